"""Gridworld GR(1) benchmark: stride (oxidd, cudd) against omega 0.4.0, in one run.

Run: ``.venv/bin/python -m benchmarks.gridworld [--quick]``; writes
``benchmarks/reports/gridworld.md``.

The game family (one robot, ``k`` obstacles on an N×N grid; cells are integer coordinates):

* variables: the robot ``rx, ry ∈ 0..N-1`` (system); obstacle ``i`` at ``o{i}x, o{i}y ∈ 0..N-1``
  (environment);
* moves: every agent moves at most one cell in the 4-neighbourhood or stays each step, written
  with the IR's arithmetic, ``(x' = x ∧ -1 ≤ y'-y ≤ 1) ∨ (y' = y ∧ -1 ≤ x'-x ≤ 1)``;
* θs: the robot starts at (0, 0); θe: every obstacle starts away from it, at Manhattan distance
  ≥ 2 from (0, 0) (``ox + oy ≥ 2``), obstacles on distinct cells;
* ρs: no collision (robot′ ≠ obstacle′) and no swap (robot′ = obstacle ∧ obstacle′ = robot);
* ρe: an obstacle never moves onto the robot's current cell (thesis §3.1 (a): no collision with
  a stopped robot); obstacles never collide with or swap with each other;
* Ji (one per obstacle): the obstacle is *far from both corners*, Manhattan distance ≥ N-2 from
  (0, 0) and from (N-1, N-1): ``N-2 ≤ ox + oy ≤ N`` (a band around the anti-diagonal).  With the
  weaker "distance ≥ 2" a single obstacle can shadow the robot forever from cells that count as
  far (the game is unrealizable for every N ≥ 4: stride, omega and an explicit-state solver
  agree), so that weaker version is the ``loose`` variant below.  With k = 2 the standard game
  is unrealizable too (presumably the two obstacles take turns guarding a corner);
* Gj: the robot is at (0, 0); the robot is at (N-1, N-1).

Variants that must be unrealizable (verdict cross-checks): ``loose`` (distance ≥ 2, above);
``lazy`` drops the obstacles' liveness
(an obstacle may park on a corner forever); ``one-corner`` weakens it to "far from (0, 0)" only
(an obstacle may park on (N-1, N-1)).

The omega game is produced from the same Game IR by :func:`to_omega`, a printer of IR formulas
into omega's TLA+-like syntax, with Mealy semantics matching stride's contract:
``aut.moore = False`` (∀e′ ∃s′), ``aut.plus_one = False`` (cpre(T) = ∀e′. ρe → ∃s′. ρs ∧ T′) and
``aut.qinit = '\\A \\E'`` (θe here reads environment variables only, so omega's
∀e ∃s. θe → θs ∧ W equals stride's ∀e. (∃s. θe) → ∃s. θe ∧ θs ∧ W).  Domains whose size is not a
power of two get their range as an explicit constraint in omega (stride adds it itself).

Measurement: every run in a fresh subprocess (peak RSS = ``ru_maxrss`` of that process), time
from building the game (IR, or omega's automaton from strings) to the verdict, median of 3 runs
when a run takes under 10 s, else 1; a timeout per run.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from stride.compiler.ir import (
    Add,
    And,
    Compare,
    Conjunct,
    Const,
    Expr,
    Game,
    Iff,
    Implies,
    IntDomain,
    Not,
    Or,
    Sub,
    Var,
    Variable,
)

from benchmarks.child import run_child

REPORT = Path(__file__).resolve().parent / "reports" / "gridworld.md"
SOLVERS = ("stride-oxidd", "stride-cudd", "omega")
FULL_SIZES = [(8, 1), (16, 1), (32, 1), (64, 1), (8, 2), (12, 2), (16, 2)]
QUICK_SIZES = [(8, 1), (16, 1), (32, 1), (8, 2)]
VARIANTS = ("standard", "loose", "lazy", "one-corner")
TIMEOUT_S = 75.0  # per run; `make bench` has to finish in about 15 minutes on two shared cores
QUICK_TIMEOUT_S = 20.0
BUDGET_S = 560.0  # the whole gridworld benchmark
RETRY_TIMEOUT_S = 20.0
RETRY_FACTOR = 1.5
"""omega on a size larger than one it timed out on: timeout max(RETRY_TIMEOUT_S, RETRY_FACTOR ×
the slowest stride run of the row)."""
QUICK_BUDGET_S = 120.0
# cheap, run first; ("one-corner", 8, 2) also agrees (checked once by hand) but costs minutes
VARIANT_RUNS = [("loose", 8, 1), ("lazy", 8, 1), ("one-corner", 16, 1)]
QUICK_VARIANT_RUNS = [("loose", 8, 1), ("lazy", 8, 1)]
REPEAT_BELOW_S = 10.0


# --------------------------------------------------------------------------------------------
# The game as stride IR


def _c(value: int) -> Expr:
    return Const(value)


def _at(x: str, y: str, cx: int, cy: int, primed: bool = False) -> Expr:
    return And((Compare("=", Var(x, primed), _c(cx)), Compare("=", Var(y, primed), _c(cy))))


def _same_cell(a: tuple[str, str], pa: bool, b: tuple[str, str], pb: bool) -> Expr:
    return And((Compare("=", Var(a[0], pa), Var(b[0], pb)),
                Compare("=", Var(a[1], pa), Var(b[1], pb))))


def _within_one(d: Expr) -> Expr:
    return And((Compare("<=", d, _c(1)), Compare(">=", d, _c(-1))))


def _step(x: str, y: str) -> Expr:
    """At most one cell in the 4-neighbourhood: |x′-x| + |y′-y| ≤ 1."""
    dx, dy = Sub(Var(x, True), Var(x)), Sub(Var(y, True), Var(y))
    return Or((And((Compare("=", dx, _c(0)), _within_one(dy))),
               And((Compare("=", dy, _c(0)), _within_one(dx)))))


def _far_from_corners(x: str, y: str, n: int, d: int, both: bool = True) -> Expr:
    """Manhattan distance ≥ ``d`` from (0, 0) (and from (n-1, n-1) when ``both``):
    ``x + y ≥ d`` (and ``x + y ≤ 2(n-1) - d``)."""
    s = Add(Var(x), Var(y))
    off_origin = Compare(">=", s, _c(d))
    if not both:
        return off_origin
    return And((off_origin, Compare("<=", s, _c(2 * (n - 1) - d))))


def gridworld(n: int, k: int, variant: str = "standard") -> Game:
    """The robot-and-``k``-obstacles game on an ``n``×``n`` grid (see the module docstring)."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}; expected one of {VARIANTS}")
    dom = IntDomain(0, n - 1)
    far = max(2, n - 2)
    robot = ("rx", "ry")
    obstacles = [(f"o{i}x", f"o{i}y") for i in range(k)]
    variables = [Variable(robot[0], dom, "sys"), Variable(robot[1], dom, "sys")]
    for ox, oy in obstacles:
        variables += [Variable(ox, dom, "env"), Variable(oy, dom, "env")]

    env_init = [Conjunct(Compare(">=", Add(Var(ox), Var(oy)), _c(2)), label=f"{ox[:2]} starts away")
                for ox, oy in obstacles]
    env_safety = []
    env_liveness = []
    sys_safety = [Conjunct(_step(*robot), label="robot moves one cell")]
    for i, o in enumerate(obstacles):
        name = o[0][:2]
        env_safety.append(Conjunct(_step(*o), label=f"{name} moves one cell"))
        env_safety.append(Conjunct(Not(_same_cell(o, True, robot, False)),
                                   label=f"{name} never enters the robot's cell"))
        for p in obstacles[:i]:
            other = p[0][:2]
            env_init.append(Conjunct(Not(_same_cell(o, False, p, False)),
                                     label=f"{name}, {other} start apart"))
            env_safety.append(Conjunct(Not(_same_cell(o, True, p, True)),
                                       label=f"{name}, {other} never collide"))
            env_safety.append(Conjunct(Not(And((_same_cell(o, True, p, False),
                                                _same_cell(p, True, o, False)))),
                                       label=f"{name}, {other} never swap"))
        sys_safety.append(Conjunct(Not(_same_cell(robot, True, o, True)),
                                   label=f"no collision with {name}"))
        sys_safety.append(Conjunct(Not(And((_same_cell(robot, True, o, False),
                                            _same_cell(o, True, robot, False)))),
                                   label=f"no swap with {name}"))
        if variant == "standard":
            env_liveness.append(Conjunct(_far_from_corners(*o, n, far), label=f"{name} goes far"))
        elif variant == "loose":
            env_liveness.append(Conjunct(_far_from_corners(*o, n, 2),
                                         label=f"{name} leaves corners"))
        elif variant == "one-corner":
            env_liveness.append(Conjunct(_far_from_corners(*o, n, far, both=False),
                                         label=f"{name} leaves (0,0)"))
    return Game(
        name=f"gridworld-{n}x{n}-k{k}" + ("" if variant == "standard" else f"-{variant}"),
        variables=tuple(variables),
        env_init=tuple(env_init),
        env_safety=tuple(env_safety),
        env_liveness=tuple(env_liveness),
        sys_init=(Conjunct(_at(*robot, 0, 0), label="robot starts at (0,0)"),),
        sys_safety=tuple(sys_safety),
        sys_liveness=(Conjunct(_at(*robot, 0, 0), label="visit (0,0)"),
                      Conjunct(_at(*robot, n - 1, n - 1), label=f"visit ({n-1},{n-1})")),
    )


