"""SLUGS importers: the thesis files, their semantics (trace replay, structured vs. slugsin
agreement), operator precedence, golden diagnostics and robustness against mangled text."""

from __future__ import annotations

import functools
import json
import random
import re
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from reference.evaluate import Evaluator, evaluate
from stride.compiler.ir import And, BoolDomain, Compare, Const, Game, IntDomain, Section, Var, walk
from stride.compiler.slugs import load_game, parse_slugsin, parse_structuredslugs
from stride.compiler.slugs.lower import bit_runs
from stride.dsl.diagnostics import StrideError, render

THESIS_STRUCTURED = [
    "navigation/Belief_Evasion_coarse_cdc_map.structuredslugs",
    "navigation/Belief_Evasion_coarse_multi_obs.structuredslugs",
    "action/Belief_Evasion_fine_abstraction.structuredslugs",
]
NAV = "navigation/Belief_Evasion_coarse_cdc_map"


@functools.cache
def _game(path: Path) -> Game:
    return load_game(path)


def _counted_sections(text: str) -> tuple[dict[str, list[str]], dict[str, int]]:
    """Declarations and formula-line counts per section, by plain line counting."""
    decls: dict[str, list[str]] = {"INPUT": [], "OUTPUT": []}
    counts: dict[str, int] = {}
    section = ""
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("["):
            section = line[1:-1]
            continue
        if section in decls:
            decls[section].append(line)
        else:
            counts[section] = counts.get(section, 0) + 1
    return decls, counts


@pytest.mark.parametrize("rel", THESIS_STRUCTURED)
def test_thesis_structured_files_import(thesis_specs: Path, rel: str) -> None:
    path = thesis_specs / rel
    game = load_game(path)
    decls, counts = _counted_sections(path.read_text())
    for owner, section in (("env", "INPUT"), ("sys", "OUTPUT")):
        declared = [v for v in game.variables if v.owner == owner]
        assert len(declared) == len(decls[section])
        for v, text in zip(declared, decls[section], strict=True):
            name, _, rng = text.partition(":")
            assert v.name == name
            if rng:
                lo, hi = rng.split("...")
                assert v.domain == IntDomain(int(lo), int(hi))
            else:
                assert v.domain == BoolDomain()
    for section in Section:
        assert len(game.section(section)) == counts.get(section.slugs_name, 0), section
    conj = game.sys_safety[0]
    assert conj.span is not None and conj.label == f"SYS_TRANS line {conj.span.line}"


def test_thesis_domains_and_sizes(thesis_specs: Path) -> None:
    nav = _game(thesis_specs / f"{NAV}.structuredslugs")
    assert nav.var("st").domain == IntDomain(0, 92) and nav.var("s_c").owner == "env"
    assert nav.var("directionrequest").domain == IntDomain(0, 4)
    sizes = [len(nav.section(s)) for s in Section]
    assert sizes == [5, 2560, 1, 2, 198, 2]
    action = load_game(thesis_specs / "action/Belief_Evasion_fine_abstraction.structuredslugs")
    assert action.var("turn").domain == IntDomain(1, 3) and action.var("turn").owner == "sys"


def test_thesis_slugsin_rebuilds_integers(thesis_specs: Path) -> None:
    bits = _game(thesis_specs / f"{NAV}.slugsin")
    nav = _game(thesis_specs / f"{NAV}.structuredslugs")
    assert [(v.name, v.domain, v.owner) for v in bits.variables] == \
        [(v.name, v.domain, v.owner) for v in nav.variables]
    # SLUGS' compiler appended the range constraints of st, s_c, sOld and directionrequest
    assert len(bits.env_init) == len(nav.env_init) + 3
    assert len(bits.env_safety) == len(nav.env_safety) + 3
    assert len(bits.sys_safety) == len(nav.sys_safety) + 1
    # "bit k of x" is one shared node per (variable, bit, primed)
    shared = {id(n) for c in bits.env_safety for n in walk(c.formula)
              if isinstance(n, Compare) and isinstance(n.lhs, Var) and n.lhs.name == "st"}
    runs = [r for k in range(7) for r in bit_runs(0, 92, k)]
    per_copy = sum(1 if a == b or a == 0 or b == 92 else 2 for a, b in runs)
    assert len(shared) == 2 * per_copy  # current and next bits, each built once


