"""Options and helpers shared by subcommands."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

from stride.compiler.bdd import BACKENDS
from stride.compiler.ir import InitSemantics
from stride.compiler.order import ORDERINGS


def add_solver_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bdd", choices=BACKENDS, default="oxidd",
                   help="BDD back end (default: oxidd; cudd reorders dynamically when an --order "
                        "other than auto is given)")
    p.add_argument("--init", choices=[s.value for s in InitSemantics],
                   default=InitSemantics.FORALL_EXISTS.value,
                   help="initial-state semantics (default: forall-exists, as SLUGS)")
    p.add_argument("--order", choices=("auto", *ORDERINGS), default="auto",
                   help="BDD variable order heuristic (default: auto — the static interleaved "
                        "order, or a sifted one when the relations are large)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")


def progress_printer(args: argparse.Namespace) -> Callable[[str], None] | None:
    """Progress lines on stderr, each stamped with the elapsed time."""
    if getattr(args, "quiet", False):
        return None
    start = time.perf_counter()

    def emit(message: str) -> None:
        print(f"[{time.perf_counter() - start:7.2f}s] {message}", file=sys.stderr, flush=True)

    return emit
