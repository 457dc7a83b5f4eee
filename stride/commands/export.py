"""``stride export FILE --to slugsin|structuredslugs``: write a game in a SLUGS format."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from stride.compiler.pipeline import load
from stride.compiler.slugs import to_slugsin, to_structuredslugs
from stride.dsl.diagnostics import Diagnostic, StrideError

_WRITERS = {"slugsin": to_slugsin, "structuredslugs": to_structuredslugs}


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "export",
        help="write a game as .slugsin or .structuredslugs",
        description="Read a specification and write the same game in one of SLUGS' formats, "
                    "to cross-check it with SLUGS or to pass it to other tools.",
    )
    p.add_argument("file", help="specification file")
    p.add_argument("--to", choices=sorted(_WRITERS), required=True, help="output format")
    p.add_argument("-o", "--output", help="output file (default: standard output)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    game = load(args.file)
    text = _WRITERS[args.to](game)
    if args.output is None:
        sys.stdout.write(text)
        return 0
    out = Path(args.output)
    try:
        out.write_text(text, encoding="utf-8")
    except OSError as err:
        raise StrideError(Diagnostic.error(f"cannot write {out}: {err.strerror or err}")) from None
    print(f"wrote {out} ({len(text.encode())} bytes, {args.to})", file=sys.stderr)
    return 0
