"""``stride simulate``: bad input is a diagnostic (exit status 2), never a traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from stride.cli import main


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    return code, capsys.readouterr().err


def test_missing_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, err = run(["simulate", str(tmp_path / "nope.stride"), "-q"], capsys)
    assert code == 2 and "cannot read mission file" in err and "Traceback" not in err


def test_not_a_mission(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    spec = tmp_path / "x.structuredslugs"
    spec.write_text("[INPUT]\na\n")
    code, err = run(["simulate", str(spec), "-q"], capsys)
    assert code == 2 and "not a mission file" in err


def test_bad_counts(capsys: pytest.CaptureFixture[str]) -> None:
    code, err = run(["simulate", "examples/ch3_pick_and_place.stride", "--paths", "0"], capsys)
    assert code == 2 and "--paths and --steps must be at least 1" in err
    code, err = run(["simulate", "examples/ch3_pick_and_place.stride", "--push-rate", "2"],
                    capsys)
    assert code == 2 and "probability" in err


def test_mission_without_keyframes(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    m = tmp_path / "m.stride"
    m.write_text('mission m\nworld w {\n  cell 2.7 m\n  map """\n    ...\n  """\n}\n'
                 "agent a : biped {\n  start (0, 0) heading east\n  no uturns\n"
                 "  task visit (2, 0) then (0, 0) forever\n}\n")
    code, err = run(["simulate", str(m), "-q", "--controllers", str(tmp_path / "c")], capsys)
    assert code == 2
    assert "m.stride:8:1: error: agent 'a' has no keyframe library" in err
    assert "Traceback" not in err


def test_agent_that_is_not_a_biped(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    m = tmp_path / "w.stride"
    m.write_text('mission w\nworld w {\n  cell 2.7 m\n  map """\n    ...\n  """\n}\n'
                 "agent a : wheeled {\n  start (0, 0) heading east\n"
                 "  task visit (2, 0) then (0, 0) forever\n}\n")
    code, err = run(["simulate", str(m), "-q", "--controllers", str(tmp_path / "c")], capsys)
    assert code == 2
    assert "w.stride:8:1: error: stride simulate walks a biped, but agent 'a' is a wheeled" in err


def test_output_directory_that_is_a_file(capsys: pytest.CaptureFixture[str],
                                         tmp_path: Path) -> None:
    """A file-system error is a diagnostic naming the path (here from `stride coordinate`,
    whose run is quick; every command shares the CLI's handler)."""
    taken = tmp_path / "taken"
    taken.write_text("not a directory\n")
    code, err = run(["coordinate", "examples/coop_case1.stride", "--out", str(taken),
                     "--steps", "2", "-q"], capsys)
    assert code == 2 and "Traceback" not in err
    assert f"cannot use '{taken}'" in err and "must not be an existing file" in err
