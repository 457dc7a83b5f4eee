"""Robots benchmark: IK tracking rate and whole-scene playback with collision checks.

Run ``.venv/bin/python -m benchmarks.robots [--quick]`` or ``python -m benchmarks.run --only
robots``; writes ``benchmarks/reports/robots.md``. Targets (issue 10): IK tracking at least 200
frames per second; playback with a collision check every frame faster than real time without
rendering (a planned walk on the CDC map, and case study 1's coordination run with Cassie,
the quadrotor and the door). Medians over repeats, all measured in one run.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
from stride.dsl.check import Mission, parse_mission
from stride.runtime.robots import cassie, mission_scene, playback, render, runs, walk
from stride.runtime.robots.ik import IkTargets, flat_pose
from stride.runtime.robots.pinocchio_model import build_pinocchio

ROOT = Path(__file__).resolve().parent.parent
REPORT = ROOT / "benchmarks" / "reports" / "robots.md"
MISSION = ROOT / "examples" / "cdc_pickup.stride"
CORRIDOR = (5, 3)
CASE_1 = ROOT / "examples" / "coop_case1.stride"


def walking_frames(n: int) -> list[IkTargets]:
    """A CoM sway and forward drift with the right foot swinging one 0.3 m step."""
    frames = []
    for k in range(n):
        s = k / (n - 1)
        com = np.array([0.15 * s, 0.06 * np.sin(np.pi * s), 0.86 - 0.02 * np.sin(np.pi * s)])
        feet = {
            "left-sole": flat_pose((0.0, 0.1305, 0.0)),
            "right-sole": flat_pose((0.3 * s, -0.1305, 0.08 * np.sin(np.pi * s))),
        }
        frames.append(IkTargets(feet=feet, com=com))
    return frames


def _ik(repeats: int, n: int) -> dict[str, float]:
    robot = build_pinocchio(cassie.cassie_tree())
    start = cassie.standing_pose(robot).q
    solver = cassie.cassie_ik(robot)
    frames = walking_frames(n)
    solver.track(frames[:20], start)  # warm up
    rates, results = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        results = solver.track(frames, start)
        rates.append(len(frames) / (time.perf_counter() - t0))
    return {
        "fps": statistics.median(rates),
        "iterations": float(np.mean([r.iterations for r in results])),
        "converged": sum(r.converged for r in results),
        "frames": len(results),
        "com": max(r.com_error for r in results),
        "foot_p": max(r.foot_position_error for r in results),
        "foot_r": max(r.foot_orientation_error for r in results),
        "loop": max(r.loop_error for r in results),
    }


def _frames(mission: Mission, steps: int, fps: float) -> list[playback.SceneFrame]:
    """Cassie's planned walk east along the CDC map's long corridor (row 3, from column 5; a
    turn at the end), the obstacle driving to and fro meanwhile."""
    x, y, _ = mission_scene.cell_center(mission, CORRIDOR)
    ox, oy, _ = mission_scene.cell_center(mission, mission.obstacles[0].start)
    plan = [(0.4, 0.0)] * (steps - 2) + [(0.4, math.radians(22.5))] * 2
    frames = walk.walk_frames(plan, start=(x, y), fps=fps)
    return [replace(f, obstacles={"mover": (ox + 0.3 * math.sin(f.t), oy)}) for f in frames]


def _playback(repeats: int, steps: int) -> dict[str, float]:
    mission = parse_mission(MISSION.read_text(), str(MISSION))
    built = mission_scene.build_mission_scene(mission)
    frames = _frames(mission, steps, 30.0)
    playback.play(mission, frames[:10], scene=built)  # warm up
    reports = [playback.play(mission, frames, scene=built) for _ in range(repeats)]
    # the same poses, checked alone: scene update + mj_forward + collision query per frame
    sc, data = built.scene, built.scene.make_data()
    poser = playback.CassiePoser()
    qs = [poser.pose(f, 0.0).q for f in frames]
    check_rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for q, f in zip(qs, frames, strict=True):
            sc.set_agent(data, built.bipeds[0], q)
            sc.set_obstacle(data, "mover", *f.obstacles["mover"])
            mujoco.mj_forward(sc.model, data)
            sc.collisions(data)
        check_rates.append(len(qs) / (time.perf_counter() - t0))
    out = {
        "frames": len(frames),
        "duration": frames[-1].t - frames[0].t,
        "fps": statistics.median(r.frames / r.seconds for r in reports),
        "realtime": statistics.median(r.realtime_factor for r in reports),
        "collisions": max(len(r.collisions) for r in reports),
        "residual": max(r.ik_residual_max for r in reports),
        "check_fps": statistics.median(check_rates),
        "render_fps": math.nan,
        "render_realtime": math.nan,
    }
    ok, _ = render.rendering_available()
    if ok:
        with tempfile.TemporaryDirectory() as tmp:
            short = frames[: min(len(frames), 45)]
            r = playback.play(mission, short, scene=built, render_dir=tmp, fps=30.0, width=320,
                              height=240)
            out["render_fps"] = r.frames / r.seconds
            out["render_realtime"] = r.realtime_factor
    return out


def _case_study(repeats: int, steps: int) -> dict[str, float]:
    """Case study 1 run by the coordination layer, walked, flown and played (door included)."""
    from stride.compiler.abstractions.multiagent import team_of
    from stride.runtime.coordination.coordinator import coordinate

    mission = parse_mission(CASE_1.read_text(), str(CASE_1))
    run = coordinate(team_of(mission), steps)
    t0 = time.perf_counter()
    frames = runs.run_frames(mission, run, fps=30.0)
    plan_seconds = time.perf_counter() - t0
    built = mission_scene.build_mission_scene(mission)
    reports = [playback.play(mission, frames, scene=built) for _ in range(repeats)]
    return {
        "steps": steps,
        "frames": len(frames),
        "duration": frames[-1].t - frames[0].t,
        "plan_seconds": plan_seconds,
        "fps": statistics.median(r.frames / r.seconds for r in reports),
        "realtime": statistics.median(r.realtime_factor for r in reports),
        "collisions": max(len(r.collisions) for r in reports),
        "residual": max(r.ik_residual_max for r in reports),
    }


def main(quick: bool = False) -> str:
    load = os.getloadavg()[0]
    repeats = 3 if quick else 5
    ik = _ik(repeats, 200 if quick else 400)
    pb = _playback(repeats, 6 if quick else 12)
    cs = _case_study(1 if quick else 3, 12 if quick else 30)
    gl = render.rendering_available()[1]
    lines = [
        "# Robots benchmark",
        "",
        f"Machine: {platform.machine()}, {platform.processor() or 'cpu'}, Python "
        f"{platform.python_version()}, MuJoCo {mujoco.__version__}; medians of {repeats} "
        "repeats in one run (`python -m benchmarks.robots" + (" --quick" if quick else "")
        + f"`); load average {load:.1f} on {os.cpu_count()} CPUs when it started (the machine "
        "is shared, so rates vary between runs).",
        "",
        "## Targets",
        "",
        "| measure | value | target |",
        "|---|---|---|",
        f"| IK tracking (Cassie: 4 loops + CoM + 2 soles, warm start) | {ik['fps']:.0f} "
        "frames/s | >= 200 |",
        f"| playback with collision check every frame, no rendering (CDC map, "
        f"{pb['frames']} frames = {pb['duration']:.1f} s of walking) | {pb['fps']:.0f} frames/s "
        f"= {pb['realtime']:.1f}x real time | > 1x |",
        f"| collisions reported on that clear path | {pb['collisions']} | 0 |",
        f"| whole-scene playback of case study 1 ({cs['steps']} coordination steps: Cassie, "
        f"quadrotor, door; {cs['frames']} frames = {cs['duration']:.0f} s), no rendering | "
        f"{cs['fps']:.0f} frames/s = {cs['realtime']:.1f}x real time | > 1x |",
        f"| collisions reported in case study 1 | {cs['collisions']} | 0 |",
        "",
        "## Details",
        "",
        "| measure | value |",
        "|---|---|",
        f"| IK: mean iterations per frame | {ik['iterations']:.2f} |",
        f"| IK: frames converged | {ik['converged']}/{ik['frames']} |",
        f"| IK: worst CoM / foot / loop residual | {ik['com']:.1e} m / {ik['foot_p']:.1e} m, "
        f"{ik['foot_r']:.1e} rad / {ik['loop']:.1e} m |",
        f"| playback: worst IK residual over the walk | {pb['residual']:.1e} m |",
        f"| case study 1: worst IK residual | {cs['residual']:.1e} m |",
        f"| case study 1: planning its walk (path following, Algorithm 1 per step) | "
        f"{cs['plan_seconds']:.1f} s |",
        f"| scene update + mj_forward + collision query alone | {pb['check_fps']:.0f} frames/s |",
        f"| playback rendered at 320x240 ({gl}) | "
        + (f"{pb['render_fps']:.1f} frames/s = {pb['render_realtime']:.2f}x real time |"
           if math.isfinite(pb["render_fps"]) else "not measured: no GL |"),
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    report = main(args.quick)
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    REPORT.write_text(report)
    print(report)
