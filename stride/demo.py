"""`make demo`: the main job on its embedded defaults.

Every specification bundled in ``examples/`` is loaded, encoded and solved; a realizable one
gets its explicit controller extracted and minimised, an unrealizable one its unrealizable core
and the environment's counter-play.  The demo grows with the project (missions compiled to
certified C and Python controllers, simulated and rendered) as those stages land.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from stride.compiler.core import unrealizable_core
from stride.compiler.counter import CounterStrategy
from stride.compiler.pipeline import check, load
from stride.compiler.strategy import extract, minimise
from stride.dsl.diagnostics import StrideError, render_all

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SUFFIXES = (".stride", ".structuredslugs", ".slugsin")


def _examples() -> list[Path]:
    return sorted(p for p in EXAMPLES.iterdir() if p.suffix in SUFFIXES)


def run_one(path: Path) -> None:
    t0 = time.perf_counter()
    game = load(path)
    result = check(game, strategy=True)
    solved = time.perf_counter() - t0
    verdict = "realizable" if result.realizable else "UNREALIZABLE"
    print(f"\n== {path.name}: {verdict} in {solved:.3f} s "
          f"({len(game.env_vars)} inputs, {len(game.sys_vars)} outputs, "
          f"{result.sym.stats['bdd_vars']} BDD variables, back end {result.backend})")
    if result.realizable:
        machine, stats = extract(result.solution)
        small = minimise(machine)
        print(f"   controller: {machine.num_nodes} nodes, {machine.num_edges} edges "
              f"({small.num_nodes} after minimisation), extracted in {stats.seconds:.3f} s")
        return
    core = unrealizable_core(result.sym, result.solution.init_semantics)
    print(f"   unrealizable core ({len(core.guarantees)} guarantees, {core.solves} solves):")
    for _, _, c in core.guarantees:
        print(f"     - {c.label}" + (f"  [{c.span}]" if c.span else ""))
    if core.assumptions:
        print("   assumptions the system relies on:")
        for _, _, c in core.assumptions:
            print(f"     - {c.label}" + (f"  [{c.span}]" if c.span else ""))
    play = CounterStrategy(result.sym).play(result.solution.init_semantics, max_steps=12)
    print(f"   the environment wins ({play.outcome}):")
    for k, step in enumerate(play.steps):
        marker = "  <- loop" if play.loop_start == k else ""
        values = ", ".join(f"{n}={v}" for n, v in step.values.items())
        print(f"     {k:2d}: {values}{marker}")


def main() -> int:
    examples = _examples()
    print(f"stride demo: {len(examples)} bundled specifications in {EXAMPLES}")
    failures = 0
    for path in examples:
        try:
            run_one(path)
        except StrideError as err:
            failures += 1
            print(render_all(err.diagnostics), file=sys.stderr)
    print(f"\nstride demo: done, {len(examples) - failures} of {len(examples)} "
          f"specifications processed. `stride --help` lists the commands.")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
