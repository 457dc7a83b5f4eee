"""The horizon search's layer expansion (stride.runtime.locomotion.horizon.expand) is the
textbook composition — Theorems 2.1.1–2.1.2 and v_switch on the grid (safety.transition_safe),
then rotate_apex, plan_sagittal and plan_lateral on the safe transitions — computed with less
work (the screen's switch reused, each exponential once, only the kept fields formed).  Every
walk depends on its choices, so it must agree bit for bit, not approximately: checked here on
random layers, straight and turning keyframes, first and later steps."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from stride.runtime.locomotion import horizon
from stride.runtime.locomotion.keyframes import TABLE_3_2
from stride.runtime.locomotion.lateral import next_apex, plan_lateral, rotate_apex
from stride.runtime.locomotion.pipm import plan_sagittal
from stride.runtime.locomotion.safety import screen, transition_safe

P = TABLE_3_2
CAPPED = dataclasses.replace(TABLE_3_2, v_switch_max=0.9)
"""With v_switch ≤ v_max (Table 3.2 has none): the screen's switch is reused."""


def _take(plan: object, keep: np.ndarray) -> object:
    changes = {f.name: np.asarray(getattr(plan, f.name))[keep]
               for f in dataclasses.fields(plan)  # type: ignore[arg-type]
               if np.ndim(getattr(plan, f.name)) > 0}
    return dataclasses.replace(plan, **changes)  # type: ignore[type-var]


def reference_expand(p: object, layer: horizon.Layer, d: float, dtheta: float,
                     first: bool) -> horizon.Layer:
    """The expansion as the textbook functions compose it (the code before issue #8's
    session 5 speed-up)."""
    w = p.omega  # type: ignore[attr-defined]
    vs = p.velocity_samples()  # type: ignore[attr-defined]
    if not first:
        vs = vs[::horizon.LOOKAHEAD_STRIDE]
    safe = np.asarray(transition_safe(layer.v[:, None], vs[None, :], d, dtheta,
                                      layer.y2[:, None], w,
                                      p.v_switch_max))  # type: ignore[attr-defined]
    rows, cols = np.nonzero(safe)
    z = np.zeros(0)
    empty = horizon.Layer(z, z, z, z, np.zeros(0, dtype=np.int64))
    if not len(rows):
        return empty
    rot = rotate_apex(layer.v[rows], layer.y1[rows], layer.y2[rows], dtheta)
    sag = plan_sagittal(d, np.asarray(rot.v_x, dtype=float), vs[cols], w,
                        np.asarray(rot.delta_x, dtype=float))
    t1, t2 = np.asarray(sag.t_fhws), np.asarray(sag.t_shws)
    fine = np.isfinite(t1) & np.isfinite(t2) & (t2 > 0.0)
    if not fine.any():
        return empty
    rows, cols = rows[fine], cols[fine]
    lat = plan_lateral(_take(sag, fine), _take(rot, fine))  # type: ignore[arg-type]
    y1 = np.asarray(lat.delta_y1_n, dtype=float)
    y2 = np.asarray(lat.delta_y2_n, dtype=float)
    keep = np.abs(y1 + y2) <= p.b_safety  # type: ignore[attr-defined]
    rows, cols, y1, y2 = rows[keep], cols[keep], y1[keep], y2[keep]
    lam = horizon.step_cost(p, dtheta, layer.y1[rows], layer.y2[rows], y1,  # type: ignore[arg-type]
                            y2)
    root = cols.astype(np.int64) if first else layer.root[rows]
    return horizon.Layer(vs[cols], y1, y2, layer.cost[rows] + lam, root, rows.astype(np.int64))


def _layer(rng: np.random.Generator, n: int) -> horizon.Layer:
    vs = P.velocity_samples()
    v = np.where(rng.random(n) < 0.7, rng.choice(vs, n),
                 rng.uniform(P.v_apex_min, P.v_apex_max, n))
    side = rng.choice([-1.0, 1.0], n)
    y2 = side * rng.uniform(0.03, 0.22, n)
    y1 = rng.uniform(-0.3, 0.3, n)
    return horizon.Layer(v, y1, y2, rng.uniform(0.0, 2.0, n), rng.integers(0, len(vs), n))


