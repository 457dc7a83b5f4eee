"""Controllers out: C header and source, Python module, JSON and DOT from a Machine.

    files = emit(machine, "traffic", Provenance(source="examples/traffic.slugsin"))
    write(files, Path("out"))

:func:`emit` returns ``{file name: text}``; the same machine, name and provenance give the same
bytes.  Tables and codes are described in :mod:`stride.compiler.emit.tables`.
"""

from __future__ import annotations

from pathlib import Path

from stride.compiler.emit.render import (
    DOT_MAX_NODES,
    Provenance,
    c_header_context,
    c_source_context,
    dot_context,
    json_context,
    python_context,
    render,
)
from stride.compiler.emit.tables import Tables, build_tables, identifier
from stride.compiler.machine import Machine

__all__ = ["DOT_MAX_NODES", "Provenance", "Tables", "build_tables", "emit", "identifier", "write"]


def emit(
    machine: Machine,
    name: str,
    provenance: Provenance | None = None,
    *,
    annotate: bool = True,
    dot: bool | None = None,
    tables: Tables | None = None,
) -> dict[str, str]:
    """Every file of the controller, by file name (``<name>.h``, ``.c``, ``.py``, ``.json`` and,
    for machines of at most :data:`DOT_MAX_NODES` nodes or when ``dot`` is true, ``.dot``).
    ``annotate=False`` drops the source path, for golden files."""
    prov = provenance or Provenance()
    t = tables or build_tables(machine, name)
    files = {
        f"{t.name}.h": render("controller.h.j2", c_header_context(t, prov, annotate)),
        f"{t.name}.c": render("controller.c.j2", c_source_context(t, prov, annotate)),
        f"{t.name}.py": render("controller.py.j2", python_context(t, prov, annotate)),
        f"{t.name}.json": render("controller.json.j2", json_context(t, machine, prov, annotate)),
    }
    if dot if dot is not None else t.num_nodes <= DOT_MAX_NODES:
        files[f"{t.name}.dot"] = render("controller.dot.j2", dot_context(t, prov, annotate))
    return files


def write(files: dict[str, str], directory: Path) -> list[Path]:
    """Write ``files`` into ``directory`` (created), returning the paths in name order."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for fname in sorted(files):
        path = directory / fname
        path.write_text(files[fname], encoding="utf-8", newline="\n")
        paths.append(path)
    return paths
