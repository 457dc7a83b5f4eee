"""Property-based testing of generated controllers (hypothesis strategies and assertions).

    from hypothesis import given
    from stride import testing
    from stride.runtime.controller import load

    ctrl = load("generated/traffic/traffic.json")
    game = testing.game_of("examples/traffic.slugsin")

    @given(testing.runs(ctrl.info, max_steps=30))
    def test_safe(run):
        testing.assert_safe(load("generated/traffic/traffic.json"), game, run)

A *run* is the list of input mappings an environment gives (the first for ``init``), drawn so
that every step is allowed by the assumptions (the certified machine answers exactly the inputs
ρe allows); ``violations=True`` mixes in moves the assumptions exclude.  See
``examples/test_traffic_controller.py``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import strategies as st

from stride.compiler.certify.evaluate import SymbolTable, evaluate
from stride.compiler.ir import Conjunct, Game, Section, Value
from stride.runtime.controller import (
    AssumptionViolation,
    BadInput,
    Controller,
    ControllerInfo,
)

Inputs = dict[str, Value]

__all__ = ["assert_live", "assert_safe", "assert_same_behaviour", "choices", "game_of",
           "lasso", "runs"]


def game_of(path: str | Path) -> Game:
    """The game of a specification file (to judge runs against)."""
    from stride.compiler.pipeline import load

    return load(path)


@st.composite
def runs(draw: st.DrawFn, info: ControllerInfo, max_steps: int = 20,
         violations: bool = False) -> list[Inputs]:
    """Input sequences the assumptions allow, walking the controller's graph; with
    ``violations`` some steps draw any input of the domains instead (maybe not allowed)."""
    if not info.initial:
        return []
    node = draw(st.sampled_from(sorted(info.initial)))
    out = [info.inputs_of(node)]
    for _ in range(draw(st.integers(0, max_steps))):
        if violations and draw(st.integers(0, 4)) == 0:
            out.append({v.name: v.value(draw(st.integers(0, v.size - 1))) for v in info.inputs})
            break
        if not info.trans[node]:
            break
        k = draw(st.integers(0, len(info.trans[node]) - 1))
        node, inputs = info.trans[node][k], info.edge_inputs(node)[k]
        out.append(inputs)
    return out


def choices(max_len: int = 8) -> st.SearchStrategy[list[int]]:
    """Edge choices for :func:`lasso`: a periodic environment."""
    return st.lists(st.integers(0, 2**16), min_size=1, max_size=max_len)


def lasso(info: ControllerInfo, pattern: Sequence[int], start: int = 0
          ) -> tuple[list[Inputs], int]:
    """The run of a periodic environment that at step k takes edge ``pattern[k % len]`` (mod
    the node's edge count) from the ``start``-th initial node, up to the first repetition of
    (node, k mod len): the inputs and the index where the loop starts.  A run that reaches a
    node without edges ends there with loop index -1."""
    if not pattern:
        raise ValueError("a lasso needs a non-empty pattern")
    node = sorted(info.initial)[start % len(info.initial)]
    seen: dict[tuple[int, int], int] = {}
    out = [info.inputs_of(node)]
    k = 0
    while (node, k % len(pattern)) not in seen:
        seen[(node, k % len(pattern))] = len(out) - 1
        succ = info.trans[node]
        if not succ:
            return out, -1
        pick = pattern[k % len(pattern)] % len(succ)
        out.append(info.edge_inputs(node)[pick])
        node = succ[pick]
        k += 1
    return out, seen[(node, k % len(pattern))]


def _play(ctrl: Controller, run: Sequence[Mapping[str, Value]]) -> list[dict[str, Value]]:
    """The full valuations of a run (inputs and the controller's outputs), per step."""
    vals = []
    for k, inputs in enumerate(run):
        out = ctrl.init(inputs) if k == 0 else ctrl.step(inputs)
        vals.append({**inputs, **out})
    return vals


def _columns(game: Game, table: SymbolTable, rows: list[dict[str, Value]]) -> Any:
    variables = game.variables
    return table.columns(variables, [tuple(r[v.name] for v in variables) for r in rows])


def _broken(game: Game, conjuncts: Sequence[Conjunct], section: Section,
            rows_cur: list[dict[str, Value]], rows_nxt: list[dict[str, Value]]
            ) -> list[tuple[int, str]]:
    """(row, conjunct name) for every row a conjunct fails on."""
    table = SymbolTable(game.variables, [c.formula for c in conjuncts])
    cur = _columns(game, table, rows_cur)
    nxt = _columns(game, table, rows_nxt) if rows_nxt else {}
    bad = []
    for k, c in enumerate(conjuncts):
        ok = evaluate(c.formula, table, cur, nxt, len(rows_cur))
        for row in np.flatnonzero(~np.asarray(ok, dtype=np.bool_)).tolist():
            name = f"{section.slugs_name} #{k}" + (f" '{c.label}'" if c.label else "")
            where = f" at {c.span}" if c.span else ""
            bad.append((row, name + where))
    return sorted(bad)


def assert_safe(ctrl: Controller, game: Game, run: Sequence[Mapping[str, Value]]) -> None:
    """Play ``run`` on a fresh ``ctrl``; every step must keep θs (first step) and ρs.  Inputs
    the assumptions exclude must be refused with AssumptionViolation, never answered."""
    vals: list[dict[str, Value]] = []
    for k, inputs in enumerate(run):
        try:
            out = ctrl.init(inputs) if k == 0 else ctrl.step(inputs)
        except AssumptionViolation:
            _assert_excluded(game, vals, dict(inputs), k)
            break
        vals.append({**inputs, **out})
    if not vals:
        return
    bad = _broken(game, game.sys_init, Section.SYS_INIT, vals[:1], [])
    if bad:
        raise AssertionError(f"initial step {vals[0]} breaks {bad[0][1]}")
    bad = _broken(game, game.sys_safety, Section.SYS_SAFETY, vals[:-1], vals[1:]) if len(
        vals) > 1 else []
    if bad:
        row, name = bad[0]
        raise AssertionError(f"step {row + 1} {vals[row]} -> {vals[row + 1]} breaks {name}")


def _assert_excluded(game: Game, vals: list[dict[str, Value]], inputs: dict[str, Value],
                     k: int) -> None:
    if k == 0:
        return  # refusing initial inputs is judged by the certifier (∃s. θe), not here
    nxt = {**vals[-1], **inputs}
    if not _broken(game, game.env_safety, Section.ENV_SAFETY, vals[-1:], [nxt]):
        _fail_refused(inputs, k)


def _fail_refused(inputs: Mapping[str, Value], k: int) -> None:
    raise AssertionError(f"step {k}: the controller refused inputs {dict(inputs)} that the "
                         "assumptions allow")


def assert_live(ctrl: Controller, game: Game, pattern: Sequence[int], start: int = 0) -> None:
    """The periodic environment ``pattern`` (see :func:`lasso`) yields a lasso; when its loop
    meets every Ji it must meet every Gj (judged on the loop's transitions)."""
    run, loop = lasso(ctrl.info, pattern, start)
    if loop < 0:
        return
    vals = _play(ctrl, run)
    cur, nxt = vals[loop:-1], vals[loop + 1:]
    met = []
    for section, conjuncts in ((Section.ENV_LIVENESS, game.env_liveness),
                               (Section.SYS_LIVENESS, game.sys_liveness)):
        table = SymbolTable(game.variables, [c.formula for c in conjuncts])
        cols_cur, cols_nxt = _columns(game, table, cur), _columns(game, table, nxt)
        met.append({
            f"{section.slugs_name} #{k}" + (f" '{c.label}'" if c.label else ""):
            bool(np.asarray(evaluate(c.formula, table, cols_cur, cols_nxt, len(cur))).any())
            for k, c in enumerate(conjuncts)
        })
    env_met, sys_met = met
    if all(env_met.values()):
        missed = [n for n, ok in sys_met.items() if not ok]
        if missed:
            raise AssertionError(
                f"a loop of {len(cur)} steps from step {loop} meets every assumption but "
                f"never {missed[0]}: {vals[loop:]}")


def assert_same_behaviour(a: Controller, b: Controller,
                          run: Sequence[Mapping[str, object]]) -> None:
    """Both controllers give the same status and outputs on every step of ``run`` (which may
    hold excluded or bad inputs: both must refuse them alike)."""
    for k, inputs in enumerate(run):
        res: list[tuple[str, dict[str, Value] | None]] = []
        for ctrl in (a, b):
            try:
                res.append(("OK", ctrl.init(inputs) if k == 0 else ctrl.step(inputs)))
            except AssumptionViolation:
                res.append(("ASSUMPTION_VIOLATED", None))
            except BadInput:
                res.append(("BAD_INPUT", None))
        if res[0] != res[1]:
            raise AssertionError(f"step {k} inputs {dict(inputs)}: {a.kind} gives {res[0]}, "
                                 f"{b.kind} gives {res[1]}")
        if res[0][0] != "OK" and k == 0:
            return
