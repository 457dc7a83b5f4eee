"""The symbolic solver against the explicit-state reference on random small games.

For every drawn game and both BDD back ends: the same verdict under both initial-state
semantics, the same winning region (over states whose variables hold domain values), and, when
realizable, an extracted strategy (and its minimisation) that the reference's machine checker
accepts — every edge keeps ρs, every allowed environment move is answered, and no reachable
cycle meets every Ji while missing a Gj.  For unrealizable games the counter-strategy's play
must end in a system deadlock or a lasso that meets every Ji and misses the blocked Gj.
"""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from reference.check_machine import check_machine
from reference.evaluate import evaluate
from reference.explicit_gr1 import solve as reference_solve
from strategies.games import games
from stride.compiler.bdd import make_manager
from stride.compiler.counter import CounterStrategy
from stride.compiler.encode import encode
from stride.compiler.ir import Game, InitSemantics
from stride.compiler.solve import reachable_states, solve
from stride.compiler.strategy import extract, minimise


def symbolic_winning(sym, winning) -> frozenset[tuple]:  # type: ignore[no-untyped-def]
    names = [v.name for v in sym.game.variables]
    domains = [v.domain.values() for v in sym.game.variables]
    out = set()
    for values in itertools.product(*domains):
        assignment = sym.bit_assignment(dict(zip(names, values, strict=True)))
        if sym.mgr.restrict(winning, assignment) == sym.mgr.true:
            out.add(values)
    return frozenset(out)


def _lasso_ok(game: Game, play) -> bool:  # type: ignore[no-untyped-def]
    """The loop of a lasso meets every Ji and misses the blocked Gj."""
    loop = play.steps[play.loop_start:] + [play.steps[play.loop_start]]
    pairs = list(itertools.pairwise(s.values for s in loop))
    j_ok = all(
        any(evaluate(c.formula, a, b) is True for a, b in pairs) for c in game.env_liveness
    )
    blocked = game.sys_liveness[play.blocked_goal].formula if game.sys_liveness else None
    g_missed = blocked is not None and not any(evaluate(blocked, a, b) is True for a, b in pairs)
    return j_ok and g_missed


@pytest.mark.parametrize("backend", ["oxidd", "cudd"])
@settings(max_examples=50)
@given(game=games(max_bits=8))
def test_symbolic_matches_reference(backend: str, game: Game) -> None:
    ref = reference_solve(game)
    for semantics, reachable in itertools.product(InitSemantics, (False, True)):
        sym = encode(game, make_manager(backend))
        sol = solve(sym, init=semantics, reachable=reachable)
        assert sol.realizable == ref.realizable(semantics), semantics
        if reachable:  # exactly W ∩ Reach
            reach = symbolic_winning(sym, reachable_states(sym))
            assert symbolic_winning(sym, sol.winning) == ref.winning & reach
        else:
            assert symbolic_winning(sym, sol.winning) == ref.winning
        if sol.realizable:
            machine, _ = extract(sol)
            assert check_machine(game, machine, semantics) == []
            assert check_machine(game, minimise(machine), semantics) == []
        else:
            play = CounterStrategy(sym).play(semantics, max_steps=200)
            assert play.outcome in ("deadlock", "lasso")
            if play.outcome == "lasso":
                assert _lasso_ok(game, play)
        # verdict only: the same verdict; the region is exact unless it stopped early, and
        # then it still contains every winning state
        quick = solve(sym, init=semantics, reachable=reachable, strategy=False,
                      verdict_only=True)
        assert quick.realizable == sol.realizable
        assert quick.complete or not quick.realizable
        if quick.complete:
            assert quick.winning == sol.winning
        else:
            assert (sol.winning & ~quick.winning) == sym.mgr.false