# --------------------------------------------------------------------------------------------
# The same game for omega


def omega_expr(e: Expr) -> str:
    """``e`` in omega's syntax (every sub-formula parenthesised; ``#`` is ≠)."""
    match e:
        case Const(value=bool() as b):
            return "TRUE" if b else "FALSE"
        case Const(value=int() as v):
            return str(v) if v >= 0 else f"(0 - {-v})"
        case Var(name, primed):
            return name + ("'" if primed else "")
        case Not(a):
            return f"~ ({omega_expr(a)})"
        case And(args):
            return "(" + " /\\ ".join(f"({omega_expr(a)})" for a in args) + ")" if args else "TRUE"
        case Or(args):
            return "(" + " \\/ ".join(f"({omega_expr(a)})" for a in args) + ")" if args else "FALSE"
        case Implies(a, b):
            return f"(({omega_expr(a)}) => ({omega_expr(b)}))"
        case Iff(a, b):
            return f"(({omega_expr(a)}) <=> ({omega_expr(b)}))"
        case Compare(op, a, b):
            sym = "#" if op == "!=" else op
            return f"(({omega_expr(a)}) {sym} ({omega_expr(b)}))"
        case Add(a, b):
            return f"(({omega_expr(a)}) + ({omega_expr(b)}))"
        case Sub(a, b):
            return f"(({omega_expr(a)}) - ({omega_expr(b)}))"
    raise TypeError(f"no omega translation for {type(e).__name__}")


