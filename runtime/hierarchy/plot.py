"""Figure 3.4(a): the CoM trajectory, the foot placements, the obstacles' tracks and the coarse
abstraction (walls, stairs, rooms, places), one picture per run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from stride.dsl.check import Mission
from stride.runtime.hierarchy.run import RunLog


def figure(mission: Mission, logs: list[RunLog], path: str | Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    grid = mission.grid
    assert grid is not None and grid.cell_size is not None
    cs = grid.cell_size
    n = len(logs)
    fig, axes = plt.subplots(n, 1, figsize=(11, 5.2 * n), squeeze=False)
    colours = {"wall": "#b22222", "stairs": "#d9b38c"}
    for ax, log in zip(axes[:, 0], logs, strict=True):
        for c in grid.cells():
            kind = grid.kind(c)
            x0, y0 = c[0] * cs, (grid.rows - c[1] - 1) * cs
            face = colours.get(kind, "#f4f4f4" if grid.ground(c) == 0 else "#e0e8f0")
            ax.add_patch(Rectangle((x0, y0), cs, cs, facecolor=face, edgecolor="#999999",
                                   linewidth=0.6))
        for p in mission.places.values():
            x0, y0 = p.cell[0] * cs, (grid.rows - p.cell[1] - 1) * cs
            ax.add_patch(Rectangle((x0, y0), cs, cs, facecolor="#7fd17f", alpha=0.6))
            ax.text(x0 + cs / 2, y0 + cs / 2, p.name, ha="center", va="center", fontsize=8)
        com = log.com_array()
        if len(com):
            ax.plot(com[:, 1], com[:, 2], "-", color="#1f4fb4", linewidth=1.0, label="CoM")
        for side, marker in (("left", "<"), ("right", ">")):
            pts = np.array([(f[2], f[3]) for f in log.feet if f[1] == side])
            if len(pts):
                ax.plot(pts[:, 0], pts[:, 1], marker, markersize=3, linestyle="none",
                        color="#222222" if side == "left" else "#777777",
                        label=f"{side} foot")
        for k, (name, track) in enumerate(sorted(log.obstacles.items())):
            tr = np.asarray(track)
            ax.plot(tr[:, 1], tr[:, 2], "o-", markersize=3, linewidth=0.8, alpha=0.7,
                    color=("#ff8c00", "#9b30ff", "#008b8b")[k % 3], label=name)
        ax.set_xlim(0, grid.cols * cs)
        ax.set_ylim(0, grid.rows * cs)
        ax.set_aspect("equal")
        ax.set_title(f"seed {log.seed}: {log.steps} steps, {log.turns} turns, "
                     f"{log.corrections} waypoint corrections, {log.visits} visits, "
                     f"{len(log.collisions)} collisions, {len(log.violations)} violations, "
                     f"{log.over_b_safety} steps beyond b_safety",
                     fontsize=9)
        ax.legend(loc="upper left", fontsize=7, ncol=3)
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
