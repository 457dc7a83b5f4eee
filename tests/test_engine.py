"""The GR(1) engine beyond verdicts: determinism, cores, orders, Ctrl-C, the command line."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from hypothesis import assume, given, settings
from reference.explicit_gr1 import solve as reference_solve
from strategies.games import games
from stride.compiler.bdd import make_manager
from stride.compiler.core import unrealizable_core
from stride.compiler.encode import encode
from stride.compiler.ir import (
    Add,
    BoolDomain,
    Compare,
    Conjunct,
    Const,
    Game,
    Iff,
    InitSemantics,
    IntDomain,
    Not,
    Or,
    Section,
    Var,
    Variable,
    eq,
)
from stride.compiler.order import ORDERINGS
from stride.compiler.pipeline import check
from stride.compiler.solve import solve
from stride.compiler.strategy import extract, minimise
from stride.dsl.diagnostics import Span, StrideError


def counter_game(env_live: bool = True) -> Game:
    """x counts up (or resets); y must mirror x' = 5; y infinitely often."""
    span = Span("counter.game", 1, 1, 1, 10)
    return Game(
        "counter",
        (Variable("x", IntDomain(0, 5), "env"), Variable("y", BoolDomain(), "sys")),
        env_init=(Conjunct(eq("x", 0), span, "x starts at 0"),),
        env_safety=(Conjunct(Or((
            Compare("=", Var("x", True), Var("x")),
            Compare("=", Var("x", True), Add(Var("x"), Const(1))),
            eq("x", 0, True),
        )), span, "x stays, counts or resets"),),
        env_liveness=(Conjunct(eq("x", 5), span, "x reaches 5"),) if env_live else (),
        sys_init=(Conjunct(Not(Var("y")), span, "y starts false"),),
        sys_safety=(Conjunct(Iff(Var("y", True), eq("x", 5, True)), span, "y mirrors x = 5"),),
        sys_liveness=(Conjunct(Var("y"), span, "y infinitely often"),),
    )


def test_same_machine_on_both_back_ends() -> None:
    machines = []
    for backend in ("oxidd", "cudd"):
        sol = solve(encode(counter_game(), make_manager(backend)))
        machines.append(extract(sol)[0])
    assert machines[0] == machines[1]
    assert machines[0].num_nodes == 6


@settings(max_examples=40)
@given(game=games(max_bits=7))
def test_orders_agree(game: Game) -> None:
    verdicts = set()
    for ordering in ORDERINGS:
        res = check(game, ordering=ordering, strategy=False)
        verdicts.add(res.realizable)
    assert len(verdicts) == 1


@settings(max_examples=40)
@given(game=games(max_bits=6))
def test_core_is_minimal_and_unrealizable(game: Game) -> None:
    assume(not reference_solve(game).realizable(InitSemantics.FORALL_EXISTS))
    sym = encode(game, make_manager("oxidd"))
    core = unrealizable_core(sym)
    kept = {(s, i) for s, i, _ in core.guarantees}

    def subgame(items: set[tuple[Section, int]]) -> Game:
        g = game
        for sec in (Section.SYS_INIT, Section.SYS_SAFETY, Section.SYS_LIVENESS):
            g = g.with_section(sec, [c for i, c in enumerate(game.section(sec))
                                     if (sec, i) in items])
        return g

    assert not reference_solve(subgame(kept)).realizable(InitSemantics.FORALL_EXISTS)
    for item in kept:
        assert reference_solve(subgame(kept - {item})).realizable(InitSemantics.FORALL_EXISTS)


def test_core_names_the_guilty_conjuncts() -> None:
    sym = encode(counter_game(env_live=False), make_manager("oxidd"))
    core = unrealizable_core(sym)
    assert sorted(c.label for _, _, c in core.guarantees) == ["y infinitely often",
                                                             "y mirrors x = 5"]


def test_minimise_merges_equivalent_nodes() -> None:
    sol = solve(encode(counter_game(), make_manager("oxidd")))
    machine, _ = extract(sol)
    small = minimise(machine)
    assert small.num_nodes <= machine.num_nodes
    assert minimise(small) == small


