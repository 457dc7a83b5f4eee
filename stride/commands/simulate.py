"""``stride simulate MISSION``: the whole hierarchy of thesis §3.6 on a mission — navigation
planner, action planner, phase-space planner — for several obstacle paths, with the Table 3.1
log (steps, turns, waypoint corrections), collision and safety checks, and a Figure 3.4(a)
picture.  Exit status 1 when any run collides or leaves the safety criteria."""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

from stride.dsl.diagnostics import Diagnostic, StrideError


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "simulate", help="run the navigation/action/phase-space hierarchy on a mission",
        description=(
            "Compile (or reuse) the mission's navigation and action planners, then walk the "
            "mission for --paths obstacle paths of --steps high-level actions each. Writes "
            "DIR/simulate.csv and .json (Table 3.1's columns per path, collisions, safety "
            "violations) and DIR/figure_3_4a.png. Exit status 1 if any run collides or breaks "
            "the safety criteria."))
    p.add_argument("mission", help="mission file (.stride) with an agent, keyframes and a map")
    p.add_argument("-o", "--output", default=None, help="output directory (default: "
                   "out/<mission>/simulate)")
    p.add_argument("--controllers", default=None,
                   help="where the compiled planners live (default: out/<mission>/controllers);"
                        " reused while the mission is unchanged")
    p.add_argument("--reuse", action="store_true",
                   help="keep cached planners even when the mission or the compiler changed, "
                        "provided each still certifies against the game the current lowering "
                        "builds (checked here, a few seconds); otherwise resynthesise. The "
                        "run then uses whichever certified controller the cache holds, so its "
                        "outputs may differ from a fresh compile's")
    p.add_argument("--paths", type=int, default=3, help="obstacle paths (runs), default 3")
    p.add_argument("--steps", type=int, default=200, help="high-level actions per run")
    p.add_argument("--seed", type=int, default=0, help="seed of the first path")
    p.add_argument("--push-rate", type=float, default=0.05,
                   help="probability of a sagittal push per straight step (eq. 3.3)")
    p.add_argument("--backend", choices=("python", "c"), default="python",
                   help="run the emitted Python tables or the compiled C (default python)")
    p.add_argument("--render", metavar="DIR", default=None,
                   help="also play the first run in MuJoCo and render frames/video into DIR")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run)


def _bar(prefix: str, unit: str = "steps", every: int = 10) -> object:
    """A progress bar on stderr, redrawn every ``every`` ``unit``."""
    start = time.perf_counter()

    def show(done: int, total: int) -> None:
        if done % every and done != total:
            return
        width = 30
        filled = width * done // max(total, 1)
        rate = done / max(time.perf_counter() - start, 1e-9)
        print(f"\r{prefix} [{'#' * filled}{'.' * (width - filled)}] {done}/{total} {unit} "
              f"({rate:.0f} {unit}/s)", end="" if done < total else "\n", file=sys.stderr,
              flush=True)

    return show


def _require_biped(path: Path) -> None:
    """The hierarchy walks Cassie: a mission whose agent is not a biped is refused at its
    line before anything is synthesised."""
    from stride.dsl.check import parse_mission

    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise StrideError(Diagnostic.error(f"cannot read mission file '{path}': {err}")) from None
    mission = parse_mission(text, str(path))
    for agent in mission.agents:
        if agent.kind != "biped":
            raise StrideError(Diagnostic.error(
                f"stride simulate walks a biped, but agent '{agent.name}' is a {agent.kind}",
                agent.span, hint="declare the agent as 'agent NAME : biped' or use "
                                 "stride coordinate for a team with other kinds"))


