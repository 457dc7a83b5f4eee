"""The runtime loader: both forms behind one interface, clear errors, backtracking."""

from __future__ import annotations

from pathlib import Path

import pytest
from emit_helpers import compiled, written
from stride.runtime.controller import (
    AssumptionViolation,
    BadInput,
    ControllerError,
    NoSafeAction,
    load,
)

BACKENDS = ["python", "c"]


@pytest.fixture(scope="module")
def mixed_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("mixed")
    written("mixed", d)
    return d


@pytest.mark.parametrize("backend", BACKENDS)
def test_named_values_and_errors(mixed_dir: Path, backend: str, tmp_path: Path) -> None:
    ctrl = load(mixed_dir / "mixed.json", backend, cache=tmp_path)
    out = ctrl.init({"wind": "east", "gust": False})
    assert out["heading"] in ("north", "east", "south", "west") and -2 <= out["trim"] <= 2
    out = ctrl.step({"wind": "west", "gust": True})
    assert out["heading"] == "west" and out["trim"] == -1
    node = ctrl.node
    with pytest.raises(AssumptionViolation):
        ctrl.step({"wind": "north", "gust": False})  # a gust forbids north next
    assert ctrl.node == node and len(ctrl.violations) == 1
    with pytest.raises(BadInput, match="unknown input 'speed'"):
        ctrl.step({"wind": "west", "gust": True, "speed": 3})
    with pytest.raises(BadInput, match="missing input 'gust'"):
        ctrl.step({"wind": "west"})
    with pytest.raises(BadInput, match="outside its domain"):
        ctrl.step({"wind": "up", "gust": True})
    with pytest.raises(BadInput, match="outside its domain"):
        ctrl.step({"wind": "west", "gust": 2**40})
    with pytest.raises(BadInput):
        ctrl.backend.set_node(10**6)
    assert ctrl.node == node


@pytest.mark.parametrize("backend", BACKENDS)
def test_step_before_init_is_refused(mixed_dir: Path, backend: str, tmp_path: Path) -> None:
    ctrl = load(mixed_dir / "mixed.json", backend, cache=tmp_path)
    with pytest.raises(BadInput, match="before init"):
        ctrl.step({"wind": "west", "gust": True})


def test_replan_picks_a_known_safe_action(mixed_dir: Path, tmp_path: Path) -> None:
    m = compiled("mixed").machine
    for backend in BACKENDS:
        ctrl = load(mixed_dir / "mixed.json", backend, cache=tmp_path)
        ctrl.init({"wind": "east", "gust": False})
        first = ctrl.step({"wind": "east", "gust": False})
        alts = ctrl.alternatives()
        outs = [ctrl.info.outputs_of(n) for n in alts]
        assert all(o != first for o in outs)
        if not alts:
            with pytest.raises(NoSafeAction):
                ctrl.replan(lambda o: True)
            continue
        rejected = first["trim"]
        new = ctrl.replan(lambda o, r=rejected: o["trim"] != r)
        assert new["trim"] != first["trim"] and new["heading"] == "east"
        assert ctrl.info.outputs_of(ctrl.node) == new
        # the replacement is an edge of a twin of the previous node in the certified machine
        assert any(ctrl.node in [s for _, s in m.edges[q]] for q in range(m.num_nodes))
        ctrl.step({"wind": "south", "gust": False})  # and the run goes on
        with pytest.raises(NoSafeAction):
            ctrl.replan(lambda o: False)


def test_prebuilt_library_and_bad_paths(mixed_dir: Path, tmp_path: Path) -> None:
    from stride.runtime.controller import build_library

    lib = build_library(mixed_dir / "mixed.c", cache=tmp_path)
    assert build_library(mixed_dir / "mixed.c", cache=tmp_path) == lib  # cached
    ctrl = load(mixed_dir / "mixed.json", library=lib)
    assert ctrl.kind == "c"
    ctrl.init({"wind": "south", "gust": False})
    assert ctrl.step({"wind": "south", "gust": False})["heading"] == "south"
    with pytest.raises(ControllerError, match="missing"):
        load(tmp_path / "nothing.json")
    with pytest.raises(ControllerError, match="unknown backend"):
        load(mixed_dir / "mixed.json", "rust")
