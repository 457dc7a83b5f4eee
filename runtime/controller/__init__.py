"""Run emitted controllers: the Python module or the C code (ctypes), behind one interface.

    from stride.runtime.controller import load
    ctrl = load("generated/traffic/traffic.json", backend="c")   # or "python"
    out = ctrl.init({"car1": False, "car2": False})
    out = ctrl.step({"car1": True, "car2": False})

``load`` takes the controller's JSON file (its metadata and graph) or any sibling file
(``.py``, ``.c``, ``.h``); the C form is compiled on demand into a cache (``$STRIDE_CACHE`` or
``~/.cache/stride/controllers``, keyed by the sources' hash) unless ``library=`` names a prebuilt
shared library.
"""

from __future__ import annotations

from pathlib import Path

from stride.runtime.controller.backends import (
    CBackend,
    PythonBackend,
    build_library,
    cache_dir,
    find_compiler,
)
from stride.runtime.controller.controller import Controller, Outputs, Status, Violation
from stride.runtime.controller.meta import (
    AssumptionViolation,
    BadInput,
    ControllerError,
    ControllerInfo,
    NoSafeAction,
    read_info,
)

__all__ = [
    "AssumptionViolation", "BadInput", "Controller", "ControllerError", "ControllerInfo",
    "NoSafeAction", "Outputs", "Status", "Violation", "build_library", "cache_dir",
    "find_compiler", "load", "read_info",
]

BACKENDS = ("python", "c")


def load(path: str | Path, backend: str | None = None, *, library: str | Path | None = None,
         cache: str | Path | None = None, compiler: str | None = None) -> Controller:
    """A controller from its files; ``backend`` is ``"python"`` or ``"c"`` (default: ``"c"``
    for a ``.c``/``.h`` path or when ``library`` is given, ``"python"`` otherwise)."""
    p = Path(path)
    if p.suffix not in (".json", ".py", ".c", ".h", ".so"):
        raise ControllerError(f"{p}: expected a controller's .json, .py, .c or .h file")
    base = p.with_suffix("")
    if backend is None:
        backend = "c" if p.suffix in (".c", ".h", ".so") or library is not None else "python"
    if backend not in BACKENDS:
        raise ControllerError(f"unknown backend {backend!r}; the backends are python, c")
    json_path = base.with_suffix(".json")
    if not json_path.exists():
        raise ControllerError(f"{json_path}: missing (the runtime reads the controller's JSON)")
    info = read_info(json_path)
    if backend == "python":
        py = base.with_suffix(".py")
        if not py.exists():
            raise ControllerError(f"{py}: missing")
        return Controller(info, PythonBackend(py))
    if library is None and p.suffix == ".so":
        library = p
    if library is not None:
        lib = Path(library)
        if not lib.exists():
            raise ControllerError(f"{lib}: no such shared library")
    else:
        src = base.with_suffix(".c")
        if not src.exists():
            raise ControllerError(f"{src}: missing")
        lib = build_library(src, cache=Path(cache) if cache else None, compiler=compiler)
    return Controller(info, CBackend(info, lib))
