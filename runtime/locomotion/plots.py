"""Phase portraits as PNG files (thesis Figures 2.2, 3.6 and 3.7), with matplotlib's Agg backend.

- :func:`plot_walk` — sagittal (x, ẋ) and lateral (y, ẏ) phase portraits of consecutive steps
  planned by Algorithm 1, with the asymptotes ẋ = ±ω(x − x_foot) of each stance (Figure 2.2).
- :func:`plot_ows` — the controllable regions of one walking step and perturbed trajectories
  (Figure 3.6).
- :func:`plot_recovery` — a perturbed step, the position guard x = x_switch and the re-placed
  foot of eq. 3.3 (Figure 3.7 (a)).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from stride.runtime.locomotion.keyframes import (  # noqa: E402
    TABLE_3_2,
    KeyframeParams,
    decide_next_apex_velocity,
)
from stride.runtime.locomotion.pipm import state_at  # noqa: E402
from stride.runtime.locomotion.recovery import RecoveryPlan  # noqa: E402
from stride.runtime.locomotion.robust import OWSController  # noqa: E402


@dataclass(frozen=True)
class StepCurve:
    """Sampled phase-space curves of one planned step (local frame of that step)."""

    x: np.ndarray
    xd: np.ndarray
    y: np.ndarray
    yd: np.ndarray
    x_feet: tuple[float, float]
    y_feet: tuple[float, float]


def plan_walk(steps: Sequence[tuple[float, float]], v_apex: float, delta_y1: float,
              delta_y2: float, params: KeyframeParams = TABLE_3_2,
              samples: int = 80) -> list[StepCurve]:
    """Chain Algorithm 1 over ``steps`` = [(d, Δθ), …] and sample each step's trajectory."""
    w = params.omega
    out: list[StepCurve] = []
    x0 = 0.0
    for d, th in steps:
        dec = decide_next_apex_velocity(d, v_apex, delta_y1, delta_y2, params, th)
        sag, lat = dec.sagittal, dec.lateral
        t1, t2 = float(np.asarray(sag.t_fhws)[0]), float(np.asarray(sag.t_shws)[0])
        xfc = float(np.asarray(sag.x_foot_c))
        xs1, vs1 = state_at(0.0, v_apex * math.cos(th), xfc, w, np.linspace(0, t1, samples))
        xsw, vsw = float(np.asarray(sag.x_switch)[0]), float(np.asarray(sag.v_switch)[0])
        xs2, vs2 = state_at(xsw, vsw, d, w, np.linspace(0, t2, samples))
        yfc, yfn = float(np.asarray(lat.y_foot_c)), float(np.asarray(lat.y_foot_n)[0])
        ys1, yv1 = state_at(0.0, -v_apex * math.sin(th), yfc, w, np.linspace(0, t1, samples))
        ysw, yvsw = float(np.asarray(lat.y_switch)[0]), float(np.asarray(lat.v_y_switch)[0])
        ys2, yv2 = state_at(ysw, yvsw, yfn, w, np.linspace(0, t2, samples))
        out.append(StepCurve(
            x=x0 + np.concatenate([xs1, xs2]), xd=np.concatenate([vs1, vs2]),
            y=np.concatenate([ys1, ys2]), yd=np.concatenate([yv1, yv2]),
            x_feet=(x0 + xfc, x0 + d), y_feet=(yfc, yfn)))
        x0 += d
        v_apex, delta_y1, delta_y2 = dec.v_apex_opt, dec.delta_y1_n, dec.delta_y2_n
    return out


def _asymptotes(ax: Axes, foot: float, omega: float, span: float, color: Any) -> None:
    s = np.array([-span, span])
    ax.plot(foot + s, omega * s, ls=":", lw=0.8, color=color)
    ax.plot(foot + s, -omega * s, ls=":", lw=0.8, color=color)


def plot_walk(curves: Sequence[StepCurve], omega: float, path: str | Path) -> Path:
    """Sagittal and lateral phase portraits of consecutive steps (Figure 2.2 (b)–(c))."""
    fig, (ax_s, ax_l) = plt.subplots(1, 2, figsize=(11, 4.2), dpi=110)
    colors = plt.get_cmap("tab10")
    for k, c in enumerate(curves):
        col = colors(k % 10)
        ax_s.plot(c.x, c.xd, color=col, lw=1.8, label=f"step {k + 1}")
        ax_s.axvline(c.x_feet[0], color=col, lw=0.6, ls="--")
        _asymptotes(ax_s, c.x_feet[0], omega, 0.12, col)
        ax_l.plot(c.y, c.yd, color=col, lw=1.8)
        ax_l.plot(c.y_feet, [0.0, 0.0], "x", color=col)
    ax_s.set(xlabel="sagittal position x (m)", ylabel="sagittal velocity ẋ (m/s)",
             title="Sagittal phase space", ylim=(0, None))
    ax_l.set(xlabel="lateral position y (m, step frame)", ylabel="lateral velocity ẏ (m/s)",
             title="Lateral phase space")
    ax_l.axhline(0.0, color="k", lw=0.5)
    ax_s.legend(fontsize=7, loc="upper right")
    return _save(fig, path)


