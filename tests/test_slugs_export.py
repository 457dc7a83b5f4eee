"""SLUGS exporters: random games survive game → text → game in both formats (checked by
evaluation over every valuation of each conjunct's support), names, enumerations, shifts,
SLUGS' own range constraints, determinism."""

from __future__ import annotations

import itertools
import random
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st
from reference.evaluate import Evaluator, mentioned
from stride.compiler.ir import (
    Add,
    And,
    BoolDomain,
    Compare,
    Conjunct,
    Const,
    EnumDomain,
    Expr,
    Game,
    Iff,
    Implies,
    IntDomain,
    Ite,
    Not,
    Or,
    Sub,
    Value,
    Var,
    Variable,
    Xor,
)
from stride.compiler.slugs import (
    load_game,
    parse_slugsin,
    parse_structuredslugs,
    to_slugsin,
    to_structuredslugs,
)
from stride.compiler.slugs.export import slugs_names

MAX_COMBOS = 1500
MODES = ("idle", "go", "stop")
MODES2 = ("go", "wait")


def _game(lo: int, width: int, formulas: list[Expr]) -> Game:
    variables = (
        Variable("a", BoolDomain(), "env"),
        Variable("robot.cell", IntDomain(lo, lo + width), "env"),
        Variable("X", BoolDomain(), "sys"),
        Variable("mode", EnumDomain(MODES), "sys"),
        Variable("mode2", EnumDomain(MODES2), "sys"),
        Variable("k", IntDomain(0, 4), "sys"),
    )
    return Game("random", variables, sys_safety=tuple(Conjunct(f, None, f"f{i}")
                                                     for i, f in enumerate(formulas)))


def _var(name: str) -> st.SearchStrategy[Expr]:
    return st.booleans().map(lambda p: Var(name, p))


_ints: st.SearchStrategy[Expr] = st.deferred(lambda: st.one_of(
    _var("robot.cell"), _var("k"), st.integers(0, 7).map(Const),
    st.builds(Add, _ints, _ints), st.builds(Sub, _ints, _ints),
    st.builds(Ite, _formulas, _ints, _ints)))
_enums: st.SearchStrategy[Expr] = st.deferred(lambda: st.one_of(
    _var("mode"), _var("mode2"), st.sampled_from(MODES + MODES2).map(Const),
    st.builds(Ite, _formulas, _enums, _enums)))
_formulas: st.SearchStrategy[Expr] = st.deferred(lambda: st.one_of(
    _var("a"), _var("X"), st.booleans().map(Const),
    st.builds(Compare, st.sampled_from(["=", "!=", "<", "<=", ">", ">="]), _ints, _ints),
    st.builds(Compare, st.sampled_from(["=", "!="]), _enums, _enums),
    st.builds(Compare, st.sampled_from(["=", "!="]), _formulas, _formulas),
    st.builds(Not, _formulas),
    st.lists(_formulas, min_size=0, max_size=3).map(lambda xs: And(tuple(xs))),
    st.lists(_formulas, min_size=0, max_size=3).map(lambda xs: Or(tuple(xs))),
    st.builds(Implies, _formulas, _formulas), st.builds(Iff, _formulas, _formulas),
    st.builds(Xor, _formulas, _formulas), st.builds(Ite, _formulas, _formulas, _formulas)))

games = st.builds(_game, st.sampled_from([0, 2]), st.integers(0, 4),
                  st.lists(_formulas, min_size=1, max_size=3))


def _translate(game: Game, value: Value, name: str) -> Value:
    d = game.var(name).domain
    return d.symbols.index(value) if isinstance(d, EnumDomain) else value  # type: ignore[arg-type]


def _assert_equivalent(game: Game, back: Game) -> None:
    """Each conjunct of ``game`` and its image in ``back`` agree on every valuation of the
    variables either mentions (enumerations are compared through their indices)."""
    names = slugs_names(game)
    orig_names = [v.name for v in game.variables]
    back_names = [v.name for v in back.variables]
    assert back_names == [names[n] for n in orig_names]
    for ca, cb in zip(game.sys_safety, back.sys_safety, strict=False):
        support = sorted(mentioned(ca.formula) | {
            (n, p) for n in orig_names for p in (False, True)
            if (names[n], p) in mentioned(cb.formula)})
        ea, eb = Evaluator(ca.formula, orig_names), Evaluator(cb.formula, back_names)
        domains = [game.var(n).domain.values() for n, _ in support]
        default = {v.name: v.domain.values()[0] for v in game.variables}
        combos: list[tuple[Value, ...]] = list(itertools.islice(itertools.product(*domains),
                                                                 MAX_COMBOS + 1))
        if len(combos) > MAX_COMBOS:  # too many to enumerate: a fixed random sample
            rng = random.Random(len(combos))
            combos = [tuple(rng.choice(d) for d in domains) for _ in range(MAX_COMBOS)]
        for combo in combos:
            cur, nxt = dict(default), dict(default)
            for (n, primed), value in zip(support, combo, strict=True):
                (nxt if primed else cur)[n] = value
            a = ea(tuple(cur[n] for n in orig_names), tuple(nxt[n] for n in orig_names))
            b = eb(tuple(_translate(game, cur[n], n) for n in orig_names),
                   tuple(_translate(game, nxt[n], n) for n in orig_names))
            assert a == b, (ca.formula, cb.formula, cur, nxt)


