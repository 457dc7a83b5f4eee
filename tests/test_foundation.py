"""The project's shape: imports, the console script, the wheel and its package data."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from conftest import ROOT


def test_imports() -> None:
    import stride.compiler
    import stride.dsl
    import stride.runtime

    assert stride.dsl.Span.__module__ == "stride.dsl.diagnostics"
    assert Path(stride.compiler.__file__).parent == ROOT / "compiler"


def test_console_script_help() -> None:
    exe = Path(sys.executable).parent / "stride"
    out = subprocess.run([str(exe), "--help"], capture_output=True, text=True, check=True)
    assert "usage: stride" in out.stdout


def test_every_subcommand_has_help() -> None:
    from stride.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name in sub.choices:  # type: ignore[union-attr]
        out = subprocess.run(
            [sys.executable, "-m", "stride", name, "--help"], capture_output=True, text=True
        )
        assert out.returncode == 0, (name, out.stderr)
        assert f"usage: stride {name}" in out.stdout


@pytest.mark.slow
def test_wheel_holds_packages_and_data(tmp_path: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(tmp_path), str(ROOT)],
        check=True,
    )
    (wheel,) = tmp_path.glob("stride-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "stride/cli.py" in names
    assert "stride/dsl/diagnostics.py" in names
    assert "stride/compiler/__init__.py" in names
    assert "stride/runtime/__init__.py" in names
    # every data file the package-data globs name must ship
    for pattern, dest in [("dsl/*.lark", "stride/dsl"),
                          ("compiler/emit/templates/*", "stride/compiler/emit/templates")]:
        for f in ROOT.glob(pattern):
            assert f"{dest}/{f.name}" in names, f
    entry = next(n for n in names if n.endswith("entry_points.txt"))
    assert "stride = stride.cli:main" in zipfile.ZipFile(wheel).read(entry).decode()

    # installed from the wheel, away from the source tree, it imports and runs
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(wheel)], check=True)
    probe = ("import stride, stride.dsl, stride.compiler, stride.runtime, pathlib, sys;"
             "from stride.cli import main;"
             f"assert pathlib.Path(stride.__file__).is_relative_to({str(target)!r}), "
             "stride.__file__;"
             "sys.exit(main(['--help']))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(target)})
    assert out.returncode == 0, out.stderr
    assert "usage: stride" in out.stdout
    assert (target / "stride" / "dsl" / "mission.lark").is_file()
