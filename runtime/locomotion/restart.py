"""Which standing states a walk can restart from (thesis §3.3: sequences "based on discrete
robot states that are known to meet the above constraints").

A standing keyframe stops the robot: the apex velocity falls back to v_apex,min and the CoM
shifts, in double support, to one of ``WEIGHT_SHIFTS`` beside the stance foot, while the feet —
and so the stance foot's distance to the waypoint line, R = Δy1 + Δy2 (Definition 2.1.3) — stay
where the last step put them.  Whether the keyframes the action planner commands after the
stand can then be walked (every transition passing Theorems 2.1.1–2.1.2, every foot within
b_safety of its waypoint) depends on R and the stance side only, and is decided here by the
keyframe decision maker's own search (:func:`.horizon.plan`, run from every weight shift for
a grid of R ``GRID`` m apart, all starts in one vectorised search).  Not yet the very same
question the walker asks after the stand: the futures searched here end where the action
planner's preview ends (they are not padded to the walker's horizon), and every weight shift
is tried while the walker only uses those within the stance width — so for short futures or a
narrow stance the table can call a state restartable that the walk then finds no whole plan
from (it stays correct in the other direction).  Fixing that is open (session 4 review).

The decisions are memoised per process and kept beside the compiled planners
(:func:`save`, :func:`load`: ``restart_table.json`` in the controllers directory, valid while
this module, :mod:`.horizon` and :mod:`.keyframes` are unchanged), so a process that reuses
the planners does not decide the same standing states again on its first walk.

The hierarchy asks before a step after which the robot may stand (the last step the action
planner's preview shows before a stand or a crossing into the next cell): its velocity plan
then prefers to leave the stance foot where every walk the action planner may command after
the stand can be walked from (:func:`restartable`, the ``settle`` of :func:`.horizon.plan`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from stride.runtime.locomotion import horizon
from stride.runtime.locomotion.keyframes import KeyframeParams

TABLE = "restart_table.json"
"""The file :func:`save` writes in a planners' directory."""

WEIGHT_SHIFTS = (0.05, 0.08, 0.11, 0.14, 0.17, 0.2)
"""|Δy2| (m) a standing keyframe may leave the CoM at beside the stance foot."""
GRID = 0.01
"""Spacing (m) of the foot-to-waypoint distances R decided (a state uses the nearest)."""


def reach_grid(p: KeyframeParams) -> np.ndarray:
    """The signed foot-to-waypoint distances R decided: −b_safety … b_safety."""
    n = int(np.floor(p.b_safety / GRID + 1e-9))
    return np.arange(-n, n + 1) * GRID


