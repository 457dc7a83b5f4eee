"""Which games get the large BDD settings (:func:`stride.compiler.pipeline.large_game`), and
that the settings change speed only: the same verdict, winning region and machine."""

from __future__ import annotations

from pathlib import Path

import pytest
from stride.compiler import pipeline
from stride.compiler.bdd.oxidd_backend import OxiddManager
from stride.compiler.emit import Provenance
from stride.compiler.emit.build import compile_result
from stride.compiler.ir import Section

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_large_by_conjuncts_or_state_bits() -> None:
    nav = pipeline.load(EXAMPLES / "cdc_pickup.stride")
    assert pipeline.state_bits(nav) < pipeline.LARGE_GAME_STATE_BITS
    assert (len(nav.section(Section.ENV_SAFETY)) + len(nav.section(Section.SYS_SAFETY))
            < pipeline.EARLY_SIFT_CONJUNCTS)
    assert not pipeline.large_game(nav)
    belief = pipeline.load(EXAMPLES / "belief_cdc.stride")
    assert pipeline.large_game(belief)  # hundreds of per-cell rules
    mgr = pipeline.game_manager(belief, "oxidd", None)
    assert isinstance(mgr, OxiddManager)
    # ⌈log2 |domain|⌉ per variable, at least one bit
    bits = {v.name: max(1, (v.domain.size() - 1).bit_length()) for v in nav.variables}
    assert pipeline.state_bits(nav) == sum(bits.values())


def test_large_by_state_bits_alone(tmp_path: Path) -> None:
    """A game with few conjuncts but a 32-bit state gets the large settings."""
    spec = tmp_path / "wide.structuredslugs"
    spec.write_text("[INPUT]\n" + "".join(f"e{k}\n" for k in range(16)) + "[OUTPUT]\n"
                    + "".join(f"s{k}\n" for k in range(16)) + "[SYS_TRANS]\ns0' <-> e0'\n")
    game = pipeline.load(spec)
    assert pipeline.state_bits(game) == 32 and len(game.section(Section.SYS_SAFETY)) == 1
    assert pipeline.large_game(game)
    floor = pipeline.game_manager(game, "oxidd", None)._gc_floor  # type: ignore[attr-defined]
    assert floor == pipeline.LARGE_GAME_GC_NODES
    spec.write_text(spec.read_text().replace("e15\n", ""))
    assert not pipeline.large_game(pipeline.load(spec))


def test_large_settings_change_nothing_but_speed(monkeypatch: pytest.MonkeyPatch) -> None:
    game = pipeline.load(EXAMPLES / "fig38_belief.stride")
    outs = []
    for large in (False, True):
        monkeypatch.setattr(pipeline, "large_game", lambda g, large=large: large)
        res = pipeline.check(game, ordering="declaration")
        floor = res.solution.sym.mgr._gc_floor  # type: ignore[attr-defined]
        assert (floor == pipeline.LARGE_GAME_GC_NODES) == large
        comp = compile_result(res, "g", Provenance(source="fig38_belief.stride"))
        outs.append(comp.files)
    assert outs[0] and outs[0] == outs[1]
