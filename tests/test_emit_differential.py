"""C, Python and the in-process machine agree on hypothesis-drawn runs, for every example."""

from __future__ import annotations

from pathlib import Path

import pytest
from emit_helpers import compiled, written
from hypothesis import given, settings
from hypothesis import strategies as st
from stride.runtime.controller import AssumptionViolation, Controller, load

from stride import testing
from stride.generate import examples, expected

NAMES = ["traffic", "single_letter", "mixed"]


def _machine_run(c, run):  # type: ignore[no-untyped-def]
    """What the in-process machine answers, step by step (None = violation)."""
    m = c.machine
    n_in = len(m.inputs)
    out = []
    node = None
    for k, inputs in enumerate(run):
        label = tuple(inputs[name] for name in m.inputs)
        if k == 0:
            hits = [n for n in sorted(m.initial) if m.values[n][:n_in] == label]
            succ = hits[0] if hits else None
        else:
            succ = m.successor(node, label)
        if succ is None:
            out.append(None)
            break
        node = succ
        out.append(m.outputs_of(node))
    return out


def _controller_run(ctrl: Controller, run):  # type: ignore[no-untyped-def]
    out = []
    for k, inputs in enumerate(run):
        try:
            out.append(ctrl.init(inputs) if k == 0 else ctrl.step(inputs))
        except AssumptionViolation:
            out.append(None)
            break
    return out


@pytest.fixture(scope="module")
def dirs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    return {n: written(n, tmp_path_factory.mktemp(n)) for n in NAMES}


@pytest.mark.parametrize("name", NAMES)
def test_three_implementations_agree(name: str, dirs: dict[str, Path], tmp_path_factory:
                                     pytest.TempPathFactory) -> None:
    cache = tmp_path_factory.mktemp("cache")
    c = compiled(name)
    info = load(dirs[name]).info

    @settings(max_examples=40, deadline=None)
    @given(testing.runs(info, max_steps=25, violations=True))
    def agree(run):  # type: ignore[no-untyped-def]
        py_ctrl = load(dirs[name], "python")
        c_ctrl = load(dirs[name], "c", cache=cache)
        expect = _machine_run(c, run)
        assert _controller_run(py_ctrl, run) == expect
        assert _controller_run(c_ctrl, run) == expect
        testing.assert_same_behaviour(load(dirs[name], "c", cache=cache),
                                      load(dirs[name], "python"), run)

    agree()


EXAMPLES = list(examples())


@pytest.mark.slow
@pytest.mark.parametrize("example", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_examples_agree(example: Path, tmp_path: Path) -> None:
    files, why = expected(example)
    if files is None:
        pytest.skip(why)
    from stride.compiler.emit import write

    write(files, tmp_path)
    json_path = next(tmp_path.glob("*.json"))
    info = load(json_path).info

    @settings(max_examples=20, deadline=None)
    @given(testing.runs(info, max_steps=30, violations=True), st.just(None))
    def agree(run, _):  # type: ignore[no-untyped-def]
        testing.assert_same_behaviour(load(json_path, "c", cache=tmp_path / "cache"),
                                      load(json_path, "python"), run)

    agree()
