"""The runtime's lateral waypoint corrections on straight steps (``corrections straight``,
§3.6): reported only where the action game allows them, only when the foot comes within one
fine cell of b_safety, and always to the side that shortens |Δy1 + Δy2|."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from stride.compiler.abstractions.action import action_spec
from stride.compiler.abstractions.action.geometry import yaw_of
from stride.dsl.check import parse_mission
from stride.runtime.hierarchy.run import Hierarchy
from test_action_game import MISSION

B_SAFETY = 0.52


def _spec(corrections: str):
    text = MISSION.format(n=12, cell=1.2, uturns="no uturns").replace(
        "  b_safety 0.2 m\n", f"  b_safety 0.2 m\n  corrections {corrections}\n")
    return action_spec(parse_mission(text, "m.stride"))


def _fake(corrections: str = "straight") -> SimpleNamespace:
    spec = _spec(corrections)
    f = spec.fine

    def world(cell: tuple[int, int], col: float, row: float) -> tuple[float, float]:
        # as Hierarchy.world: columns grow east (+x), rows grow south (−y)
        return (col + 0.5) * f.fx, -(row + 0.5) * f.fy

    return SimpleNamespace(spec=spec, world=world)


@pytest.mark.parametrize("h", [0, 4, 8, 12])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_correction_shortens_the_foot_to_waypoint_distance(h: int, sign: float) -> None:
    fake = _fake()
    cellsize = fake.spec.fine.fx
    walker = SimpleNamespace(yaw=yaw_of(h), dy1=sign * 0.32, dy2=sign * 0.16)
    side = Hierarchy._straight_correction(fake, walker, (0, 0), 6, 6, h, B_SAFETY)  # type: ignore[arg-type]
    assert side in ("left", "right")
    # apply it as the run does, and measure Definition 2.1.3 against the moved waypoint
    sx, sy = fake.spec.shift(h, "nominal", side)
    old, new = fake.world((0, 0), 6, 6), fake.world((0, 0), 6 + sx, 6 + sy)
    w2 = SimpleNamespace(yaw=walker.yaw, dy1=walker.dy1, dy2=walker.dy2)
    Hierarchy._move_waypoint(w2, old, new)  # type: ignore[arg-type]
    assert abs(w2.dy1 + w2.dy2) == pytest.approx(0.48 - cellsize)


def test_no_correction_far_from_b_safety_or_where_the_game_forbids_it() -> None:
    fake = _fake()
    far = SimpleNamespace(yaw=yaw_of(4), dy1=0.2, dy2=0.16)  # 0.36 m: more than a cell inside
    assert Hierarchy._straight_correction(fake, far, (0, 0), 6, 6, 4, B_SAFETY) == "none"  # type: ignore[arg-type]
    nominal = {"t_nd": "nominal", "lateral": "none"}
    assert Hierarchy._may_correct(fake, 4, nominal, "flat")  # type: ignore[arg-type]
    assert not Hierarchy._may_correct(fake, 5, nominal, "flat")  # type: ignore[arg-type]
    assert not Hierarchy._may_correct(fake, 4, {"t_nd": "nominal", "lateral": "left"}, "flat")  # type: ignore[arg-type]
    assert not Hierarchy._may_correct(fake, 4, {"t_nd": "forward", "lateral": "none"}, "flat")  # type: ignore[arg-type]
    assert not Hierarchy._may_correct(_fake("turns"), 4, nominal, "flat")  # type: ignore[arg-type]