def to_omega(game: Game) -> Any:
    """An ``omega.symbolic.temporal.Automaton`` for ``game`` (integer domains only)."""
    from omega.symbolic import temporal as trl

    aut = trl.Automaton()
    decl: dict[str, tuple[int, int]] = {}
    for v in game.variables:
        if not isinstance(v.domain, IntDomain):
            raise TypeError("this printer handles integer variables only")
        decl[v.name] = (v.domain.lo, v.domain.hi)
    aut.declare_variables(**decl)
    aut.varlist.update(env=[v.name for v in game.env_vars], sys=[v.name for v in game.sys_vars])

    def ranges(owner: str, primed: bool) -> list[str]:
        out = []
        for v in game.variables:
            d = v.domain
            assert isinstance(d, IntDomain)
            if v.owner == owner and d.size() & (d.size() - 1):  # not a power of two
                name = v.name + ("'" if primed else "")
                out.append(f"(({d.lo} <= {name}) /\\ ({name} <= {d.hi}))")
        return out

    def section(conjuncts: tuple[Conjunct, ...], extra: list[str]) -> str:
        parts = [f"({omega_expr(c.formula)})" for c in conjuncts] + extra
        return " /\\ ".join(parts) if parts else "TRUE"

    aut.init["env"] = section(game.env_init, ranges("env", False))
    aut.init["sys"] = section(game.sys_init, ranges("sys", False))
    aut.action["env"] = section(game.env_safety, ranges("env", True))
    aut.action["sys"] = section(game.sys_safety, ranges("sys", True))
    # omega's persistence '<>[]' lists the complements of the environment's recurrence goals
    env_live = [omega_expr(c.formula) for c in game.env_liveness] or ["TRUE"]
    aut.win["<>[]"] = aut.bdds_from(*[f"~ ({j})" for j in env_live])
    aut.win["[]<>"] = aut.bdds_from(*[omega_expr(c.formula) for c in game.sys_liveness])
    aut.qinit = r"\A \E"
    aut.moore = False
    aut.plus_one = False
    return aut


