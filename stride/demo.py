"""`make demo`: the main job on its embedded defaults.

Every specification bundled in ``examples/`` (missions and SLUGS files) is loaded, encoded and
solved.  A realizable one is compiled: its controller extracted, minimised, certified against
the game independently of the solver, and emitted as C, Python and JSON under ``out/demo/``;
then the C controller (built with the system compiler, loaded through ctypes) and the Python
controller are driven side by side on a seeded random run of allowed inputs and must agree.
An unrealizable one gets its unrealizable core and the environment's counter-play.  The demo
ends with short MuJoCo videos (``out/demo/videos/``): Cassie walking the CDC map, the certified
CDC pick-up controller at work with its obstacle, the chapter 3 pick-and-place world's
navigation controller walked up the stairs between its two rooms, and case study 1 of chapter 4
(the quadrotor finds the door, Cassie opens it) — or, where no offscreen OpenGL works, the
reason why not.
"""

from __future__ import annotations

import hashlib
import random
import sys
import time
from pathlib import Path

from stride.compiler.core import unrealizable_core
from stride.compiler.counter import CounterStrategy
from stride.compiler.pipeline import CheckResult, check, load
from stride.dsl.diagnostics import StrideError, render_all

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
OUT = EXAMPLES.parent / "out" / "demo"
SUFFIXES = (".stride", ".structuredslugs", ".slugsin")
PICKUP_VIDEO = "cdc_pickup.stride"
"""The example whose certified controller the pick-up video shows."""
PICK_AND_PLACE_VIDEO = "ch3_pick_and_place.stride"
"""The chapter 3 world (two rooms, stairs, two obstacles) whose navigation controller the
pick-and-place video shows, walked by Cassie up the stairs."""


def write_videos(machines: dict[str, object]) -> None:
    """The closing videos, rendered with MuJoCo offscreen (reasons printed where no GL)."""
    from stride.runtime.robots.videos import demo_videos

    print("\n== videos (MuJoCo, offscreen)")
    t0 = time.perf_counter()
    made = demo_videos(OUT / "videos", pickup_machine=machines.get(PICKUP_VIDEO),
                       log=lambda line: print(f"   {line}"))
    machine = machines.get(PICK_AND_PLACE_VIDEO)
    if machine is not None and all(isinstance(v, Path) for v in made.values()):
        from stride.runtime.robots.videos import navigation_video

        t1 = time.perf_counter()
        made["pick_and_place"] = navigation_video(OUT / "videos", EXAMPLES / PICK_AND_PLACE_VIDEO,
                                                  machine=machine, steps=40)
        print(f"   videos: wrote {made['pick_and_place']} in {time.perf_counter() - t1:.1f} s")
    for name, what in made.items():
        print(f"   {name}: {what}")
    print(f"   videos done in {time.perf_counter() - t0:.1f} s")


def _examples() -> list[Path]:
    return sorted(p for p in EXAMPLES.iterdir() if p.suffix in SUFFIXES)


def run_one(path: Path) -> object | None:
    """Solve one bundled specification; returns the compiled machine when it is realizable."""
    t0 = time.perf_counter()
    game = load(path)
    result = check(game, strategy=True)
    solved = time.perf_counter() - t0
    verdict = "realizable" if result.realizable else "UNREALIZABLE"
    print(f"\n== {path.name}: {verdict} in {solved:.3f} s "
          f"({len(game.env_vars)} inputs, {len(game.sys_vars)} outputs, "
          f"{result.sym.stats['bdd_vars']} BDD variables, back end {result.backend})")
    if result.realizable:
        return compile_and_run(path, result)
    core = unrealizable_core(result.sym, result.solution.init_semantics)
    print(f"   unrealizable core ({len(core.guarantees)} guarantees, {core.solves} solves):")
    for _, _, c in core.guarantees:
        print(f"     - {c.label}" + (f"  [{c.span}]" if c.span else ""))
    if core.assumptions:
        print("   assumptions the system relies on:")
        for _, _, c in core.assumptions:
            print(f"     - {c.label}" + (f"  [{c.span}]" if c.span else ""))
    play = CounterStrategy(result.sym).play(result.solution.init_semantics, max_steps=12)
    print(f"   the environment wins ({play.outcome}):")
    for k, step in enumerate(play.steps):
        marker = "  <- loop" if play.loop_start == k else ""
        values = ", ".join(f"{n}={v}" for n, v in step.values.items())
        print(f"     {k:2d}: {values}{marker}")
    return None


