"""Robots benchmark: IK tracking frames per second and scene collision-check rate.

Run ``.venv/bin/python -m benchmarks.robots``; writes ``benchmarks/reports/robots.md``.
Targets (issue 10): IK tracking >= 200 frames/s; kinematic playback with collision checks
faster than real time (here: checks per second against a 50 Hz playback rate).
"""

from __future__ import annotations

import platform
import time
from pathlib import Path

import mujoco
import numpy as np
from stride.runtime.robots import cassie, quadrotor, scene
from stride.runtime.robots.ik import IkTargets, flat_pose
from stride.runtime.robots.pinocchio_model import build_pinocchio
from stride.runtime.robots.transforms import transform

REPORT = Path(__file__).parent / "reports" / "robots.md"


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


def main() -> None:
    robot = build_pinocchio(cassie.cassie_tree())
    start = cassie.standing_pose(robot).q
    solver = cassie.cassie_ik(robot)
    frames = walking_frames(400)
    solver.track(frames[:20], start)  # warm up
    t0 = time.perf_counter()
    results = solver.track(frames, start)
    ik_time = time.perf_counter() - t0
    fps = len(frames) / ik_time
    worst = {
        k: max(getattr(r, k) for r in results)
        for k in ("com_error", "foot_position_error", "foot_orientation_error", "loop_error")
    }
    iters = float(np.mean([r.iterations for r in results]))
    converged = sum(r.converged for r in results)

    layout = scene.build_scene(
        scene.SceneGeometry(
            walls=[scene.Box(f"w{i}", (2.0, -2.0 + i, 1.0), (0.2, 0.9, 2.0)) for i in range(5)],
            obstacles=[scene.MovingObstacle("rover", (-1.5, 0.0))],
            agents=[
                scene.Agent("cassie", cassie.cassie_tree(), q=start),
                scene.Agent("quad", quadrotor.quadrotor_tree(), pose=transform(None, (0, 0, 2))),
            ],
        )
    )
    data = layout.make_data()
    qs = [r.q for r in results]
    t0 = time.perf_counter()
    hits = 0
    for k, q in enumerate(qs):
        layout.set_agent(data, "cassie", q)
        layout.set_obstacle(data, "rover", -1.5 + 0.002 * k, 0.0)
        mujoco.mj_kinematics(layout.model, data)
        mujoco.mj_collision(layout.model, data)
        hits += len(layout.collisions(data))
    check_rate = len(qs) / (time.perf_counter() - t0)

    lines = [
        "# Robots benchmark",
        "",
        f"Machine: {platform.machine()}, Python {platform.python_version()}, "
        f"MuJoCo {mujoco.__version__}",
        "",
        "| measure | value | target |",
        "|---|---|---|",
        f"| IK tracking (Cassie, loops + CoM + 2 feet, warm start) | {fps:.0f} frames/s | >= 200 |",
        f"| mean iterations per frame | {iters:.2f} | |",
        f"| frames converged | {converged}/{len(results)} | all |",
        f"| worst CoM residual | {worst['com_error']:.1e} m | |",
        f"| worst foot residual | {worst['foot_position_error']:.1e} m, "
        f"{worst['foot_orientation_error']:.1e} rad | |",
        f"| worst loop residual | {worst['loop_error']:.1e} m | < 1e-6 |",
        f"| scene kinematics + collision check | {check_rate:.0f} frames/s "
        f"({check_rate / 50:.0f}x real time at 50 Hz) | > 1x |",
        f"| collisions found in the benchmark playback | {hits} | 0 |",
        "",
    ]
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    REPORT.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