# --------------------------------------------------------------------------------------------
# One measured run (in the child process)


def _run_once(solver: str, n: int, k: int, variant: str) -> dict[str, Any]:
    if solver == "omega":
        import contextlib
        import io

        from omega.games import gr1

        t0 = time.perf_counter()
        aut = to_omega(gridworld(n, k, variant))
        z, _, _ = gr1.solve_streett_game(aut)
        with contextlib.redirect_stdout(io.StringIO()):  # is_realizable prints when it fails
            realizable = bool(gr1.is_realizable(z, aut))
        seconds = time.perf_counter() - t0
    else:
        from stride.compiler.pipeline import check

        backend = solver.removeprefix("stride-")
        t0 = time.perf_counter()
        result = check(gridworld(n, k, variant), backend=backend, strategy=False,
                       verdict_only=True)
        realizable = result.realizable
        seconds = time.perf_counter() - t0
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {"realizable": realizable, "seconds": seconds, "rss_mb": rss_mb}


def _child(solver: str, n: int, k: int, variant: str, timeout: float) -> dict[str, Any]:
    return run_child("benchmarks.gridworld", [solver, str(n), str(k), variant], timeout)


@dataclass
class Measurement:
    solver: str
    n: int
    k: int
    variant: str
    status: str  # ok | timeout | error | skipped
    realizable: bool | None = None
    seconds: float | None = None  # median
    runs: int = 0
    rss_mb: float | None = None  # peak over the runs
    timeout: float = TIMEOUT_S
    error: str = ""


def measure(solver: str, n: int, k: int, variant: str, *, repeats: int = 3,
            timeout: float = TIMEOUT_S, deadline: float | None = None) -> Measurement:
    """Median of up to ``repeats`` fresh-process runs (one when a run takes ≥ 10 s); repeats
    stop early when ``deadline`` (a ``time.perf_counter()`` value) would be passed."""
    first = _child(solver, n, k, variant, timeout)
    if first["status"] != "ok":
        return Measurement(solver, n, k, variant, first["status"], timeout=timeout,
                           error=first.get("error", ""))
    runs = [first]
    if first["seconds"] < REPEAT_BELOW_S:
        for _ in range(repeats - 1):
            if deadline is not None and time.perf_counter() + 3 * first["seconds"] > deadline:
                break
            again = _child(solver, n, k, variant, timeout)
            if again["status"] != "ok":
                break
            runs.append(again)
    verdicts = {r["realizable"] for r in runs}
    if len(verdicts) != 1:
        return Measurement(solver, n, k, variant, "error", timeout=timeout,
                           error="verdict changed between runs")
    return Measurement(solver, n, k, variant, "ok", realizable=runs[0]["realizable"],
                       seconds=statistics.median(r["seconds"] for r in runs), runs=len(runs),
                       rss_mb=max(r["rss_mb"] for r in runs), timeout=timeout)