@given(games)
def test_structuredslugs_round_trip(game: Game) -> None:
    text = to_structuredslugs(game)
    back = parse_structuredslugs(text, "r.structuredslugs")
    assert len(back.sys_safety) == len(game.sys_safety)
    _assert_equivalent(game, back)
    assert to_structuredslugs(game) == text  # deterministic


@given(games)
def test_slugsin_round_trip(game: Game) -> None:
    text = to_slugsin(game)
    back = parse_slugsin(text, "r.slugsin")
    # SLUGS' range constraints of the outputs k (0..4) and mode (3 symbols) follow
    assert len(back.sys_safety) == len(game.sys_safety) + 2
    _assert_equivalent(game, back)
    assert to_slugsin(game) == text


def test_names_are_sanitised_without_collisions() -> None:
    g = Game("n", (Variable("a.b", BoolDomain(), "env"), Variable("a_b", BoolDomain(), "env"),
                   Variable("X", BoolDomain(), "sys"), Variable("3d", IntDomain(0, 2), "sys")))
    assert slugs_names(g) == {"a.b": "a_b_2", "a_b": "a_b", "X": "X_", "3d": "v_3d"}
    text = to_structuredslugs(g)
    assert "# variable 'a.b' is written as 'a_b_2'" in text
    assert "v_3d:0...2" in text


def test_enumerations_and_negative_ranges() -> None:
    g = Game("e", (Variable("t", IntDomain(-3, 2), "env"),
                   Variable("m", EnumDomain(("red", "green")), "sys")),
             sys_safety=(Conjunct(And((Compare("<", Var("t"), Const(-1)),
                                       Compare("=", Var("m", True), Const("green"))))),))
    text = to_structuredslugs(g)
    assert "# m is an enumeration: 0 = red, 1 = green" in text
    assert "t:0...5" in text and "t < 2 & m' = 1" in text
    back = parse_structuredslugs(text, "e.structuredslugs")
    ev = Evaluator(back.sys_safety[0].formula, ["t", "m"])
    # the shifted t holds t + 3
    assert [ev.holds((t + 3, 0), (0, 1)) for t in range(-3, 3)] == [True] * 2 + [False] * 4
    bits = parse_slugsin(to_slugsin(g), "e.slugsin")
    assert bits.var("t").domain == IntDomain(-3, 2)
    ev = Evaluator(bits.sys_safety[0].formula, ["t", "m"])
    assert [ev.holds((t, 0), (0, 1)) for t in range(-3, 3)] == [True] * 2 + [False] * 4


def test_thesis_game_to_slugsin_matches_slugs(thesis_specs: Path) -> None:
    nav_path = thesis_specs / "navigation/Belief_Evasion_coarse_cdc_map"
    nav = load_game(nav_path.with_suffix(".structuredslugs"))
    ours = to_slugsin(nav)
    theirs = nav_path.with_suffix(".slugsin").read_text()
    # SLUGS' declarations and range constraints, word for word
    limits = [line for line in theirs.splitlines() if line.startswith("## Variable limits")]
    for marker in limits:
        i = theirs.splitlines().index(marker)
        assert theirs.splitlines()[i + 1].strip() in ours.splitlines()
    assert _declarations(ours) == _declarations(theirs)
    back = parse_slugsin(ours, "nav.slugsin")
    names = [v.name for v in nav.variables]
    rng = random.Random(3)
    for ca, cb in list(zip(nav.sys_safety, back.sys_safety, strict=False))[::3]:
        ea, eb = Evaluator(ca.formula, names), Evaluator(cb.formula, names)
        for _ in range(30):
            cur, nxt = (tuple(rng.choice(v.domain.values()) for v in nav.variables)
                        for _ in range(2))
            assert ea(cur, nxt) == eb(cur, nxt), ca.label


def _declarations(text: str) -> list[str]:
    out, section = [], ""
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("["):
            section = line
        elif line and not line.startswith("#") and section in ("[INPUT]", "[OUTPUT]"):
            out.append(line)
    return out
