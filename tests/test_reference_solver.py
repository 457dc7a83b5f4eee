"""The explicit reference solver, its evaluator and the machine checker, on known games.

Hand-made games fix the winning region and both verdicts; hand-built machines (good and broken)
fix what ``check_machine`` must accept and reject; hypothesis checks properties that must hold
on any game (fixpoint, monotonicity in assumptions and guarantees, the two init semantics).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import replace

import pytest
from hypothesis import given, settings
from reference.check_machine import check_machine, strongly_connected_components
from reference.evaluate import EvaluationError, Evaluator, evaluate
from reference.explicit_gr1 import (
    IllFormedGame,
    build_arena,
    cpre,
    gr1_operator,
    solve,
    winning_indices,
)
from reference.strategy import synthesize
from strategies.games import bits, games
from stride.compiler.ir import (
    FALSE,
    TRUE,
    Add,
    And,
    BoolDomain,
    Compare,
    Conjunct,
    Const,
    EnumDomain,
    Expr,
    Game,
    Iff,
    Implies,
    IntDomain,
    Not,
    Or,
    Sub,
    Var,
    Variable,
    Xor,
)
from stride.compiler.machine import Machine

# --------------------------------------------------------------------------------------------
# helpers

BOOL = BoolDomain()


def P(name: str) -> Var:
    """The next value of ``name``."""
    return Var(name, True)


def make_game(variables: list[Variable], **sections: Sequence[Expr]) -> Game:
    conj = {
        name: tuple(Conjunct(f, label=f"{name}[{k}]") for k, f in enumerate(formulas))
        for name, formulas in sections.items()
    }
    return Game("test", tuple(variables), **conj)  # type: ignore[arg-type]


def env(name: str, domain: BoolDomain | IntDomain | EnumDomain = BOOL) -> Variable:
    return Variable(name, domain, "env")


def sys(name: str, domain: BoolDomain | IntDomain | EnumDomain = BOOL) -> Variable:
    return Variable(name, domain, "sys")


def step_at_most_one(x: str) -> Expr:
    """|x′ − x| ≤ 1."""
    return And(
        (Compare("<=", P(x), Add(Var(x), Const(1))), Compare(">=", P(x), Sub(Var(x), Const(1))))
    )


def states_where(game: Game, pred: object) -> frozenset[tuple[object, ...]]:
    """Every state (tuple in game.variables order) whose valuation satisfies ``pred(dict)``."""
    arena = build_arena(game)
    names = [v.name for v in game.variables]
    return frozenset(s for s in arena.states if pred(dict(zip(names, s, strict=True))))  # type: ignore[operator]


# --------------------------------------------------------------------------------------------
# the evaluator


def test_evaluate_exact_arithmetic_and_comparisons() -> None:
    x, y = Var("x"), Var("y")
    assert evaluate(Add(x, Const(3)), {"x": 5}) == 8
    assert evaluate(Sub(x, y), {"x": 0, "y": 3}) == -3  # no wrap-around
    assert evaluate(Compare("<", Sub(x, y), Const(0)), {"x": 0, "y": 3}) is True
    assert evaluate(Compare(">=", P("x"), Add(x, Const(1))), {"x": 1}, {"x": 2}) is True
    assert evaluate(Compare("=", x, Const("red")), {"x": "red"}) is True
    assert evaluate(Compare("!=", x, y), {"x": "red", "y": "red"}) is False
    assert evaluate(Xor(Var("b"), Not(Var("c"))), {"b": True, "c": True}) is True
    assert evaluate(Implies(FALSE, FALSE), {}) is True
    assert evaluate(Iff(TRUE, Var("b")), {"b": False}) is False


def test_evaluate_rejects_ill_typed_expressions() -> None:
    with pytest.raises(EvaluationError, match="comparison of bool with int"):
        evaluate(Compare("=", Var("b"), Const(1)), {"b": True})
    with pytest.raises(EvaluationError, match="expected an integer"):
        evaluate(Add(Var("b"), Const(1)), {"b": True})
    with pytest.raises(EvaluationError, match="expected a formula"):
        evaluate(And((Var("x"), TRUE)), {"x": 1})
    with pytest.raises(EvaluationError, match="comparison of enum with int"):
        evaluate(Compare("<", Var("x"), Const(1)), {"x": "red"})
    with pytest.raises(EvaluationError, match="next-step values"):
        evaluate(P("x"), {"x": True})
    with pytest.raises(EvaluationError, match="unknown variable"):
        evaluate(Var("nope"), {"x": True})


def test_evaluator_shares_dag_nodes() -> None:
    # 200 levels of e_{k+1} = e_k ∧ e_k: a tree walk would take 2^200 steps
    e: Expr = Var("b")
    for _ in range(200):
        e = And((e, e))
    ev = Evaluator(e, ["b"])
    assert ev((True,)) is True and ev((False,)) is False
    assert ev.support_current == (0,) and ev.support_next == ()


# --------------------------------------------------------------------------------------------
# hand-made games with known winning regions and verdicts


def test_trivially_realizable() -> None:
    g = make_game([env("e"), sys("s")])
    r = solve(g)
    assert len(r.winning) == 4
    assert r.realizable("forall-exists") and r.realizable("robotics")


def test_trivially_unrealizable() -> None:
    g = make_game([env("e"), sys("s")], sys_safety=[FALSE])
    r = solve(g)
    assert r.winning == frozenset()
    assert not r.realizable("forall-exists") and not r.realizable("robotics")


def test_pure_safety_game_partial_region() -> None:
    # the env may demand x′ = 2 at any step; x moves by at most one: only x ≥ 1 is safe
    x = IntDomain(0, 2)
    base = make_game(
        [env("e"), sys("x", x)],
        sys_safety=[step_at_most_one("x"), Implies(P("e"), Compare("=", P("x"), Const(2)))],
    )
    r = solve(base)
    assert r.winning == states_where(base, lambda v: v["x"] >= 1)
    assert r.realizable("forall-exists")  # the system starts at x ≥ 1
    assert not r.realizable("robotics")  # x = 0 satisfies the (empty) initial conditions
    at_zero = replace(base, sys_init=(Conjunct(Compare("=", Var("x"), Const(0))),), _index={})
    assert not solve(at_zero).realizable("forall-exists")
    at_one = replace(base, sys_init=(Conjunct(Compare("=", Var("x"), Const(1))),), _index={})
    assert solve(at_one).realizable("robotics")


def test_buchi_game_env_can_freeze_the_system() -> None:
    # x in 0..3 moves by one; the env can freeze it (e′ → x′ = x); goal: x = 3 infinitely often
    g = make_game(
        [env("e"), sys("x", IntDomain(0, 3))],
        sys_safety=[step_at_most_one("x"), Implies(P("e"), Compare("=", P("x"), Var("x")))],
        sys_liveness=[Compare("=", Var("x"), Const(3))],
    )
    r = solve(g)
    assert r.winning == states_where(g, lambda v: v["x"] == 3)
    assert r.realizable()  # the system may start at x = 3
    assert not r.realizable("robotics")


def test_env_liveness_assumption_saves_the_system() -> None:
    # same game, but the env must unfreeze infinitely often: every state wins
    g = make_game(
        [env("e"), sys("x", IntDomain(0, 3))],
        sys_safety=[step_at_most_one("x"), Implies(P("e"), Compare("=", P("x"), Var("x")))],
        sys_liveness=[Compare("=", Var("x"), Const(3))],
        env_liveness=[Not(Var("e"))],
    )
    r = solve(g)
    assert len(r.winning) == len(r.arena.states) == 8
    assert r.realizable() and r.realizable("robotics")


def test_two_goals_patrol() -> None:
    # visit both ends of 0..4 infinitely often while the env may freeze, but not forever
    g = make_game(
        [env("e"), sys("x", IntDomain(0, 4))],
        sys_safety=[step_at_most_one("x"), Implies(P("e"), Compare("=", P("x"), Var("x")))],
        sys_liveness=[Compare("=", Var("x"), Const(0)), Compare("=", Var("x"), Const(4))],
        env_liveness=[Not(P("e"))],
    )
    assert len(solve(g).winning) == 10
    no_assumption = replace(g, env_liveness=(), _index={})
    assert solve(no_assumption).winning == frozenset()


def test_primed_liveness_is_judged_on_transitions() -> None:
    frozen = [Iff(P("s"), Var("s"))]
    changes = make_game(
        [env("e"), sys("s")], sys_safety=frozen, sys_liveness=[Xor(P("s"), Var("s"))]
    )
    assert solve(changes).winning == frozenset()
    holds = make_game([env("e"), sys("s")], sys_safety=frozen, sys_liveness=[Var("s")])
    assert solve(holds).winning == states_where(holds, lambda v: v["s"])
    # the env may freeze s (e′ → s′ = s) but must let go infinitely often — a primed assumption
    toggle = make_game(
        [env("e"), sys("s")],
        sys_safety=[Implies(P("e"), Iff(P("s"), Var("s")))],
        sys_liveness=[Xor(P("s"), Var("s"))],
        env_liveness=[Not(P("e"))],
    )
    assert len(solve(toggle).winning) == 4
    assert solve(replace(toggle, env_liveness=(), _index={})).winning == frozenset()


def test_initial_semantics_differ() -> None:
    # s is frozen and must hold infinitely often: only s = true wins
    g = make_game([env("e"), sys("s")], sys_safety=[Iff(P("s"), Var("s"))], sys_liveness=[Var("s")])
    r = solve(g)
    assert r.realizable("forall-exists")  # the system picks s = true initially
    assert not r.realizable("robotics")  # (e, s = false) satisfies both (empty) inits
    constrained = replace(g, sys_init=(Conjunct(Var("s")),), _index={})
    assert solve(constrained).realizable("robotics")


def test_env_without_legal_move_loses() -> None:
    # from e = true the env has no legal move; the system can never move at all
    g = make_game([env("e"), sys("s")], env_safety=[Not(Var("e"))], sys_safety=[FALSE])
    r = solve(g)
    assert r.winning == states_where(g, lambda v: v["e"])
    assert not r.realizable()
    assert solve(replace(g, env_init=(Conjunct(Var("e")),), _index={})).realizable()


def test_env_init_mentioning_outputs() -> None:
    # θe = (e ↔ s): for each e, only s = e is a possible start; W = {s}
    g = make_game(
        [env("e"), sys("s")],
        env_init=[Iff(Var("e"), Var("s"))],
        sys_safety=[Iff(P("s"), Var("s"))],
        sys_liveness=[Var("s")],
    )
    r = solve(g)
    assert not r.realizable("forall-exists")  # e = false forces s = false, a losing state
    assert not r.realizable("robotics")


def test_non_power_of_two_domains() -> None:
    # env e in 1..5, sys x in 0..2 moving by one; x′ + 3 ≥ e′ must hold
    g = make_game(
        [env("e", IntDomain(1, 5)), sys("x", IntDomain(0, 2))],
        sys_safety=[step_at_most_one("x"), Compare(">=", Add(P("x"), Const(3)), P("e"))],
    )
    r = solve(g)
    assert len(r.arena.states) == 15  # no value outside the domains
    assert r.winning == states_where(g, lambda v: v["x"] >= 1)


def test_exact_arithmetic_no_wraparound() -> None:
    # x′ = x + 1 cannot be met at x = 3 (4 is not 0): every state eventually loses
    counter = make_game(
        [env("e"), sys("x", IntDomain(0, 3))],
        sys_safety=[Compare("=", P("x"), Add(Var("x"), Const(1)))],
    )
    assert solve(counter).winning == frozenset()
    wrap = Or(
        (
            Compare("=", P("x"), Add(Var("x"), Const(1))),
            And((Compare("=", Var("x"), Const(3)), Compare("=", P("x"), Const(0)))),
        )
    )
    assert (
        len(solve(make_game([env("e"), sys("x", IntDomain(0, 3))], sys_safety=[wrap])).winning) == 8
    )
    # negative intermediate values are exact too: x − 2 < 0 at x ∈ {0, 1}
    neg = make_game(
        [env("e"), sys("x", IntDomain(0, 3))],
        sys_safety=[Compare(">=", Sub(P("x"), Const(2)), Const(0))],
    )
    assert len(solve(neg).winning) == 8


def test_enumerations_compare_by_symbol() -> None:
    d = EnumDomain(("n", "e", "s", "w"))
    g = make_game(
        [env("o", d), sys("h", d)],
        sys_safety=[Compare("!=", P("h"), P("o")), Compare("=", P("h"), Var("h"))],
    )
    # h is frozen and the env may step onto it: nothing wins
    assert solve(g).winning == frozenset()
    avoid = make_game([env("o", d), sys("h", d)], sys_safety=[Compare("!=", P("h"), P("o"))])
    assert len(solve(avoid).winning) == 16


def test_ill_formed_games_are_rejected() -> None:
    with pytest.raises(IllFormedGame, match="next value of 's'"):
        build_arena(make_game([env("e"), sys("s")], env_safety=[P("s")]))
    with pytest.raises(IllFormedGame, match="next value of 'e'"):
        build_arena(make_game([env("e"), sys("s")], sys_init=[P("e")]))
    with pytest.raises(IllFormedGame, match="unknown variable 'z'"):
        build_arena(make_game([env("e"), sys("s")], sys_safety=[Var("z")]))


# --------------------------------------------------------------------------------------------
# check_machine on hand-built machines
#
# the game: s must copy e (s′ ↔ e′) and hold infinitely often, assuming e does

COPY_VARS = [env("e"), sys("s")]
COPY = make_game(
    COPY_VARS, sys_safety=[Iff(P("s"), P("e"))], sys_liveness=[Var("s")], env_liveness=[Var("e")]
)


def copy_machine(
    edges: tuple[tuple[tuple[tuple[bool, ...], int], ...], ...] | None = None,
    values: tuple[tuple[bool, ...], ...] = ((False, False), (True, True)),
    initial: tuple[int, ...] = (0, 1),
) -> Machine:
    default = (((False,), 0), ((True,), 1))
    return Machine(
        variables=tuple(COPY_VARS),
        inputs=("e",),
        outputs=("s",),
        values=values,
        goal=(0,) * len(values),
        edges=edges if edges is not None else (default,) * len(values),
        initial=initial,
    )


def test_good_machine_passes() -> None:
    assert check_machine(COPY, copy_machine()) == []
    assert solve(COPY).realizable()


def test_missing_input_is_caught() -> None:
    m = copy_machine(edges=((((False,), 0),), (((False,), 0), ((True,), 1))))
    (msg,) = check_machine(COPY, m)
    assert msg == "node 0 (e=False, s=False) does not answer the input (e=True)"


def test_safety_breaking_edge_is_caught() -> None:
    values = ((False, False), (True, True), (True, False))
    bad = (((False,), 0), ((True,), 2))
    m = copy_machine(edges=(bad, bad, bad), values=values, initial=(0, 1))
    errors = check_machine(COPY, m)
    assert (
        "edge node 0 (e=False, s=False) --(e=True)--> node 2 violates sys_safety #0 'sys_safety[0]'"
        in errors
    )


def test_bad_cycle_is_caught() -> None:
    # without the assumption, staying at e = s = false forever is a legal losing run
    game = replace(COPY, env_liveness=(), _index={})
    errors = check_machine(game, copy_machine())
    assert len(errors) == 1
    assert errors[0].startswith(
        "sys_liveness #0 'sys_liveness[0]' is never met on a reachable cycle through nodes [0]"
    )


def test_missing_initial_node_and_bad_initial_node() -> None:
    assert check_machine(COPY, copy_machine(initial=(0,))) == [
        "no initial node for the initial input (e=True)"
    ]
    game = replace(COPY, sys_init=(Conjunct(Not(Var("s")), label="start low"),), _index={})
    assert check_machine(game, copy_machine()) == [
        "initial node 1 (e=True, s=True) violates sys_init #0 'start low'"
    ]


def test_robotics_semantics_needs_every_initial_state() -> None:
    errors = check_machine(COPY, copy_machine(), semantics="robotics")
    assert errors == [
        "no initial node for the initial state (e=False, s=True)",
        "no initial node for the initial state (e=True, s=False)",
    ]


def test_label_and_successor_disagree() -> None:
    m = copy_machine(edges=((((False,), 1), ((True,), 1)), (((False,), 0), ((True,), 1))))
    errors = check_machine(COPY, m)
    assert errors == [
        "edge node 0 (e=False, s=False) --(e=False)--> node 1: "
        "successor's inputs differ from the label"
    ]


def test_shape_mismatch() -> None:
    m = replace(copy_machine(), inputs=("s",), outputs=("e",))
    assert check_machine(COPY, m) == ["machine inputs ['s'] are not the env variables"]
    m = copy_machine(values=((False, 2), (True, True)))  # type: ignore[arg-type]
    assert "node 0: s=2 is outside its domain bool" in check_machine(COPY, m)


def test_strongly_connected_components() -> None:
    succ = {0: [1], 1: [2, 3], 2: [0], 3: [3], 4: [0]}
    assert sorted(strongly_connected_components([0, 1, 2, 3, 4], succ)) == [[0, 1, 2], [3], [4]]


# --------------------------------------------------------------------------------------------
# properties of random games


@given(games(max_bits=7))
def test_winning_region_is_the_greatest_fixpoint(game: Game) -> None:
    arena = build_arena(game)
    w = winning_indices(arena)
    assert gr1_operator(arena, w) == w
    # the system can always stay inside W (W ⊆ cpre(W′))
    assert w <= cpre(arena, lambda _s, tr: tr.target in w)


@given(games(max_bits=6))
def test_robotics_implies_forall_exists(game: Game) -> None:
    r = solve(game)
    a = r.arena
    env_part = [
        tuple(x for x, v in zip(s, game.variables, strict=True) if v.owner == "env")
        for s in a.states
    ]
    starts = {env_part[k] for k in range(len(a.states)) if a.env_init[k]}
    both = {env_part[k] for k in range(len(a.states)) if a.env_init[k] and a.sys_init[k]}
    if r.realizable("robotics") and starts <= both:
        assert r.realizable("forall-exists")


@given(games(max_bits=5), games(max_bits=5))
def test_assumptions_help_and_guarantees_hurt(game: Game, other: Game) -> None:
    # borrow a liveness formula only when it reads the same variables
    w = solve(game).winning_set
    names = [(v.name, v.domain, v.owner) for v in game.variables]
    if [(v.name, v.domain, v.owner) for v in other.variables] != names:
        other = game
    extra = (other.env_liveness + other.sys_liveness + (Conjunct(TRUE),))[0]
    more_assumed = replace(game, env_liveness=game.env_liveness + (extra,), _index={})
    assert w <= solve(more_assumed).winning_set
    more_promised = replace(game, sys_liveness=game.sys_liveness + (extra,), _index={})
    assert solve(more_promised).winning_set <= w
    if game.sys_liveness:
        fewer_promised = replace(game, sys_liveness=game.sys_liveness[1:], _index={})
        assert w <= solve(fewer_promised).winning_set
    # a trivially true assumption or guarantee changes nothing
    with_true = replace(game, env_liveness=game.env_liveness + (Conjunct(TRUE),), _index={})
    assert solve(with_true).winning_set == w


@given(games(max_bits=6))
def test_safety_only_region_contains_the_winning_region(game: Game) -> None:
    arena = build_arena(game)
    w = winning_indices(arena)
    safe = winning_indices(build_arena(replace(game, env_liveness=(), sys_liveness=(), _index={})))
    assert w <= safe


def test_random_games_split() -> None:
    """Drawn games are valid and small, and both verdicts and partial regions are common."""
    tally: Counter[object] = Counter()

    @settings(max_examples=100, derandomize=True, database=None)
    @given(games(max_bits=7))
    def draw(game: Game) -> None:
        assert 2 <= sum(bits(v.domain) for v in game.variables) <= 7
        assert 1 <= len(game.env_vars) <= 5 and 1 <= len(game.sys_vars) <= 5
        r = solve(game)
        tally[r.realizable()] += 1
        size, won = len(r.arena.states), len(r.winning_set)
        tally["W=all" if won == size else "W=empty" if won == 0 else "W partial"] += 1

    draw()
    total = tally[True] + tally[False]
    print(f"random games: {dict(tally)}")
    assert tally[True] >= total // 4 and tally[False] >= total // 4, tally
    assert tally["W partial"] >= total // 10, tally


# --------------------------------------------------------------------------------------------
# the reference's own strategy, checked by check_machine: the solver and the checker agree


def test_reference_strategy_on_known_games() -> None:
    m = synthesize(solve(COPY))
    assert m is not None and check_machine(COPY, m) == []
    # the first winning start per input: s = false for both; then s copies e
    assert [m.values[k] for k in m.initial] == [(False, False), (True, False)]
    assert sorted(m.values) == [(False, False), (True, False), (True, True)]
    # unrealizable: no machine
    assert synthesize(solve(replace(COPY, env_liveness=(), _index={}))) is None


@given(games(max_bits=6))
def test_reference_strategy_wins_random_games(game: Game) -> None:
    r = solve(game)
    for semantics in ("forall-exists", "robotics"):
        machine = synthesize(r, semantics)
        assert (machine is not None) == r.realizable(semantics)
        if machine is not None:
            assert check_machine(game, machine, semantics) == []
