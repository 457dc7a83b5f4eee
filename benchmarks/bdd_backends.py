"""Compare the BDD back ends on a solver-like workload; writes benchmarks/reports/bdd_backends.md.

Run: ``.venv/bin/python -m benchmarks.bdd_backends [--repeats R] [--sizes 8,16] [--obstacles K]``
(``--config NAME`` runs a subset and leaves the report alone).

Workload: a robot (system) and one or more obstacles (environment) on an N×N grid, each
moving one cell in x or y (or staying) per step; the robot must never share an obstacle's cell
and must avoid walls on a fifth of the cells (seeded).  Each coordinate has b = log2 N bits,
current and next bits interleaved, the agents' coordinates interleaved bit by bit (the
encoder's order).  Solved as a GR(1) solver would:

    cpre(Z) = ∀e′. (ρe → ∃s′. (ρs ∧ Z′))                       (controllable predecessor)
    W = νZ. safe ∧ cpre(Z)                                      (safety)
    A = μY. W ∧ (goal ∨ cpre(Y))                                (reachability inside W)

plus a forward reachability of the joint moves, R = μR. init ∨ (∃cur. (ρe ∧ ρs ∧ R))[next ↦ cur].
That exercises the relational product, renaming, ∀ and the Boolean operators the way the solver
does.  Every configuration runs in its own subprocess (so peak RSS is per configuration); each
reports median wall times over the repeats, of building the relations and of the fixpoints.
The counts of W, A and R are compared across configurations as a cross-check.
"""

from __future__ import annotations

import argparse
import json
import random
import resource
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from stride.compiler.bdd.cudd_backend import CuddManager
from stride.compiler.bdd.oxidd_backend import OxiddManager

REPORT = Path(__file__).resolve().parent / "reports" / "bdd_backends.md"

CONFIGS: dict[str, Callable[[], Any]] = {
    "oxidd bcdd, 1 thread": lambda: OxiddManager("bcdd", threads=1),
    "oxidd bdd, 1 thread": lambda: OxiddManager("bdd", threads=1),
    "oxidd bcdd, 2 threads": lambda: OxiddManager("bcdd", threads=2),
    "oxidd bcdd, cache 2^22": lambda: OxiddManager("bcdd", cache_capacity=1 << 22),
    "cudd, no reordering": lambda: CuddManager(reordering=False),
    "cudd, sifting": lambda: CuddManager(reordering=True),
}


