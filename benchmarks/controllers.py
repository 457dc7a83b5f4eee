"""Controllers: step latency (C, Python), table size, emit and certify time at thesis scale.

A 20,000-node machine (the thesis' navigation planner size) is built explicitly for a ring game
(environment ``x`` walks a ring of 100 cells, the system's ``y`` accumulates ``x`` modulo 200);
it is certified against that game independently of the solver, emitted, and stepped along a
random allowed walk.  The full run also compiles the thesis' navigation spec.
"""

from __future__ import annotations

import random
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from stride.compiler.certify import certify
from stride.compiler.emit import build_tables, emit, write
from stride.compiler.ir import (
    Add,
    And,
    Compare,
    Conjunct,
    Const,
    Game,
    IntDomain,
    Ite,
    Or,
    Sub,
    Var,
    Variable,
)
from stride.compiler.machine import Machine
from stride.runtime.controller import find_compiler

N, M = 100, 200


def ring_game(n: int = N, m: int = M) -> Game:
    x, xn, y, yn = Var("x"), Var("x", True), Var("y"), Var("y", True)
    step = Or((Compare("=", xn, x), Compare("=", xn, Add(x, Const(1))),
               Compare("=", xn, Sub(x, Const(1))),
               And((Compare("=", x, Const(n - 1)), Compare("=", xn, Const(0)))),
               And((Compare("=", x, Const(0)), Compare("=", xn, Const(n - 1))))))
    total = Add(y, xn)
    acc = Compare("=", yn, Ite(Compare(">=", total, Const(m)), Sub(total, Const(m)), total))
    return Game("ring", (Variable("x", IntDomain(0, n - 1), "env"),
                         Variable("y", IntDomain(0, m - 1), "sys")),
                env_init=(Conjunct(Compare("=", x, Const(0)), label="start"),),
                sys_init=(Conjunct(Compare("=", y, Const(0)), label="start"),),
                env_safety=(Conjunct(step, label="walk"),),
                sys_safety=(Conjunct(acc, label="accumulate"),),
                env_liveness=(Conjunct(Compare("!=", x, Const(0)), label="move"),),
                sys_liveness=(Conjunct(Or((Compare("=", y, Const(0)),
                                           Compare("!=", x, Const(0)))), label="rest"),))


def ring_machine(n: int = N, m: int = M) -> Machine:
    game = ring_game(n, m)
    index = {(x, y): x * m + y for x in range(n) for y in range(m)}
    values = tuple((x, y) for x in range(n) for y in range(m))
    edges = []
    for x, y in values:
        succ = sorted({x, (x + 1) % n, (x - 1) % n})
        edges.append(tuple(((xn,), index[(xn, (y + xn) % m)]) for xn in succ))
    return Machine(game.variables, ("x",), ("y",), values, (0,) * len(values), tuple(edges),
                   (index[(0, 0)],))