# --------------------------------------------------------------------------------------------
# Report


def _fmt_time(m: Measurement) -> str:
    if m.status == "timeout":
        return f"> {m.timeout:.0f} (timeout)"
    if m.status == "skipped":
        return f"not run ({m.error})"
    if m.status != "ok" or m.seconds is None:
        return "error"
    text = f"{m.seconds:.3f}" if m.seconds < 10 else f"{m.seconds:.1f}"
    return text + ("" if m.runs >= 3 or m.seconds >= REPEAT_BELOW_S else f" ({m.runs} run)")


def _verdict(m: Measurement) -> str:
    if m.status != "ok":
        return m.status
    return "realizable" if m.realizable else "unrealizable"


def _ratio(a: Measurement, b: Measurement) -> str:
    """b's time over a's."""
    if a.status != "ok" or a.seconds is None:
        return "—"
    if b.status == "timeout":
        return f"> {b.timeout / a.seconds:.1f}×"
    if b.status != "ok" or b.seconds is None:
        return "—"
    return f"{b.seconds / a.seconds:.1f}×"


def _agree(ms: list[Measurement]) -> str:
    verdicts = {m.realizable for m in ms if m.status == "ok"}
    if not verdicts:
        return "—"
    if len(verdicts) > 1:
        return "**NO**"
    return "yes" if sum(m.status == "ok" for m in ms) > 1 else "(one solver)"


