"""Unrealizable cores: which guarantees make a game unrealizable, and which assumptions matter.

The *core* is a minimal set of guarantee conjuncts (initial, safety and liveness) that is already
unrealizable together with all the assumptions: removing any one of them makes the game
realizable.  It is found by deletion in halving chunks (ddmin): a chunk is dropped whenever the
rest stays unrealizable, and the final pass tries every conjunct alone, which makes the result
minimal (not necessarily minimum).  Every test re-uses the conjuncts' BDDs (one encoding).

Assumptions never cause unrealizability — dropping one only strengthens the environment — so
they cannot be minimised the same way.  An assumption *matters* for the core when the system
relies on it: dropping it shrinks the system's winning region of the core game.  Those are the
assumptions a user could strengthen to repair the specification.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from stride.compiler.bdd.protocol import Function
from stride.compiler.encode import SymbolicGame
from stride.compiler.ir import Conjunct, InitSemantics, Section
from stride.compiler.solve import solve

Progress = Callable[[str], None]
GUARANTEES = (Section.SYS_INIT, Section.SYS_SAFETY, Section.SYS_LIVENESS)
ASSUMPTIONS = (Section.ENV_INIT, Section.ENV_SAFETY, Section.ENV_LIVENESS)
Item = tuple[Section, int]


@dataclass
class Core:
    guarantees: list[tuple[Section, int, Conjunct]]
    assumptions: list[tuple[Section, int, Conjunct]]
    solves: int
    assumptions_checked: bool
    """False when there were too many assumption conjuncts to test each one."""


def _keep(items: Sequence[Item], sections: Sequence[Section]) -> dict[Section, list[int]]:
    keep: dict[Section, list[int]] = {s: [] for s in sections}
    for sec, i in items:
        keep[sec].append(i)
    return keep


def _losing_inits(sym: SymbolicGame, winning: Function) -> Function:
    """Initial states (θe ∧ θs) outside the winning region."""
    return sym.env_init & sym.sys_init & ~winning


def unrealizable_core(
    sym: SymbolicGame,
    init: InitSemantics = InitSemantics.FORALL_EXISTS,
    *,
    progress: Progress | None = None,
    max_assumption_tests: int = 200,
) -> Core:
    """A minimal unrealizable subset of the guarantees of an unrealizable game."""
    solves = 0

    def unrealizable(items: Sequence[Item]) -> bool:
        nonlocal solves
        solves += 1
        sub = sym.restricted(_keep(items, GUARANTEES))
        return not solve(sub, init=init, strategy=False).realizable

    everything: list[Item] = [(s, i) for s in GUARANTEES for i in range(len(sym.parts[s]))]
    if not unrealizable(everything):
        raise ValueError("the game is realizable; it has no unrealizable core")
    core = list(everything)
    chunk = max(1, len(core) // 2)
    while True:
        i = 0
        while i < len(core):
            candidate = core[:i] + core[i + chunk:]
            if unrealizable(candidate):
                core = candidate
            else:
                i += chunk
        if progress:
            progress(f"core: {len(core)} guarantees left after chunks of {chunk} ({solves} solves)")
        if chunk == 1:
            break
        chunk = max(1, chunk // 2)

    # which assumptions the system relies on, in the core game
    core_keep = _keep(core, GUARANTEES)
    base = solve(sym.restricted(core_keep), init=init, strategy=False)
    solves += 1
    assumptions: list[tuple[Section, int, Conjunct]] = []
    all_assumptions = [(s, i) for s in ASSUMPTIONS for i in range(len(sym.parts[s]))]
    checked = len(all_assumptions) <= max_assumption_tests
    if checked:
        for sec, i in all_assumptions:
            others = [k for k in range(len(sym.parts[sec])) if k != i]
            weaker_game = sym.restricted({**core_keep, sec: others})
            weaker = solve(weaker_game, init=init, strategy=False)
            solves += 1
            if sec is Section.ENV_INIT:
                changed = _losing_inits(weaker_game, weaker.winning) != _losing_inits(
                    sym, base.winning)
            else:
                changed = weaker.winning != base.winning
            if changed:
                assumptions.append((sec, i, sym.parts[sec][i][1]))
    guarantees = [(sec, i, sym.parts[sec][i][1]) for sec, i in core]
    return Core(guarantees, assumptions, solves, checked)