def run(args: argparse.Namespace) -> int:
    from stride.runtime.hierarchy import RunConfig, planners
    from stride.runtime.hierarchy import run as run_hierarchy
    from stride.runtime.hierarchy.analysis import breakdown, merged
    from stride.runtime.hierarchy.plot import figure

    if args.paths < 1 or args.steps < 1:
        raise StrideError(Diagnostic.error(
            f"--paths and --steps must be at least 1 (got {args.paths} and {args.steps})",
            hint="e.g. stride simulate mission.stride --paths 3 --steps 200"))
    if not 0.0 <= args.push_rate <= 1.0:
        raise StrideError(Diagnostic.error(f"--push-rate is a probability, not {args.push_rate}",
                                           hint="give a value between 0 and 1"))
    path = Path(args.mission)
    if path.suffix != ".stride":
        raise StrideError(Diagnostic.error(
            f"'{path}' is not a mission file", hint="stride simulate reads .stride missions"))
    _require_biped(path)
    stem = path.stem
    out = Path(args.output or Path("out") / stem / "simulate")
    ctrl_dir = Path(args.controllers or Path("out") / stem / "controllers")
    say = (lambda s: None) if args.quiet else (
        lambda s: print(f"stride simulate: {s}", file=sys.stderr, flush=True))
    p = planners(path, ctrl_dir, args.backend, progress=None if args.quiet else say,
                 reuse=args.reuse)
    say(f"navigation planner {p.nodes['navigation']} nodes, action planner "
        f"{p.nodes['action']} nodes ({args.backend} tables)")
    if "restart_table" in p.seconds:
        say(f"restart table (standing states of every walk after a stand) decided in "
            f"{p.seconds['restart_table']:.1f} s, kept in {ctrl_dir}")
    logs = []
    rows: list[dict[str, object]] = []
    timings: list[dict[str, object]] = []
    for k in range(args.paths):
        seed = args.seed + k
        cfg = RunConfig(steps=args.steps, seed=seed, push_rate=args.push_rate)
        t0, c0 = time.perf_counter(), time.process_time()
        log = run_hierarchy(p, cfg, None if args.quiet else _bar(f"path {k + 1}"))  # type: ignore[arg-type]
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        logs.append(log)
        rows.append({"path": k + 1, "seed": seed, "steps": log.steps, "turns": log.turns,
                     "waypoint_corrections": log.corrections, "pushes": log.pushes,
                     "navigation_steps": log.navigation_steps, "visits": log.visits,
                     "coarse_collisions": len(log.coarse_collisions),
                     "collisions": len(log.collisions), "violations": len(log.violations),
                     "max_foot_to_waypoint_m": round(log.max_reach, 3),
                     "steps_over_b_safety": log.over_b_safety})
        timings.append({"path": k + 1, "wall_seconds": round(wall, 3),
                        "cpu_seconds": round(cpu, 3),
                        "walking_steps": log.walking_steps,
                        "walking_steps_per_second": round(log.walking_steps / max(wall, 1e-9), 1),
                        "walking_steps_per_cpu_second": round(log.walking_steps / max(cpu, 1e-9),
                                                              1)})
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "simulate.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    detail = [{"seed": lg.seed, "coarse_collisions": lg.coarse_collisions,
               "collisions": lg.collisions, "violations": lg.violations}
              for lg in logs]
    (out / "simulate.json").write_text(json.dumps({"mission": str(path), "runs": rows,
                                                   "problems": detail}, indent=2) + "\n",
                                       encoding="utf-8")
    # wall times vary run to run: kept apart, so the log itself is byte-identical
    (out / "timings.json").write_text(json.dumps(timings, indent=2) + "\n", encoding="utf-8")
    pic = figure(p.mission, logs, out / "figure_3_4a.png")
    lib = p.mission.keyframes[p.mission.agents[0].keyframes or ""].library  # type: ignore[attr-defined]
    where = merged([breakdown(lg, lib.b_safety) for lg in logs])
    (out / "safety.txt").write_text(
        f"walking steps beyond b_safety = {lib.b_safety:g} m or with a violation, "
        f"{len(logs)} paths (runtime/hierarchy/analysis.py)\n{where.table()}\n",
        encoding="utf-8")
    print("path  steps  turns  waypoint corrections  collisions  violations  > b_safety"
          "  walking  walking/s  walking/CPU s")
    for r, tm in zip(rows, timings, strict=True):
        print(f"{r['path']:>4}  {r['steps']:>5}  {r['turns']:>5}  {r['waypoint_corrections']:>20}"
              f"  {r['collisions']:>10}  {r['violations']:>10}  {r['steps_over_b_safety']:>10}"
              f"  {tm['walking_steps']:>7}  {tm['walking_steps_per_second']:>9}"
              f"  {tm['walking_steps_per_cpu_second']:>13}")
    print("(steps: every action, stands included, as Table 3.1; walking: the steps that moved a "
          "foot, the ones walking speed is counted in)")
    print(f"wrote {out / 'simulate.csv'}, {out / 'simulate.json'}, {out / 'safety.txt'}, {pic}")
    if args.render:
        from stride.runtime.hierarchy.scene import scene_frames
        from stride.runtime.robots.playback import play

        lib = p.mission.keyframes[p.mission.agents[0].keyframes or ""]
        frames = scene_frames(logs[0], lib.library.h_apex)  # type: ignore[attr-defined]
        from stride.runtime.robots.render import RenderError

        try:
            rep = play(p.mission, frames, render_dir=args.render,
                       progress=None if args.quiet else _bar("render", "frames", 25))
        except RenderError as err:
            raise StrideError(Diagnostic.error(
                f"cannot render: {err}",
                hint="offscreen rendering needs EGL or OSMesa (MUJOCO_GL=egl|osmesa); "
                     "run without --render to simulate only")) from None
        print(f"rendered {rep.frames} frames into {args.render} "
              f"({len(rep.collisions)} MuJoCo contacts between robots and walls/obstacles)")
        for frame, a, b, depth in rep.collisions[:10]:
            print(f"MuJoCo playback, frame {frame}: {a} touches {b} ({depth * 1000:.1f} mm)",
                  file=sys.stderr)
        if rep.collisions:
            return 1
    bad = [lg for lg in logs if not lg.ok]
    for lg in bad:
        for msg in (lg.coarse_collisions + lg.collisions + lg.violations)[:10]:
            print(f"seed {lg.seed}: {msg}", file=sys.stderr)
    return 1 if bad else 0