def plot_ows(ctrl: OWSController, trajectories: Sequence[tuple[np.ndarray, np.ndarray]],
             path: str | Path) -> Path:
    """Controllable regions of both stance phases and trajectories (Figure 3.6)."""
    g = ctrl.grid
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    extent = (g.x0, g.x0 + g.nx * g.dx, g.v0, g.v0 + g.nv * g.dv)
    for region, cmap, label in ((ctrl.phase1.controllable, "Blues", "phase 1 (foot c)"),
                                (ctrl.phase2.controllable, "Oranges", "phase 2 (foot n)")):
        ax.imshow(np.where(region, 1.0, np.nan).T, origin="lower", extent=extent,
                  aspect="auto", cmap=cmap, vmin=0, vmax=2, alpha=0.6)
        ax.plot([], [], "s", color=plt.get_cmap(cmap)(0.5), label=label)
    ax.imshow(np.where(ctrl.switch_target, 1.0, np.nan).T, origin="lower", extent=extent,
              aspect="auto", cmap="Greens", vmin=0, vmax=1.2, alpha=0.7)
    for x, v in trajectories:
        ax.plot(x, v, color="k", lw=0.7)
    ax.axvline(ctrl.d, color="r", ls="--", lw=0.8, label="next apex x = d")
    ax.set(xlabel="sagittal position x (m)", ylabel="sagittal velocity ẋ (m/s)",
           title=f"OWS controllable regions, T = ({ctrl.d} m, [{ctrl.v_lo}, {ctrl.v_hi}] m/s)")
    ax.legend(fontsize=7, loc="upper left")
    return _save(fig, path)


def plot_recovery(d: float, v_apex_c: float, v_apex_n: float, omega: float, x_p: float,
                  v_p: float, plan: RecoveryPlan, path: str | Path) -> Path:
    """Nominal and perturbed sagittal plans with the position guard (Figure 3.7 (a))."""
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    t = np.linspace(0.0, 1.2, 300)
    xn1, vn1 = state_at(0.0, v_apex_c, 0.0, omega, t)
    m = np.asarray(xn1) <= plan.x_switch
    ax.plot(np.asarray(xn1)[m], np.asarray(vn1)[m], color="tab:blue", label="nominal")
    xn2, vn2 = state_at(d, v_apex_n, d, omega, -t)
    m2 = np.asarray(xn2) >= plan.x_switch
    ax.plot(np.asarray(xn2)[m2], np.asarray(vn2)[m2], color="tab:blue")
    xp, vp = state_at(x_p, v_p, 0.0, omega, t)
    mp = np.asarray(xp) <= plan.x_switch
    ax.plot(np.asarray(xp)[mp], np.asarray(vp)[mp], color="tab:red", label="perturbed")
    xr, vr = state_at(plan.x_switch, plan.v_switch_dist, plan.x_foot_n, omega, t)
    mr = np.asarray(xr) <= plan.x_foot_n + 0.05
    ax.plot(np.asarray(xr)[mr], np.asarray(vr)[mr], color="tab:green", label="re-planned")
    ax.axvline(plan.x_switch, color="k", ls="--", lw=0.8, label="position guard x_switch")
    ax.axvline(plan.x_foot_n, color="tab:green", ls=":", lw=0.8, label="new foot")
    ax.axvline(d, color="tab:blue", ls=":", lw=0.8, label="nominal foot")
    ax.set(xlabel="sagittal position x (m)", ylabel="sagittal velocity ẋ (m/s)",
           title=f"Recovery (t_nd = {plan.t_nd.value}, waypoint shift {plan.waypoint_shift})",
           ylim=(0, None))
    ax.legend(fontsize=7)
    return _save(fig, path)


def _save(fig: Figure, path: str | Path) -> Path:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(p, format="png", metadata={"Software": None})
    plt.close(fig)
    return p