def _same(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    assert a is not None and b is not None
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("dtheta", [0.0, math.radians(22.5), -math.radians(22.5),
                                    math.radians(11.25)])
@pytest.mark.parametrize("d", [0.2, 0.31, 0.38])
@pytest.mark.parametrize("first", [True, False])
@pytest.mark.parametrize("p", [P, CAPPED], ids=["table_3_2", "v_switch_max"])
def test_expand_is_the_textbook_composition_bit_for_bit(dtheta: float, d: float,
                                                        first: bool, p: object) -> None:
    rng = np.random.default_rng(int(1000 * d) + int(100 * dtheta) + first)
    kept = 0
    for n in (1, 7, 60):
        layer = _layer(rng, n)
        got = horizon.expand(p, layer, d, dtheta, first)  # type: ignore[arg-type]
        want = reference_expand(p, layer, d, dtheta, first)
        assert len(got) == len(want)
        if len(want):
            for f in ("v", "y1", "y2", "cost", "root", "parent"):
                assert _same(getattr(got, f), getattr(want, f)), f
        kept += len(want)
    assert kept > 0  # the comparison saw expanded states


@pytest.mark.parametrize("dtheta", [0.0, math.radians(22.5), -math.radians(22.5)])
def test_screen_is_transition_safe(dtheta: float) -> None:
    rng = np.random.default_rng(3)
    layer = _layer(rng, 80)
    vs = P.velocity_samples()
    mixed = 0
    for d in (0.05, 0.1, 0.31, 0.5):
        safe, x_sw, v_sw = screen(layer.v[:, None], vs[None, :], d, dtheta, layer.y2[:, None],
                                  P.omega, 0.9)
        want = np.asarray(transition_safe(layer.v[:, None], vs[None, :], d, dtheta,
                                          layer.y2[:, None], P.omega, 0.9))
        assert safe.shape == want.shape and (safe == want).all()
        mixed += 0 < int(want.sum()) < want.size
        assert x_sw is not None and v_sw is not None and x_sw.shape == want.shape
    assert mixed  # some grid had both safe and unsafe transitions
    safe, x_sw, _ = screen(layer.v[:, None], vs[None, :], 0.31, dtheta, layer.y2[:, None],
                           P.omega, None)
    assert x_sw is None and (safe == np.asarray(transition_safe(
        layer.v[:, None], vs[None, :], 0.31, dtheta, layer.y2[:, None], P.omega))).all()


def test_next_apex_is_plan_lateral() -> None:
    rng = np.random.default_rng(5)
    layer = _layer(rng, 200)
    for dtheta in (0.0, math.radians(22.5)):
        rot = rotate_apex(layer.v, layer.y1, layer.y2, dtheta)
        sag = plan_sagittal(0.31, np.asarray(rot.v_x), layer.v[::-1].copy(), P.omega,
                            np.asarray(rot.delta_x))
        fine = np.isfinite(np.asarray(sag.t_fhws)) & (np.asarray(sag.t_shws) > 0.0)
        assert fine.sum() > 50
        lat = plan_lateral(_take(sag, fine), _take(rot, fine))  # type: ignore[arg-type]
        r = _take(rot, fine)
        y1, y2 = next_apex(np.asarray(sag.t_fhws)[fine], np.asarray(sag.t_shws)[fine],
                           r.delta_y, r.v_y, r.y_waypoint, P.omega)  # type: ignore[attr-defined]
        assert _same(y1, np.asarray(lat.delta_y1_n)) and _same(y2, np.asarray(lat.delta_y2_n))


def reference_prune(layer: horizon.Layer, beam: int) -> horizon.Layer:
    """:func:`.horizon.prune` as first written: a two-key sort, np.unique and np.union1d."""
    kv = np.round(layer.v / horizon.MERGE[0]).astype(np.int64)
    k1 = np.clip(np.round(layer.y1 / horizon.MERGE[1]).astype(np.int64) + 2048, 0, 4095)
    k2 = np.clip(np.round(layer.y2 / horizon.MERGE[2]).astype(np.int64) + 2048, 0, 4095)
    key = ((kv * 4096 + k1) * 4096 + k2) * 1024 + layer.root
    order = np.lexsort((np.arange(len(key)), layer.cost, key))
    k = key[order]
    idx = order[np.r_[True, k[1:] != k[:-1]]]
    idx = idx[np.argsort(layer.cost[idx], kind="stable")]
    _, per_root = np.unique(layer.root[idx], return_index=True)
    return layer.take(np.union1d(idx[:beam], idx[per_root]))


@pytest.mark.parametrize("beam", [1, 5, 48])
def test_prune_keeps_what_the_two_key_sort_keeps(beam: int) -> None:
    rng = np.random.default_rng(beam)
    for n in (1, 2, 30, 400):
        layer = _layer(rng, n)
        # ties: repeated states and equal costs, as the discrete velocity grid makes them
        dup = rng.integers(0, n, n // 3)
        v, y1, y2 = layer.v.copy(), layer.y1.copy(), layer.y2.copy()
        v[dup], y1[dup], y2[dup] = v[0], y1[0], y2[0]
        cost = np.round(layer.cost, 1)
        root = rng.integers(0, 6, n)
        lay = horizon.Layer(v, y1, y2, cost, root, np.arange(n, dtype=np.int64))
        got, want = horizon.prune(lay, beam), reference_prune(lay, beam)
        assert got.parent is not None and want.parent is not None
        assert got.parent.tolist() == want.parent.tolist()
        assert len(want) < n or n < 3


def reference_prune_groups(layer: horizon.Layer, group: np.ndarray, beam: int) -> np.ndarray:
    """restart's per-group prune as first written (np.r_, np.repeat, np.sort): the kept
    indices."""
    kv = np.maximum(np.round(layer.v / horizon.MERGE[0]).astype(np.int64), 0)
    k1 = np.clip(np.round(layer.y1 / horizon.MERGE[1]).astype(np.int64) + 2048, 0, 4095)
    k2 = np.clip(np.round(layer.y2 / horizon.MERGE[2]).astype(np.int64) + 2048, 0, 4095)
    bits_root = max(int(layer.root.max()), 1).bit_length()
    bits_v = max(int(kv.max()), 1).bit_length()
    by_root = (group << bits_root) | layer.root
    key = (((by_root << bits_v) | kv) << 24) | (k1 << 12) | k2
    order = np.lexsort((np.arange(len(key)), layer.cost, key))
    k = key[order]
    idx = order[np.r_[True, k[1:] != k[:-1]]]
    by_cost = np.argsort(layer.cost[idx], kind="stable")
    idx = idx[by_cost[np.argsort(group[idx][by_cost], kind="stable")]]
    g = group[idx]
    start = np.r_[0, np.nonzero(g[1:] != g[:-1])[0] + 1]
    rank = np.arange(len(idx)) - np.repeat(start, np.diff(np.r_[start, len(idx)]))
    keep = rank < beam
    br = by_root[idx]
    o = np.lexsort((np.arange(len(br)), layer.cost[idx], br))
    keep[o[np.r_[True, br[o][1:] != br[o][:-1]]]] = True
    return np.sort(idx[keep])


@pytest.mark.parametrize("beam", [1, 4, 48])
def test_grouped_prune_keeps_what_the_reference_keeps(beam: int) -> None:
    from stride.runtime.locomotion.restart import _prune_groups

    rng = np.random.default_rng(10 + beam)
    for n in (1, 3, 50, 600):
        layer = _layer(rng, n)
        dup = rng.integers(0, n, n // 3)
        v, y1, y2 = layer.v.copy(), layer.y1.copy(), layer.y2.copy()
        v[dup], y1[dup], y2[dup] = v[0], y1[0], y2[0]
        lay = horizon.Layer(v, y1, y2, np.round(layer.cost, 1), rng.integers(0, 6, n),
                            np.arange(n, dtype=np.int64))
        group = rng.integers(0, 5, n).astype(np.int64)
        got, g = _prune_groups(lay, group, beam)
        want = reference_prune_groups(lay, group, beam)
        assert got.parent is not None and got.parent.tolist() == want.tolist()
        assert g.tolist() == group[want].tolist()
