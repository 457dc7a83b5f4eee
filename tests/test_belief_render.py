"""Figure-3.3-style pictures of belief tracking and the visibility picture for the docs."""

from __future__ import annotations

from pathlib import Path

from PIL import Image
from stride.runtime.belief import Belief, BeliefTracker, BeliefWorld, Visible
from stride.runtime.belief import render as rd

CDC = list(rd.CDC_MAP)


def at(col: int, row: int) -> int:
    return row * 13 + col


def centre(cell: int) -> tuple[int, int]:
    r, c = divmod(cell, 13)
    return c * rd.CELL + rd.CELL // 2, r * rd.CELL + rd._BANNER + rd.CELL // 2


def corner(cell: int) -> tuple[int, int]:
    """A pixel inside the cell, away from the discs drawn at its centre."""
    r, c = divmod(cell, 13)
    return c * rd.CELL + 3, r * rd.CELL + rd._BANNER + 3


def scenario() -> tuple[BeliefWorld, list[tuple[int, int | None, Visible | Belief]]]:
    """The obstacle walks west out of view and round the pillar; the robot waits in the east."""
    w = BeliefWorld.build(CDC, 6)
    robot = [at(10, 3)] * 4 + [at(9, 3)] * 3
    obstacle = [at(6, 3), at(5, 3), at(5, 4), at(4, 4), at(3, 4), at(3, 3), at(3, 2)]
    tracker = BeliefTracker(w, robot[0], obstacle[0])
    steps: list[tuple[int, int | None, Visible | Belief]] = []
    for t, (r, o) in enumerate(zip(robot, obstacle, strict=True)):
        state = tracker.state if t == 0 else tracker.step(r, w.observe(r, o))
        assert isinstance(state, Visible | Belief)
        steps.append((r, o, state))
    return w, steps


def test_run_writes_frames_and_gif(tmp_path: Path) -> None:
    w, steps = scenario()
    paths = rd.write_run(w, steps, tmp_path / "run", "cdc")
    assert [p.name for p in paths] == [f"cdc_{t:03d}.png" for t in range(len(steps))] + ["cdc.gif"]
    for p in paths:
        assert p.stat().st_size > 1000
    with Image.open(paths[-1]) as gif:
        assert gif.n_frames == len(steps)
    first = Image.open(paths[0]).convert("RGB")
    assert first.size == (13 * rd.CELL, 7 * rd.CELL + rd._BANNER)
    colours = first.getcolors(4096)
    assert colours is not None and len(colours) >= 5


def test_frame_colours_follow_figure_3_3() -> None:
    w, steps = scenario()
    robot, obstacle, state = steps[1]
    assert isinstance(state, Belief)
    img = rd.frame(w, robot, obstacle, state).convert("RGB")
    assert img.getpixel(corner(at(0, 0))) == rd.WALL
    assert img.getpixel(centre(robot)) == rd.ROBOT
    seen = w.visible(robot)
    assert img.getpixel(corner(at(10, 1))) == rd.VISIBLE and at(10, 1) in seen
    believed = w.cells(state.regions) - seen
    for cell in sorted(believed):
        colour = rd.REGION_COLOURS[w.region_of[cell] % len(rd.REGION_COLOURS)]
        assert img.getpixel(corner(cell)) == colour
    dark = w.free() - seen - believed
    assert dark and all(img.getpixel(corner(c)) == rd.HIDDEN for c in dark)
    # the hidden obstacle is a hollow orange ring: its centre shows the cell's colour
    assert obstacle not in seen
    assert img.getpixel(centre(obstacle)) != rd.OBSTACLE
    x, y = centre(obstacle)
    assert rd.OBSTACLE in {img.getpixel((x + dx, y)) for dx in range(-rd.CELL // 2, 0)}
    visible = rd.frame(w, *steps[0]).convert("RGB")
    assert visible.getpixel(centre(at(6, 3))) == rd.OBSTACLE


def test_region_map_and_visibility_picture(tmp_path: Path) -> None:
    w = BeliefWorld.build(CDC, 6)
    regions = rd.region_map(w).convert("RGB")
    shown = {regions.getpixel(corner(c)) for c in w.free()}
    assert shown == set(rd.REGION_COLOURS[:6])
    out = tmp_path / "img" / "visibility.png"
    rd.main([str(out)])
    pic = Image.open(out).convert("RGB")
    assert pic.getpixel(corner(at(9, 3))) == rd.VISIBLE  # in range, clear line
    assert pic.getpixel(corner(at(3, 3))) == rd.OCCLUDED  # behind the pillar l43
    assert pic.getpixel(corner(at(11, 3))) == rd.HIDDEN  # out of range


def test_docs_picture_is_current() -> None:
    """docs/img/visibility.png shows what ``python -m stride.runtime.belief.render`` draws now
    (the map part: the banner's text depends on Pillow's default font)."""
    docs = Path(__file__).resolve().parent.parent / "docs" / "img" / "visibility.png"
    fresh = rd.docs_visibility_picture().convert("RGB")
    stored = Image.open(docs).convert("RGB")
    assert stored.size == fresh.size
    box = (0, rd._BANNER, fresh.width, fresh.height)
    assert stored.crop(box).tobytes() == fresh.crop(box).tobytes()
