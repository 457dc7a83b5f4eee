"""The ``auto`` order race's early stop: the static probe stops when the sifting child is done,
and the verdict is always the one of the plain race (static probe in full, then the sifted
probe bounded by static / SIFT_MARGIN, sifted only when that much faster)."""

from __future__ import annotations

from pathlib import Path

import pytest
from stride.compiler import pipeline
from stride.compiler.bdd import make_manager
from stride.compiler.encode import SymbolicGame, encode
from stride.compiler.pipeline import SIFT_MARGIN, STATIC_PROBE_SECONDS, ProbeStopped, _decide

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "fig38_belief.stride"
INF = float("inf")


def _pair() -> tuple[SymbolicGame, SymbolicGame]:
    game = pipeline.load(EXAMPLE)
    return (encode(game, make_manager("oxidd"), ordering="interleave"),
            encode(game, make_manager("oxidd"), ordering="declaration"))


def test_probe_stops_when_asked_and_runs_out_of_budget_otherwise() -> None:
    static, _ = _pair()
    with pytest.raises(ProbeStopped) as stopped:
        pipeline.probe_seconds(static, budget=60.0, stop=lambda: True)
    assert 0.0 <= stopped.value.seconds <= 60.0
    assert static.reach is None  # stopped before the reachable states were complete
    # an exhausted budget is infinite, whatever stop says
    assert pipeline.probe_seconds(static, budget=0.0, stop=lambda: True) == INF
    seconds = pipeline.probe_seconds(static, budget=60.0, stop=lambda: False)
    assert 0.0 < seconds < 60.0 and static.reach is not None


def _scripted(monkeypatch: pytest.MonkeyPatch, static: SymbolicGame, sifted: SymbolicGame,
              static_s: float, sifted_s: float) -> list[tuple[str, float | None]]:
    """Replace the probe by one that answers ``static_s`` / ``sifted_s`` (infinite beyond the
    budget, as the real one) and records (which, budget)."""
    calls: list[tuple[str, float | None]] = []

    def fake(sym: SymbolicGame, steps: int = 3, budget: float | None = None,
             stop: object = None) -> float:
        which = "static" if sym is static else "sifted"
        calls.append((which, budget))
        s = static_s if which == "static" else sifted_s
        return s if budget is None or s <= budget else INF

    monkeypatch.setattr(pipeline, "probe_seconds", fake)
    return calls


def test_exhausted_static_probe_keeps_sifted_without_probing(
        monkeypatch: pytest.MonkeyPatch) -> None:
    static, sifted = _pair()
    calls = _scripted(monkeypatch, static, sifted, INF, 5.0)
    assert _decide(static, sifted, INF, False, None) is sifted
    assert calls == []


@pytest.mark.parametrize(("static_s", "sifted_s", "winner"),
                         [(2.0, 1.0, "sifted"), (2.0, 1.9, "static"), (2.0, 30.0, "static")])
def test_finished_static_probe_is_the_plain_race(monkeypatch: pytest.MonkeyPatch,
                                                 static_s: float, sifted_s: float,
                                                 winner: str) -> None:
    static, sifted = _pair()
    calls = _scripted(monkeypatch, static, sifted, static_s, sifted_s)
    got = _decide(static, sifted, static_s, False, None)
    assert got is (sifted if winner == "sifted" else static)
    assert calls == [("sifted", static_s / SIFT_MARGIN)]


def test_stopped_static_probe(monkeypatch: pytest.MonkeyPatch) -> None:
    static, sifted = _pair()
    # stopped after 4 s: a sifted probe within 4 / margin wins at once
    calls = _scripted(monkeypatch, static, sifted, INF, 3.0)
    assert _decide(static, sifted, 4.0, True, None) is sifted
    assert calls == [("sifted", 4.0 / SIFT_MARGIN)]
    # slower than that: both probes again in full, and the plain race decides — here the
    # static probe finishes in 6 s, and the sifted 5 s is not 1.25 times faster
    calls = _scripted(monkeypatch, static, sifted, 6.0, 5.0)
    static.reach = sifted.reach = static.env_init  # any cached value must be dropped
    assert _decide(static, sifted, 4.0, True, None) is static
    assert calls == [("sifted", 4.0 / SIFT_MARGIN), ("static", STATIC_PROBE_SECONDS),
                     ("sifted", 6.0 / SIFT_MARGIN)]
    assert static.reach is None and sifted.reach is None
    # … and a static probe that then runs out of budget loses to the sifted order
    calls = _scripted(monkeypatch, static, sifted, INF, 5.0)
    assert _decide(static, sifted, 4.0, True, None) is sifted
    assert calls == [("sifted", 4.0 / SIFT_MARGIN), ("static", STATIC_PROBE_SECONDS)]
