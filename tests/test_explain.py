"""``stride explain``: the unrealizable core is shown at the mission lines that cause it."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from stride.cli import main
from stride.commands.explain import explain_text

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

UNREALIZABLE = """mission corridor
world w {
  map \"\"\"
    #####
    #...#
    #####
  \"\"\"
}
agent r : ground {
  start (1, 1)
  task reach (3, 1)
  task avoid (2, 1)
}
"""


def test_core_points_at_task_lines(tmp_path: Path) -> None:
    f = tmp_path / "corridor.stride"
    f.write_text(UNREALIZABLE)
    text = explain_text(str(f))
    assert text.startswith(f"{f}: UNREALIZABLE")
    assert re.search(rf"^{re.escape(str(f))}:11:3: note: guarantee \(always eventually\): r "
                     r"eventually reaches \(3, 1\)$", text, re.M), text
    assert re.search(rf"^{re.escape(str(f))}:12:3: note: guarantee \(always\): r never enters "
                     r"\(2, 1\)$", text, re.M), text
    assert "  12 |   task avoid (2, 1)" in text and "^~~~" in text


def test_realizable_game_is_summarised(tmp_path: Path) -> None:
    f = tmp_path / "ok.stride"
    f.write_text(UNREALIZABLE.replace("  task avoid (2, 1)\n", ""))
    assert explain_text(str(f)).startswith(f"{f}: REALIZABLE")


def test_explain_structuredslugs_points_at_spec_lines(tmp_path: Path) -> None:
    f = tmp_path / "t.structuredslugs"
    f.write_text("[INPUT]\nx\n\n[OUTPUT]\ny\n\n[SYS_TRANS]\ny' <-> x'\n!y'\n\n"
                 "[SYS_LIVENESS]\ny\n")
    text = explain_text(str(f))
    assert "UNREALIZABLE" in text
    assert re.search(rf"^{re.escape(str(f))}:9:1: note: guarantee \(always\)", text, re.M), text


def test_cli_explain_reports_user_errors_without_traceback(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "bad.stride"
    f.write_text("mission m\nagent r : robot {\n}\n")
    assert main(["explain", "-q", str(f)]) == 2
    err = capsys.readouterr().err
    assert re.search(rf"^{re.escape(str(f))}:2:11: error: unknown agent kind 'robot'$", err, re.M)


def test_explain_draws_the_losing_run_on_the_map() -> None:
    from pathlib import Path

    from stride.commands.explain import explain_text

    example = Path(__file__).resolve().parent.parent / "examples" / "cdc_blocking_obstacle.stride"
    text = explain_text(str(example))
    assert "on the map (C = cassie, m = mover):" in text
    maps = [line for line in text.splitlines() if line.startswith("    #")]
    assert len(maps) % 7 == 0 and maps  # whole 13x7 maps, side by side
    assert sum(line.count("C") for line in maps) >= 1
    assert sum(line.count("m") for line in maps) >= 1
