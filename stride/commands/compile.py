"""``stride compile FILE -o DIR``: a certified controller as C, Python, JSON (and DOT)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from stride.commands.common import add_solver_options, progress_printer
from stride.compiler.emit import write
from stride.compiler.emit.build import compile_file
from stride.compiler.ir import InitSemantics


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "compile",
        help="synthesise, certify and emit a controller",
        description=(
            "Solve a realizable specification, extract its controller, certify it against the "
            "game (independently of the solver) and write DIR/NAME.h, .c, .py, .json and, for "
            "small machines, .dot. Exit status 1 for an unrealizable specification."
        ),
    )
    p.add_argument("file", help="specification file")
    p.add_argument("-o", "--output", default=".", help="output directory (default: .)")
    p.add_argument("--name", help="controller name (default: the file's stem)")
    p.add_argument("--no-minimise", action="store_true", help="keep the machine as extracted")
    p.add_argument("--dot", choices=("auto", "yes", "no"), default="auto",
                   help="write DOT (auto: machines up to 200 nodes)")
    p.add_argument("--no-annotate", action="store_true",
                   help="leave the source path out of the files (stable golden files)")
    p.add_argument("--no-rival", action="store_true",
                   help="on a large game, do not also compile it in a second process under "
                        "the other sifted order (the first machine wins; the same machine "
                        "either way)")
    add_solver_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from stride.compiler.emit.build import Unrealizable
    from stride.dsl.diagnostics import render_all, use_colour

    progress = progress_printer(args)
    try:
        out = compile_file(
            args.file, args.name, backend=args.bdd, init=InitSemantics(args.init),
            ordering=args.order, minimised=not args.no_minimise,
            annotate=not args.no_annotate,
            dot={"auto": None, "yes": True, "no": False}[args.dot], progress=progress,
            rival=not args.no_rival,
        )
    except Unrealizable as err:
        print(render_all(err.diagnostics, colour=use_colour(sys.stderr)), file=sys.stderr)
        return 1
    paths = write(out.files, Path(args.output))
    t = out.tables
    print(f"{args.file}: controller {t.name}: {t.num_nodes} nodes, {t.num_edges} edges, "
          f"{t.bytes_per_edge():.2f} table bytes per edge")
    print(f"  certified  {out.report.reachable} reachable nodes in {out.report.seconds:.3f} s")
    print("  time       " + ", ".join(f"{k} {v:.3f} s" for k, v in out.timings.items())
          + (" (solved by the rival process: the order sifted after the build)"
             if out.by_rival else ""))
    for path in paths:
        print(f"  wrote      {path}")
    return 0