def _load_trace(path: Path) -> list[dict[str, int]]:
    """The authors' saved run (the file was cut off after its last step's comma)."""
    text = path.read_text().rstrip().rstrip(",")
    if not text.endswith("}}"):
        text += "}}"
    saved = json.loads(text)["saved_states"]
    return [saved[k]["action_info"]["State"] for k in sorted(saved, key=int)]


def _states(game: Game, steps: list[dict[str, int]]) -> list[tuple[bool | int, ...]]:
    """SLUGS' JSON output reports an integer as its offset word ``value − lo``."""
    out = []
    for step in steps:
        row: list[bool | int] = []
        for v in game.variables:
            d = v.domain
            row.append(bool(step[v.name]) if isinstance(d, BoolDomain)
                       else step[v.name] + d.lo if isinstance(d, IntDomain) else step[v.name])
        out.append(tuple(row))
    return out


def _violations(game: Game, states: list[tuple[bool | int, ...]], itemise: bool = True
                ) -> list[str]:
    names = [v.name for v in game.variables]
    bad = [c.label for s in (Section.ENV_INIT, Section.SYS_INIT) for c in game.section(s)
           if not Evaluator(c.formula, names).holds(states[0])]
    for section in (Section.ENV_SAFETY, Section.SYS_SAFETY):
        conjuncts = game.section(section)
        # one evaluator for the whole section, so sub-formulas shared by conjuncts (the bits of
        # an imported slugsin) are evaluated once per step
        whole = Evaluator(And(tuple(c.formula for c in conjuncts)), names)
        for i in range(len(states) - 1):
            if not whole.holds(states[i], states[i + 1]):
                if not itemise:
                    return [f"{section.slugs_name} @ step {i}"]
                bad += [f"{c.label} @ step {i}" for c in conjuncts
                        if not Evaluator(c.formula, names).holds(states[i], states[i + 1])]
    return bad


@pytest.mark.parametrize("suffix", [".structuredslugs", ".slugsin"])
def test_trace_replays_through_navigation_game(thesis_specs: Path, suffix: str) -> None:
    game = _game(thesis_specs / f"{NAV}{suffix}")
    steps = _load_trace(thesis_specs / "traces/Belief_Evasion_coarse_cdc_map.json")
    states = _states(game, steps)
    assert len(states) == 10
    assert _violations(game, states) == []
    # the check can fail: teleport the robot in the last step
    k = [v.name for v in game.variables].index("s_c")
    broken = states[:-1] + [states[-1][:k] + (0,) + states[-1][k + 1:]]
    assert _violations(game, broken, itemise=False) == ["ENV_TRANS @ step 8"]


def test_trace_replays_through_action_game(thesis_specs: Path) -> None:
    game = load_game(thesis_specs / "action/Belief_Evasion_fine_abstraction.structuredslugs")
    trace = _load_trace(thesis_specs / "traces/Belief_Evasion_fine_abstraction.json")
    states = _states(game, trace)
    assert len(states) > 100
    assert _violations(game, states) == []


