"""CEGAR refinement of belief regions (compiler/abstractions/refine.py, thesis §3.4.1)."""

from __future__ import annotations

import json

import pytest
from stride.compiler.abstractions.belief import layout
from stride.compiler.abstractions.refine import refine, split_region
from stride.compiler.abstractions.regions import validate_partition
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError

from stride.cli import main

TINY = '''mission tiny
world w {
  map """
    #######
    #.....#
    #.#.#.#
    #.....#
    #######
  """
}
regions auto 1
obstacle o {
  start (5, 3)
  moves 1
  avoids stopped robot
  eventually leaves beyond 1 cells
}
agent bot : biped {
  start (1, 1) heading east
  sees 2 cells, blocked by wall corners
  task patrol (1, 1), (5, 3)
}
'''


def test_refine_splits_an_exploited_region_and_reports_each_step() -> None:
    m = parse_mission(TINY, "tiny.stride")
    lines: list[str] = []
    out = refine(m, 1, progress=lines.append)
    assert [s.index for s in out.steps] == [0, 1]
    first = out.steps[0]
    assert not first.realizable and first.regions == 1
    assert first.exploited and first.exploited[0][0] == "r0" and first.exploited[0][1] >= 1
    assert first.split is not None and first.split.startswith("r0 (13 cells) → r0a")
    assert out.steps[1].regions == 2 and len(out.partition) == 2
    assert out.names == ("r0a", "r0b")
    lay = layout(m)
    validate_partition(lay.world.walls, out.partition)  # still a partition of the free cells
    assert sum(len(r) for r in out.partition) == len(lay.world.free())
    assert [ln.split(":")[0] for ln in lines if ln.startswith("refinement")] == [
        "refinement 0", "refinement 1"]
    assert out.game is not None and {"belief.r0a", "belief.r0b"} <= {
        v.name for v in out.game.variables}


def test_split_region_along_visibility_then_halves() -> None:
    lay = layout(parse_mission(TINY, "tiny.stride"))
    region = lay.world.regions[0]
    a, b, how = split_region(lay, 0, {8})
    assert how == "along the visibility boundary" and a | b == region and not a & b
    assert a == region & lay.world.visible(8)
    a2, b2, how2 = split_region(lay, 0, set())
    assert how2 == "in halves" and a2 and b2 and a2 | b2 == region
    assert split_region(lay, 0, set()) == (a2, b2, how2)  # deterministic


def test_refine_command_json(capsys: pytest.CaptureFixture[str], tmp_path: object) -> None:
    from pathlib import Path

    p = Path(str(tmp_path)) / "tiny.stride"
    p.write_text(TINY.replace("regions auto 1", "regions auto 3"), encoding="utf-8")
    assert main(["check", "-q", "--json", "--refine", "2", str(p)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [s["index"] for s in out["steps"]] == list(range(len(out["steps"])))
    assert 1 <= len(out["steps"]) <= 3 and out["steps"][0]["regions"] == 3
    assert out["realizable"] == out["steps"][-1]["realizable"]
    assert sum(len(cells) for cells in out["regions"].values()) == 13  # the free cells
    assert len(out["regions"]) == out["steps"][-1]["regions"]


def test_refine_needs_belief_regions() -> None:
    m = parse_mission(TINY.replace("regions auto 1\n", "belief none\n"), "tiny.stride")
    with pytest.raises(StrideError, match="no regions to refine"):
        refine(m, 2)


def test_negative_refinement_limit_is_a_diagnostic(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "-q", "--refine", "-1", "examples/fig38_belief.stride"]) == 2
    err = capsys.readouterr().err
    assert "--refine takes how many refinement steps" in err and "Traceback" not in err