class Grid:
    """The grid game's variables and relations in one manager."""

    def __init__(self, m: Any, n: int, obstacles: int) -> None:
        self.m = m
        self.bits = max(1, (n - 1).bit_length())
        self.n = n
        self.obstacles = [f"o{k}" for k in range(obstacles)]
        # coordinate -> current / next bit indices, most significant first; the agents'
        # x coordinates interleaved bit by bit, then their y coordinates
        agents = ["r", *self.obstacles]
        names = tuple(a + "x" for a in agents) + tuple(a + "y" for a in agents)
        cur: dict[str, list[int]] = {c: [] for c in names}
        nxt: dict[str, list[int]] = {c: [] for c in names}
        for i in range(self.bits):
            for c in names:
                cur[c].append(m.add_var(f"{c}{i}"))
                nxt[c].append(m.add_var(f"{c}{i}'"))
        self.cur, self.nxt = cur, nxt
        self.all_cur = [v for c in names for v in cur[c]]
        self.all_next = [v for c in names for v in nxt[c]]
        self.sys_next = m.varset(nxt["rx"] + nxt["ry"])
        self.env_next = m.varset([v for o in self.obstacles for v in nxt[o + "x"] + nxt[o + "y"]])
        self.cur_set = m.varset(self.all_cur)
        self.prime = m.renaming(dict(zip(self.all_cur, self.all_next, strict=True)))
        self.unprime = m.renaming(dict(zip(self.all_next, self.all_cur, strict=True)))

    def eq(self, a: Sequence[int], b: Sequence[int]) -> Any:
        m, f = self.m, self.m.true
        for x, y in zip(a, b, strict=True):
            f = f & ~(m.var(x) ^ m.var(y))
        return f

    def const(self, a: Sequence[int], k: int) -> Any:
        m, f = self.m, self.m.true
        for pos, x in enumerate(a):
            bit = k >> (len(a) - 1 - pos) & 1
            f = f & (m.var(x) if bit else ~m.var(x))
        return f

    def less(self, a: Sequence[int], k: int) -> Any:
        """value(a) < k, built from the least significant bit: at a bit where k has 1 the
        suffix is less if a has 0 there or the rest is less; where k has 0, only if both."""
        m = self.m
        if k >= 1 << len(a):
            return m.true
        f = m.false
        for pos in reversed(range(len(a))):
            x = m.var(a[pos])
            f = (~x | f) if k >> (len(a) - 1 - pos) & 1 else (~x & f)
        return f

    def succ(self, a: Sequence[int], b: Sequence[int]) -> Any:
        """value(b) = value(a) + 1, without overflow (ripple carry from the low bit)."""
        m, f, carry = self.m, self.m.true, self.m.true
        for x, y in zip(reversed(a), reversed(b), strict=True):
            f = f & ~(m.var(y) ^ (m.var(x) ^ carry))
            carry = m.var(x) & carry
        return f & ~carry

    def move(self, xc: str, yc: str) -> Any:
        """One agent moves at most one cell along x or y and stays on the grid."""
        cx, nx, cy, ny = self.cur[xc], self.nxt[xc], self.cur[yc], self.nxt[yc]

        def step(c: list[int], n: list[int]) -> Any:
            return self.succ(c, n) | self.succ(n, c)

        stay_x, stay_y = self.eq(cx, nx), self.eq(cy, ny)
        inside = self.less(nx, self.n) & self.less(ny, self.n)
        return ((stay_x & (stay_y | step(cy, ny))) | (stay_y & step(cx, nx))) & inside

    def walls(self, coords: tuple[list[int], list[int]]) -> Any:
        """Walls on a fifth of the cells, drawn by a seeded generator (the same on every run),
        never on the robot's start (0, 0) or goal (n−1, n−1)."""
        xs, ys = coords
        rng = random.Random(self.n)
        cells = [(x, y) for x in range(self.n) for y in range(self.n)]
        blocked = [c for c in cells if rng.random() < 0.2 and c not in ((0, 0), self.goal)]
        f = self.m.false
        for x, y in blocked:
            f = f | (self.const(xs, x) & self.const(ys, y))
        return f

    @property
    def goal(self) -> tuple[int, int]:
        return (self.n - 1, self.n - 1)


def solve(m: Any, n: int, obstacles: int) -> dict[str, Any]:
    t0 = time.perf_counter()
    c0 = time.process_time()
    g = Grid(m, n, obstacles)
    cur, nxt, obs = g.cur, g.nxt, g.obstacles
    rho_e = m.true
    for o in obs:
        rho_e = rho_e & g.move(o + "x", o + "y") & g.less(cur[o + "x"], n)
        rho_e = rho_e & g.less(cur[o + "y"], n)
    wall = g.walls((cur["rx"], cur["ry"]))
    wall_next = m.rename(wall, g.prime)
    rho_s = g.move("rx", "ry") & ~wall_next
    safe = g.less(cur["rx"], n) & g.less(cur["ry"], n) & ~wall
    for o in obs:
        rho_s = rho_s & ~(g.eq(nxt["rx"], nxt[o + "x"]) & g.eq(nxt["ry"], nxt[o + "y"]))
        safe = safe & ~(g.eq(cur["rx"], cur[o + "x"]) & g.eq(cur["ry"], cur[o + "y"]))
    goal = g.const(cur["rx"], n - 1) & g.const(cur["ry"], n - 1)
    built, c_built = time.perf_counter(), time.process_time()

    def cpre(z: Any) -> Any:
        sys_move = m.and_exists(rho_s, m.rename(z, g.prime), g.sys_next)
        return m.forall(~rho_e | sys_move, g.env_next)

    z = m.true
    while True:
        z_new = safe & cpre(z)
        if z_new == z:
            break
        z = z_new
    y = m.false
    while True:
        y_new = z & (goal | cpre(y))
        if y_new == y:
            break
        y = y_new
    init = g.const(cur["rx"], 0) & g.const(cur["ry"], 0)
    for k, o in enumerate(obs):
        init = init & g.const(cur[o + "x"], n - 1 - k) & g.const(cur[o + "y"], 0)
    joint = rho_e & rho_s
    r = init
    while True:
        image = m.rename(m.and_exists(joint, r, g.cur_set), g.unprime)
        r_new = r | image
        if r_new == r:
            break
        r = r_new
    done, c_done = time.perf_counter(), time.process_time()
    over = g.all_cur
    return {
        "build_s": built - t0,
        "build_cpu_s": c_built - c0,
        "solve_s": done - built,
        "solve_cpu_s": c_done - c_built,
        "W": m.sat_count(z, over),
        "A": m.sat_count(y, over),
        "R": m.sat_count(r, over),
        "nodes": max(m.node_count(f) for f in (z, y, r, joint)),
        "vars": m.num_vars,
    }


