"""``stride render MISSION``: the belief evolving step by step, as in thesis Figure 3.3.

A realizable belief mission is compiled (solve → extract → certify → emit); its emitted Python
controller then drives the robot while seeded random obstacles move under the assumptions and
the runtime tracker keeps the belief (``runtime/belief/simulate.py``).  An unrealizable mission
shows the environment's counter-strategy instead.  Frames (PNG, one per step), the region map
and an animated GIF are written to ``--out``.
"""

from __future__ import annotations

import argparse
import hashlib
import tempfile
from collections.abc import Mapping
from pathlib import Path

from stride.commands.common import progress_printer
from stride.compiler.abstractions import lower
from stride.compiler.abstractions.belief import BeliefLayout, layout
from stride.compiler.counter import CounterStrategy
from stride.compiler.emit import write
from stride.compiler.emit.build import compile_result
from stride.compiler.emit.render import Provenance
from stride.compiler.pipeline import check
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.runtime.belief.render import frame, region_map
from stride.runtime.belief.simulate import Frame, Stepper, controller_run, counter_run


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "render", help="draw a belief mission's run step by step (PNG frames and a GIF)",
        description="Compile a belief mission's controller and draw its run against seeded "
                    "random obstacles (or, when unrealizable, the environment's winning play) "
                    "as in thesis Figure 3.3: robot, obstacle, walls, visible cells and the "
                    "believed regions in colour.")
    p.add_argument("file", help="mission file (.stride) whose agent 'sees'")
    p.add_argument("-o", "--output", "--out", dest="out", metavar="DIR", default="out/render",
                   help="directory for the frames and the GIF (default: out/render)")
    p.add_argument("--steps", type=int, default=20, help="steps to play (default 20)")
    p.add_argument("--seed", type=int, default=0, help="seed of the obstacles' moves")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    p.set_defaults(func=run)


class _PythonController(Stepper):
    def __init__(self, files: dict[str, str], name: str, work: Path) -> None:
        from stride.runtime.controller import load

        write(files, work)
        self.ctl = load(work / f"{name}.json", "python")

    def init(self, inputs: Mapping[str, object]) -> Mapping[str, object]:
        return self.ctl.init(inputs)

    def step(self, inputs: Mapping[str, object]) -> Mapping[str, object]:
        return self.ctl.step(inputs)


def _title(lay: BeliefLayout, t: int, f: Frame) -> str:
    parts = []
    for name, state in zip(lay.obstacles, f.states, strict=True):
        if hasattr(state, "cell"):
            parts.append(f"{name} seen l{state.cell}")
        else:
            regions = sorted(getattr(state, "regions", ()))
            parts.append(f"{name} hidden {{" + ",".join(lay.region_names[i] for i in regions)
                         + "}")
    return f"step {t}: {lay.robot} l{f.robot} {f.action}; " + "; ".join(parts)


def run(args: argparse.Namespace) -> int:
    progress = progress_printer(args)
    path = Path(args.file)
    if args.steps < 1:
        raise StrideError(Diagnostic.error(f"--steps must be at least 1, not {args.steps}"))
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise StrideError(Diagnostic.error(f"cannot read mission file '{path}': {err}")) from None
    m = parse_mission(text, str(path))
    if not m.agents or m.agents[0].sees is None:
        raise StrideError(Diagnostic.error(
            "stride render draws belief missions: the agent has no 'sees' line",
            m.agents[0].span if m.agents else m.span,
            hint="add 'sees 4 cells, blocked by wall' and 'regions auto 6' to the mission"))
    game = lower(m)
    lay = layout(m)
    grid = m.grid
    assert grid is not None
    res = check(game, strategy=True, progress=progress)
    if res.realizable:
        prov = Provenance(source=str(path), source_sha256=hashlib.sha256(
            text.encode("utf-8")).hexdigest())
        compiled = compile_result(res, m.name, prov, progress=progress)
        with tempfile.TemporaryDirectory() as tmp:
            ctl = _PythonController(compiled.files, m.name, Path(tmp))
            frames = controller_run(lay, ctl, grid.index(m.agents[0].start),
                                    [grid.index(o.start) for o in m.obstacles], args.steps,
                                    args.seed)
        kind = f"the certified controller against random obstacles (seed {args.seed})"
    else:
        play = CounterStrategy(res.sym).play(res.solution.init_semantics, max_steps=args.steps)
        frames = counter_run(lay, [s.values for s in play.steps])
        kind = f"the environment's winning play ({play.outcome})"
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    images = []
    for t, f in enumerate(frames):
        img = frame(lay.world, f.robot, f.obstacles[0] if f.obstacles else None,
                    f.states[0], _title(lay, t, f))
        img.save(out / f"{m.name}_{t:03d}.png")
        images.append(img)
    region_map(lay.world, f"{m.name}: {len(lay.world.regions)} belief regions").save(
        out / f"{m.name}_regions.png")
    gif = out / f"{m.name}.gif"
    images[0].save(gif, save_all=True, append_images=images[1:], duration=600, loop=0)
    verdict = "realizable" if res.realizable else "unrealizable"
    print(f"{path}: {verdict}; drew {len(frames)} steps of {kind}")
    print(f"  wrote {out}/{m.name}_000.png … {m.name}_{len(frames) - 1:03d}.png, "
          f"{m.name}_regions.png, {gif.name}")
    return 0
