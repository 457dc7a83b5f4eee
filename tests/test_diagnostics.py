from __future__ import annotations

import re

from stride.dsl.diagnostics import (
    Diagnostic,
    DiagnosticBag,
    Note,
    SourceCache,
    Span,
    StrideError,
    render,
    render_all,
)


def _sources() -> SourceCache:
    s = SourceCache()
    s.register("m.stride", "mission demo\nplace a = (3, 4)\nplace b = (99, 1)\n")
    return s


def test_render_has_location_line_and_carets() -> None:
    d = Diagnostic.error(
        "cell (99, 1) is outside the 13x7 grid",
        Span("m.stride", 3, 11, 3, 17),
        hint="columns run 0..12",
    )
    text = render(d, sources=_sources())
    lines = text.splitlines()
    assert lines[0] == "m.stride:3:11: error: cell (99, 1) is outside the 13x7 grid"
    assert lines[1] == "   3 | place b = (99, 1)"
    assert lines[2] == "     |           ^~~~~~~"
    assert lines[3] == "  hint: columns run 0..12"
    assert "\033[" not in text


def test_colour_only_when_asked() -> None:
    d = Diagnostic.error("bad", Span.point("m.stride", 1, 1))
    assert "\033[" in render(d, colour=True, sources=_sources())


def test_notes_point_at_second_site() -> None:
    d = Diagnostic.error(
        "place 'a' defined twice",
        Span("m.stride", 2, 7, 2, 7),
        notes=[Note("first defined here", Span("m.stride", 1, 1, 1, 7))],
    )
    text = render(d, sources=_sources())
    assert re.search(r"note: m\.stride:1:1: first defined here", text)


def test_bag_sorts_by_position_and_counts() -> None:
    bag = DiagnosticBag()
    bag.error("second", Span.point("m.stride", 3, 1))
    bag.error("first", Span.point("m.stride", 2, 5))
    try:
        bag.raise_if_errors()
    except StrideError as err:
        assert [d.message for d in err.diagnostics] == ["first", "second"]
        assert render_all(err.diagnostics, sources=_sources()).endswith("2 errors")
    else:  # pragma: no cover
        raise AssertionError("no error raised")


def test_span_merge_and_missing_file() -> None:
    a = Span("f", 1, 5, 1, 8)
    b = Span("f", 2, 1, 2, 3)
    assert a.merge(b) == Span("f", 1, 5, 2, 3)
    d = Diagnostic.error("x", Span.point("/nonexistent/file.stride", 1, 1))
    assert render(d).splitlines() == ["/nonexistent/file.stride:1:1: error: x"]
