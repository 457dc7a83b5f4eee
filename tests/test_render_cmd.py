"""``stride render``: a belief mission's run drawn as PNG frames and a GIF, the certified
controller in the loop with the runtime tracker (realizable) or the counter-strategy
(unrealizable); and the simulated runs keep the belief sound."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image
from stride.compiler.abstractions.belief import layout
from stride.dsl.check import parse_mission
from stride.runtime.belief.simulate import Frame, Stepper, controller_run
from stride.runtime.belief.tracker import Belief, Visible, possible_cells
from test_refine import TINY

from stride.cli import main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_render_realizable_mission_draws_controller_run(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    out = tmp_path / "r"
    assert main(["render", "-q", str(EXAMPLES / "fig38_belief.stride"), "--out", str(out),
                 "--steps", "6", "--seed", "3"]) == 0
    said = capsys.readouterr().out
    assert "realizable; drew 7 steps of the certified controller" in said
    pngs = sorted(out.glob("fig38_belief_0*.png"))
    assert len(pngs) == 7 and (out / "fig38_belief_regions.png").exists()
    gif = Image.open(out / "fig38_belief.gif")
    assert gif.n_frames == 7
    first = Image.open(pngs[0]).convert("RGB")
    assert first.size == Image.open(pngs[-1]).size
    assert any(Image.open(p).convert("RGB").tobytes() != first.tobytes() for p in pngs[1:])


def test_render_unrealizable_mission_draws_counter_play(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    p = tmp_path / "tiny.stride"
    p.write_text(TINY, encoding="utf-8")
    assert main(["render", "-q", str(p), "--out", str(tmp_path / "c"), "--steps", "5"]) == 0
    assert "unrealizable; drew" in capsys.readouterr().out
    assert (tmp_path / "c" / "tiny.gif").exists()


def test_render_rejects_a_mission_without_sees(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", str(EXAMPLES / "first.stride"), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "stride render draws belief missions" in err and "hint:" in err


class _Greedy(Stepper):
    """A stand-in controller that always stops (a legal, if idle, system)."""

    def __init__(self, robot: tuple[int, int]) -> None:
        self.x, self.y = robot

    def init(self, inputs: object) -> dict[str, object]:
        return {"bot.x": self.x, "bot.y": self.y, "bot.action": "stop"}

    def step(self, inputs: object) -> dict[str, object]:
        return self.init(inputs)


@pytest.mark.parametrize("seed", range(4))
def test_simulated_runs_keep_the_obstacle_inside_the_belief(seed: int) -> None:
    m = parse_mission(TINY.replace("regions auto 1", "regions auto 3"), "tiny.stride")
    lay = layout(m)
    frames: list[Frame] = controller_run(lay, _Greedy((1, 1)), 8, [26], 25, seed)
    assert len(frames) == 26
    for f in frames:
        (cell,), (state,) = f.obstacles, f.states
        assert cell is not None and cell != f.robot
        assert isinstance(state, Visible | Belief)
        assert cell in possible_cells(lay.world, state, f.robot)
