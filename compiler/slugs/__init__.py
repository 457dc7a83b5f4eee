"""SLUGS formats: .structuredslugs and .slugsin importers and exporters.

``load_game(path)`` reads either format (chosen by the file's suffix); ``parse_structuredslugs``
and ``parse_slugsin`` read texts; ``to_structuredslugs`` and ``to_slugsin`` write games back.
"""

from __future__ import annotations

import os
from pathlib import Path

from stride.compiler.ir import Game
from stride.compiler.slugs.export import to_slugsin, to_structuredslugs
from stride.compiler.slugs.slugsin import parse_slugsin
from stride.compiler.slugs.structured import parse_structuredslugs
from stride.dsl.diagnostics import SOURCES, Diagnostic, StrideError

__all__ = ["load_game", "parse_slugsin", "parse_structuredslugs", "to_slugsin",
           "to_structuredslugs"]

_READERS = {".structuredslugs": parse_structuredslugs, ".slugsin": parse_slugsin}


def load_game(path: str | os.PathLike[str]) -> Game:
    """The game in the SLUGS file at ``path`` (``.structuredslugs`` or ``.slugsin``).

    A missing or unreadable file, an unknown suffix or bad content raises
    :class:`~stride.dsl.diagnostics.StrideError`.
    """
    p = Path(path)
    reader = _READERS.get(p.suffix)
    if reader is None:
        raise StrideError(Diagnostic.error(
            f"{p}: not a SLUGS file (expected a .structuredslugs or .slugsin suffix)"))
    try:
        data = p.read_bytes()
    except OSError as err:
        raise StrideError(Diagnostic.error(f"cannot read {p}: {err.strerror or err}")) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise StrideError(Diagnostic.error(
            f"{p}: not UTF-8 text (byte {err.start} cannot be decoded)")) from None
    SOURCES.register(str(p), text)
    return reader(text, str(p))