def test_type_errors_are_diagnostics() -> None:
    bad = Game("bad", (Variable("x", IntDomain(0, 3), "env"), Variable("y", BoolDomain(), "sys")),
               sys_safety=(Conjunct(Var("x"), Span("b.game", 3, 1, 3, 1), "x as formula"),),
               env_safety=(Conjunct(Var("y", True), Span("b.game", 2, 1, 2, 1), "reads y'"),))
    with pytest.raises(StrideError) as err:
        encode(bad, make_manager("oxidd"))
    messages = [d.message for d in err.value.diagnostics]
    assert any("cannot read the system's next value y'" in m for m in messages)
    assert any("'x' is not boolean" in m for m in messages)
    assert [d.span.line for d in err.value.diagnostics if d.span] == [2, 3]


def _stride(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "stride", *args], capture_output=True, text=True)


def test_cli_check_json(thesis_specs) -> None:  # type: ignore[no-untyped-def]
    for name in ("toy/traffic.slugsin", "toy/single_letter.slugsin"):
        for backend in ("oxidd", "cudd"):
            out = _stride("check", str(thesis_specs / name), "--json", "--bdd", backend)
            assert out.returncode == 0, out.stderr
            data = json.loads(out.stdout)
            assert data["realizable"] is True
            assert data["backend"] == backend
            assert data["seconds"] >= 0


def test_cli_unrealizable_exits_zero(tmp_path) -> None:  # type: ignore[no-untyped-def]
    spec = tmp_path / "never.structuredslugs"
    spec.write_text("[INPUT]\nx\n\n[OUTPUT]\ny\n\n[SYS_TRANS]\ny' <-> x'\n\n[SYS_LIVENESS]\n"
                    "y\n")
    out = _stride("check", str(spec), "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["realizable"] is False


def test_cli_errors_are_diagnostics(tmp_path) -> None:  # type: ignore[no-untyped-def]
    spec = tmp_path / "broken.structuredslugs"
    spec.write_text("[INPUT]\nx\n\n[SYS_TRANS]\nx' -> \n")
    out = _stride("check", str(spec))
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert f"{spec}:5:" in out.stderr
    missing = _stride("check", str(tmp_path / "nope.slugsin"))
    assert missing.returncode == 2 and "cannot read" in missing.stderr


def test_cli_export_round_trip(thesis_specs, tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "traffic.structuredslugs"
    res = _stride("export", str(thesis_specs / "toy/traffic.slugsin"), "--to",
                  "structuredslugs", "-o", str(out))
    assert res.returncode == 0, res.stderr
    again = _stride("check", str(out), "--json")
    assert json.loads(again.stdout)["realizable"] is True


@pytest.mark.slow
def test_ctrl_c_stops_cleanly(thesis_specs) -> None:  # type: ignore[no-untyped-def]
    import signal
    import time

    spec = thesis_specs / "navigation/Belief_Evasion_coarse_cdc_map.structuredslugs"
    proc = subprocess.Popen([sys.executable, "-m", "stride", "check", str(spec), "--order",
                             "interleave"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    time.sleep(4.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err


def test_oxidd_out_of_memory_falls_back_to_cudd(monkeypatch: pytest.MonkeyPatch) -> None:
    import stride.compiler.pipeline as pipeline

    real = pipeline._check
    tried: list[str] = []

    def exhausted(game, backend, *args):  # type: ignore[no-untyped-def]
        tried.append(backend)
        if backend == "oxidd":
            raise MemoryError("node store full")
        return real(game, backend, *args)

    monkeypatch.setattr(pipeline, "_check", exhausted)
    messages: list[str] = []
    result = pipeline.check(counter_game(), progress=messages.append)
    assert tried == ["oxidd", "cudd"]
    assert result.backend == "cudd" and result.fallback_from == "oxidd"
    assert result.realizable
    assert any("ran out of memory" in m for m in messages)
    with pytest.raises(MemoryError):
        pipeline.check(counter_game(), fallback=False)