def overhead(make: Callable[[], Any]) -> float:
    """Nanoseconds per ``f & g`` on two tiny functions (result cached): the adapter's cost."""
    m = make()
    for i in range(4):
        m.add_var(f"v{i}")
    f = m.var(0) | m.var(1)
    g = m.var(2) ^ m.var(3)
    reps = 200_000
    t0 = time.perf_counter()
    for _ in range(reps):
        f & g
    return (time.perf_counter() - t0) / reps * 1e9


def run_one(config: str, sizes: list[int], obstacles: int, repeats: int) -> dict[str, Any]:
    make = CONFIGS[config]
    out: dict[str, Any] = {"config": config, "sizes": {}}
    for n in sizes:
        runs = []
        for _ in range(repeats):
            m = make()
            runs.append(solve(m, n, obstacles))
            del m
        facts = dict(runs[-1])
        for key in ("build_s", "build_cpu_s", "solve_s", "solve_cpu_s"):
            facts[key] = statistics.median(r[key] for r in runs)
        out["sizes"][str(n)] = facts
    out["and_ns"] = overhead(make)
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sizes", default="8,16")
    ap.add_argument("--obstacles", type=int, default=2)
    ap.add_argument("--config", action="append", choices=list(CONFIGS),
                    help="run only this configuration (repeatable); the report is left alone")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    if args.one:
        print(json.dumps(run_one(args.one, sizes, args.obstacles, args.repeats)))
        return 0
    configs = args.config or list(CONFIGS)
    results = []
    for config in configs:
        cmd = [sys.executable, "-m", "benchmarks.bdd_backends", "--one", config,
               "--sizes", args.sizes, "--obstacles", str(args.obstacles),
               "--repeats", str(args.repeats)]
        done = subprocess.run(cmd, capture_output=True, text=True, check=True)
        results.append(json.loads(done.stdout))
        print(f"  done: {config}", file=sys.stderr)
    for n in sizes:
        counts = {tuple(r["sizes"][str(n)][k] for k in ("W", "A", "R")) for r in results}
        if len(counts) != 1:
            raise SystemExit(f"back ends disagree on the {n}x{n} grid: {counts}")
    max_build = max(r["sizes"][str(n)]["build_cpu_s"] for r in results for n in sizes)
    cmdline = (f"python -m benchmarks.bdd_backends --repeats {args.repeats} --sizes {args.sizes} "
               f"--obstacles {args.obstacles}")
    lines = [
        f"# BDD back ends: grid-world game, robot and {args.obstacles} obstacle(s)",
        "",
        f"`{cmdline}`: medians of {args.repeats} runs, a fresh manager each, of the wall and the",
        "CPU time (process time: all threads; less disturbed by other load on the machine) of",
        "the three fixpoints (safety νZ, reachability μY, forward reachability μR); building",
        f"the relations took at most {max_build:.3f} s CPU everywhere.  RSS is the peak of the",
        "configuration's own process; `&` is one cached `f & g` on tiny functions, i.e. the",
        "per-call cost of the adapter and the binding.",
        "",
        "| back end | " + " | ".join(f"{n}×{n} wall / CPU (s)" for n in sizes)
        + " | `&` (ns) | RSS (MB) |",
        "|---|" + "---:|" * (len(sizes) + 2),
    ]
    for r in results:
        cells = [f"{r['sizes'][str(n)]['solve_s']:.2f} / {r['sizes'][str(n)]['solve_cpu_s']:.2f}"
                 for n in sizes]
        lines.append(f"| {r['config']} | " + " | ".join(cells)
                     + f" | {r['and_ns']:.0f} | {r['peak_rss_mb']:.0f} |")
    lines += ["", "| grid | BDD variables | \\|W\\| | \\|A\\| | \\|R\\| "
              "| largest BDD (nodes, first back end) |", "|---|" + "---:|" * 5]
    for n in sizes:
        s = results[0]["sizes"][str(n)]
        lines.append(f"| {n}×{n} | {s['vars']} | {s['W']} | {s['A']} | {s['R']} "
                     f"| {s['nodes']} |")
    text = "\n".join(lines) + "\n"
    if not args.config:
        REPORT.parent.mkdir(parents=True, exist_ok=True)
        REPORT.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
