"""A top-down picture of a played run: the map, Cassie's CoM path and footholds, the quadrotor's
and the obstacles' paths, doors, places and any collisions (matplotlib, Agg; no GL needed)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402
from stride.dsl.check import Mission  # noqa: E402
from stride.runtime.robots import mission_scene  # noqa: E402
from stride.runtime.robots.playback import PlaybackReport, SceneFrame  # noqa: E402

KIND_COLOURS = {"wall": "#6b6660", "stairs": "#9aa7bd", "door": "#8c5a33", "uncertain": "#e8d88a"}


def plot_run(mission: Mission, frames: Sequence[SceneFrame], path: str | Path,
             report: PlaybackReport | None = None, title: str | None = None) -> Path:
    """Write the picture of ``frames`` in ``mission`` to ``path`` (PNG); with ``report`` the
    frames that collided are marked."""
    grid, size = mission_scene.mission_grid(mission)
    fig, ax = plt.subplots(figsize=(max(4.0, grid.cols * 0.6), max(3.0, grid.rows * 0.6)),
                           dpi=110)
    for (col, row) in grid.cells():
        kind = grid.kind((col, row))
        x0, y0 = col * size, (grid.rows - row - 1) * size
        level = grid.ground((col, row)) if kind != "wall" else 0.0
        colour = KIND_COLOURS.get(kind, "#f4f4f2" if level <= 0 else "#d9dfe8")
        ax.add_patch(Rectangle((x0, y0), size, size, facecolor=colour, edgecolor="#dddddd",
                               linewidth=0.4))
    for place in mission.places.values():
        x, y, _ = mission_scene.cell_center(mission, place.cell)
        ax.annotate(place.name, (x, y), ha="center", va="center", fontsize=7, color="#2a6e3f")
    if frames and frames[0].feet:
        xs = [f.com[0] for f in frames]
        ys = [f.com[1] for f in frames]
        ax.plot(xs, ys, color="#222222", lw=1.0, label="Cassie's CoM")
        for side, colour in (("left", "#1f77b4"), ("right", "#d62728")):
            holds = list(dict.fromkeys(f.feet[side][:2] for f in frames if f.stance == side))
            if holds:
                ax.scatter([p[0] for p in holds], [p[1] for p in holds], s=4, color=colour,
                           label=f"{side} footholds")
    quads = [f.quad for f in frames if f.quad is not None]
    if quads:
        ax.plot([q[0] for q in quads], [q[1] for q in quads], ls="--", color="#2b4cc4", lw=1.0,
                label="quadrotor")
    names = sorted({n for f in frames for n in f.obstacles})
    for name in names:
        pts = [f.obstacles[name] for f in frames if name in f.obstacles]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], ls=":", color="#c0392b", lw=1.2,
                label=f"obstacle {name}")
    if report is not None and report.collisions:
        hit = sorted({c.frame for c in report.collisions})
        ax.scatter([frames[i].com[0] for i in hit], [frames[i].com[1] for i in hit], marker="x",
                   color="red", s=30, label=f"collisions ({len(report.collisions)})")
    ax.set_xlim(0, grid.cols * size)
    ax.set_ylim(0, grid.rows * size)
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_title(title or f"{mission.name}: {len(frames)} frames, "
                 f"{frames[-1].t - frames[0].t if frames else 0:.0f} s", fontsize=9)
    ax.legend(fontsize=6, loc="upper right", framealpha=0.85)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, format="png", metadata={"Software": None})
    plt.close(fig)
    return out
