"""stride.dsl — the mission language: grammar, parser, AST with spans, checks, diagnostics."""

from stride.dsl.diagnostics import Diagnostic, Note, Severity, Span, StrideError, render

__all__ = ["Diagnostic", "Note", "Severity", "Span", "StrideError", "render"]
