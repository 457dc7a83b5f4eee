"""``stride check FILE``: realizability of a game, with time and BDD statistics."""

from __future__ import annotations

import argparse
import json
import time

from stride.commands.common import add_solver_options, progress_printer
from stride.compiler.ir import InitSemantics
from stride.compiler.pipeline import check, load
from stride.compiler.strategy import extract, minimise
from stride.dsl.diagnostics import Diagnostic, StrideError


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "check",
        help="decide whether a specification is realizable",
        description=(
            "Decide realizability of a GR(1) specification (.structuredslugs, .slugsin). "
            "Exit status 0 for either verdict, non-zero for errors."
        ),
    )
    p.add_argument("file", help="specification file")
    add_solver_options(p)
    p.add_argument("--strategy", action="store_true",
                   help="also extract the explicit controller and report its size")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (realizable, seconds, backend, statistics)")
    p.add_argument("--refine", type=int, default=0, metavar="N",
                   help="belief missions: when unrealizable, split the belief regions the "
                        "counter-strategy exploits and solve again, up to N times (CEGAR, §3.4.1)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    progress = None if args.json else progress_printer(args)
    if args.refine < 0:
        raise StrideError(Diagnostic.error(
            f"--refine takes how many refinement steps to try at most, not {args.refine}",
            hint="e.g. stride check mission.stride --refine 4 (0 solves without refining)"))
    if args.refine:
        from stride.compiler.abstractions.refine import refine_command

        return refine_command(args, progress)
    t0 = time.perf_counter()
    game = load(args.file)
    load_seconds = time.perf_counter() - t0
    result = check(game, backend=args.bdd, init=InitSemantics(args.init), ordering=args.order,
                   strategy=args.strategy, progress=progress)
    result.timings = {"load": load_seconds, **result.timings}
    summary = result.summary()
    if args.strategy and result.realizable:
        t0 = time.perf_counter()
        machine, _ = extract(result.solution, progress=progress)
        small = minimise(machine)
        summary["strategy"] = {
            "nodes": machine.num_nodes,
            "edges": machine.num_edges,
            "minimised_nodes": small.num_nodes,
            "minimised_edges": small.num_edges,
            "seconds": round(time.perf_counter() - t0, 6),
        }
    if args.json:
        print(json.dumps(summary, sort_keys=True))
        return 0
    verdict = "REALIZABLE" if result.realizable else "UNREALIZABLE"
    bdd = summary["bdd"]
    assert isinstance(bdd, dict)
    print(f"{args.file}: {verdict} ({summary['init']} initial semantics)")
    t = result.timings
    print(f"  time       {summary['seconds']:.3f} s (load {t['load']:.3f} s, "
          f"encode {t['encode']:.3f} s, solve {t['solve']:.3f} s)")
    fell_back = f" (after {result.fallback_from} ran out of memory)" if result.fallback_from else ""
    print(f"  back end   {result.backend}{fell_back}, {bdd['bdd_vars']} BDD variables, "
          f"winning region {bdd['winning_nodes']} nodes, peak {bdd['peak_live_nodes']} live nodes")
    print(f"  variables  {len(game.env_vars)} inputs, {len(game.sys_vars)} outputs")
    strat = summary.get("strategy")
    if isinstance(strat, dict):
        print(f"  strategy   {strat['nodes']} nodes, {strat['edges']} edges "
              f"(minimised: {strat['minimised_nodes']} nodes, {strat['minimised_edges']} edges) "
              f"in {strat['seconds']:.3f} s")
    return 0
