"""The solver's shortcuts against the textbook fixpoint, entry by entry.

:func:`stride.compiler.solve.solve` computes ∃s′. (ρs ∧ live) once per ring, grows Y by
attractor rings while cpre(live) alone grows it, warm-starts the X fixpoints from the previous Z
iteration and removes an assumption's lost states (Ji ∧ escape) from the X bound before the
first step.  None of these may change anything: the textbook solver
below recomputes every ring from scratch (no warm starts, full targets) and must give the same
winning region and the same strategy entries — goal, ring, assumption, states and target, as
BDDs — on random games and on the belief missions.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from strategies.games import games
from stride.compiler.bdd import make_manager
from stride.compiler.bdd.protocol import Function
from stride.compiler.encode import SymbolicGame, encode
from stride.compiler.ir import Game
from stride.compiler.pipeline import load
from stride.compiler.solve import cpre, reachable_states, solve

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

Entry = tuple[int, int, int, Function, Function]


def textbook(sym: SymbolicGame, reachable: bool) -> tuple[Function, list[Entry]]:
    """W = νZ. ⋀j μY. ⋁i νX. cpre((Gj ∧ Z′) ∨ Y′ ∨ (¬Ji ∧ X′)), with the solver's rings: a ring
    that cpre(live) alone grows is an attractor ring (assumption -1), otherwise every X
    fixpoint runs from Z; the last Z iteration's entries are returned."""
    mgr = sym.mgr
    z = reachable_states(sym) if reachable else mgr.true
    assert z is not None
    while True:
        z_start, record = z, []
        for j, g in enumerate(sym.sys_live):
            reach_goal = g & sym.prime(z)
            y, ring, covered = mgr.false, 0, mgr.false
            while True:
                live = reach_goal | sym.prime(y)
                forced = cpre(sym, live) & z
                if (forced & ~y) != mgr.false:
                    fresh = forced & ~covered
                    if fresh != mgr.false:
                        record.append((j, ring, -1, fresh, live))
                    covered, y, ring = covered | forced, y | forced, ring + 1
                    if (z & ~y) == mgr.false:
                        break
                    continue
                new_y = y
                for i, a in enumerate(sym.env_live):
                    if ~a == mgr.false:
                        continue
                    x = z
                    while True:
                        new_x = cpre(sym, live | (~a & sym.prime(x))) & z
                        if new_x == x:
                            break
                        x = new_x
                    fresh = x & ~covered
                    if fresh != mgr.false:
                        record.append((j, ring, i, fresh, live | (~a & sym.prime(x))))
                    covered, new_y = covered | x, new_y | x
                ring += 1
                if new_y == y or (z & ~new_y) == mgr.false:
                    y = new_y
                    break
                y = new_y
            z = z & y
        if z == z_start:
            return z, record


def assert_same(sym: SymbolicGame, reachable: bool) -> None:
    sol = solve(sym, reachable=reachable)
    winning, entries = textbook(sym, reachable)
    assert sol.winning == winning
    got = [(e.goal, e.ring, e.assumption, e.states, e.target) for e in sol.entries]
    assert len(got) == len(entries)
    for mine, ref in zip(got, entries, strict=True):
        assert mine[:3] == ref[:3]
        assert mine[3] == ref[3], f"entry {mine[:3]}: other states"
        assert mine[4] == ref[4], f"entry {mine[:3]}: other target"


@settings(max_examples=60, deadline=None)
@given(game=games(max_bits=8))
def test_random_games_match_textbook(game: Game) -> None:
    sym = encode(game, make_manager("oxidd"))
    for reachable in (False, True):
        assert_same(sym, reachable)


@pytest.mark.parametrize("example", ["fig38_belief.stride", "fig38_no_belief.stride"])
def test_belief_missions_match_textbook(example: str) -> None:
    game = load(EXAMPLES / example)
    sym = encode(game, make_manager("oxidd"))
    assert sym.sys_live and sym.env_live  # the rings and the X steps are exercised
    assert_same(sym, reachable=True)


def test_confirming_iteration_taken_over() -> None:
    """fig38_belief's second Z iteration meets both goals with the targets of the first and
    the first's Y inside Z: both are taken over, not recomputed, and the solution is still the
    textbook's entry by entry (the takeover is exact, see solve's docstring)."""
    game = load(EXAMPLES / "fig38_belief.stride")
    sym = encode(game, make_manager("oxidd"))
    sol = solve(sym, reachable=True)
    assert sol.stats.replayed_goals >= 1
    assert sol.stats.z_iterations == 2
    assert_same(sym, reachable=True)

