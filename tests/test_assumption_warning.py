"""An ``assume always`` formula with no next value constrains only the state the environment
moves from — where it is false the environment has no move and the system wins by getting
there — so the lowering warns (a :class:`StrideWarning`), and the command line shows it."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest
from stride.compiler.abstractions import lower
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideWarning

from stride.cli import main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
BASE = (EXAMPLES / "cdc_blocking_obstacle.stride").read_text(encoding="utf-8")


def _with(line: str) -> str:
    text = BASE.replace("  task visit pickup then dropoff forever\n",
                        f"  task visit pickup then dropoff forever\n  {line}\n")
    assert line in text
    return text


def test_current_state_assumption_warns_at_its_line() -> None:
    text = _with("assume always mover.cell != cassie.cell")
    line = text.splitlines().index("  assume always mover.cell != cassie.cell") + 1
    with pytest.warns(StrideWarning) as record:
        lower(parse_mission(text, "w.stride"))
    (w,) = [r for r in record if isinstance(r.message, StrideWarning)]
    d = w.message.diagnostic
    assert d.span is not None and (d.span.file, d.span.line) == ("w.stride", line)
    assert "no next value" in d.message and d.hint and "prime" in d.hint


def test_primed_assumption_and_examples_do_not_warn() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", StrideWarning)
        lower(parse_mission(_with("assume always mover.cell' != (5, 3)"), "w.stride"))
        for path in sorted(EXAMPLES.glob("*.stride")):
            text = path.read_text(encoding="utf-8")
            if "assume always" in text:
                lower(parse_mission(text, str(path)))


def test_cli_renders_the_warning_once_and_still_succeeds(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    p = tmp_path / "w.stride"
    text = _with("assume always mover.cell != cassie.cell")
    line = text.splitlines().index("  assume always mover.cell != cassie.cell") + 1
    p.write_text(text, encoding="utf-8")
    assert main(["check", str(p)]) == 0
    err = capsys.readouterr().err
    assert err.count(": warning:") == 1 and "no next value" in err and f"w.stride:{line}:" in err
