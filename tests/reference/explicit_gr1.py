"""The explicit-state GR(1) reference solver: every state enumerated, fixpoints over sets.

The game (thesis eq. 2.7) is (θe ∧ □ρe ∧ ⋀i □◇Ji) → (θs ∧ □ρs ∧ ⋀j □◇Gj) with Mealy steps: from
state s the environment picks next values e′ with ρe(s, e′), then the system picks s′ with
ρs(s, e′s′).  A *transition* is a pair (s, t) of full valuations; Ji and Gj are judged on
transitions because they may mention next values.  The winning region is

    W = νZ. ⋀j μY. ⋁i νX. cpre((Gj ∧ Z′) ∨ Y′ ∨ (¬Ji ∧ X′))
    cpre(T) = { s | ∀e′. ρe(s, e′) → ∃s′. ρs(s, e′s′) ∧ (s, e′s′) ∈ T }

computed literally (no assumption Ji: one trivially-true J; no guarantee Gj: one true G).  An
environment without a legal move loses: cpre holds vacuously.  The verdict (``compiler/ir.py``):

* ``"forall-exists"``: ∀e. (∃s. θe) → ∃s. (θe ∧ θs ∧ W);
* ``"robotics"``: ∀e ∀s. (θe ∧ θs) → W.

Simple rather than fast: meant for games of at most ~10 bits of state.  Usage::

    from reference.explicit_gr1 import solve

    result = solve(game)
    result.winning                     # frozenset of states, tuples in game.variables order
    result.realizable("forall-exists") # bool; also "robotics" or an InitSemantics
    result.initial_states              # frozenset of states satisfying θe ∧ θs

``build_arena``, ``cpre`` and ``gr1_operator`` (one application of the Z body) are exposed for
property tests.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

from stride.compiler.ir import Conjunct, Expr, Game, InitSemantics, Value

from .evaluate import Evaluator, PartialState, State, mentioned, valuations

MAX_STATES = 1 << 12


class IllFormedGame(ValueError):
    """The game breaks an IR rule the reference relies on (priming, unknown variable, size)."""


@dataclass(frozen=True)
class Transition:
    """One legal step from a state: where it leads, and which Gj / Ji it satisfies."""

    target: int
    goals: tuple[bool, ...]
    """Gj(s, t) for each system liveness guarantee j (one ``True`` when there are none)."""
    assumptions: tuple[bool, ...]
    """Ji(s, t) for each environment liveness assumption i (one ``True`` when there are none)."""


@dataclass(frozen=True)
class EnvMove:
    """One environment move e′ allowed by ρe, with every system answer allowed by ρs."""

    inputs: tuple[Value, ...]
    """e′, in ``game.env_vars`` order."""
    answers: tuple[Transition, ...]


@dataclass(frozen=True)
class Arena:
    """The explicit game graph.  States are indexed by their position in ``states``."""

    game: Game
    states: tuple[State, ...]
    moves: tuple[tuple[EnvMove, ...], ...]
    """Per state: the environment's legal moves (none: the environment has lost)."""
    env_init: tuple[bool, ...]
    """Per state: θe."""
    sys_init: tuple[bool, ...]
    """Per state: θs."""

    @property
    def num_goals(self) -> int:
        return max(1, len(self.game.sys_liveness))

    @property
    def num_assumptions(self) -> int:
        return max(1, len(self.game.env_liveness))

    def index(self, state: State) -> int:
        return self.states.index(state)


def _formula(conjuncts: Iterable[Conjunct]) -> list[Expr]:
    return [c.formula for c in conjuncts]


