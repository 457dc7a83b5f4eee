"""Which standing states a walk can restart from (thesis §3.3: sequences "based on discrete
robot states that are known to meet the above constraints").

A standing keyframe stops the robot: the apex velocity falls back to v_apex,min and the CoM
shifts, in double support, to one of ``WEIGHT_SHIFTS`` beside the stance foot — at most the
stance separation (the lateral distance between the feet), the CoM stays between them — while
the feet, and so the stance foot's distance to the waypoint line, R = Δy1 + Δy2 (Definition
2.1.3), stay where the last step put them.  Whether the keyframes the action planner commands
after the stand can then be walked (every transition passing Theorems 2.1.1–2.1.2, every foot
within b_safety of its waypoint) is the walker's own question at the stand
(:meth:`stride.runtime.hierarchy.walker.Walker.shift_weight`): is there a weight shift within
the stance separation from which :func:`.horizon.plan` (the same beam, over the same
keyframes, padded by the caller to the walker's horizon) finds a complete plan?  It is
answered here per weight shift, all starts in one vectorised search (:func:`search`), and the
answer for a stance separation is read off the shifts it allows (a test compares it with
``shift_weight``'s own choice).  Two approximations are left, both on the asking side: R is
decided on a grid ``GRID`` m apart (a state uses the nearest grid point), and a plan asking
about a state it has not walked yet takes the stance separation the lateral plan predicts
(:func:`.horizon.separation`: the waypoint line running on through the current waypoint),
which the feet the walker measures at the stand match only where the waypoints do lie on one
line (not across a correction or a diagonal's fine-grid jog).

The decisions are memoised per process and kept beside the compiled planners
(:func:`save`, :func:`load`: ``restart_table.json`` in the controllers directory, valid while
the locomotion package's code is unchanged), so a process that reuses the planners does not
decide the same standing states again; :func:`save` merges under a lock with what the file
holds, so concurrent walks do not lose each other's decisions.  The planners' build fills it
(:func:`build`, called by :func:`stride.runtime.hierarchy.controllers.planners` with every walk
the action planner may command after a stand, tagged with that controller's digest), so even
the first walk of a fresh directory finds its standing states decided; a state only a walk
reaches (a narrower stance, a walk the enumeration misses) is decided when met.

The hierarchy asks before a step after which the robot may stand (the last step the action
planner's preview shows before a stand or a crossing into the next cell) — and, with
``RunConfig.settle_stands``, at a stand whose walk may stand again within the horizon: its
velocity plan (or weight shift) then prefers to
leave the stance foot where every walk the action planner may command after the stand can be
walked from (:func:`restartable`, the ``settle`` of :func:`.horizon.plan`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from stride.runtime.locomotion import horizon
from stride.runtime.locomotion.keyframes import KeyframeParams

try:
    import fcntl
except ImportError:  # not POSIX: saves are unlocked (write a temporary file, rename)
    fcntl = None  # type: ignore[assignment]

TABLE = "restart_table.json"
"""The file :func:`save` writes in a planners' directory."""

WEIGHT_SHIFTS = (0.05, 0.08, 0.11, 0.14, 0.17, 0.2)
"""|Δy2| (m) a standing keyframe may leave the CoM at beside the stance foot (ascending; the
CoM stays between the feet, so a walk uses those up to its stance separation).  Measured, not
adopted (issue #8, session 5): with 0.02 m too (the CoM nearly over the stance foot) the
straight walk after a stand runs on a line nearer that foot — within ~0.1 m of the waypoint
line, which a right turn two steps after the next stand needs and which no straight walk from
0.05 m gets nearer than ~0.17 m — and the nine (8, 2) misses of chapter 3 seeds 0–11 go, but
seed 8 then meets a turn two steps after a stand that no line reaches (11 steps: the turn's
correction leaves the stand beyond b_safety, from where no straight walk gets back) and two
pushes at v_apex,max need eq. 3.3 to move the foot two fine cells: 15 steps beyond b_safety and
3 violations against 12 and 0.  (``RunConfig.settle_stands`` keeps the near-foot shift for
stands whose plan needs it; it is off by default, see there.)"""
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
    k1 = horizon.merge_cell(layer.y1, horizon.MERGE[1])
    k2 = horizon.merge_cell(layer.y2, horizon.MERGE[2])
    bits_root = max(int(layer.root.max()), 1).bit_length()
    bits_v = max(int(kv.max()), 1).bit_length()
    assert max(int(group.max()), 1).bit_length() + bits_root + bits_v + 24 < 63
    by_root = (group << bits_root) | layer.root                        # (group, first v)
    key = (((by_root << bits_v) | kv) << 24) | (k1 << 12) | k2         # … and merge cell
    idx = horizon.cheapest_per_key(key, layer.cost)                    # in key order
    by_cost = np.argsort(layer.cost[idx], kind="stable")
    idx = idx[by_cost[np.argsort(group[idx][by_cost], kind="stable")]]  # group, cost, key
    new = horizon.segments(group[idx])
    rank = np.arange(len(idx)) - np.flatnonzero(new)[np.cumsum(new) - 1]  # place in its group
    keep = rank < beam
    keep[horizon.cheapest_per_key(by_root[idx], layer.cost[idx])] = True
    mask = np.zeros(len(layer), dtype=bool)  # idx holds each state once: sorted by a mask
    mask[idx[keep]] = True
    chosen = np.flatnonzero(mask)
    return layer.take(chosen), group[chosen]


