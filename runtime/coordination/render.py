"""Pictures of a coordinated run in the manner of thesis Figures 4.2 and 4.4–4.6.

One frame per step: walls red and free cells white (the house style of ``runtime.belief``),
doors brown (a closed door filled, an open one outlined), uncertain regions yellow (``?`` not
met yet, ``!`` met and waiting to be sensed; once sensed green if traversable, dark red with a
cross if not).  Cassie (or any agent that sees) is a disc with a tick for its heading, the
quadcopter a diamond drawn above the cell's centre (it flies above, §4.2); each agent's current
patrol targets carry its colour and the letters A/B (a runtime-assigned goal of Algorithm 3 a
frame in its colour), its recent cells a trail.  Cells where a
seeing agent believes a hidden agent may be are tinted in that agent's colour.  The banner holds
the step and the method, the band below the map the step's events (the last ones stay for a few
frames).  :func:`write_run` writes ``<name>_000.png`` …, the animated ``<name>.gif`` and
``<name>_story.png``, the frames at the events side by side (the panels of Figure 4.2).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from PIL import Image, ImageDraw
from stride.dsl.world import Cell
from stride.runtime.coordination.coordinator import Event, Run, Step

CELL = 40
WALL = (200, 40, 40)
FREE = (255, 255, 255)
GRID_LINE = (110, 110, 110)
DOOR = (140, 90, 40)
UNKNOWN = (250, 220, 90)
SENSED_FREE = (170, 225, 160)
SENSED_WALL = (120, 20, 20)
TEXT = (20, 20, 20)
AGENT_COLOURS = [(40, 90, 220), (250, 150, 30), (60, 170, 90), (170, 60, 170)]
"""Agent i (mission order) is drawn in AGENT_COLOURS[i mod 4]: Cassie blue, quadcopter orange
in the case studies."""

_BANNER = 22
_BAND = 58
_KEEP = 4
"""Frames an event stays in the band."""
_TRAIL = 6


def _box(cell: Cell, inset: int = 0) -> tuple[int, int, int, int]:
    x, y = cell[0] * CELL, cell[1] * CELL + _BANNER
    return x + inset, y + inset, x + CELL - 1 - inset, y + CELL - 1 - inset


def _tint(colour: tuple[int, int, int], base: tuple[int, int, int] = FREE,
          alpha: float = 0.28) -> tuple[int, int, int]:
    r, g, b = (int(base[i] * (1 - alpha) + colour[i] * alpha) for i in range(3))
    return r, g, b


def frame(run: Run, t: int, recent: Sequence[Event] = ()) -> Image.Image:
    """The picture of step ``t`` of ``run`` with ``recent`` events written below the map."""
    team, step = run.team, run.steps[t]
    grid = team.grid
    img = Image.new("RGB", (grid.cols * CELL, grid.rows * CELL + _BANNER + _BAND),
                    (235, 235, 235))
    draw = ImageDraw.Draw(img)
    colour = {a.name: AGENT_COLOURS[i % len(AGENT_COLOURS)] for i, a in enumerate(team.agents)}
    believed: dict[Cell, tuple[int, int, int]] = {}
    for b in step.beliefs:
        if not b.visible:
            for c in b.cells:
                believed[c] = colour[b.other]
    for c in grid.cells():
        fill = WALL if grid.kind(c) == "wall" else _tint(believed[c]) if c in believed else FREE
        draw.rectangle(_box(c), fill=fill, outline=GRID_LINE)
    for r in team.resolvables:
        box = _box(r.cell, 3)
        outcome = step.resolved.get(r.name)
        if r.kind == "door":
            if outcome is None:
                draw.rectangle(box, fill=DOOR)
                draw.text((box[0] + 12, box[1] + 11), "D", fill=FREE)
            else:
                draw.rectangle(box, outline=DOOR, width=3)
                draw.text((box[0] + 4, box[1] + 11), "open", fill=DOOR)
        elif outcome is None:
            draw.rectangle(box, fill=UNKNOWN, outline=DOOR if r.name in step.known else None,
                           width=2)
            draw.text((box[0] + 13, box[1] + 11), "!" if r.name in step.known else "?",
                      fill=TEXT)
        elif outcome == "wall":
            draw.rectangle(box, fill=SENSED_WALL)
            draw.line((box[0], box[1], box[2], box[3]), fill=FREE, width=2)
            draw.line((box[0], box[3], box[2], box[1]), fill=FREE, width=2)
        else:
            draw.rectangle(box, fill=SENSED_FREE)
    for i, agent in enumerate(team.agents):
        goal = step.agents[agent.name].objective
        for letter, c, dx in (("A", goal.a, 0), ("B", goal.b, 12)):
            x0, y0, _, _ = _box(c)
            draw.text((x0 + 2 + dx, y0 + 1 + 12 * i), letter, fill=colour[agent.name])
        asked = step.agents[agent.name].request
        if asked is not None:  # Algorithm 3's runtime-assigned goal
            draw.rectangle(_box(asked, 1), outline=colour[agent.name], width=3)
    for agent in team.agents:
        trail = [s.agents[agent.name].cell for s in run.steps[max(0, t - _TRAIL):t]]
        for c in trail:
            x0, y0, x1, y1 = _box(c)
            mx, my = (x0 + x1) // 2, (y0 + y1) // 2
            draw.ellipse((mx - 2, my - 2, mx + 2, my + 2), fill=colour[agent.name])
    for agent in team.agents:
        a = step.agents[agent.name]
        x0, y0, x1, y1 = _box(a.cell)
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        if agent.kind == "quadcopter":
            cy -= 6
            rad = 9
            draw.polygon([(cx, cy - rad), (cx + rad, cy), (cx, cy + rad), (cx - rad, cy)],
                         fill=colour[agent.name], outline=TEXT)
            if a.held:
                draw.text((cx - 3, cy - 6), "H", fill=FREE)
        else:
            draw.ellipse(_box(a.cell, 8), fill=colour[agent.name])
            dx, dy = {"north": (0, -1), "east": (1, 0), "south": (0, 1),
                      "west": (-1, 0)}.get(a.heading or "", (0, 0))
            draw.line((cx, cy, cx + 12 * dx, cy + 12 * dy), fill=FREE, width=3)
    draw.rectangle((0, 0, img.width - 1, _BANNER - 1), fill=(235, 235, 235))
    names = ", ".join(f"{a.name} ({a.kind})" for a in team.agents)
    method = {"resynthesis": "resynthesis (Alg. 2)", "assignable": "assignable goals (Alg. 3)"}
    draw.text((6, 5), f"{run.mission} · step {t} · {method.get(run.method, run.method)} · "
              f"{names}", fill=TEXT)
    y = grid.rows * CELL + _BANNER + 3
    for e in list(recent)[-4:]:
        draw.text((6, y), _short(f"[{e.step}] {e.text}", img.width), fill=TEXT)
        y += 13
    return img


def _short(text: str, width: int) -> str:
    text = text.replace("→", "->")  # the default bitmap font has no arrow
    room = max(10, width // 6)
    return text if len(text) <= room else text[:room - 1] + "…"


def _recent(run: Run, t: int) -> list[Event]:
    return [e for s in run.steps[max(0, t - _KEEP):t + 1] for e in s.events
            if e.kind != "resynthesis" or e.step == t]


def story_steps(run: Run) -> list[int]:
    """The steps shown in the storyboard: the first, each step with an event, the last."""
    marked = [s.t for s in run.steps if any(e.kind in ("violation", "resolved")
                                            for e in s.events)]
    return sorted({0, *marked, len(run.steps) - 1})


def storyboard(run: Run, columns: int = 3) -> Image.Image:
    """The frames at :func:`story_steps` side by side, as the panels of Figure 4.2."""
    panels = [frame(run, t, _recent(run, t)) for t in story_steps(run)]
    w, h = panels[0].size
    rows = (len(panels) + columns - 1) // columns
    sheet = Image.new("RGB", (columns * w + (columns - 1) * 6, rows * h + (rows - 1) * 6),
                      (255, 255, 255))
    for i, p in enumerate(panels):
        sheet.paste(p, ((i % columns) * (w + 6), (i // columns) * (h + 6)))
    return sheet


def write_run(run: Run, out_dir: Path, name: str | None = None, frame_ms: int = 350
              ) -> list[Path]:
    """Write every step's PNG, the animated GIF and the storyboard; the paths written, the
    GIF and the storyboard last."""
    if not run.steps:
        raise ValueError("nothing to draw: the run has no steps")
    name = name or run.mission
    out_dir.mkdir(parents=True, exist_ok=True)
    frames, paths = [], []
    for step in run.steps:
        img = frame(run, step.t, _recent(run, step.t))
        path = out_dir / f"{name}_{step.t:03d}.png"
        img.save(path)
        frames.append(img)
        paths.append(path)
    gif = out_dir / f"{name}.gif"
    frames[0].save(gif, save_all=True, append_images=frames[1:], duration=frame_ms, loop=0)
    story = out_dir / f"{name}_story.png"
    storyboard(run).save(story)
    return [*paths, gif, story]


def key_frame(run: Run, step: Step) -> Image.Image:
    """The frame of ``step`` (a convenience for notebooks and docs)."""
    return frame(run, step.t, _recent(run, step.t))