def test_structured_and_slugsin_agree_on_thesis_game(thesis_specs: Path) -> None:
    """Conjunct by conjunct, the structured file and SLUGS' own compilation of it agree on
    valuations biased towards the constants each conjunct mentions."""
    nav = _game(thesis_specs / f"{NAV}.structuredslugs")
    bits = _game(thesis_specs / f"{NAV}.slugsin")
    names = [v.name for v in nav.variables]
    rng = random.Random(7)
    for section in Section:
        pairs = list(zip(nav.section(section), bits.section(section), strict=False))
        if section is Section.ENV_SAFETY:
            pairs = pairs[::11]
        for a, b in pairs:
            consts: dict[str, list[int]] = {}
            for n in walk(a.formula):
                if isinstance(n, Compare) and isinstance(n.lhs, Var) and \
                        isinstance(n.rhs, Const) and isinstance(n.rhs.value, int):
                    c = n.rhs.value
                    consts.setdefault(n.lhs.name, []).extend([c - 1, c, c, c + 1])
            ea, eb = Evaluator(a.formula, names), Evaluator(b.formula, names)
            for _ in range(12):
                cur, nxt = (tuple(_pick(v.name, v.domain, consts, rng) for v in nav.variables)
                            for _ in range(2))
                assert ea(cur, nxt) == eb(cur, nxt), (a.label, b.label, cur, nxt)


def _pick(name: str, domain: object, consts: dict[str, list[int]], rng: random.Random) -> object:
    if isinstance(domain, BoolDomain):
        return rng.random() < 0.5
    assert isinstance(domain, IntDomain)
    options = [c for c in consts.get(name, []) if domain.lo <= c <= domain.hi]
    if options and rng.random() < 0.8:
        return rng.choice(options)
    return rng.randint(domain.lo, domain.hi)


# ------------------------------------------------------------------------------------------
# semantics of the structured dialect

HEAD = "[INPUT]\na\nb\nc\nx:0...5\n[OUTPUT]\ny:2...9\nd\n"


def _one(formula: str, section: str = "SYS_TRANS") -> Game:
    return parse_structuredslugs(f"{HEAD}[{section}]\n{formula}\n", "t.structuredslugs")


def _truth(formula: str, cur: dict[str, object], nxt: dict[str, object] | None = None) -> object:
    g = _one(formula)
    return evaluate(g.sys_safety[0].formula, cur, nxt or cur)  # type: ignore[arg-type]


BOOLS = {"a": True, "b": False, "c": False, "d": True, "x": 3, "y": 4}


def test_precedence_and_associativity() -> None:
    assert _truth("a | b & c", BOOLS) is True  # & binds tighter than |
    assert _truth("b -> c -> b", BOOLS) is False  # (b -> c) -> b, as SLUGS' grammar says
    assert _truth("b <-> c -> a", BOOLS) is False  # <-> is loosest: b <-> (c -> a)
    assert _truth("a ^ a | d", BOOLS) is False  # | tighter than ^
    assert _truth("!x = 3", BOOLS) is False  # ! applies to the comparison
    assert _truth("~b /\\ (a \\/ c) && [d]", BOOLS) is True


def test_exact_arithmetic() -> None:
    cur = dict(BOOLS, x=5, y=9)
    assert _truth("x' = x + 1", cur, dict(cur, x=0)) is False  # no wrap-around
    assert _truth("x + y = 14", cur) is True
    assert _truth("x + y > 13 & y - x = 4 & x - y + 10 = 6", cur) is True
    assert _truth("x' + 4 = y", cur, dict(cur, x=5)) is True
    assert _truth("X (x = 5 & a)", cur, dict(cur, x=5, a=True)) is True


def test_sections_accumulate_and_comments() -> None:
    text = (f"# spec\n{HEAD}[SYS_TRANS]\na # trailing\n\n  # indented comment\n"
            "[ENV_TRANS]\nb'\n[SYS_TRANS]\nd'\n")
    g = parse_structuredslugs(text, "t.structuredslugs")
    assert [c.label for c in g.sys_safety] == ["SYS_TRANS line 11", "SYS_TRANS line 17"]
    assert g.sys_safety[0].span is not None and g.sys_safety[0].span.column == 1
    assert [c.label for c in g.env_safety] == ["ENV_TRANS line 15"]


# ------------------------------------------------------------------------------------------
# diagnostics

