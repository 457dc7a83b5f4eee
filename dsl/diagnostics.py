"""Source spans and diagnostics: how every part of stride reports a user's mistake.

Error data is kept apart from error display (see docs/architecture.md): a :class:`Diagnostic`
holds the facts — severity, message, the :class:`Span` it is about, notes and a hint — and
:func:`render` turns it into ``file:line:col: error: message``, the source line and a caret
underline, coloured only when writing to a terminal.
"""

from __future__ import annotations

import enum
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import TextIO


@dataclass(frozen=True, order=True)
class Span:
    """A region of a source file; lines and columns count from 1, ``end_column`` is inclusive."""

    file: str
    line: int
    column: int
    end_line: int
    end_column: int

    @staticmethod
    def point(file: str, line: int, column: int) -> Span:
        return Span(file, line, column, line, column)

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"

    def merge(self, other: Span) -> Span:
        """The smallest span covering both (same file)."""
        start = min((self.line, self.column), (other.line, other.column))
        end = max((self.end_line, self.end_column), (other.end_line, other.end_column))
        return Span(self.file, start[0], start[1], end[0], end[1])


class Severity(enum.Enum):
    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


@dataclass(frozen=True)
class Note:
    message: str
    span: Span | None = None


@dataclass(frozen=True)
class Diagnostic:
    severity: Severity
    message: str
    span: Span | None = None
    notes: tuple[Note, ...] = ()
    hint: str | None = None

    @staticmethod
    def error(
        message: str,
        span: Span | None = None,
        *,
        notes: Iterable[Note] = (),
        hint: str | None = None,
    ) -> Diagnostic:
        return Diagnostic(Severity.ERROR, message, span, tuple(notes), hint)

    @staticmethod
    def warning(
        message: str,
        span: Span | None = None,
        *,
        notes: Iterable[Note] = (),
        hint: str | None = None,
    ) -> Diagnostic:
        return Diagnostic(Severity.WARNING, message, span, tuple(notes), hint)

    def sort_key(self) -> tuple[str, int, int, str]:
        if self.span is None:
            return ("", 0, 0, self.message)
        return (self.span.file, self.span.line, self.span.column, self.message)


class StrideWarning(UserWarning):
    """A warning about user input that does not stop processing (a suspicious but legal
    formula).  Issued through Python's :mod:`warnings` (see :func:`warn`), so library users
    filter or catch it the usual way; the command line renders its diagnostic."""

    def __init__(self, diagnostic: Diagnostic) -> None:
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic


def warn(message: str, span: Span | None = None, *, hint: str | None = None) -> None:
    """Issue a :class:`StrideWarning` for ``span``."""
    import warnings

    warnings.warn(StrideWarning(Diagnostic.warning(message, span, hint=hint)), stacklevel=2)


class StrideError(Exception):
    """Raised with one or more diagnostics when user input cannot be processed."""

    def __init__(self, diagnostics: Diagnostic | Sequence[Diagnostic]) -> None:
        if isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics: list[Diagnostic] = sorted(diagnostics, key=Diagnostic.sort_key)
        super().__init__("; ".join(d.message for d in self.diagnostics))


@dataclass
class DiagnosticBag:
    """Collects several diagnostics in one run (sorted by position when raised)."""

    items: list[Diagnostic] = field(default_factory=list)

    def add(self, diagnostic: Diagnostic) -> None:
        self.items.append(diagnostic)

    def error(
        self,
        message: str,
        span: Span | None = None,
        *,
        notes: Iterable[Note] = (),
        hint: str | None = None,
    ) -> None:
        self.items.append(Diagnostic.error(message, span, notes=notes, hint=hint))

    @property
    def has_errors(self) -> bool:
        return any(d.severity is Severity.ERROR for d in self.items)

    def raise_if_errors(self) -> None:
        if self.has_errors:
            raise StrideError(self.items)


# ---------------------------------------------------------------------------------------------
# Rendering

_COLOURS = {
    Severity.ERROR: "\033[1;31m",
    Severity.WARNING: "\033[1;33m",
    Severity.NOTE: "\033[1;36m",
}
_BOLD, _RESET, _BLUE = "\033[1m", "\033[0m", "\033[1;34m"


class SourceCache:
    """File texts by name, so a renderer can quote lines; texts may be registered in memory."""

    def __init__(self) -> None:
        self._texts: dict[str, list[str] | None] = {}

    def register(self, file: str, text: str) -> None:
        self._texts[file] = text.splitlines()

    def line(self, file: str, number: int) -> str | None:
        if file not in self._texts:
            try:
                with open(file, encoding="utf-8", errors="replace") as fh:
                    self._texts[file] = fh.read().splitlines()
            except OSError:
                self._texts[file] = None
        lines = self._texts[file]
        if lines is None or not 1 <= number <= len(lines):
            return None
        return lines[number - 1]


SOURCES = SourceCache()


def use_colour(stream: TextIO) -> bool:
    if os.environ.get("NO_COLOR"):
        return False
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def _excerpt(span: Span, sources: SourceCache, colour: str, reset: str) -> list[str]:
    text = sources.line(span.file, span.line)
    if text is None:
        return []
    text = text.expandtabs(1)
    gutter = f"{span.line:>4} | "
    start = max(span.column, 1)
    if span.end_line == span.line:
        end = max(span.end_column, start)
    else:
        end = max(len(text), start)
    end = min(end, max(len(text), start))
    carets = "^" + "~" * (end - start)
    pad = " " * (len(gutter) - 2) + "| "
    return [gutter + text, pad + " " * (start - 1) + colour + carets + reset]


def render(
    diagnostic: Diagnostic,
    *,
    colour: bool = False,
    sources: SourceCache | None = None,
) -> str:
    """``file:line:col: severity: message``, the source line, a caret underline, notes, hint."""
    sources = sources or SOURCES
    sev_c = _COLOURS[diagnostic.severity] if colour else ""
    bold = _BOLD if colour else ""
    reset = _RESET if colour else ""
    where = f"{diagnostic.span}: " if diagnostic.span else ""
    out = [f"{bold}{where}{reset}{sev_c}{diagnostic.severity.value}:{reset} "
           f"{bold}{diagnostic.message}{reset}"]
    if diagnostic.span:
        out += _excerpt(diagnostic.span, sources, sev_c, reset)
    for note in diagnostic.notes:
        nwhere = f"{note.span}: " if note.span else ""
        blue = _BLUE if colour else ""
        out.append(f"  {blue}note:{reset} {nwhere}{note.message}")
        if note.span:
            out += ["  " + line for line in _excerpt(note.span, sources, blue, reset)]
    if diagnostic.hint:
        out.append(f"  {bold}hint:{reset} {diagnostic.hint}")
    return "\n".join(out)


def render_all(
    diagnostics: Iterable[Diagnostic], *, colour: bool = False, sources: SourceCache | None = None
) -> str:
    items = sorted(diagnostics, key=Diagnostic.sort_key)
    text = "\n".join(render(d, colour=colour, sources=sources) for d in items)
    errors = sum(1 for d in items if d.severity is Severity.ERROR)
    if errors:
        text += f"\n{errors} error{'s' if errors != 1 else ''}"
    return text