def compile_and_run(path: Path, result: CheckResult, steps: int = 200) -> object:
    """Certify and emit the solved game's controller, then run its C and Python forms side
    by side."""
    from stride.compiler.emit import write
    from stride.compiler.emit.build import compile_result
    from stride.compiler.emit.render import Provenance
    from stride.runtime.controller import load as load_controller

    name = path.stem if path.suffix == ".stride" else f"{path.stem}_{path.suffix[1:]}"
    prov = Provenance(source=str(path.relative_to(EXAMPLES.parent)),
                      source_sha256=hashlib.sha256(path.read_bytes()).hexdigest())
    compiled = compile_result(result, name, prov)
    written = write(compiled.files, OUT / name)
    t = compiled.tables
    print(f"   controller: {t.num_nodes} nodes, {t.num_edges} edges (minimised), "
          f"{t.bytes_per_edge():.1f} table bytes per edge; " + ", ".join(
              f"{k} {v:.2f} s" for k, v in compiled.timings.items()))
    print(f"   {compiled.report.summary()}; wrote {len(written)} files to {OUT / name}")
    json_file = next(p for p in written if p.suffix == ".json")
    c_ctrl = load_controller(json_file, "c")
    py_ctrl = load_controller(json_file, "python")
    machine, rng = compiled.machine, random.Random(7)
    node = machine.initial[0]
    values = machine.valuation(node)
    first = {name: values[name] for name in machine.inputs}
    if c_ctrl.init(first) != py_ctrl.init(first):
        raise RuntimeError(f"C and Python controllers disagree at init on {first}")
    t0 = time.perf_counter()
    dead_ends = 0
    for _ in range(steps):
        if not machine.edges[node]:
            # the environment has no legal move here (it loses, as in SLUGS): start again
            dead_ends += 1
            node = machine.initial[0]
            first = {name: machine.valuation(node)[name] for name in machine.inputs}
            if c_ctrl.init(first) != py_ctrl.init(first):
                raise RuntimeError(f"C and Python controllers disagree at init on {first}")
            continue
        label, node = rng.choice(machine.edges[node])
        inputs = dict(zip(machine.inputs, label, strict=True))
        out_c, out_py = c_ctrl.step(inputs), py_ctrl.step(inputs)
        if out_c != out_py:
            raise RuntimeError(f"C and Python controllers disagree on {inputs}: "
                               f"{out_c} vs {out_py}")
    seconds = time.perf_counter() - t0
    print(f"   ran the C and Python controllers side by side for {steps} steps of allowed "
          f"inputs: identical outputs ({seconds * 1e6 / steps:.1f} µs per step pair)"
          + (f"; restarted {dead_ends}× where the environment had no legal move"
             if dead_ends else ""))
    return machine


def main() -> int:
    examples = _examples()
    print(f"stride demo: {len(examples)} bundled specifications in {EXAMPLES}")
    failures = 0
    machines: dict[str, object] = {}
    for path in examples:
        try:
            machine = run_one(path)
        except StrideError as err:
            failures += 1
            print(render_all(err.diagnostics), file=sys.stderr)
            continue
        if machine is not None:
            machines[path.name] = machine
    try:
        write_videos(machines)
    except StrideError as err:  # e.g. a run that collides gets no video: said, and a failure
        failures += 1
        print(render_all(err.diagnostics), file=sys.stderr)
    print(f"\nstride demo: done, {len(examples) - failures} of {len(examples)} "
          f"specifications processed. `stride --help` lists the commands.")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