GOLDEN = [
    ("foo & a", r"^t:10:1: error: unknown variable 'foo'"),
    ("a ->", r"^t:10:5: error: expected a formula after '->'"),
    ("x = 6", r"^t:10:5: error: value 6 is outside x's range 0\.\.5"),
    ("y' != 1 | a", r"^t:10:7: error: value 1 is outside y's range 2\.\.9"),
    ("(a & b", r"^t:10:7: error: expected '\)' to close the '\(' at column 1"),
    ("a & x", r"^t:10:5: error: expected a formula, found an integer expression"),
    ("a + 1 = 2", r"^t:10:1: error: expected an integer expression, found a formula"),
    ("a b", r"^t:10:3: error: unexpected 'b' after the formula"),
    ("x = 1 = 1", r"^t:10:7: error: comparisons cannot be chained"),
    ("a $ b", r"^t:10:3: error: unexpected character '\$'"),
    ("x * 2 = 4", r"^t:10:3: error: multiplication '\*' is not supported"),
    ("G a", r"^t:10:1: error: temporal operator 'G' is not allowed"),
]


@pytest.mark.parametrize(("formula", "expected"), GOLDEN)
def test_golden_diagnostics(formula: str, expected: str) -> None:
    with pytest.raises(StrideError) as info:
        parse_structuredslugs(f"{HEAD}[SYS_TRANS]\n{formula}\n", "t")
    assert re.search(expected, render(info.value.diagnostics[0])), render(info.value.diagnostics[0])


@pytest.mark.parametrize(("text", "expected"), [
    ("[INPUT]\na\n[OUTPUT]\nd\n[ENV_TRANS]\nd'\n",
     r"^t:6:1: error: ENV_TRANS cannot mention the next value of an output: 'd'' is an output"),
    ("[INPUT]\na\n[OUTPUT]\nd\n[ENV_INIT]\nd\n",
     r"^t:6:1: error: ENV_INIT may only mention inputs: 'd' is an output"),
    ("[INPUT]\na\n[SYS_INIT]\na'\n", r"^t:4:1: error: initial conditions cannot mention next"),
    ("[INPUT]\nx:5...3\n", r"^t:2:1: error: empty range 5\.\.\.3 for 'x'"),
    ("[INPUT]\na\na\n", r"^t:3:1: error: variable 'a' is declared twice"),
    ("[INPUT]\nx:1..3\n", r"^t:2:1: error: malformed declaration 'x:1\.\.3'"),
    ("a\n", r"^t:1:1: error: a line outside any section"),
    ("[SYS_GOALS]\n", r"^t:1:1: error: unknown section '\[SYS_GOALS\]'"),
])
def test_golden_file_diagnostics(text: str, expected: str) -> None:
    with pytest.raises(StrideError) as info:
        parse_structuredslugs(text, "t")
    assert re.search(expected, render(info.value.diagnostics[0])), render(info.value.diagnostics[0])


def test_several_errors_per_run_in_order() -> None:
    with pytest.raises(StrideError) as info:
        parse_structuredslugs(f"{HEAD}[SYS_TRANS]\nfoo\na\nx = 9\nb ->\n", "t")
    where = [(d.span.line, d.span.column) for d in info.value.diagnostics if d.span]
    assert where == [(10, 1), (12, 5), (13, 5)]


@pytest.mark.parametrize(("line", "expected"), [
    ("& a", r"^t:6:4: error: premature end of line: expected an operand after 'a'"),
    ("| a b c", r"^t:6:7: error: stray token 'c' after the formula"),
    ("& a foo", r"^t:6:5: error: unknown variable 'foo'"),
    ("$ 2 a ? 1", r"^t:6:9: error: '\? 1' recalls element 1 of a buffer that has only 1"),
    ("? 0", r"^t:6:1: error: '\?' recalls a buffer element outside any '\$' buffer"),
    ("$ x a", r"^t:6:3: error: '\$' must be followed by the number of buffer elements"),
])
def test_golden_slugsin_diagnostics(line: str, expected: str) -> None:
    text = f"[INPUT]\na\nb\n[OUTPUT]\nd\n{line}\n".replace("\nd\n", "\nd\n[SYS_TRANS]\n", 1)
    text = "\n".join(text.splitlines()[:4] + ["[SYS_TRANS]", line]) + "\n"
    with pytest.raises(StrideError) as info:
        parse_slugsin(text, "t")
    assert re.search(expected, render(info.value.diagnostics[0])), render(info.value.diagnostics[0])


