"""The CDC mission and its hand-written SLUGS counterpart have the same winning region.

Both games are encoded with the same BDD variable order (bit by bit, through the name mapping
cassie.x ↔ cassie_x …; enumeration codes equal the SLUGS integers), solved, and the SLUGS
winning region is carried over to the mission's manager by Shannon expansion, so the two
regions are compared as BDDs over the same variables.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from stride.compiler.bdd import make_manager
from stride.compiler.bdd.protocol import Function, Manager
from stride.compiler.encode import encode
from stride.compiler.order import variable_order
from stride.compiler.pipeline import load
from stride.compiler.solve import solve

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def transfer(f: Function, src: Manager, dst: Manager, levels: list[int]) -> Function:
    """The function ``f`` of ``src`` rebuilt in ``dst`` (same variable indices)."""
    memo: dict[tuple[Function, int], Function] = {}

    def go(g: Function, i: int) -> Function:
        if g == src.true:
            return dst.true
        if g == src.false:
            return dst.false
        key = (g, i)
        if key in memo:
            return memo[key]
        v = levels[i]
        hi, lo = src.restrict(g, {v: True}), src.restrict(g, {v: False})
        out = go(lo, i + 1) if hi == lo else dst.ite(dst.var(v), go(hi, i + 1), go(lo, i + 1))
        memo[key] = out
        return out

    return go(f, 0)


@pytest.mark.slow
def test_cdc_mission_and_structuredslugs_have_equal_winning_regions() -> None:
    mission = load(EXAMPLES / "cdc_pickup.stride")
    slugs = load(EXAMPLES / "cdc_pickup.structuredslugs")
    to_slugs = {v.name: v.name.replace(".", "_").replace("visit0", "visit")
                for v in mission.variables}
    assert sorted(to_slugs.values()) == sorted(v.name for v in slugs.variables)
    for v in mission.variables:
        assert slugs.var(to_slugs[v.name]).owner == v.owner
        assert slugs.var(to_slugs[v.name]).domain.size() == v.domain.size()
    levels_m: list[str] = []
    for name, k in variable_order(mission, "interleave"):
        levels_m += [f"{name}.{k}", f"{name}'.{k}"]
    levels_s = [to_slugs[b.rsplit(".", 1)[0].rstrip("'")] + ("'" if "'" in b else "") + "."
                + b.rsplit(".", 1)[1] for b in levels_m]
    mgr_m, mgr_s = make_manager("oxidd"), make_manager("oxidd")
    sym_m = encode(mission, mgr_m, levels=levels_m)
    sym_s = encode(slugs, mgr_s, levels=levels_s)
    w_m = solve(sym_m, strategy=False)
    w_s = solve(sym_s, strategy=False)
    assert w_m.realizable and w_s.realizable
    order = mgr_s.level_order()
    carried = transfer(w_s.winning, mgr_s, mgr_m, order)
    cur = list(sym_m.cur_vars)
    assert mgr_m.sat_count(w_m.winning & sym_m.valid, cur) > 0
    assert (w_m.winning & sym_m.valid) == (carried & sym_m.valid)
