"""Pictures of belief tracking in the style of thesis Figure 3.3, and of the visibility rule.

Colours follow Figure 3.3: walls (static obstacles) red, visible cells white, non-visible cells
black unless they lie in a region of the current belief — then they take that region's colour;
the robot is a blue disc, the obstacle an orange one (drawn hollow while the robot does not see
it: the picture shows the truth, the colours show what the planner believes).  Frames are drawn
with Pillow, one PNG per step, and joined into an animated GIF.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from PIL import Image, ImageDraw
from stride.runtime.belief.tracker import Belief, BeliefWorld, ObstacleState, Visible

CELL = 40
"""Pixels per grid cell."""

WALL = (200, 40, 40)
VISIBLE = (255, 255, 255)
HIDDEN = (0, 0, 0)
OCCLUDED = (150, 150, 150)
GRID_LINE = (110, 110, 110)
ROBOT = (40, 90, 220)
OBSTACLE = (250, 150, 30)
OBSTACLE_EDGE = (90, 45, 0)
TEXT = (20, 20, 20)
REGION_COLOURS = [
    (102, 194, 165), (141, 160, 203), (231, 138, 195), (166, 216, 84), (255, 217, 47),
    (229, 196, 148), (27, 158, 119), (117, 112, 179), (230, 171, 2), (166, 118, 29),
]
"""Region i is drawn in REGION_COLOURS[i mod 10]."""

_BANNER = 22


def _canvas(world: BeliefWorld) -> tuple[Image.Image, ImageDraw.ImageDraw]:
    rows, cols = world.walls.shape
    img = Image.new("RGB", (cols * CELL, rows * CELL + _BANNER), (235, 235, 235))
    return img, ImageDraw.Draw(img)


def _title(img: Image.Image, draw: ImageDraw.ImageDraw, title: str) -> Image.Image:
    """The banner is drawn last, over anything that strayed into it (the range circle)."""
    draw.rectangle((0, 0, img.width - 1, _BANNER - 1), fill=(235, 235, 235))
    draw.text((6, 5), title, fill=TEXT)
    return img


def _box(cell: int, cols: int, inset: int = 0) -> tuple[int, int, int, int]:
    r, c = divmod(cell, cols)
    x, y = c * CELL, r * CELL + _BANNER
    return x + inset, y + inset, x + CELL - 1 - inset, y + CELL - 1 - inset


def frame(world: BeliefWorld, robot_cell: int, obstacle_cell: int | None,
          state: ObstacleState, title: str = "") -> Image.Image:
    """One picture: cells coloured by wall / visible / believed region / hidden, the robot and
    (when given) the true obstacle cell."""
    cols = world.cols
    img, draw = _canvas(world)
    seen = world.visible(robot_cell)
    believed = world.cells(state.regions) if isinstance(state, Belief) else frozenset()
    for cell in range(world.walls.size):
        if world.walls.flat[cell]:
            colour = WALL
        elif cell in seen:
            colour = VISIBLE
        elif cell in believed:
            colour = REGION_COLOURS[world.region_of[cell] % len(REGION_COLOURS)]
        else:
            colour = HIDDEN
        draw.rectangle(_box(cell, cols), fill=colour, outline=GRID_LINE)
    draw.ellipse(_box(robot_cell, cols, 7), fill=ROBOT)
    if obstacle_cell is not None:
        if obstacle_cell in seen:
            draw.ellipse(_box(obstacle_cell, cols, 7), fill=OBSTACLE)
        else:
            draw.ellipse(_box(obstacle_cell, cols, 7), outline=OBSTACLE, width=5)
            draw.ellipse(_box(obstacle_cell, cols, 7), outline=OBSTACLE_EDGE, width=1)
    return _title(img, draw, title)


def region_map(world: BeliefWorld, title: str = "belief regions") -> Image.Image:
    """Figure 3.3 (a): every region in its colour, walls red."""
    img, draw = _canvas(world)
    for cell in range(world.walls.size):
        colour = WALL if world.walls.flat[cell] else REGION_COLOURS[
            world.region_of[cell] % len(REGION_COLOURS)]
        draw.rectangle(_box(cell, world.cols), fill=colour, outline=GRID_LINE)
        if not world.walls.flat[cell]:
            x0, y0, _, _ = _box(cell, world.cols)
            draw.text((x0 + 4, y0 + 3), f"R{world.region_of[cell]}", fill=TEXT)
    return _title(img, draw, title)


def write_run(world: BeliefWorld, steps: Sequence[tuple[int, int | None, ObstacleState]],
              out_dir: Path, name: str = "belief", frame_ms: int = 600) -> list[Path]:
    """Write ``steps`` — (robot cell, true obstacle cell or None, tracked state) per step — as
    ``<name>_000.png`` … and ``<name>.gif`` in ``out_dir``; returns the paths written, the GIF
    last."""
    if not steps:
        raise ValueError("nothing to draw: no steps")
    out_dir.mkdir(parents=True, exist_ok=True)
    frames = []
    paths = []
    for t, (robot, obstacle, state) in enumerate(steps):
        img = frame(world, robot, obstacle, state, f"step {t}: {_label(state)}")
        path = out_dir / f"{name}_{t:03d}.png"
        img.save(path)
        frames.append(img)
        paths.append(path)
    gif = out_dir / f"{name}.gif"
    frames[0].save(gif, save_all=True, append_images=frames[1:], duration=frame_ms, loop=0)
    paths.append(gif)
    return paths


def _label(state: ObstacleState) -> str:
    if isinstance(state, Visible):
        return f"obstacle visible in l{state.cell}"
    if isinstance(state, Belief):
        return "belief {" + ", ".join(f"R{i}" for i in sorted(state.regions)) + "}"
    return "hidden (no belief)"


def visibility_picture(world: BeliefWorld, robot_cell: int, radius: int,
                       title: str | None = None) -> Image.Image:
    """The visibility rule seen from ``robot_cell``: visible cells white, free cells within
    range but occluded grey, out of range black, walls red, sensing range drawn as a circle
    (Euclidean radius ``radius`` around the robot's centre)."""
    cols = world.cols
    img, draw = _canvas(world)
    seen = world.visible(robot_cell)
    rr, rc = divmod(robot_cell, cols)
    for cell in range(world.walls.size):
        r, c = divmod(cell, cols)
        near = (r - rr) ** 2 + (c - rc) ** 2 <= radius * radius
        if world.walls.flat[cell]:
            colour = WALL
        elif cell in seen:
            colour = VISIBLE
        else:
            colour = OCCLUDED if near else HIDDEN
        draw.rectangle(_box(cell, cols), fill=colour, outline=GRID_LINE)
    x0, y0, x1, y1 = _box(robot_cell, cols)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    rad = radius * CELL
    draw.ellipse((cx - rad, cy - rad, cx + rad, cy + rad), outline=ROBOT, width=2)
    draw.ellipse(_box(robot_cell, cols, 7), fill=ROBOT)
    return _title(img, draw, title or f"cells visible from l{robot_cell} (range {radius})")


CDC_MAP = (
    "#############",
    "#.#....##...#",
    "#......##...#",
    "#...#.......#",
    "#......##...#",
    "#...#..##...#",
    "#############",
)
"""The thesis' 13×7 BeliefEvasion_CDC map (benchmarks/thesis-specs/maps/MAPS_ascii.txt)."""


def docs_visibility_picture(cell: int = 44) -> Image.Image:
    """The docs picture of the visibility rule (docs/img/visibility.png): the CDC map seen from
    ``cell`` (default l44, beside the pillar l43) with the default rule."""
    from stride.compiler.abstractions.visibility import DEFAULT_RANGE

    world = BeliefWorld.build(list(CDC_MAP))
    title = (f"vis from l{cell}, range {DEFAULT_RANGE}: white visible, grey occluded, "
             "black out of range")
    return visibility_picture(world, cell, DEFAULT_RANGE, title)


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m stride.runtime.belief.render OUT.png [--cell N]``: write
    :func:`docs_visibility_picture`."""
    import argparse

    ap = argparse.ArgumentParser(description="draw the visibility rule on the CDC map")
    ap.add_argument("out", type=Path)
    ap.add_argument("--cell", type=int, default=44, help="robot cell index (default l44)")
    args = ap.parse_args(argv)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    docs_visibility_picture(args.cell).save(args.out)


if __name__ == "__main__":
    main()
