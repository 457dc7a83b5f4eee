"""The rival compile (compiler/portfolio.py): whichever process's machine wins, the emitted
files are the same bytes, and the rival is only started where it can pay off."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies.games import games
from stride.compiler import pipeline
from stride.compiler.bdd import make_manager
from stride.compiler.emit import Provenance
from stride.compiler.emit import build as build_module
from stride.compiler.encode import encode
from stride.compiler.order import sifted_levels
from stride.compiler.portfolio import Rival, wanted
from stride.compiler.solve import SolveStopped, solve
from stride.compiler.strategy import extract

ROOT = Path(__file__).resolve().parent.parent
LARGE = ROOT / "examples" / "belief_cdc.stride"  # 331 safety conjuncts: a rival's game
SMALL = ROOT / "examples" / "cdc_pickup.stride"


def _compile(path: Path, **options: Any) -> build_module.Compiled:
    game = pipeline.load(path)
    return build_module.compile_game(game, path.stem, Provenance(source=path.name),
                                     annotate=False, **options)


def test_rival_only_for_large_games_on_oxidd_auto() -> None:
    large, small = pipeline.load(LARGE), pipeline.load(SMALL)
    assert wanted(large, "oxidd", "auto")
    assert not wanted(small, "oxidd", "auto")
    assert not wanted(large, "cudd", "auto")
    assert not wanted(large, "oxidd", "interleave")


def test_post_build_sifting_orders_every_bit() -> None:
    game = pipeline.load(LARGE)
    during, after = sifted_levels(game), sifted_levels(game, during_build=False)
    assert sorted(during) == sorted(after)
    assert len(set(after)) == len(after)


@pytest.fixture(scope="module")
def alone() -> build_module.Compiled:
    compiled = _compile(LARGE, rival=False)
    assert not compiled.by_rival
    return compiled


def test_the_rivals_machine_is_this_process_machine(monkeypatch: pytest.MonkeyPatch,
                                                    alone: build_module.Compiled) -> None:
    """Force the rival to win (this process's solver waits for it and then stops) and compare
    with a compile that has no rival: the same files, byte for byte."""
    real_check = build_module.check

    def check_after_rival(game: Any, **kwargs: Any) -> Any:
        stop = kwargs["stop"]
        deadline = time.perf_counter() + 300.0
        while not stop():
            assert time.perf_counter() < deadline, "the rival sent no machine"
            time.sleep(0.05)
        return real_check(game, **kwargs)  # its solver stops at once

    monkeypatch.setattr(build_module, "check", check_after_rival)
    won = _compile(LARGE)
    assert won.by_rival
    assert won.files == alone.files
    assert won.report.reachable == alone.report.reachable
    assert {"encode", "solve", "extract", "certify", "emit"} <= set(won.timings)


def test_this_process_can_win(monkeypatch: pytest.MonkeyPatch,
                              alone: build_module.Compiled) -> None:
    """A rival that never answers changes nothing: the machine comes from this process."""
    monkeypatch.setattr(Rival, "ready", lambda self: False)
    compiled = _compile(LARGE)
    assert not compiled.by_rival
    assert compiled.files == alone.files


def test_solver_stops_when_asked() -> None:
    game = pipeline.load(LARGE)
    with pytest.raises(SolveStopped):
        pipeline.check(game, stop=lambda: True)


@settings(max_examples=30, deadline=None)
@given(games(max_bits=7), st.randoms(use_true_random=False))
def test_the_machine_does_not_depend_on_the_variable_order(game: Any, rng: Any) -> None:
    """What lets either process's machine win: extraction under any BDD variable order (here
    a random permutation of all bits) gives the machine of the static order."""
    static = encode(game, make_manager("oxidd"), ordering="interleave")
    levels = list(static.mgr.var_name(i) for i in static.mgr.level_order())
    rng.shuffle(levels)
    shuffled = encode(game, make_manager("oxidd"), levels=levels)
    assert [shuffled.mgr.var_name(i) for i in shuffled.mgr.level_order()] == levels
    first, second = (solve(sym, strategy=True, reachable=True) for sym in (static, shuffled))
    assert first.realizable == second.realizable
    if first.realizable:
        assert extract(first)[0] == extract(second)[0]
