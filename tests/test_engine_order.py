"""The encoder's static order and clustering heuristics (engine speed work, issue #3).

The heuristics change only how fast the solver runs, never what it computes: the verdict and the
winning region (as a set of states) are the same under every order, which
tests/test_solver_vs_reference.py checks on random games; here, on a small case-by-case table
of the kind the thesis' navigation specifications are made of, that the heuristics do what
their documentation says.
"""

from __future__ import annotations

from stride.compiler.bdd import make_manager
from stride.compiler.encode import encode
from stride.compiler.order import _interacting_groups, _VarMasks
from stride.compiler.slugs.structured import parse_structuredslugs
from stride.compiler.solve import solve

# A robot cell r (an input moved by the system's request d) and two obstacles a, b whose next
# cell each depends, case by case, on r and on the obstacle's own cell: two tables sharing r.
# One stray comparison of an obstacle with the robot ("a' != r") among many table lines.
N = 15  # cells 0..N-1: a table has N² lines, more than COMPARED_SHARE (200)
_HEADER = f"""[INPUT]
a:0...{N - 1}
b:0...{N - 1}
r:0...{N - 1}

[OUTPUT]
d:0...2

[ENV_INIT]
r = 0
a = {N - 1}
b = {N - 2}

[SYS_INIT]
d = 0

[ENV_TRANS]
d = 0 -> r' = r
d = 1 -> r' + 1 = r
d = 2 -> r' = r + 1
"""


def _table(obstacle: str) -> str:
    lines = []
    for r in range(N):
        for x in range(N):
            succ = sorted({x, min(N - 1, x + 1), max(0, x - 1)} - {r} or {x})
            lines.append(f"(r = {r} /\\ {obstacle} = {x}) -> "
                         + " \\/ ".join(f"{obstacle}' = {s}" for s in succ))
    return "\n".join(lines) + "\n"


SPEC = (_HEADER + _table("a") + _table("b") + "d = 0 -> a' != r\n\n"
        "[SYS_LIVENESS]\nr = 0\n"
        f"r = {N - 1}\n\n"
        "[ENV_LIVENESS]\na = 0\n")


def _game():  # type: ignore[no-untyped-def]
    return parse_structuredslugs(SPEC, "tables.structuredslugs")


def test_tables_keep_cells_apart_and_the_selector_on_top() -> None:
    game = _game()
    groups = _interacting_groups(game, _VarMasks(game))
    # one comparison among N² + 1 shared conjuncts does not interleave a with r
    assert ["a"] in groups and ["b"] in groups
    assert not any("a" in g and "r" in g for g in groups)
    # r selects the updates of a and b in every table line: its group comes first
    assert "r" in groups[0]


def test_arithmetic_pairs_are_still_interleaved() -> None:
    game = parse_structuredslugs(
        "[INPUT]\nx:0...7\n[OUTPUT]\ny:0...7\n[SYS_TRANS]\ny' = x' + 1\ny' = x + 1 \\/ y' = x\n"
        "[SYS_LIVENESS]\ny = 3\n", "sum.structuredslugs")
    groups = _interacting_groups(game, _VarMasks(game))
    assert ["x", "y"] in groups


def test_each_next_variable_is_quantified_after_its_own_cluster() -> None:
    """The range constraints (a, b, r range over 0..14 on 4 bits) are one conjunct per variable:
    no cluster mentions every next-state variable, so early quantification can quantify a'
    before the clusters of b' (before the fix, the last cluster quantified all of them)."""
    game = _game()
    sym = encode(game, make_manager("oxidd"), cluster_limit=50)
    assert len(sym.env_trans.parts) > 1
    schedule = sym.env_trans._schedule
    assert all(len(q.vars) < len(sym.env_next.vars) for q in schedule)
    a_next = set(sym.bits["a"].nxt)
    b_next = set(sym.bits["b"].nxt)
    step = {v: i for i, q in enumerate(schedule) for v in q.vars}
    assert {step[v] for v in a_next} != {step[v] for v in b_next}
    assert len(sym.env_trans.part_supports()) == len(sym.env_trans.parts)


def test_order_heuristics_do_not_change_the_winning_region() -> None:
    """Same game under the old rule (every compared pair interleaved, groups in declaration
    order) and the weighed one: same verdict, same number of winning states."""
    import stride.compiler.order as enc

    game = _game()
    results = []
    for weighed in (True, False):
        old = enc.WEIGHED_GROUPS
        enc.WEIGHED_GROUPS = weighed
        try:
            mgr = make_manager("oxidd")
            sym = encode(game, mgr, ordering="interleave")
        finally:
            enc.WEIGHED_GROUPS = old
        sol = solve(sym, strategy=False)
        states = mgr.sat_count(sol.winning & sym.valid, list(sym.cur_vars))
        results.append((sol.realizable, states))
    assert results[0] == results[1]
    assert results[0][1] > 0
