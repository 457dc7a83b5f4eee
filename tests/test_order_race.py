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


def _busy_levels(seconds: float) -> list[str]:
    """Stands in for the sifting search: ``seconds`` of CPU, then an order."""
    import time

    t0 = time.process_time()
    while time.process_time() - t0 < seconds:
        pass
    return ["x"]


def test_sifting_child_gets_its_rescue_budget_only_when_the_static_order_is_hopeless(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A search that needs more than ``cpu_seconds`` is given up at that budget (CPU seconds
    of the child, whatever the wall clock), unless the caller is ``patient``: then it may run
    up to ``rescue_seconds``, and its order is used."""
    game = pipeline.load(EXAMPLE)
    monkeypatch.setattr(pipeline, "sifted_levels", lambda g: _busy_levels(1.5))
    impatient = pipeline.SiftSearch(game, 0.3, rescue_seconds=20.0)
    assert impatient.result() is None
    patient = pipeline.SiftSearch(game, 0.3, rescue_seconds=20.0)
    assert patient.result(patient=True) == ["x"]
    # the rescue budget is the child's hard limit: past it, even a patient wait gives up
    killed = pipeline.SiftSearch(game, 0.3, rescue_seconds=1.0)
    assert killed.result(patient=True) is None


def test_child_cpu_reads_the_running_child(monkeypatch: pytest.MonkeyPatch) -> None:
    game = pipeline.load(EXAMPLE)
    monkeypatch.setattr(pipeline, "sifted_levels", lambda g: _busy_levels(0.8))
    search = pipeline.SiftSearch(game, 5.0)
    import time

    time.sleep(0.5)
    cpu = search.child_cpu()
    search.cancel()
    if Path("/proc/self/stat").exists():
        assert cpu is not None and 0.0 < cpu <= 0.8
