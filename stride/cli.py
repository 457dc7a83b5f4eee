"""The ``stride`` command line.

Each subcommand lives in its own module under ``stride/commands`` and registers itself here; a
subcommand appears only once it works. User errors are reported through stride's diagnostics
(``file:line:col``, the line, a caret), never as a traceback.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Callable, Sequence

import stride
from stride.dsl.diagnostics import (
    Diagnostic,
    StrideError,
    StrideWarning,
    render_all,
    use_colour,
)

Command = Callable[[argparse.Namespace], int]

# (name, module) pairs; each module defines ``register(subparsers) -> None`` which sets
# ``func`` on its parser.
_COMMANDS: list[str] = ["check", "export", "compile", "explain", "coordinate", "render",
                        "simulate"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="stride",
        description=(
            "stride compiles mission files and GR(1) specifications into certified controllers."
        ),
    )
    parser.add_argument("--version", action="version", version=f"stride {stride.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    import importlib

    for name in _COMMANDS:
        module = importlib.import_module(f"stride.commands.{name}")
        module.register(sub)
    return parser


def _report(diagnostics: Sequence[Diagnostic]) -> None:
    print(render_all(diagnostics, colour=use_colour(sys.stderr)), file=sys.stderr)


def _show_warnings(caught: list[warnings.WarningMessage]) -> None:
    """Render the :class:`StrideWarning` diagnostics a command raised, each once; other
    warnings go to the usual handler."""
    seen: list[Diagnostic] = []
    for w in caught:
        if isinstance(w.message, StrideWarning):
            if w.message.diagnostic not in seen:
                seen.append(w.message.diagnostic)
        else:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno, w.file, w.line)
    if seen:
        _report(seen)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Command | None = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 0
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", StrideWarning)
            try:
                return func(args)
            finally:
                _show_warnings(caught)
    except StrideError as err:
        _report(err.diagnostics)
        return 2
    except MemoryError as err:
        detail = f" ({err})" if str(err) else ""
        _report([Diagnostic.error(
            f"the BDD back end ran out of memory{detail}",
            hint="try the other back end (--bdd cudd reorders dynamically when an --order is "
                 "given) or another variable order (--order sift|interleave|declaration)",
        )])
        return 3
    except KeyboardInterrupt:
        print("stride: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except OSError as err:
        # a path the user gave cannot be read or written (an output directory that is a
        # file, a full disk, no permission): say which and why, without a traceback
        where = f" '{err.filename}'" if err.filename else ""
        _report([Diagnostic.error(
            f"cannot use{where}: {err.strerror or err}",
            hint="check the paths given on the command line (an output directory must not "
                 "be an existing file) and their permissions",
        )])
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
