"""PNG phase portraits (thesis Figures 2.2, 3.6, 3.7)."""

from __future__ import annotations

import math
from pathlib import Path

from stride.runtime.locomotion.keyframes import TABLE_3_2
from stride.runtime.locomotion.montecarlo import run_monte_carlo
from stride.runtime.locomotion.pipm import state_at
from stride.runtime.locomotion.plots import plan_walk, plot_ows, plot_recovery, plot_walk
from stride.runtime.locomotion.recovery import recover
from stride.runtime.locomotion.robust import RobustConfig, synthesize_ows

PNG = b"\x89PNG\r\n\x1a\n"


def _check(p: Path) -> None:
    data = p.read_bytes()
    assert data.startswith(PNG) and len(data) > 20_000


def test_walk_portrait(tmp_path: Path) -> None:
    steps = [(0.42, 0.0), (0.31, math.radians(22.5)), (0.31, math.radians(22.5)), (0.42, 0.0)]
    curves = plan_walk(steps, 0.45, 0.10, 0.14)
    assert len(curves) == 4 and all(c.xd.min() > 0 for c in curves)
    _check(plot_walk(curves, TABLE_3_2.omega, tmp_path / "fig2_2.png"))


def test_ows_and_recovery_portraits(tmp_path: Path) -> None:
    ctrl = synthesize_ows(0.416, 0.45, 0.7, RobustConfig(dx=0.01, dv=0.02, omega_step=0.1))
    res = run_monte_carlo(ctrl, 15, seed=0, record=15)
    _check(plot_ows(ctrl, res.paths, tmp_path / "fig3_6.png"))
    w = TABLE_3_2.omega
    x, v = state_at(0.0, 0.45, 0.0, w, 0.1)
    plan = recover(0.42, 0.45, 0.45, w, float(x), float(v) + 0.3)
    _check(plot_recovery(0.42, 0.45, 0.45, w, float(x), float(v) + 0.3, plan,
                         tmp_path / "fig3_7.png"))
