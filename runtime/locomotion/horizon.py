"""The keyframe decision maker over a horizon of keyframes (Algorithm 1 planned several steps
ahead, thesis §2.1.4 and §3.3).

Algorithm 1 picks v_apex,n for one keyframe.  Chosen greedily, step by step, it keeps the
robot at v_apex,min on straight runs (λ of the next step is smallest there), and a turn whose
step goes toward the stance foot (eq. 3.2) entered that slowly diverges laterally: no next apex
velocity keeps the foot within b_safety of the waypoint (Definition 2.1.3).  Such a turn needs
speed *before* it (the authors' planner walked "from 0.1 m/s rising 0.05 per step to 0.45–0.6,
about 0.2 when turning").  This module plans the apex velocities of the next keyframes
together: a breadth-first search over the sampled v_apex of every step, each transition
screened by the same safety criteria as Algorithm 1 (Theorems 2.1.1–2.1.2, Corollaries 1–2,
v_switch) and kept only if its lateral plan (Newton–Raphson foot placement) keeps
|Δy1,n + Δy2,n| ≤ b_safety.  Among the velocity sequences that stay safe for the whole horizon
the one of least summed λ is taken and its first velocity executed; the next step plans again
(receding horizon).  Nothing is relaxed: a horizon with no safe sequence is reported as such.

Every layer is one vectorised evaluation (states × sampled velocities); near-identical states
are merged (grid of ``MERGE`` m/s and m) and at most ``beam`` states are kept per layer — the
cheapest, plus the cheapest descendant of every first-step velocity still alive, so that no
first choice is dropped while it can still reach the end of the horizon.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from stride.runtime.locomotion.keyframes import KeyframeParams
from stride.runtime.locomotion.lateral import next_apex
from stride.runtime.locomotion.pipm import PIPMError
from stride.runtime.locomotion.safety import screen

MERGE = (0.01, 0.005, 0.005)
"""Grid (v, Δy1, Δy2) on which states of one layer count as the same."""
LOOKAHEAD_STRIDE = 3
"""Beyond the first step the velocities are sampled every this many v_inc (the first step,
the one executed, is chosen at Algorithm 1's full resolution; later steps plan again)."""

TERMINAL_WEIGHT = 10.0
"""Weight of the terminal cost: how far the last planned apex's foot-to-waypoint distance
|Δy1 + Δy2| is from the periodic |Δy1,d + Δy2,d|.  λ alone lets a plan drift sideways within
b_safety over the horizon (mixed step lengths on straight runs) until no velocity keeps
b_safety; the terminal cost prefers plans that end re-centred.  10 was the best of 0, 3, 6,
10, 15, 30 on the chapter 3 mission's three paths (steps beyond b_safety 83 → 40, violations
12 → 0); it only ranks plans that pass every check."""

Keyframe = tuple[float, float]
"""(d, Δθ) of one walking step."""


@dataclass(frozen=True)
class Layer:
    """The states reached after one more keyframe: apex velocity, Δy1, Δy2, summed λ and the
    index (into the velocity samples) of the first step's v_apex,n they descend from."""

    v: np.ndarray
    y1: np.ndarray
    y2: np.ndarray
    cost: np.ndarray
    root: np.ndarray
    parent: np.ndarray | None = None
    """Index of each state's predecessor in the layer it was expanded from."""

    def __len__(self) -> int:
        return len(self.v)

    def take(self, keep: np.ndarray) -> Layer:
        """The states ``keep`` (a mask or indices) of this layer."""
        return Layer(self.v[keep], self.y1[keep], self.y2[keep], self.cost[keep],
                     self.root[keep], None if self.parent is None else self.parent[keep])


def step_cost(p: KeyframeParams, dtheta: float, y1_c: np.ndarray, y2_c: np.ndarray,
              y1: np.ndarray, y2: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
    """Algorithm 1's λ = c1|Δy1,d − Δy1,n| + c2|Δy2,d − Δy2,n|, the desired values signed for
    the next stance side, sign = −sign(Δy1,c + Δy2,c) (Proposition 2.1.3 (ii)); with ``rows``
    the current states (Δy1,c, Δy2,c) are a layer's and ``rows`` names each step's."""
    steering = abs(dtheta) > 1e-12
    side = -np.sign(y1_c + y2_c)
    side = np.where(side == 0.0, -1.0, side)
    dy1_d = side * (p.delta_y1_d_steering if steering else p.delta_y1_d)
    dy2_d = side * p.delta_y2_d
    if rows is not None:
        dy1_d, dy2_d = dy1_d[rows], dy2_d[rows]
    c1, c2 = (p.c1_steering, p.c2_steering) if steering else (p.c1, p.c2)
    return np.asarray(c1 * np.abs(dy1_d - y1) + c2 * np.abs(dy2_d - y2))


_SAMPLES: dict[KeyframeParams, tuple[float, np.ndarray, np.ndarray]] = {}
"""Per keyframe model: ω and the sampled v_apex,n of the first and of the later steps (the
search asks for them every layer; ω is a property computed on each read)."""


def samples(p: KeyframeParams) -> tuple[float, np.ndarray, np.ndarray]:
    """(ω, every sampled velocity, every ``LOOKAHEAD_STRIDE``-th), computed once per model."""
    got = _SAMPLES.get(p)
    if got is None:
        vs = p.velocity_samples()
        got = _SAMPLES[p] = (p.omega, vs, vs[::LOOKAHEAD_STRIDE])
    return got


def expand(p: KeyframeParams, layer: Layer, d: float, dtheta: float, first: bool) -> Layer:
    """Every safe successor of every state of ``layer`` under keyframe (d, Δθ) that keeps the
    foot within b_safety of the waypoint (``first``: the executed step, all sampled
    velocities; later steps every ``LOOKAHEAD_STRIDE``-th).

    The arithmetic is that of :func:`.safety.transition_safe` on the grid (states × velocities),
    then :func:`.lateral.rotate_apex`, :func:`.pipm.plan_sagittal` and
    :func:`.lateral.plan_lateral` on the safe transitions, element by element, with what the
    screen computed (the switch of A.8) reused and only the fields the search keeps formed."""
    w, all_vs, later = samples(p)
    vs = all_vs if first else later
    safe, x_sw_grid, v_sw_grid = screen(layer.v[:, None], vs[None, :], d, dtheta,
                                        layer.y2[:, None], w, p.v_switch_max)
    rows, cols = np.nonzero(safe)
    z = np.zeros(0)
    empty = Layer(z, z, z, z, np.zeros(0, dtype=np.int64))
    if not len(rows):
        return empty
    # the rotated state (rotate_apex) and what of the sagittal plan depends on it alone:
    # computed once per state of the layer, taken for each of its safe transitions
    sin, cos = np.sin(dtheta), np.cos(dtheta)
    s_vx = np.multiply(layer.v, cos)
    s_xfc = np.negative(np.multiply(layer.y2, sin))
    x_foot_c = s_xfc[rows]
    w2 = np.square(w)
    if x_sw_grid is None or v_sw_grid is None:
        # switch_position(0, x_foot_c, v_x, d, d, v_n, ω), then orbit_velocity (A.7–A.8)
        step = np.subtract(d, s_xfc)[rows]
        if np.any(step == 0.0):
            raise PIPMError("switch_position: x_foot,n = x_foot,c, the orbits never switch "
                            "(A.8)")
        behind = np.square(np.subtract(0.0, s_xfc))
        sq_vx = np.square(s_vx)
        c = ((behind - np.square(np.subtract(d, d)))[rows]
             + (np.square(vs)[cols] - sq_vx[rows]) / w2)
        x_sw = 0.5 * (c / step + np.add(s_xfc, d)[rows])
        rad = w2 * (np.square(np.subtract(x_sw, x_foot_c)) - behind[rows]) + sq_vx[rows]
        with np.errstate(invalid="ignore"):
            v_sw = np.where(rad >= 0.0, np.sqrt(np.maximum(rad, 0.0)), np.nan)
    else:
        x_sw, v_sw = x_sw_grid[rows, cols], v_sw_grid[rows, cols]
    ok = (x_sw >= 0.0) & (x_sw <= np.asarray(d)) & np.isfinite(v_sw) & (v_sw > 0.0)
    ok = ok & (s_vx > 0.0)[rows] & (vs > 0.0)[cols]
    with np.errstate(invalid="ignore", divide="ignore"):
        v_sw_w = v_sw / w
        t1 = np.log((x_sw - x_foot_c + v_sw_w) / (-s_xfc + s_vx / w)[rows]) / w
        t2 = np.log((vs / w)[cols] / (x_sw - np.asarray(d) + v_sw_w)) / w
    fine = ok & np.isfinite(t1) & np.isfinite(t2) & (t2 > 0.0)
    if not fine.any():
        return empty
    if not fine.all():
        sub = np.flatnonzero(fine)
        rows, cols, t1, t2 = rows[sub], cols[sub], t1[sub], t2[sub]
    y1, y2 = next_apex(t1, t2, np.multiply(layer.y2, cos),
                       -np.multiply(layer.v, sin), np.multiply(layer.y1, cos), w, rows=rows)
    kept = np.abs(y1 + y2) <= p.b_safety
    if not kept.all():
        keep = np.flatnonzero(kept)
        rows, cols, y1, y2 = rows[keep], cols[keep], y1[keep], y2[keep]
    lam = step_cost(p, dtheta, layer.y1, layer.y2, y1, y2, rows=rows)
    root = cols.astype(np.int64) if first else layer.root[rows]
    return Layer(vs[cols], y1, y2, layer.cost[rows] + lam, root, rows.astype(np.int64))


def segments(sorted_values: np.ndarray) -> np.ndarray:
    """Where each run of equal entries of a sorted array starts (a boolean mask)."""
    new = np.empty(len(sorted_values), dtype=bool)
    new[:1] = True
    np.not_equal(sorted_values[1:], sorted_values[:-1], out=new[1:])
    return new


def cheapest_per_key(key: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """For every distinct ``key``, in ascending key order, the index of its cheapest entry
    (the lowest index among equally cheap ones): ``np.lexsort((cost, key))``'s first entry per
    key, with one integer sort instead of a two-key sort."""
    if not len(key):
        return np.zeros(0, dtype=np.int64)
    order = np.argsort(key, kind="stable")
    new = segments(key[order])
    starts = np.flatnonzero(new)
    seg = np.cumsum(new) - 1                          # each sorted entry's key segment
    c = cost[order]
    pos = np.flatnonzero(c == np.minimum.reduceat(c, starts)[seg])
    first = segments(seg[pos])                       # the first (lowest index) of each key
    return np.asarray(order[pos[first]])


def first_of_each(values: np.ndarray) -> np.ndarray:
    """The position of the first occurrence of every distinct entry of ``values``, in
    ascending value order (``np.unique(values, return_index=True)[1]``)."""
    order = np.argsort(values, kind="stable")
    return np.asarray(order[segments(values[order])])


def merge_cell(y: np.ndarray, size: float) -> np.ndarray:
    """The merge grid's cell of a lateral offset: round(y / size), offset into 0…4095."""
    return np.minimum(np.maximum(np.round(y / size).astype(np.int64) + 2048, 0), 4095)


def prune(layer: Layer, beam: int) -> Layer:
    """Merge near-identical states (keeping the cheaper) and keep at most ``beam`` states plus
    the cheapest state of every surviving first-step velocity."""
    if not len(layer):
        return layer
    kv = np.round(layer.v / MERGE[0]).astype(np.int64)
    k1, k2 = merge_cell(layer.y1, MERGE[1]), merge_cell(layer.y2, MERGE[2])
    key = ((kv * 4096 + k1) * 4096 + k2) * 1024 + layer.root
    idx = cheapest_per_key(key, layer.cost)
    idx = idx[np.argsort(layer.cost[idx], kind="stable")]
    chosen = np.zeros(len(layer), dtype=bool)        # the union, in index order
    chosen[idx[:beam]] = True
    chosen[idx[first_of_each(layer.root[idx])]] = True
    return layer.take(np.flatnonzero(chosen))


@dataclass(frozen=True)
class HorizonPlan:
    """The outcome of planning ``requested`` keyframes ahead: ``depth`` of them have a safe
    velocity sequence; ``first`` maps each first-step v_apex,n that reaches that depth to the
    least summed λ of its sequences."""

    requested: int
    depth: int
    first: dict[float, float]

    @property
    def complete(self) -> bool:
        return self.depth == self.requested

    def best(self) -> float | None:
        """The first-step velocity of least summed λ (the smaller velocity on ties)."""
        if not self.first:
            return None
        return min(self.first, key=lambda v: (self.first[v], v))


def separation(layer: Layer, grown: Layer, dtheta: float) -> np.ndarray:
    """The stance separation after each step of ``grown`` (expanded from ``layer`` under a
    keyframe of heading change ``dtheta``): the lateral distance, in the new frame, between the
    foot that landed and the one it leaves, |R_c cos Δθ − R_n| with R = Δy1 + Δy2 (the lateral
    plan's y_foot,n − y_foot,c; the waypoint line runs on through the current waypoint)."""
    assert grown.parent is not None
    r_c = (layer.y1 + layer.y2)[grown.parent]
    return np.asarray(np.abs(r_c * np.cos(dtheta) - (grown.y1 + grown.y2)))


Settle = tuple[int, Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]]
"""(i, keep): after keyframe ``i`` only the states (Δy1, Δy2, stance separation) for which
``keep`` holds."""


def plan(p: KeyframeParams, keyframes: Sequence[Keyframe], v_c: float, dy1_c: float,
         dy2_c: float, beam: int = 48, settle: Settle | None = None) -> HorizonPlan:
    """Plan the apex velocities of ``keyframes`` from the apex (v_apex,c, Δy1,c, Δy2,c);
    ``settle`` restricts the states after one keyframe (e.g. to those a walk can restart from
    after a stand, :mod:`.restart`)."""
    vs = samples(p)[1]
    layer = Layer(np.array([v_c]), np.array([dy1_c]), np.array([dy2_c]), np.zeros(1),
                  np.zeros(1, dtype=np.int64))
    depth = 0
    for i, (d, dtheta) in enumerate(keyframes):
        grown = expand(p, layer, d, dtheta, first=i == 0)
        if settle is not None and settle[0] == i and len(grown):
            sep = separation(layer, grown, dtheta)
            grown = grown.take(np.asarray(settle[1](grown.y1, grown.y2, sep), dtype=bool))
        nxt = prune(grown, beam)
        if not len(nxt):
            break
        layer, depth = nxt, i + 1
    last: dict[float, float] = {}
    if depth:  # the first-step velocities that reach the deepest layer, their least cost
        reach = np.abs(layer.y1 + layer.y2)
        total = layer.cost + TERMINAL_WEIGHT * np.abs(reach - (p.delta_y1_d + p.delta_y2_d))
        for r, c in zip(layer.root.tolist(), total.tolist(), strict=True):
            v = float(vs[r])
            last[v] = min(c, last.get(v, np.inf))
    return HorizonPlan(len(keyframes), depth, last)


def intersect(plans: Sequence[HorizonPlan]) -> HorizonPlan | None:
    """Plans of alternative futures (e.g. each request the navigation planner may make at the
    next crossing): the first-step velocities every complete one admits, costs summed; None
    when some future has no complete plan or no velocity serves them all."""
    if not plans or not all(pl.complete for pl in plans):
        return None
    common = set(plans[0].first)
    for pl in plans[1:]:
        common &= set(pl.first)
    if not common:
        return None
    return HorizonPlan(max(pl.requested for pl in plans), max(pl.depth for pl in plans),
                       {v: sum(pl.first[v] for pl in plans) for v in sorted(common)})
