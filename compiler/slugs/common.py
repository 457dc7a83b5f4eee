"""What both SLUGS input formats share: sections, their reading rules, and variable access rules.

A SLUGS file is a sequence of lines; a line ``[NAME]`` opens a section, lines whose first
non-blank character is ``#`` are comments, blank lines are ignored, and a section may be opened
several times (its lines accumulate).  ``[INPUT]``/``[OUTPUT]`` declare the environment's and the
system's variables; the six formula sections hold one conjunct per line (thesis eq. 2.7):

    (θe ∧ □ρe ∧ ⋀i □◇Ji) → (θs ∧ □ρs ∧ ⋀j □◇Gj)

SLUGS restricts what each formula section may read (``GR1Context`` in SLUGS' sources), which the
IR contract (``compiler/ir.py``) states the same way:

======================  ===========================================================
section                 may mention
======================  ===========================================================
``ENV_INIT``            current inputs
``SYS_INIT``            current inputs and outputs
``ENV_TRANS``           current inputs and outputs, next inputs
``SYS_TRANS``           everything
``ENV_LIVENESS``        current inputs and outputs, next inputs
``SYS_LIVENESS``        everything
======================  ===========================================================
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from stride.compiler.ir import Owner, Section
from stride.dsl.diagnostics import DiagnosticBag, Span

FORMULA_SECTIONS: dict[str, Section] = {s.slugs_name: s for s in Section}
DECLARATION_SECTIONS: dict[str, Owner] = {"INPUT": "env", "OUTPUT": "sys"}
UNSUPPORTED_SECTIONS = ("OBSERVABLE_INPUT", "UNOBSERVABLE_INPUT", "CONTROLLABLE_INPUT")

MAX_ERRORS = 100
"""Stop collecting diagnostics after this many (the rest of the file is still read)."""


@dataclass(frozen=True)
class Line:
    """One content line of a SLUGS file: its section header name, 1-based number and text."""

    section: str
    number: int
    text: str
    """The raw line, without its line break."""
    start: int
    """1-based column of the first non-blank character."""
    end: int
    """1-based column of the last non-blank character."""

    def span(self, file: str) -> Span:
        return Span(file, self.number, self.start, self.number, self.end)


def read_lines(text: str, file: str, bag: DiagnosticBag) -> Iterator[Line]:
    """The content lines of ``text`` with the section each belongs to.

    Unknown section headers and content before the first header are reported into ``bag``;
    lines of an unknown section are skipped.
    """
    section = ""
    known = True
    for number, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if not stripped or stripped[0] == "#":
            continue
        start = len(raw) - len(raw.lstrip()) + 1
        end = len(raw.rstrip())
        if stripped[0] == "[":
            name = stripped[1:-1].strip() if stripped.endswith("]") else ""
            span = Span(file, number, start, number, end)
            if not stripped.endswith("]") or not name:
                bag.error(f"malformed section header '{stripped}'", span,
                          hint="a section header looks like '[SYS_TRANS]'")
                known = False
            elif name in UNSUPPORTED_SECTIONS:
                bag.error(f"section [{name}] (partial observability) is not supported", span)
                known = False
            elif name not in FORMULA_SECTIONS and name not in DECLARATION_SECTIONS:
                bag.error(f"unknown section '[{name}]'", span,
                          hint="sections are [INPUT], [OUTPUT], [ENV_INIT], [SYS_INIT], "
                               "[ENV_TRANS], [SYS_TRANS], [ENV_LIVENESS] and [SYS_LIVENESS]")
                known = False
            else:
                section, known = name, True
            continue
        if not section and known:
            bag.error("a line outside any section", Span(file, number, start, number, end),
                      hint="start the file with a section header such as '[INPUT]'")
            known = False
            continue
        if known and section:
            yield Line(section, number, raw, start, end)


def access_error(section: Section, owner: Owner, primed: bool) -> str | None:
    """Why a variable of ``owner`` (primed or not) may not appear in ``section``, or None."""
    if section is Section.ENV_INIT:
        if primed:
            return "initial conditions cannot mention next values"
        if owner == "sys":
            return "ENV_INIT may only mention inputs"
    elif section is Section.SYS_INIT:
        if primed:
            return "initial conditions cannot mention next values"
    elif section in (Section.ENV_SAFETY, Section.ENV_LIVENESS):
        if primed and owner == "sys":
            return f"{section.slugs_name} cannot mention the next value of an output"
    return None


def conjunct_label(section: Section, line: int) -> str:
    """The provenance label of the conjunct written on ``line`` of ``section``."""
    return f"{section.slugs_name} line {line}"