def validate(game: Game) -> None:
    """Raise :class:`IllFormedGame` unless every conjunct respects the IR's variable rules.

    Initial conditions read current values only; ρe may read next values of environment variables
    only; ρs and liveness formulas may read every current and next value.
    """
    names = [v.name for v in game.variables]
    if len(set(names)) != len(names):
        raise IllFormedGame(f"game {game.name!r}: duplicate variable names {names}")
    owner = {v.name: v.owner for v in game.variables}
    for section, rule in (
        ("env_init", "none"),
        ("sys_init", "none"),
        ("env_safety", "env"),
        ("sys_safety", "all"),
        ("env_liveness", "all"),
        ("sys_liveness", "all"),
    ):
        for k, c in enumerate(getattr(game, section)):
            for name, primed in sorted(mentioned(c.formula)):
                if name not in owner:
                    raise IllFormedGame(f"{section}[{k}] {c.label!r}: unknown variable {name!r}")
                if primed and (rule == "none" or (rule == "env" and owner[name] != "env")):
                    raise IllFormedGame(
                        f"{section}[{k}] {c.label!r}: may not read the next value of {name!r}"
                    )


def build_arena(game: Game, max_states: int = MAX_STATES) -> Arena:
    """Enumerate every state and every legal transition of ``game``."""
    validate(game)
    names = [v.name for v in game.variables]
    count = 1
    for v in game.variables:
        count *= v.domain.size()
    if count > max_states:
        raise IllFormedGame(f"game {game.name!r} has {count} states, more than {max_states}")
    states: tuple[State, ...] = tuple(valuations(game.variables))
    index = {s: k for k, s in enumerate(states)}
    env_pos = [k for k, v in enumerate(game.variables) if v.owner == "env"]
    sys_pos = [k for k, v in enumerate(game.variables) if v.owner == "sys"]
    env_vals = valuations(game.env_vars)
    sys_vals = valuations(game.sys_vars)

    def conj(formulas: list[Expr]) -> Callable[[PartialState, PartialState | None], bool]:
        evs = [Evaluator(f, names) for f in formulas]
        return lambda cur, nxt: all(ev.holds(cur, nxt) for ev in evs)

    theta_e, theta_s = conj(_formula(game.env_init)), conj(_formula(game.sys_init))
    rho_e, rho_s = conj(_formula(game.env_safety)), conj(_formula(game.sys_safety))
    goals = [Evaluator(f, names) for f in _formula(game.sys_liveness)]
    assumptions = [Evaluator(f, names) for f in _formula(game.env_liveness)]

    moves: list[tuple[EnvMove, ...]] = []
    for s in states:
        legal: list[EnvMove] = []
        for e in env_vals:
            partial: list[Value | None] = [None] * len(names)
            for k, x in zip(env_pos, e, strict=True):
                partial[k] = x
            if not rho_e(s, tuple(partial)):
                continue
            answers: list[Transition] = []
            for y in sys_vals:
                full = list(partial)
                for k, x in zip(sys_pos, y, strict=True):
                    full[k] = x
                t = tuple(full)
                if not rho_s(s, t):
                    continue
                g = tuple(ev.holds(s, t) for ev in goals) or (True,)
                a = tuple(ev.holds(s, t) for ev in assumptions) or (True,)
                answers.append(Transition(index[t], g, a))  # type: ignore[index]
            legal.append(EnvMove(e, tuple(answers)))
        moves.append(tuple(legal))
    return Arena(
        game=game,
        states=states,
        moves=tuple(moves),
        env_init=tuple(theta_e(s, None) for s in states),
        sys_init=tuple(theta_s(s, None) for s in states),
    )


StateSet = frozenset[int]
"""A set of state indices of an :class:`Arena`."""


def cpre(arena: Arena, target: Callable[[int, Transition], bool]) -> StateSet:
    """cpre(T) = { s | ∀e′. ρe(s, e′) → ∃s′. ρs(s, e′s′) ∧ T(s, e′s′) }, T given as a predicate."""
    return frozenset(
        s
        for s, legal in enumerate(arena.moves)
        if all(any(target(s, tr) for tr in move.answers) for move in legal)
    )


def nu_x(arena: Arena, z: StateSet, y: StateSet, j: int, i: int) -> StateSet:
    """νX. cpre((Gj ∧ Z′) ∨ Y′ ∨ (¬Ji ∧ X′)), iterated down from every state."""

    def body(x: StateSet) -> Callable[[int, Transition], bool]:
        def good(_s: int, tr: Transition) -> bool:
            return (
                (tr.goals[j] and tr.target in z)
                or tr.target in y
                or (not tr.assumptions[i] and tr.target in x)
            )

        return good

    x: StateSet = frozenset(range(len(arena.states)))
    while True:
        x_next = cpre(arena, body(x))
        if x_next == x:
            return x
        x = x_next


