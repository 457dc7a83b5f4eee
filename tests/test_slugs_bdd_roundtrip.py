"""Round trips through SLUGS' formats give the same game: equal BDDs, section by section.

The game and its re-imported copy are encoded on one manager with the same bits (the importer
keeps names and integer domains), so every section's conjunction must be the same BDD node.
"""

from __future__ import annotations

from hypothesis import HealthCheck, assume, given, settings
from strategies.games import games
from stride.compiler.bdd import make_manager
from stride.compiler.encode import ExprEncoder, encode
from stride.compiler.ir import EnumDomain, Game, IntDomain, Section, Var, walk
from stride.compiler.slugs import (
    parse_slugsin,
    parse_structuredslugs,
    to_slugsin,
    to_structuredslugs,
)

FILTERED = [HealthCheck.too_slow, HealthCheck.filter_too_much]
"""Most drawn games are not plain (:func:`_plain`); hypothesis then sometimes judged the
filtering excessive in undeterministic runs and failed the test without a counterexample."""


def _sections_equal(a: Game, b: Game) -> None:
    mgr = make_manager("oxidd")
    sym = encode(a, mgr)
    other = ExprEncoder(b, mgr, sym.bits)
    for section in Section:
        mine = mgr.true
        for f, _ in sym.parts[section]:
            mine = mine & f
        theirs = mgr.true
        for c in b.section(section):
            theirs = theirs & other.formula(c.formula)
        if section.is_assumption and section is not Section.ENV_LIVENESS:
            rng = sym.ranges["env0" if section is Section.ENV_INIT else "env"]
        elif section in (Section.SYS_INIT, Section.SYS_SAFETY):
            rng = sym.ranges["sys0" if section is Section.SYS_INIT else "sys"]
        else:
            rng = mgr.true
        # exporters may spell the range constraints out; inside the domains both agree
        rng = rng & sym.valid & sym.prime(sym.valid)
        assert (mine & rng) == (theirs & rng), section


def _plain(game: Game) -> bool:
    """No enumerations (exported as integers), names SLUGS takes as they are, and nothing
    SLUGS' sections cannot say: outputs in ENV_INIT, next outputs in ENV_LIVENESS."""
    sys_names = {v.name for v in game.sys_vars}
    env_live_ok = all(
        not (n.primed and n.name in sys_names)
        for c in game.env_liveness for n in walk(c.formula) if isinstance(n, Var)
    ) and all(
        n.name not in sys_names
        for c in game.env_init for n in walk(c.formula) if isinstance(n, Var)
    )
    return env_live_ok and all(
        not isinstance(v.domain, EnumDomain) and v.name.isidentifier() and v.domain.size() > 1
        and not (isinstance(v.domain, IntDomain) and v.domain.lo < 0)  # SLUGS shifts these
        for v in game.variables
    )


@settings(max_examples=40, suppress_health_check=FILTERED)
@given(game=games(max_bits=8))
def test_structuredslugs_round_trip_has_equal_bdds(game: Game) -> None:
    assume(_plain(game))
    again = parse_structuredslugs(to_structuredslugs(game), "roundtrip.structuredslugs")
    assert [(v.name, v.domain, v.owner) for v in again.variables] == [
        (v.name, v.domain, v.owner) for v in game.variables]
    _sections_equal(game, again)


@settings(max_examples=40, suppress_health_check=FILTERED)
@given(game=games(max_bits=8))
def test_slugsin_round_trip_has_equal_bdds(game: Game) -> None:
    assume(_plain(game))
    again = parse_slugsin(to_slugsin(game), "roundtrip.slugsin")
    assert {v.name for v in again.variables} == {v.name for v in game.variables}
    _sections_equal(game, again)


def test_export_refuses_what_slugs_cannot_say() -> None:
    import pytest
    from stride.compiler.ir import BoolDomain, Conjunct, Variable
    from stride.dsl.diagnostics import Span, StrideError

    span = Span("g.game", 4, 1, 4, 5)
    game = Game("g", (Variable("e", BoolDomain(), "env"), Variable("s", BoolDomain(), "sys")),
                env_init=(Conjunct(Var("s"), span, "reads an output"),),
                env_liveness=(Conjunct(Var("s", True), Span("g.game", 6, 1, 6, 2), "next out"),))
    for writer in (to_structuredslugs, to_slugsin):
        with pytest.raises(StrideError) as err:
            writer(game)
        messages = [(d.span.line if d.span else 0, d.message) for d in err.value.diagnostics]
        assert messages[0][0] == 4 and "ENV_INIT may only mention inputs ('s')" in messages[0][1]
        assert messages[1][0] == 6 and "next value of an output ('s'')" in messages[1][1]
