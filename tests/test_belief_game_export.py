"""Example 3 of the belief issue: a belief game exported by ``stride export --to slugsin`` and
read back by stride's importer has the same winning region as the mission's game.

Both games are encoded with the same BDD variable order (bit by bit through the name mapping
bot.x ↔ bot_x …; the exporter writes enumerations as their integer codes), solved, and the
re-imported game's winning region is carried over to the mission's manager, so the regions are
compared as BDDs over the same variables (as tests/test_navigation_cdc.py does)."""

from __future__ import annotations

from pathlib import Path

from stride.compiler.bdd import make_manager
from stride.compiler.encode import encode
from stride.compiler.order import variable_order
from stride.compiler.pipeline import load
from stride.compiler.slugs import parse_slugsin, to_slugsin
from stride.compiler.solve import solve
from test_navigation_cdc import transfer

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_exported_belief_game_has_equal_winning_region() -> None:
    mission = load(EXAMPLES / "fig38_belief.stride")
    text = to_slugsin(mission)
    assert text == to_slugsin(load(EXAMPLES / "fig38_belief.stride"))  # deterministic
    slugs = parse_slugsin(text, "fig38_belief.slugsin")
    to_slugs = {v.name: v.name.replace(".", "_") for v in mission.variables}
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
    carried = transfer(w_s.winning, mgr_s, mgr_m, mgr_s.level_order())
    assert mgr_m.sat_count(w_m.winning & sym_m.valid, list(sym_m.cur_vars)) > 0
    assert (w_m.winning & sym_m.valid) == (carried & sym_m.valid)
