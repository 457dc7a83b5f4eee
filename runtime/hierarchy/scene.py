"""A hierarchy run as playback frames for the robots' playback API
(:func:`stride.runtime.robots.playback.play`): Cassie's CoM, yaw, stance and feet and the
obstacles' centres, resampled at a fixed rate from the run's CoM samples."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from stride.runtime.hierarchy.run import RunLog


def scene_frames(log: RunLog, h_apex: float, fps: float = 30.0) -> list[Any]:
    from stride.runtime.robots.playback import SceneFrame

    try:
        from stride.runtime.robots.walk import COM_HEIGHT
    except ImportError:  # pragma: no cover - the robots package always has it
        COM_HEIGHT = 0.86
    com = log.com_array()
    if not len(com):
        return []
    ts = np.arange(com[0, 0], com[-1, 0], 1.0 / fps)
    xs, ys = np.interp(ts, com[:, 0], com[:, 1]), np.interp(ts, com[:, 0], com[:, 2])
    zs = np.interp(ts, com[:, 0], com[:, 3]) - h_apex + COM_HEIGHT
    feet_events = sorted(log.feet)
    first = {"left": None, "right": None}  # type: dict[str, tuple[float, float, float] | None]
    frames = []
    k = 0
    current: dict[str, tuple[float, float, float]] = {}
    stance = "left"
    for i, t in enumerate(ts):
        while k < len(feet_events) and feet_events[k][0] <= t:
            _, side, fx, fy, fz = feet_events[k]
            current[side] = (fx, fy, fz)
            stance = side
            k += 1
        if len(current) < 2:  # before both feet have landed: stand beside the CoM
            for side, s in (("left", 1.0), ("right", -1.0)):
                current.setdefault(side, (float(xs[i]), float(ys[i]) + 0.135 * s,
                                          float(zs[i]) - COM_HEIGHT))
        j = min(i + 1, len(ts) - 1)
        yaw = math.atan2(ys[j] - ys[max(i - 1, 0)], xs[j] - xs[max(i - 1, 0)]) if j > 0 else 0.0
        obs = {}
        for name, track in log.obstacles.items():
            tr = np.asarray(track)
            obs[name] = (float(np.interp(t, tr[:, 0], tr[:, 1])),
                         float(np.interp(t, tr[:, 0], tr[:, 2])))
        frames.append(SceneFrame(float(t), (float(xs[i]), float(ys[i]), float(zs[i])), yaw,
                                 stance, dict(current), obs))
    del first
    return frames