def render(rows: list[list[Measurement]], variant_rows: list[list[Measurement]], quick: bool,
           wall: float, timeout: float) -> str:
    lines = [
        "# Gridworld GR(1) benchmark: stride vs omega 0.4.0",
        "",
        "Generated by `python -m benchmarks.gridworld" + (" --quick" if quick else "") + "` "
        f"({wall:.0f} s wall, on {os.cpu_count()} cores shared with other work).  Game family: "
        "see the docstring of `benchmarks/gridworld.py` (robot visits (0,0) and (N-1,N-1) "
        "infinitely often; k obstacles, each infinitely often at Manhattan distance ≥ N-2 from "
        "both corners; no collisions or swaps).  Seconds: from building the game to the "
        "verdict (stride: `check(..., strategy=False, verdict_only=True)`, which stops once "
        "the initial states leave the shrinking Z; omega computes the whole winning region), "
        "each run in a fresh process, median of 3 when a run takes < 10 s (else 1); RSS: "
        "peak resident set of the process (interpreter and imports included); timeout "
        f"{timeout:.0f} s per run; once omega timed out, it runs on the larger sizes of the "
        f"same k once each with timeout max({RETRY_TIMEOUT_S:.0f} s, {RETRY_FACTOR:g} × the "
        "slowest stride run that finished at that size), enough to show which is faster.  "
        "omega 0.4.0 runs "
        "on dd.cudd.  Ratios: omega seconds / stride seconds (a lower bound when omega timed "
        "out).",
        "",
        "| N | k | verdict | agree | stride-oxidd s | stride-cudd s | omega s | "
        "omega/oxidd | omega/cudd | peak RSS MB oxidd / cudd / omega |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for ox, cu, om in rows:
        verdict = next((_verdict(m) for m in (ox, cu, om) if m.status == "ok"), "—")
        rss = " / ".join(f"{m.rss_mb:.0f}" if m.rss_mb is not None else "—" for m in (ox, cu, om))
        lines.append(
            f"| {ox.n} | {ox.k} | {verdict} | {_agree([ox, cu, om])} | {_fmt_time(ox)} | "
            f"{_fmt_time(cu)} | {_fmt_time(om)} | {_ratio(ox, om)} | {_ratio(cu, om)} | {rss} |")
    if variant_rows:
        lines += [
            "",
            "Variants (verdict cross-checks).  `loose`: obstacles need only be at distance ≥ 2 "
            "from both corners infinitely often — a single obstacle can then shadow the robot "
            "forever (unrealizable for N ≥ 4; an independent explicit-state solver agreed on "
            "N = 4, 5, 6, 8); `lazy`: no obstacle liveness; `one-corner`: obstacles need only "
            "leave (0,0).  All three must be unrealizable.",
            "",
            "| variant | N | k | stride-oxidd | stride-cudd | omega | agree | seconds oxidd / "
            "cudd / omega |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for ox, cu, om in variant_rows:
            secs = " / ".join(_fmt_time(m) for m in (ox, cu, om))
            lines.append(f"| {ox.variant} | {ox.n} | {ox.k} | {_verdict(ox)} | {_verdict(cu)} | "
                         f"{_verdict(om)} | {_agree([ox, cu, om])} | {secs} |")
    lines += ["", *targets(rows, variant_rows)]
    errors = [m for r in rows + variant_rows for m in r if m.status == "error"]
    if errors:
        lines += ["", "Errors:", ""]
        lines += [f"- {m.solver} N={m.n} k={m.k} {m.variant}: {m.error}" for m in errors]
    return "\n".join(lines) + "\n"


def targets(rows: list[list[Measurement]], variant_rows: list[list[Measurement]]) -> list[str]:
    out = ["## Targets", ""]
    all_ms = [m for r in rows + variant_rows for m in r]
    disagree = [f"{r[0].variant} N={r[0].n} k={r[0].k}" for r in rows + variant_rows
                if _agree(r) == "**NO**"]
    out.append("- omega and stride agree on every verdict they reached: "
               + ("met" if not disagree else f"NOT met ({', '.join(disagree)})"))
    bad = [f"{r[0].variant} N={r[0].n}" for r in variant_rows
           if any(m.status == "ok" and m.realizable for m in r)]
    ran = [r for r in variant_rows if any(m.status == "ok" for m in r)]
    out.append("- the variants meant to be unrealizable are: "
               + ("NOT met (" + ", ".join(bad) + ")" if bad else
                  f"met ({len(ran)} of {len(variant_rows)} variants decided)" if ran else
                  "not checked (no variant finished)"))
    n32 = [m for r in rows for m in r if m.n == 32 and m.k == 1 and m.solver != "omega"]
    if n32:
        parts = [f"{m.solver} {_fmt_time(m)} s" for m in n32]
        ok = all(m.status == "ok" and m.seconds is not None and m.seconds < 1 for m in n32)
        out.append(f"- k=1, N=32 under 1 s: {'met' if ok else 'NOT met'} ({', '.join(parts)})")
    for backend in ("stride-oxidd", "stride-cudd"):
        slower, unknown = [], []
        for r in rows:
            s = next(m for m in r if m.solver == backend)
            om = next(m for m in r if m.solver == "omega")
            where = f"N={s.n} k={s.k}"
            if s.status == "ok" and om.status == "timeout":
                if s.seconds is not None and s.seconds < om.timeout:
                    continue  # omega > its timeout > stride
                unknown.append(where)
                continue
            if s.status == "ok" and om.status == "ok":
                if om.seconds is not None and s.seconds is not None and om.seconds <= s.seconds:
                    slower.append(where)
                continue
            unknown.append(where)
        verdict = "met" if not slower and not unknown else "NOT met" if slower else "not shown"
        detail = ([f"slower at {', '.join(slower)}"] if slower else []) + (
            [f"not compared at {', '.join(unknown)} (timeouts shorter than stride's run)"]
            if unknown else [])
        out.append(f"- {backend} faster than omega on every size: {verdict}"
                   + (f" ({'; '.join(detail)})" if detail else ""))
    peak = max((m.rss_mb for m in all_ms if m.rss_mb is not None and m.solver != "omega"),
               default=0.0)
    out.append(f"- stride peak memory under 2 GB: {'met' if peak < 2048 else 'NOT met'} "
               f"(largest {peak:.0f} MB among finished runs)")
    return out


def main(quick: bool = False, timeout: float | None = None, budget: float | None = None) -> str:
    """Run the benchmark, write ``reports/gridworld.md`` and return its text.

    ``timeout``: seconds per run; ``budget``: seconds for the whole benchmark (later runs get
    what is left, and are not started when less than 5 s is left)."""
    t0 = time.perf_counter()
    sizes = QUICK_SIZES if quick else FULL_SIZES
    repeats = 1 if quick else 3
    timeout = timeout or (QUICK_TIMEOUT_S if quick else TIMEOUT_S)
    deadline = t0 + (budget or (QUICK_BUDGET_S if quick else BUDGET_S))
    timed_out: dict[tuple[str, int], int] = {}  # (solver, k) -> smallest N that timed out

    def run(solver: str, n: int, k: int, variant: str, reps: int,
            row: list[Measurement] | None = None) -> Measurement:
        left = deadline - time.perf_counter()
        limit = timeout
        if variant == "standard" and (solver, k) in timed_out:
            # omega timed out on a smaller N: on this one it only has to be shown slower than
            # the stride runs of the row, so it gets a shorter timeout (one run) instead of
            # none — "> T s" against stride's measured seconds is still a measured comparison
            done = [m.seconds for m in row or [] if m.status == "ok" and m.seconds is not None]
            if solver != "omega" or not done:
                return Measurement(solver, n, k, variant, "skipped",
                                   error=f"timed out at N={timed_out[solver, k]}")
            limit, reps = max(RETRY_TIMEOUT_S, RETRY_FACTOR * max(done)), 1
        if left < 5:
            return Measurement(solver, n, k, variant, "skipped", error="time budget spent")
        m = measure(solver, n, k, variant, repeats=reps, timeout=min(limit, left),
                    deadline=deadline)
        if m.status == "timeout" and variant == "standard":
            timed_out[solver, k] = n
        print(f"  gridworld {variant} N={n} k={k} {solver}: {_verdict(m)} {_fmt_time(m)} s",
              file=sys.stderr, flush=True)
        return m

    variants = QUICK_VARIANT_RUNS if quick else VARIANT_RUNS
    variant_rows = [[run(s, n, k, v, 1) for s in SOLVERS] for v, n, k in variants]
    rows: list[list[Measurement]] = []
    for n, k in sizes:
        row: list[Measurement] = []
        for s in SOLVERS:  # omega last: its retry timeout depends on the stride runs
            row.append(run(s, n, k, "standard", repeats, row))
        rows.append(row)
    text = render(rows, variant_rows, quick, time.perf_counter() - t0, timeout)
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    REPORT.write_text(text)
    return text


def _cli(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.gridworld", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small sizes, one run each")
    ap.add_argument("--timeout", type=float, help=f"seconds per run (default {TIMEOUT_S:.0f})")
    ap.add_argument("--budget", type=float, help=f"seconds in all (default {BUDGET_S:.0f})")
    ap.add_argument("--child", nargs=4, metavar=("SOLVER", "N", "K", "VARIANT"),
                    help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        solver, n, k, variant = args.child
        os.environ.setdefault("OMP_NUM_THREADS", "1")
        print(json.dumps(_run_once(solver, int(n), int(k), variant)))
        return 0
    print(main(args.quick, args.timeout, args.budget))
    return 0


if __name__ == "__main__":
    raise SystemExit(_cli())
