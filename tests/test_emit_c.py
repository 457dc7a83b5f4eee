"""Emitted C: warning-free under gcc and clang, sanitizer-clean, agreeing with the machine."""

from __future__ import annotations

import random
import subprocess
from pathlib import Path

import pytest
from emit_helpers import STRICT, build_driver, compiled, compilers, sanitizers_link, written
from stride.compiler.emit import emit


@pytest.mark.parametrize("name", ["traffic", "single_letter", "mixed"])
def test_output_is_deterministic_and_fully_rendered(name: str) -> None:
    c = compiled(name)
    again = emit(c.machine, name, None)
    first = emit(c.machine, name, None)
    assert again == first
    for fname, text in c.files.items():
        assert "{{" not in text and "{%" not in text, fname
    assert set(c.files) == {f"{name}.{s}" for s in ("h", "c", "py", "json", "dot")}


@pytest.mark.parametrize("cc", compilers())
@pytest.mark.parametrize("name", ["traffic", "mixed"])
def test_c_compiles_warning_free(tmp_path: Path, cc: str, name: str) -> None:
    written(name, tmp_path)
    proc = subprocess.run([cc, *STRICT, "-c", str(tmp_path / f"{name}.c"), "-o",
                           str(tmp_path / "x.o")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""


def c_value(v: object, x: object) -> int:
    if v.kind == "enum":
        return v.symbols.index(x)
    return int(x)


@pytest.mark.slow
@pytest.mark.parametrize("cc", compilers())
def test_c_under_sanitizers_matches_machine(tmp_path: Path, cc: str) -> None:
    """Random walks with out-of-domain and excluded inputs mixed in: the C driver (ASan, UBSan)
    prints what the in-process machine predicts."""
    if not sanitizers_link(cc):
        pytest.skip(f"{cc} cannot link the sanitizer runtimes here")
    c = compiled("mixed")
    t = c.tables
    written("mixed", tmp_path)
    exe = build_driver(tmp_path, t.name, [v.ident for v in t.inputs],
                       [v.ident for v in t.outputs], cc)
    rng = random.Random(7)
    m = c.machine
    lines, expect = [], []
    node = -1
    for _ in range(400):
        r = rng.random()
        if r < 0.1:  # out of the domain
            vals = [rng.choice([-1, 4, 99]) if v.kind != "bool" else 2 for v in t.inputs]
            lines.append(" ".join(map(str, vals)))
            expect.append("2")
            continue
        cands = m.initial if node < 0 else [s for _, s in m.edges[node]]
        if r < 0.25 or not cands:  # any valuation in the domains: maybe excluded
            label = tuple(v.value(rng.randrange(v.size)) for v in t.inputs)
        else:
            label = tuple(m.values[rng.choice(list(cands))][:len(t.inputs)])
        lines.append(" ".join(str(c_value(v, x)) for v, x in zip(t.inputs, label, strict=True)))
        if node < 0:
            hits = [n for n in sorted(m.initial) if m.values[n][:len(t.inputs)] == label]
            succ = hits[0] if hits else None
        else:
            succ = m.successor(node, label)
        if succ is None:
            expect.append("1")
            continue
        node = succ
        outs = m.outputs_of(node)
        expect.append(" ".join(["0", *(str(c_value(v, outs[v.name])) for v in t.outputs)]))
    proc = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == expect
    assert "runtime error" not in proc.stderr


def test_tables_stay_small() -> None:
    t = compiled("single_letter").tables
    assert t.bytes_per_edge() <= 16
    assert t.num_edges == compiled("single_letter").machine.num_edges
