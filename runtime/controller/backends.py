"""The two forms of a controller behind one low-level interface.

A backend answers ``init``/``step`` with ``(status, outputs, message)``; status 0 OK, 1
ASSUMPTION_VIOLATED, 2 BAD_INPUT, as the generated code.
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path
from types import ModuleType
from typing import Any, Protocol

from stride.runtime.controller.meta import BadInput, ControllerError, ControllerInfo, Value

OK, ASSUMPTION_VIOLATED, BAD_INPUT = 0, 1, 2
Result = tuple[int, dict[str, Value] | None, str]

C_FLAGS = ("-std=c99", "-O2", "-shared", "-fPIC")


class Backend(Protocol):
    kind: str

    def init(self, inputs: Mapping[str, object]) -> Result: ...

    def step(self, inputs: Mapping[str, object]) -> Result: ...

    @property
    def node(self) -> int: ...

    def set_node(self, node: int) -> None: ...


class PythonBackend:
    """The generated Python module, imported from its file."""

    kind = "python"

    def __init__(self, path: Path) -> None:
        self.module = _import(path)
        self.ctrl = self.module.Controller()

    def init(self, inputs: Mapping[str, object]) -> Result:
        status, out, msg = self.ctrl.init_status(inputs)
        return int(status), out, str(msg)

    def step(self, inputs: Mapping[str, object]) -> Result:
        status, out, msg = self.ctrl.step_status(inputs)
        return int(status), out, str(msg)

    @property
    def node(self) -> int:
        return int(self.ctrl.node)

    def set_node(self, node: int) -> None:
        try:
            self.ctrl.set_node(node)
        except ValueError as err:
            raise BadInput(str(err)) from None


def _import(path: Path) -> ModuleType:
    name = f"_stride_controller_{hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:12]}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ControllerError(f"{path}: cannot import the controller module")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def cache_dir() -> Path:
    env = os.environ.get("STRIDE_CACHE")
    base = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return (base if env else base / "stride") / "controllers"


def find_compiler() -> str:
    for cand in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cand and shutil.which(cand):
            return cand
    raise ControllerError("no C compiler found (set CC, or install gcc or clang)")


def build_library(source: Path, *, cache: Path | None = None, compiler: str | None = None,
                  extra_flags: tuple[str, ...] = ()) -> Path:
    """Compile ``source`` (its header beside it) into a shared library in the cache, keyed by
    the sources' contents, the compiler and the flags; reused when present."""
    cc = compiler or find_compiler()
    header = source.with_suffix(".h")
    digest = hashlib.sha256()
    for part in (source.read_bytes(), header.read_bytes() if header.exists() else b"",
                 cc.encode(), " ".join(C_FLAGS + extra_flags).encode()):
        digest.update(part)
        digest.update(b"\0")
    out_dir = cache or cache_dir()
    out_dir.mkdir(parents=True, exist_ok=True)
    lib = out_dir / f"{source.stem}-{digest.hexdigest()[:16]}.so"
    if lib.exists():
        return lib
    with tempfile.TemporaryDirectory(dir=out_dir) as tmp:
        tmp_lib = Path(tmp) / lib.name
        cmd = [cc, *C_FLAGS, *extra_flags, "-I", str(source.parent), str(source), "-o",
               str(tmp_lib)]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise ControllerError(f"building {source} failed:\n{' '.join(cmd)}\n{proc.stderr}")
        os.replace(tmp_lib, lib)
    return lib