SettleSep = tuple[int, Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]]
"""(i, keep) as :data:`.horizon.Settle`: after keyframe ``i`` only the states (Δy1, Δy2, stance
separation) for which ``keep`` holds."""


def search(p: KeyframeParams, keyframes: Sequence[horizon.Keyframe], v: np.ndarray,
           y1: np.ndarray, y2: np.ndarray, beam: int = 48, settle: SettleSep | None = None
           ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`.horizon.plan` (same beam, same ``settle``) from every starting apex (v, Δy1,
    Δy2) at once: per start, how many of ``keyframes`` its plan reaches and the least cost
    there (summed λ plus the terminal cost: what :meth:`.horizon.HorizonPlan.best` ranks; inf
    when it reaches none)."""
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
        g = group[grown.parent]
        if settle is not None and settle[0] == i:
            keep = np.asarray(settle[1](grown.y1, grown.y2,
                                        horizon.separation(layer, grown, dtheta)), dtype=bool)
            grown, g = grown.take(keep), g[keep]
            if not len(grown):
                break
        layer, group = _prune_groups(grown, g, beam)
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


Key = tuple[KeyframeParams, tuple[horizon.Keyframe, ...], int]
_MEMO: dict[Key, dict[int, dict[int, bool]]] = {}
"""(params, keyframes, side) → grid index k → weight shift (mm) → complete plan?"""


def _mm(m: float) -> int:
    return int(round(m * 1000))


def allowed(separation: float) -> int:
    """How many of ``WEIGHT_SHIFTS`` (the smallest ones) a stance separation allows."""
    return sum(1 for m in WEIGHT_SHIFTS if m <= separation + 1e-9)


def restarts_from(p: KeyframeParams, keyframes: tuple[horizon.Keyframe, ...], side: int,
                  ks: Sequence[int] | np.ndarray,
                  separations: Sequence[float] | np.ndarray | None = None) -> np.ndarray:
    """Can ``keyframes`` be walked from standing with the stance foot on ``side`` (+1: Δy2 >
    0, the foot right of the CoM) at the foot-to-waypoint distances R = ``reach_grid(p)[k]``
    for k in ``ks``, the feet ``separations`` apart (default: every weight shift allowed)?
    True when a weight shift within the separation has a complete plan — the walker's
    question at the stand.  Memoised per process and weight shift (the shifts are searched in
    ascending order, all pending queries at once; a query is decided by its first
    success)."""
    memo = _MEMO.setdefault((p, keyframes, side), {})
    kk = np.asarray(ks, dtype=np.int64)
    counts = (np.full(len(kk), len(WEIGHT_SHIFTS), dtype=np.int64) if separations is None
              else np.searchsorted(np.asarray(WEIGHT_SHIFTS),
                                   np.asarray(separations, dtype=float) + 1e-9, side="right"))
    code = kk * (len(WEIGHT_SHIFTS) + 1) + counts
    uniq, inverse = np.unique(code, return_inverse=True)
    queries = [(int(u) // (len(WEIGHT_SHIFTS) + 1), int(u) % (len(WEIGHT_SHIFTS) + 1))
               for u in uniq.tolist()]
    answer: dict[tuple[int, int], bool] = {}
    todo: list[tuple[int, int]] = []
    for k, c in queries:
        known = memo.get(k, {})
        verdicts = [known.get(_mm(m)) for m in WEIGHT_SHIFTS[:c]]
        if any(verdicts):
            answer[(k, c)] = True
        elif all(v is False for v in verdicts):
            answer[(k, c)] = False
        else:
            todo.append((k, c))
    for m in WEIGHT_SHIFTS:
        if not todo:
            break
        here = [(k, c) for k, c in todo if m <= WEIGHT_SHIFTS[c - 1] + 1e-12]
        search_ks = sorted({k for k, _ in here if _mm(m) not in memo.get(k, {})})
        if search_ks:
            r = reach_grid(p)[search_ks]
            y2 = np.full(len(search_ks), side * m)
            ok = walkable_from(p, keyframes, np.full(len(search_ks), p.v_apex_min), r - y2, y2)
            for k, good in zip(search_ks, ok.tolist(), strict=True):
                memo.setdefault(k, {})[_mm(m)] = bool(good)
        for k, c in here:
            if memo[k][_mm(m)]:
                answer[(k, c)] = True
        todo = [q for q in todo if q not in answer]
    for q in todo:
        answer[q] = False
    decided_ = np.array([answer[q] for q in queries], dtype=bool)
    return np.asarray(decided_[inverse.reshape(-1)], dtype=bool)


def restartable(p: KeyframeParams, futures: Sequence[tuple[horizon.Keyframe, ...]],
                y1: np.ndarray, y2: np.ndarray, separation: np.ndarray | None = None
                ) -> np.ndarray:
    """Which states (Δy1, Δy2), the feet ``separation`` apart, could stand and then walk every
    one of ``futures`` (the keyframes after the stand, one sequence per walk the action
    planner may command, each as long as the walker plans over)."""
    ok = np.ones(len(y1), dtype=bool)
    if not futures:
        return ok
    rs = reach_grid(p)
    idx = np.clip(np.round((y1 + y2 - rs[0]) / GRID).astype(np.int64), 0, len(rs) - 1)
    side = np.where(y2 > 0.0, 1, -1)
    sep = (np.full(len(y1), np.inf) if separation is None
           else np.asarray(separation, dtype=float))
    for seq in futures:
        for s in (1, -1):
            here = (side == s) & ok
            if here.any():
                ok[here] = restarts_from(p, tuple(seq), s, idx[here], sep[here])
    return ok


_BUILT: set[str] = set()
"""Tags (:func:`build`) of the walk sets whose every standing state this table has decided."""


def build(p: KeyframeParams, walks: Sequence[tuple[tuple[horizon.Keyframe, ...], int]],
          tag: str) -> int:
    """Decide every foot-to-waypoint distance of :func:`reach_grid` for each (keyframes,
    stance side) of ``walks`` (every weight shift allowed: the answer for a narrower stance is
    searched when asked) and remember ``tag`` as built; returns the decisions added."""
    before = decided()
    ks = list(range(len(reach_grid(p))))
    for kfs, side in walks:
        restarts_from(p, tuple(kfs), side, ks)
    _BUILT.add(tag)
    return decided() - before


def built(tag: str) -> bool:
    """Whether :func:`build` ran for ``tag`` (in this process or a table it loaded)."""
    return tag in _BUILT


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
                    "side": side,
                    "restartable": {str(k): {str(m): memo[k][m] for m in sorted(memo[k])}
                                    for k in sorted(memo)}})
    return sorted(out, key=lambda e: json.dumps(e, sort_keys=True))


def decided() -> int:
    """How many (walk, side, R, weight shift) decisions this process holds."""
    return sum(len(v) for m in _MEMO.values() for v in m.values())


def save(directory: str | Path) -> Path:
    """Write every decision this process holds, merged with those the file holds, to
    ``directory/restart_table.json``, sorted (same decisions, same bytes).  The merge runs
    under an exclusive lock on ``.restart_table.json.lock`` (re-read, merge, write a temporary
    file, rename), so concurrent walks never lose each other's decisions and a reader sees the
    old or the new table."""
    path = Path(directory) / TABLE
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_name(f".{TABLE}.lock"), "a", encoding="utf-8") as lock:
        locked = False
        if fcntl is not None:
            try:
                fcntl.flock(lock, fcntl.LOCK_EX)
                locked = True
            except OSError:  # a file system without flock: merge and rename unlocked
                pass
        try:
            load(directory)
            text = json.dumps({"code": code_digest(), "built": sorted(_BUILT),
                               "entries": _entries()}, indent=1, sort_keys=True) + "\n"
            tmp = path.with_name(f".{TABLE}.{os.getpid()}")
            tmp.write_text(text, encoding="utf-8")
            tmp.replace(path)
        finally:
            if locked:
                fcntl.flock(lock, fcntl.LOCK_UN)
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
        parsed: list[tuple[Key, dict[int, dict[int, bool]]]] = []
        for e in data["entries"]:
            params: dict[str, object] = {k: tuple(v) if isinstance(v, list) else v
                                         for k, v in e["params"].items()}
            p = KeyframeParams(**params)  # type: ignore[arg-type]
            kfs = tuple((float(d), float(t)) for d, t in e["keyframes"])
            parsed.append(((p, kfs, int(e["side"])),
                           {int(k): {int(m): bool(good) for m, good in shifts.items()}
                            for k, shifts in e["restartable"].items()}))
        tags = {str(t) for t in data.get("built", [])}
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return 0
    _BUILT.update(tags)
    # merged only once every entry has parsed: a half-broken table adds nothing
    read = 0
    for key, decisions in parsed:
        memo = _MEMO.setdefault(key, {})
        for k, shifts in decisions.items():
            known = memo.setdefault(k, {})
            for m, good in shifts.items():
                known.setdefault(m, good)
                read += 1
    return read
