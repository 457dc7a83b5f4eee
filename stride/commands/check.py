"""``stride check FILE``: realizability of a game, with time and BDD statistics."""

from __future__ import annotations

import argparse
import json

from stride.commands.common import add_solver_options, progress_printer
from stride.compiler.ir import InitSemantics
from stride.compiler.pipeline import check, load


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
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (realizable, seconds, backend, statistics)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    progress = None if args.json else progress_printer(args)
    game = load(args.file)
    result = check(game, backend=args.bdd, init=InitSemantics(args.init), ordering=args.order,
                   strategy=False, progress=progress)
    summary = result.summary()
    if args.json:
        print(json.dumps(summary, sort_keys=True))
        return 0
    verdict = "REALIZABLE" if result.realizable else "UNREALIZABLE"
    bdd = summary["bdd"]
    assert isinstance(bdd, dict)
    print(f"{args.file}: {verdict} ({summary['init']} initial semantics)")
    print(f"  time       {summary['seconds']:.3f} s "
          f"(encode {result.timings['encode']:.3f} s, solve {result.timings['solve']:.3f} s)")
    print(f"  back end   {result.backend}, {bdd['bdd_vars']} BDD variables, "
          f"winning region {bdd['winning_nodes']} nodes, peak {bdd['peak_live_nodes']} live nodes")
    print(f"  variables  {len(game.env_vars)} inputs, {len(game.sys_vars)} outputs")
    return 0