class CBackend:
    """The generated C, through ctypes, from a shared library."""

    kind = "c"

    def __init__(self, info: ControllerInfo, library: Path) -> None:
        self.info = info
        self.lib = ctypes.CDLL(str(library))
        p = info.name

        def struct(name: str, side: Any) -> type[ctypes.Structure]:
            fields = [(v.ident, ctypes.c_int32) for v in side] or [("unused_", ctypes.c_int32)]
            return type(name, (ctypes.Structure,), {"_fields_": fields})

        self.Inputs = struct("Inputs", info.inputs)
        self.Outputs = struct("Outputs", info.outputs)

        class Ctrl(ctypes.Structure):
            _fields_ = [("node", ctypes.c_uint32)]

        self.ctrl = Ctrl(0xFFFFFFFF)
        try:
            self._init = getattr(self.lib, f"{p}_init")
            self._step = getattr(self.lib, f"{p}_step")
            self._set = getattr(self.lib, f"{p}_set_node")
        except AttributeError as err:
            raise ControllerError(f"{library}: not the library of controller {p} ({err})") from None
        for fn, args in ((self._init, 3), (self._step, 3)):
            fn.argtypes = [ctypes.POINTER(Ctrl), ctypes.POINTER(self.Inputs),
                           ctypes.POINTER(self.Outputs)][:args]
            fn.restype = ctypes.c_int
        self._set.argtypes = [ctypes.POINTER(Ctrl), ctypes.c_uint32]
        self._set.restype = ctypes.c_int
        self._in = self.Inputs()
        self._out = self.Outputs()
        self._fields = [(v.name, v.ident, v) for v in info.inputs]
        self._decoders = [(v.name, v.ident, v.kind, v.symbols) for v in info.outputs]

    def _fill(self, inputs: Mapping[str, object]) -> str:
        """Copy ``inputs`` into the input struct; a message when that is impossible."""
        try:
            if len(inputs) != len(self._fields):
                raise KeyError
            for name, ident, v in self._fields:
                value = inputs[name]
                if v.kind == "enum":
                    if value not in v.symbols:
                        return f"input {name!r} = {value!r} is outside its domain {v.domain}"
                    setattr(self._in, ident, v.symbols.index(str(value)))
                elif type(value) is int and -(2**31) <= value < 2**31 or type(value) is bool:
                    setattr(self._in, ident, int(value))  # type: ignore[arg-type,unused-ignore]
                else:
                    return f"input {name!r} = {value!r} is outside its domain {v.domain}"
        except (KeyError, TypeError):
            try:
                self.info.check_names(inputs)
            except BadInput as err:
                return str(err)
            return f"bad inputs {inputs!r}"
        return ""

    def _result(self, status: int, inputs: Mapping[str, object]) -> Result:
        if status == OK:
            out: dict[str, Value] = {}
            for name, ident, kind, symbols in self._decoders:
                raw = getattr(self._out, ident)
                out[name] = bool(raw) if kind == "bool" else symbols[raw] if kind == "enum" else raw
            return OK, out, ""
        if status == BAD_INPUT:
            for _, _, v in self._fields:
                try:
                    v.c_value(inputs[v.name])
                except BadInput as err:
                    return BAD_INPUT, None, str(err)
            return BAD_INPUT, None, "step before init"
        return status, None, f"no move for inputs {dict(inputs)!r} at node {self.node}"

    def init(self, inputs: Mapping[str, object]) -> Result:
        msg = self._fill(inputs)
        if msg:
            return BAD_INPUT, None, msg
        return self._result(self._init(ctypes.byref(self.ctrl), ctypes.byref(self._in),
                                       ctypes.byref(self._out)), inputs)

    def step(self, inputs: Mapping[str, object]) -> Result:
        msg = self._fill(inputs)
        if msg:
            return BAD_INPUT, None, msg
        return self._result(self._step(ctypes.byref(self.ctrl), ctypes.byref(self._in),
                                       ctypes.byref(self._out)), inputs)

    @property
    def node(self) -> int:
        n = int(self.ctrl.node)
        return -1 if n == 0xFFFFFFFF else n

    def set_node(self, node: int) -> None:
        if type(node) is not int or not 0 <= node < 2**32 or self._set(
                ctypes.byref(self.ctrl), node) != OK:
            raise BadInput(f"node {node!r} is not in 0..{self.info.num_nodes - 1}")