def test_slugsin_bad_integer_bits() -> None:
    with pytest.raises(StrideError, match=r"integer 'x' with range 0\.\.5 needs bits 0\.\.2"):
        parse_slugsin("[INPUT]\nx@0.0.5\nx@1\n[ENV_INIT]\nx@1\n", "t")


def test_slugsin_sharing_is_kept() -> None:
    g = parse_slugsin("[INPUT]\na\nb\n[SYS_TRANS]\n$ 3 & a b | ? 0 a & ? 1 ? 0\n", "t")
    f = g.sys_safety[0].formula
    assert sum(1 for _ in walk(f)) == 5  # a, b, the shared '& a b', the '|', the root
    assert evaluate(f, {"a": True, "b": True}) is True
    assert evaluate(f, {"a": True, "b": False}) is False


def test_load_game_errors(tmp_path: Path) -> None:
    with pytest.raises(StrideError, match=r"cannot read .*missing\.slugsin"):
        load_game(tmp_path / "missing.slugsin")
    (tmp_path / "spec.txt").write_text("[INPUT]\n")
    with pytest.raises(StrideError, match="not a SLUGS file"):
        load_game(tmp_path / "spec.txt")
    (tmp_path / "bin.slugsin").write_bytes(b"\xff\xfe")
    with pytest.raises(StrideError, match="not UTF-8"):
        load_game(tmp_path / "bin.slugsin")


# ------------------------------------------------------------------------------------------
# robustness: mangled text gives diagnostics, never a traceback

STRUCTURED_SAMPLE = (f"{HEAD}[ENV_INIT]\nx = 2 & !a\n[SYS_TRANS]\n(a \\/ b) -> y' + 1 = x + 3\n"
                     "!((x = 5)) -> (d' <-> (d | c))\n[SYS_LIVENESS]\ny = 4\n")
SLUGSIN_SAMPLE = ("[INPUT]\na\nx@0.0.5\nx@1\nx@2\n[OUTPUT]\nd\n[ENV_INIT]\n& ! a x@1\n"
                  "[SYS_TRANS]\n$ 2 ^ x@0.0.5' d | ? 0 ! d'\n| ! x@2 & d a'\n")
_PIECES = ["(", ")", "&", "|", "!", "'", "=", "+", "-", "->", "$", "?", "0", "7", "99", "[",
           "]", "x", "y", "a", " ", "\n", "#", ":", "...", "@", "\\/", "<->"]


@st.composite
def _mangled(draw: st.DrawFn, sample: str) -> str:
    text = sample
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, len(text)))
        j = min(len(text), i + draw(st.integers(0, 4)))
        piece = draw(st.sampled_from(_PIECES) | st.text(max_size=3))
        text = text[:i] + piece + text[j:]
    return text


@given(_mangled(STRUCTURED_SAMPLE))
def test_mangled_structuredslugs_never_crashes(text: str) -> None:
    try:
        parse_structuredslugs(text, "m.structuredslugs")
    except StrideError as err:
        assert err.diagnostics and all(render(d) for d in err.diagnostics)


@given(_mangled(SLUGSIN_SAMPLE))
def test_mangled_slugsin_never_crashes(text: str) -> None:
    try:
        parse_slugsin(text, "m.slugsin")
    except StrideError as err:
        assert err.diagnostics and all(render(d) for d in err.diagnostics)