C_BENCH = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "ring.h"
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec * 1e9 + (double)t.tv_nsec; }
int main(void) {
  static int32_t walk[1 << 16];
  int n = 0; long v;
  while (n < (1 << 16) && scanf("%ld", &v) == 1) walk[n++] = (int32_t)v;
  ring_ctrl c; ring_inputs in; ring_outputs out; long sum = 0;
  in.x = walk[0];
  if (ring_init(&c, &in, &out) != RING_OK) return 1;
  for (int rep = 0; rep < 41; rep++) {
    uint32_t start = c.node; double t0 = now();
    for (int k = 1; k < n; k++) {
      in.x = walk[k];
      if (ring_step(&c, &in, &out) != RING_OK) return 2;
      sum += out.y;
    }
    double t1 = now(); printf("%.3f\n", (t1 - t0) / (n - 1));
    ring_set_node(&c, start);
  }
  fprintf(stderr, "%ld\n", sum);
  return 0;
}
"""


def _walk(machine: Machine, steps: int, seed: int = 1) -> list[int]:
    rng = random.Random(seed)
    node = machine.initial[0]
    walk = [machine.values[node][0]]
    for _ in range(steps):
        lbl, node = rng.choice(machine.edges[node])
        walk.append(lbl[0])
    return walk  # type: ignore[return-value]


def main(quick: bool) -> str:
    lines = ["# Controllers: emitted tables, step latency, certification", ""]
    t0 = time.perf_counter()
    machine = ring_machine()
    game = ring_game()
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    report = certify(game, machine)
    t_cert = time.perf_counter() - t0
    t0 = time.perf_counter()
    tables = build_tables(machine, "ring")
    files = emit(machine, "ring", tables=tables)
    t_emit = time.perf_counter() - t0
    bpe = tables.bytes_per_edge()
    walk = _walk(machine, 5000 if quick else 50000)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        write(files, d)
        (d / "bench.c").write_text(C_BENCH)
        cc = find_compiler()
        subprocess.run([cc, "-std=c99", "-O2", "-I", str(d), str(d / "bench.c"),
                        str(d / "ring.c"), "-o", str(d / "bench")], check=True)
        # the walk starts at the initial node; the harness resets to it between passes
        proc = subprocess.run([str(d / "bench")], input=" ".join(map(str, walk)),
                              capture_output=True, text=True, check=True)
        c_ns = statistics.median(float(s) for s in proc.stdout.split())
        import importlib.util
        spec = importlib.util.spec_from_file_location("ring_bench", d / "ring.py")
        assert spec and spec.loader
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        ctrl = mod.Controller()
        steps = [{"x": x} for x in walk]
        per = []
        for _ in range(5 if quick else 15):
            ctrl.init(steps[0])
            t = time.perf_counter()
            for s in steps[1:]:
                ctrl.step(s)
            per.append((time.perf_counter() - t) / (len(steps) - 1) * 1e9)
        py_ns = statistics.median(per)
        from stride.runtime.controller import load
        rt = load(d / "ring.json", "python")
        rt.init(steps[0])
        t = time.perf_counter()
        for s in steps[1:2001]:
            rt.step(s)
        rt_ns = (time.perf_counter() - t) / 2000 * 1e9
    lines += [
        "## Targets", "",
        "| target | goal | measured | met |", "| --- | --- | --- | --- |",
        f"| C median step, {machine.num_nodes} nodes | ≤ 100 ns | {c_ns:.1f} ns | "
        f"{'yes' if c_ns <= 100 else 'no'} |",
        f"| Python median step (generated module) | ≤ 5 µs | {py_ns / 1000:.2f} µs | "
        f"{'yes' if py_ns <= 5000 else 'no'} |",
        f"| table bytes per edge | ≤ 16 | {bpe:.2f} | {'yes' if bpe <= 16 else 'no'} |",
        f"| emit + certify, {machine.num_nodes} nodes | < 5 s | {t_emit + t_cert:.2f} s "
        f"(emit {t_emit:.2f}, certify {t_cert:.2f}) | {'yes' if t_emit + t_cert < 5 else 'no'} |",
        "",
        "## Details", "",
        f"- ring machine: {machine.num_nodes} nodes, {machine.num_edges} edges, built in "
        f"{t_build:.2f} s; certify stages: "
        + ", ".join(f"{k} {v:.3f} s" for k, v in report.timings.items()),
        f"- C tables {sum(tables.table_bytes().values())} bytes: " + ", ".join(
            f"{k} {v}" for k, v in tables.table_bytes().items()),
        f"- Python step through the runtime wrapper (`stride.runtime.controller`): "
        f"{rt_ns / 1000:.2f} µs",
        f"- C step median over 41 passes of a {len(walk) - 1}-step random walk, `{cc} -O2`",
    ]
    if not quick:
        lines += ["", "## Thesis navigation planner", ""]
        from stride.compiler.emit.build import compile_file
        spec_path = (Path(__file__).resolve().parents[2] / "shared" / "benchmarks"
                     / "thesis-specs" / "navigation"
                     / "Belief_Evasion_coarse_cdc_map.structuredslugs")
        if spec_path.exists():
            for minimised in (False, True):
                out = compile_file(spec_path, "nav", minimised=minimised)
                lines.append(
                    f"- {'minimised' if minimised else 'as extracted'}: "
                    f"{out.tables.num_nodes} nodes, {out.tables.num_edges} edges, "
                    f"{out.tables.bytes_per_edge():.2f} bytes/edge; " + ", ".join(
                        f"{k} {v:.2f} s" for k, v in out.timings.items()))
        else:
            lines.append("- spec not found; skipped")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    import sys
    print(main("--quick" in sys.argv))
