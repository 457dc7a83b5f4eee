"""A winning controller read off the explicit fixpoints: the reference's own strategy.

Memory is the index j of the pursued guarantee.  For goal j at fixpoint Z = W the μY iterates
Y₀ = ∅ ⊆ Y₁ ⊆ … ⊆ Yₖ = W and, per rank r ≥ 1 and assumption i,

    X_{j,r,i} = νX. cpre((Gj ∧ W′) ∨ Y′_{r−1} ∨ (¬Ji ∧ X′)),      Y_r = ⋃i X_{j,r,i}.

In state s with goal j, let r be the least rank with s ∈ Y_r and i the least index with
s ∈ X_{j,r,i}; for the environment's move the system takes the first answer (in arena order) that

1. meets Gj and stays in W — the goal becomes j + 1 (mod the number of goals); else
2. enters Y_{r−1} — closer to Gj; else
3. avoids Ji and stays in X_{j,r,i}.

One exists because s ∈ cpre(…).  Within a rank, i never increases, so a run that never leaves
rank r ends with the environment avoiding some Ji forever.  Initial nodes follow
``compiler/machine.py``: one per initial input (the first winning start) under
``"forall-exists"``, every θe ∧ θs state under ``"robotics"``.  Used to test the checker and the
solver against each other (a machine built from a wrong W fails ``check_machine``).
"""

from __future__ import annotations

from collections import deque

from stride.compiler.ir import InitSemantics, Value
from stride.compiler.machine import Machine

from .explicit_gr1 import (
    Arena,
    ReferenceResult,
    StateSet,
    Transition,
    mu_y_layers,
    nu_x,
)


class _Ranks:
    """The Y layers and X sets of one guarantee j at Z = W."""

    def __init__(self, arena: Arena, w: StateSet, j: int) -> None:
        self.layers = mu_y_layers(arena, w, j)
        self.x = {
            (r, i): nu_x(arena, w, self.layers[r - 1], j, i)
            for r in range(1, len(self.layers))
            for i in range(arena.num_assumptions)
        }
        self.num_assumptions = arena.num_assumptions

    def rank(self, s: int) -> tuple[int, int]:
        r = next(r for r in range(1, len(self.layers)) if s in self.layers[r])
        i = next(i for i in range(self.num_assumptions) if s in self.x[(r, i)])
        return r, i


def _choose(
    answers: tuple[Transition, ...], w: StateSet, ranks: _Ranks, j: int, r: int, i: int
) -> tuple[Transition, bool]:
    """The chosen answer and whether it meets goal j (rules 1–3 of the module doc)."""
    for tr in answers:
        if tr.goals[j] and tr.target in w:
            return tr, True
    for tr in answers:
        if tr.target in ranks.layers[r - 1]:
            return tr, False
    for tr in answers:
        if not tr.assumptions[i] and tr.target in ranks.x[(r, i)]:
            return tr, False
    raise AssertionError("state outside cpre: the winning region is not a fixpoint")


def synthesize(
    result: ReferenceResult, semantics: InitSemantics | str = InitSemantics.FORALL_EXISTS
) -> Machine | None:
    """A winning Mealy machine for the solved game, or ``None`` when it is unrealizable."""
    mode = InitSemantics(semantics)
    if not result.realizable(mode):
        return None
    arena, w = result.arena, result.winning_set
    game = arena.game
    ranks = [_Ranks(arena, w, j) for j in range(arena.num_goals)]
    env_pos = [k for k, v in enumerate(game.variables) if v.owner == "env"]
    n = range(len(arena.states))
    starts = [s for s in n if arena.env_init[s] and arena.sys_init[s]]
    if mode is InitSemantics.FORALL_EXISTS:
        first: dict[tuple[Value, ...], int] = {}
        for s in starts:
            if s in w:
                first.setdefault(tuple(arena.states[s][k] for k in env_pos), s)
        starts = sorted(first.values())
    nodes: dict[tuple[int, int], int] = {}
    order: list[tuple[int, int]] = []
    for s in starts:
        nodes[(s, 0)] = len(order)
        order.append((s, 0))
    edges: list[list[tuple[tuple[Value, ...], int]]] = []
    queue = deque(order)
    while queue:
        s, j = queue.popleft()
        r, i = ranks[j].rank(s)
        out: list[tuple[tuple[Value, ...], int]] = []
        for move in arena.moves[s]:
            tr, reached = _choose(move.answers, w, ranks[j], j, r, i)
            key = (tr.target, (j + 1) % arena.num_goals if reached else j)
            if key not in nodes:
                nodes[key] = len(order)
                order.append(key)
                queue.append(key)
            out.append((move.inputs, nodes[key]))
        edges.append(sorted(out))
    return Machine(
        variables=game.variables,
        inputs=tuple(v.name for v in game.env_vars),
        outputs=tuple(v.name for v in game.sys_vars),
        values=tuple(arena.states[s] for s, _ in order),
        goal=tuple(j for _, j in order),
        edges=tuple(tuple(e) for e in edges),
        initial=tuple(range(len(starts))),
    )