def _prune_groups(layer: horizon.Layer, group: np.ndarray, beam: int
                  ) -> tuple[horizon.Layer, np.ndarray]:
    """:func:`.horizon.prune` applied to every group of states on its own (one group per
    starting state): near-identical states merged, then per group the ``beam`` cheapest
    and the cheapest of every first-step velocity."""
    kv = np.maximum(np.round(layer.v / horizon.MERGE[0]).astype(np.int64), 0)
    k1 = np.clip(np.round(layer.y1 / horizon.MERGE[1]).astype(np.int64) + 2048, 0, 4095)
    k2 = np.clip(np.round(layer.y2 / horizon.MERGE[2]).astype(np.int64) + 2048, 0, 4095)
    bits_root = max(int(layer.root.max()), 1).bit_length()
    bits_v = max(int(kv.max()), 1).bit_length()
    assert max(int(group.max()), 1).bit_length() + bits_root + bits_v + 24 < 63
    by_root = (group << bits_root) | layer.root                        # (group, first v)
    key = (((by_root << bits_v) | kv) << 24) | (k1 << 12) | k2         # … and merge cell
    order = np.lexsort((layer.cost, key))
    k = key[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = k[1:] != k[:-1]
    idx = order[first]
    idx = idx[np.lexsort((layer.cost[idx], group[idx]))]
    g = group[idx]
    start = np.r_[0, np.nonzero(g[1:] != g[:-1])[0] + 1]
    rank = np.arange(len(idx)) - np.repeat(start, np.diff(np.r_[start, len(idx)]))
    keep = rank < beam
    rr = by_root[idx]
    head_order = np.lexsort((layer.cost[idx], rr))
    h = rr[head_order]
    head = np.ones(len(head_order), dtype=bool)
    head[1:] = h[1:] != h[:-1]
    keep[head_order[head]] = True
    chosen = np.sort(idx[keep])
    return layer.take(chosen), group[chosen]


def search(p: KeyframeParams, keyframes: Sequence[horizon.Keyframe], v: np.ndarray,
           y1: np.ndarray, y2: np.ndarray, beam: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """:func:`.horizon.plan` (same beam) from every starting apex (v, Δy1, Δy2) at once: per
    start, how many of ``keyframes`` its plan reaches and the least cost there (summed λ plus
    the terminal cost: what :meth:`.horizon.HorizonPlan.best` ranks; inf when it reaches
    none)."""
    n = len(v)
    layer = horizon.Layer(np.asarray(v, dtype=float), np.asarray(y1, dtype=float),
                          np.asarray(y2, dtype=float), np.zeros(n), np.zeros(n, dtype=np.int64))
    group = np.arange(n)
    depth = np.zeros(n, dtype=np.int64)
    best = np.full(n, np.inf)
    target = p.delta_y1_d + p.delta_y2_d
    for i, (d, dtheta) in enumerate(keyframes):
        grown = horizon.expand(p, layer, d, dtheta, first=i == 0)
        if not len(grown) or grown.parent is None:
            break
        layer, group = _prune_groups(grown, group[grown.parent], beam)
        alive = np.unique(group)
        depth[alive] = i + 1
        total = layer.cost + horizon.TERMINAL_WEIGHT * np.abs(np.abs(layer.y1 + layer.y2)
                                                              - target)
        best[alive] = np.inf
        np.minimum.at(best, group, total)
    return depth, best


def walkable_from(p: KeyframeParams, keyframes: Sequence[horizon.Keyframe], v: np.ndarray,
                  y1: np.ndarray, y2: np.ndarray, beam: int = 48) -> np.ndarray:
    """For every starting apex (v, Δy1, Δy2): does :func:`.horizon.plan` (same beam) find a
    complete plan over ``keyframes``?  All starts are searched together."""
    return np.asarray(search(p, keyframes, v, y1, y2, beam)[0] == len(keyframes), dtype=bool)


_MEMO: dict[tuple[KeyframeParams, tuple[horizon.Keyframe, ...], int], dict[int, bool]] = {}


def restarts_from(p: KeyframeParams, keyframes: tuple[horizon.Keyframe, ...], side: int,
                  ks: Sequence[int]) -> np.ndarray:
    """Can ``keyframes`` be walked from standing with the stance foot on ``side`` (+1: Δy2 >
    0, the foot right of the CoM) at the foot-to-waypoint distances R = ``reach_grid(p)[k]``
    for k in ``ks``?  True when some weight shift has a complete plan; memoised per process
    (the weight shifts nearest Δy2,d are tried first, a grid point is decided by its first
    success)."""
    memo = _MEMO.setdefault((p, keyframes, side), {})
    todo = sorted({int(k) for k in ks} - set(memo))
    for m in sorted(WEIGHT_SHIFTS, key=lambda w: (abs(w - p.delta_y2_d), w)):
        if not todo:
            break
        r = reach_grid(p)[todo]
        y2 = np.full(len(todo), side * m)
        ok = walkable_from(p, keyframes, np.full(len(todo), p.v_apex_min), r - y2, y2)
        for k, good in zip(todo, ok.tolist(), strict=True):
            if good:
                memo[k] = True
        todo = [k for k in todo if k not in memo]
    for k in todo:
        memo[k] = False
    return np.array([memo[int(k)] for k in ks], dtype=bool)


def restartable(p: KeyframeParams, futures: Sequence[tuple[horizon.Keyframe, ...]],
                y1: np.ndarray, y2: np.ndarray) -> np.ndarray:
    """Which states (Δy1, Δy2) could stand and then walk every one of ``futures`` (the
    keyframes after the stand, one sequence per walk the action planner may command)."""
    ok = np.ones(len(y1), dtype=bool)
    if not futures:
        return ok
    rs = reach_grid(p)
    idx = np.clip(np.round((y1 + y2 - rs[0]) / GRID).astype(np.int64), 0, len(rs) - 1)
    side = np.where(y2 > 0.0, 1, -1)
    for seq in futures:
        for s in (1, -1):
            here = (side == s) & ok
            if here.any():
                ok[here] = restarts_from(p, tuple(seq), s, idx[here].tolist())
    return ok


def code_digest() -> str:
    """A digest of the code the decisions come from — every module of the locomotion package
    (the decision maker's search, the Theorem 2.1.1–2.1.2 checks, the phase-space planner and
    the keyframe model it calls): a table written by other code is not loaded."""
    h = hashlib.sha256()
    for mod in sorted(Path(__file__).parent.glob("*.py")):
        h.update(mod.name.encode())
        h.update(mod.read_bytes())
    return h.hexdigest()


def _entries() -> list[dict[str, object]]:
    out = []
    for (p, kfs, side), memo in _MEMO.items():
        out.append({"params": dataclasses.asdict(p), "keyframes": [list(k) for k in kfs],
                    "side": side, "restartable": {str(k): memo[k] for k in sorted(memo)}})
    return sorted(out, key=lambda e: json.dumps(e, sort_keys=True))


def decided() -> int:
    """How many (walk, side, R) decisions this process holds."""
    return sum(len(m) for m in _MEMO.values())


def save(directory: str | Path) -> Path:
    """Write every decision this process holds (and those already in the file) to
    ``directory/restart_table.json``, sorted (same decisions, same bytes); written to a
    temporary file and renamed, so a concurrent reader sees the old or the new table."""
    path = Path(directory) / TABLE
    load(directory)
    text = json.dumps({"code": code_digest(), "entries": _entries()}, indent=1,
                      sort_keys=True) + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{TABLE}.{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
    return path


def load(directory: str | Path) -> int:
    """Add the decisions of ``directory/restart_table.json`` to this process' table; returns
    how many were read (0 when the file is missing, unreadable or written by other code: it is
    a cache, recomputed on demand)."""
    path = Path(directory) / TABLE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("code") != code_digest():
            return 0
        parsed: list[tuple[tuple[KeyframeParams, tuple[tuple[float, float], ...], int],
                           dict[int, bool]]] = []
        for e in data["entries"]:
            params: dict[str, object] = {k: tuple(v) if isinstance(v, list) else v
                                         for k, v in e["params"].items()}
            p = KeyframeParams(**params)  # type: ignore[arg-type]
            kfs = tuple((float(d), float(t)) for d, t in e["keyframes"])
            parsed.append(((p, kfs, int(e["side"])),
                           {int(k): bool(good) for k, good in e["restartable"].items()}))
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return 0
    # merged only once every entry has parsed: a half-broken table adds nothing
    read = 0
    for key, decisions in parsed:
        memo = _MEMO.setdefault(key, {})
        for k, good in decisions.items():
            memo.setdefault(k, good)
            read += 1
    return read