def mu_y_layers(arena: Arena, z: StateSet, j: int) -> list[StateSet]:
    """The iterates Y₀ = ∅ ⊆ Y₁ ⊆ … of μY. ⋁i νX. cpre((Gj ∧ Z′) ∨ Y′ ∨ (¬Ji ∧ X′)).

    The last element is the fixpoint.
    """
    layers: list[StateSet] = [frozenset()]
    while True:
        y = layers[-1]
        y_next: StateSet = frozenset().union(
            *(nu_x(arena, z, y, j, i) for i in range(arena.num_assumptions))
        )
        if y_next == y:
            return layers
        layers.append(y_next)


def gr1_operator(arena: Arena, z: StateSet) -> StateSet:
    """One application of the body of νZ: ⋀j μY. ⋁i νX. cpre((Gj ∧ Z′) ∨ Y′ ∨ (¬Ji ∧ X′))."""
    result: StateSet = frozenset(range(len(arena.states)))
    for j in range(arena.num_goals):
        result &= mu_y_layers(arena, z, j)[-1]
    return result


def winning_indices(arena: Arena) -> StateSet:
    """W = νZ. gr1_operator(Z), iterated down from every state."""
    z: StateSet = frozenset(range(len(arena.states)))
    while True:
        z_next = gr1_operator(arena, z)
        if z_next == z:
            return z
        z = z_next


def _env_part(arena: Arena, s: int) -> tuple[Value, ...]:
    state = arena.states[s]
    return tuple(x for x, v in zip(state, arena.game.variables, strict=True) if v.owner == "env")


def realizable_from(arena: Arena, winning: StateSet, semantics: InitSemantics | str) -> bool:
    """The verdict for a winning region under the given initial-state semantics."""
    mode = InitSemantics(semantics)
    n = range(len(arena.states))
    if mode is InitSemantics.ROBOTICS:
        # ∀e ∀s. (θe ∧ θs) → W
        return all(s in winning for s in n if arena.env_init[s] and arena.sys_init[s])
    # ∀e. (∃s. θe) → ∃s. (θe ∧ θs ∧ W)
    needed = {_env_part(arena, s) for s in n if arena.env_init[s]}
    met = {
        _env_part(arena, s) for s in n if arena.env_init[s] and arena.sys_init[s] and s in winning
    }
    return needed <= met


@dataclass(frozen=True)
class ReferenceResult:
    """What the reference solver says about a game."""

    arena: Arena
    winning_set: StateSet
    """W as state indices of ``arena``."""

    @property
    def winning(self) -> frozenset[State]:
        """W as a set of full valuations (tuples in ``game.variables`` order)."""
        return frozenset(self.arena.states[s] for s in self.winning_set)

    @property
    def initial_states(self) -> frozenset[State]:
        """Every state that satisfies θe ∧ θs."""
        a = self.arena
        return frozenset(
            a.states[s] for s in range(len(a.states)) if a.env_init[s] and a.sys_init[s]
        )

    def realizable(self, semantics: InitSemantics | str = InitSemantics.FORALL_EXISTS) -> bool:
        return realizable_from(self.arena, self.winning_set, semantics)


def solve(game: Game, max_states: int = MAX_STATES) -> ReferenceResult:
    """Build the arena of ``game`` and compute its winning region."""
    arena = build_arena(game, max_states)
    return ReferenceResult(arena, winning_indices(arena))


def winning_region(game: Game) -> frozenset[State]:
    """W of ``game``: the states from which the system wins (tuples in ``game.variables`` order)."""
    return solve(game).winning


def is_realizable(game: Game, semantics: InitSemantics | str = InitSemantics.FORALL_EXISTS) -> bool:
    """Whether the system has a winning strategy from the initial states ``semantics`` requires."""
    return solve(game).realizable(semantics)
