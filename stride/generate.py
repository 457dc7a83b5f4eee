"""``python -m stride.generate`` (``make generated``): rebuild ``generated/`` for every example.

Every ``examples/*.stride``, ``*.structuredslugs`` and ``*.slugsin`` whose kind stride can load is
compiled (solve, extract, minimise, certify, emit) into ``generated/<name>/``.  The files carry
the example's path relative to the repository, so they are the same on every machine.
``--check`` rebuilds in memory and lists the stale files instead (exit status 1 if any).
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from collections.abc import Iterator
from pathlib import Path

from stride.compiler.emit import write
from stride.compiler.emit.build import Unrealizable, compile_file
from stride.dsl.diagnostics import StrideError

ROOT = Path(__file__).resolve().parent.parent
SUFFIXES = (".stride", ".structuredslugs", ".slugsin")


def examples(root: Path = ROOT) -> Iterator[Path]:
    for suffix in SUFFIXES:
        yield from sorted((root / "examples").glob(f"*{suffix}"))


def output_names(root: Path = ROOT) -> list[tuple[Path, str]]:
    """Each example with its directory under ``generated/``: its stem, or, when an earlier kind
    (in :data:`SUFFIXES` order) has the same stem, ``<stem>_<kind>``."""
    taken: set[str] = set()
    out = []
    for ex in examples(root):
        name = ex.stem if ex.stem not in taken else f"{ex.stem}_{ex.suffix.lstrip('.')}"
        taken.add(name)
        out.append((ex, name))
    return out


def expected(path: Path, root: Path = ROOT) -> tuple[dict[str, str] | None, str]:
    """The files ``generated/<stem>/`` must hold for one example, or ``None`` and the reason
    it has none (a kind stride cannot load yet, an unrealizable specification)."""
    key = (str(path.resolve()), hashlib.sha256(path.read_bytes()).hexdigest())
    if key in _CACHE:
        return _CACHE[key]
    _CACHE[key] = result = _expected(path, root)
    return result


_CACHE: dict[tuple[str, str], tuple[dict[str, str] | None, str]] = {}


def _expected(path: Path, root: Path) -> tuple[dict[str, str] | None, str]:
    try:
        compiled = compile_file(path, source_name=path.relative_to(root).as_posix())
    except Unrealizable:
        return None, "unrealizable (no controller)"
    except StrideError as err:
        if "cannot tell what kind" in str(err):
            return None, f"stride cannot load {path.suffix} files yet"
        raise
    return compiled.files, ""


def stale(root: Path = ROOT) -> list[str]:
    """Generated files that are missing, different or left over (relative paths)."""
    problems: list[str] = []
    wanted_dirs = set()
    for ex, dirname in output_names(root):
        files, _ = expected(ex, root)
        if files is None:
            continue
        out = root / "generated" / dirname
        wanted_dirs.add(out.name)
        for fname, text in files.items():
            p = out / fname
            if not p.exists() or p.read_text(encoding="utf-8") != text:
                problems.append(p.relative_to(root).as_posix())
        if out.is_dir():
            problems += [p.relative_to(root).as_posix() for p in sorted(out.iterdir())
                         if p.name not in files]
    gen = root / "generated"
    if gen.is_dir():
        problems += [p.relative_to(root).as_posix() for p in sorted(gen.iterdir())
                     if p.is_dir() and p.name not in wanted_dirs]
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m stride.generate", description=__doc__)
    parser.add_argument("--check", action="store_true", help="report stale files, write none")
    args = parser.parse_args(argv)
    if args.check:
        bad = stale()
        for p in bad:
            print(f"stale: {p}")
        return 1 if bad else 0
    for ex, dirname in output_names():
        files, why = expected(ex)
        if files is None:
            print(f"skip {ex.relative_to(ROOT)}: {why}")
            continue
        out = ROOT / "generated" / dirname
        if out.is_dir():
            for old in out.iterdir():
                if old.name not in files and old.is_file():
                    old.unlink()
        for path in write(files, out):
            print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
