"""Controller tables: everything the emitters print, decided here, in Python.

Codes.  A variable's code is offset binary: ``value - lo`` for an integer ``lo..hi``, the symbol's
index for an enumeration, 0/1 for a boolean.  The inputs of one step are packed into one *input
code* in mixed radix, the first input most significant (``code = Σ code_i · stride_i``), so the
order of input codes is the lexicographic order of the inputs' codes; outputs likewise into an
*output code*.

Tables (compressed sparse rows):

* ``node_output[n]``  output code of node n (the system's answer that led there);
* ``node_input[n]``   input code of node n (its environment part);
* ``edge_start[n] .. edge_start[n+1]`` the edges of node n in ``edge_input`` / ``edge_target``,
  sorted by input code;
* ``init_input`` / ``init_node`` the initial nodes, sorted by input code (then node).

A step looks the input code up by binary search in its node's slice: no edge = the environment
broke its assumptions.

Transient inputs (:mod:`stride.compiler.transient`; ``Tables.transient``): a non-initial node's
``node_input`` holds the first input that reached it, and an edge's ``edge_input`` may differ
from its target's ``node_input`` in the transient inputs' digits (only there; the runtime's
``ControllerInfo.input_key`` zeroes them).  The step lookup is unchanged; initial nodes keep
their whole input.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from itertools import chain
from operator import itemgetter

import numpy as np
import numpy.typing as npt
from stride.compiler.ir import BoolDomain, EnumDomain, IntDomain, Value, Variable
from stride.compiler.machine import Machine
from stride.dsl.diagnostics import Diagnostic, StrideError

MAX_CODE = 2**63
"""Packed input/output codes must fit a signed 64-bit integer."""


def identifier(text: str) -> str:
    """``text`` as a C/Python identifier: other characters become ``_``; never starts with a
    digit or is empty."""
    ident = re.sub(r"[^0-9A-Za-z_]", "_", text)
    if not ident or ident[0].isdigit():
        ident = "v_" + ident
    return ident


def _unique(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out: list[str] = []
    for n in names:
        cand = n
        k = 1
        while cand.lower() in seen:
            k += 1
            cand = f"{n}_{k}"
        seen[cand.lower()] = 1
        out.append(cand)
    return out


@dataclass(frozen=True)
class VarCodec:
    """One variable: its name, C identifier, domain and how values map to codes."""

    name: str
    ident: str
    owner: str
    kind: str  # "bool" | "int" | "enum"
    lo: int
    """Least *C value*: ``lo`` of an integer domain, 0 for booleans and enumerations."""
    size: int
    stride: int
    """Weight of this variable's code in its side's packed code."""
    symbols: tuple[str, ...]
    symbol_idents: tuple[str, ...]
    bits: int
    """Bits of the SLUGS encoding (⌈log₂ size⌉, at least 1)."""

    @property
    def hi(self) -> int:
        return self.lo + self.size - 1

    def code(self, value: Value) -> int:
        if self.kind == "bool":
            return 1 if value else 0
        if self.kind == "int":
            assert isinstance(value, int)
            return value - self.lo
        assert isinstance(value, str)
        return self.symbols.index(value)

    def value(self, code: int) -> Value:
        if self.kind == "bool":
            return bool(code)
        if self.kind == "int":
            return self.lo + code
        return self.symbols[code]

    def domain_text(self) -> str:
        if self.kind == "bool":
            return "bool"
        if self.kind == "int":
            return f"{self.lo}..{self.hi}"
        return "{" + ", ".join(self.symbols) + "}"


def codec(v: Variable, ident: str, stride: int) -> VarCodec:
    d = v.domain
    symbols: tuple[str, ...]
    if isinstance(d, BoolDomain):
        kind, lo, size, symbols = "bool", 0, 2, ()
    elif isinstance(d, IntDomain):
        kind, lo, size, symbols = "int", d.lo, d.size(), ()
    else:
        assert isinstance(d, EnumDomain)
        kind, lo, size, symbols = "enum", 0, d.size(), d.symbols
    if kind == "int" and not (-(2**31) <= d.lo and d.hi < 2**31):  # type: ignore[union-attr]
        raise StrideError(Diagnostic.error(
            f"variable '{v.name}' has domain {d}, beyond 32-bit integers",
            v.span, hint="the emitted controllers pass values as int32",
        ))
    sym_idents = tuple(_unique([identifier(s).upper() for s in symbols]))
    bits = max(1, (size - 1).bit_length())
    return VarCodec(v.name, ident, v.owner, kind, lo, size, stride, symbols, sym_idents, bits)


def _side(variables: list[Variable], idents: dict[str, str]) -> tuple[list[VarCodec], int]:
    strides: list[int] = []
    total = 1
    for v in reversed(variables):
        strides.append(total)
        total *= v.domain.size()
    strides.reverse()
    return [codec(v, idents[v.name], s) for v, s in zip(variables, strides, strict=True)], total


def ctype_for(max_value: int) -> tuple[str, int]:
    """The smallest unsigned C type holding ``0..max_value`` and its size in bytes."""
    for bits, name in ((8, "uint8_t"), (16, "uint16_t"), (32, "uint32_t"), (64, "uint64_t")):
        if max_value < 2**bits:
            return name, bits // 8
    raise ValueError(max_value)


@dataclass(frozen=True)
class Tables:
    name: str
    """The controller's identifier (module name, C prefix)."""
    variables: tuple[VarCodec, ...]
    inputs: tuple[VarCodec, ...]
    outputs: tuple[VarCodec, ...]
    input_space: int
    output_space: int
    node_input: tuple[int, ...]
    node_output: tuple[int, ...]
    goal: tuple[int, ...]
    edge_start: tuple[int, ...]
    edge_input: tuple[int, ...]
    edge_target: tuple[int, ...]
    init_input: tuple[int, ...]
    init_node: tuple[int, ...]
    transient: tuple[str, ...] = ()
    """The transient inputs, in input order (see the module docstring)."""

    @property
    def num_nodes(self) -> int:
        return len(self.node_input)

    @property
    def num_edges(self) -> int:
        return len(self.edge_input)

    def c_types(self) -> dict[str, tuple[str, int]]:
        """C element type and size for every table."""
        node_t = ctype_for(max(self.num_nodes, 1))
        return {
            "edge_start": ctype_for(max(self.num_edges, 1)),
            "edge_input": ctype_for(max(self.input_space - 1, 1)),
            "edge_target": node_t,
            "node_output": ctype_for(max(self.output_space - 1, 1)),
            "node_input": ctype_for(max(self.input_space - 1, 1)),
            "init_input": ctype_for(max(self.input_space - 1, 1)),
            "init_node": node_t,
        }

    def table_bytes(self) -> dict[str, int]:
        """Bytes of each C table (``node_input`` is not emitted in C)."""
        types = self.c_types()
        return {
            name: types[name][1] * len(getattr(self, name))
            for name in ("edge_start", "edge_input", "edge_target", "node_output",
                         "init_input", "init_node")
        }

    def bytes_per_edge(self) -> float:
        return sum(self.table_bytes().values()) / max(self.num_edges, 1)

    def pack(self, side: tuple[VarCodec, ...], values: dict[str, Value]) -> int:
        return sum(c.code(values[c.name]) * c.stride for c in side)

    def unpack(self, side: tuple[VarCodec, ...], code: int) -> dict[str, Value]:
        return {c.name: c.value((code // c.stride) % c.size) for c in side}


class _Weights(dict[Value, int]):
    """A variable's code times its stride, per value (computed on first sight)."""

    def __init__(self, c: VarCodec) -> None:
        super().__init__()
        self.c = c

    def __missing__(self, value: Value) -> int:
        found = self[value] = self.c.code(value) * self.c.stride
        return found


def build_tables(machine: Machine, name: str) -> Tables:
    """The tables of ``machine``; ``name`` becomes the controller's identifier."""
    ident = identifier(name)
    var_idents = dict(zip(
        [v.name for v in machine.variables],
        _unique([identifier(v.name) for v in machine.variables]), strict=True,
    ))
    by_name = {v.name: v for v in machine.variables}
    inputs, in_space = _side([by_name[n] for n in machine.inputs], var_idents)
    outputs, out_space = _side([by_name[n] for n in machine.outputs], var_idents)
    if in_space > MAX_CODE or out_space > MAX_CODE:
        raise StrideError(Diagnostic.error(
            f"controller '{name}' has {in_space} input and {out_space} output valuations; "
            "packed codes must fit 63 bits",
            hint="split the specification or narrow the variables' domains",
        ))
    position = {v.name: k for k, v in enumerate(machine.variables)}
    in_pos = [(position[c.name], c) for c in inputs]
    out_pos = [(position[c.name], c) for c in outputs]

    num_nodes = machine.num_nodes
    columns = (list(zip(*machine.values, strict=True)) if num_nodes
               else [() for _ in machine.variables])
    """Each variable's value at every node."""

    def packed(side: list[tuple[int, VarCodec]]) -> npt.NDArray[np.int64]:
        """Every node's packed code of ``side`` (the sum fits: codes stay below 2^63)."""
        out = np.zeros(num_nodes, dtype=np.int64)
        for p, c in side:
            weight = _Weights(c)
            out += np.fromiter(map(weight.__getitem__, columns[p]), dtype=np.int64,
                               count=num_nodes)
        return out

    node_in = packed(in_pos)
    node_input = tuple(node_in.tolist())
    node_output = tuple(packed(out_pos).tolist())
    label_pos = list(enumerate(inputs))
    transient = [c for c in inputs if c.name in machine.transient]

    def key(code: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        for c in transient:
            code = code - (code // c.stride) % c.size * c.stride
        return code

    # every edge in one array, its input code computed once per label object (extraction
    # shares one tuple among the edges with the same input)
    counts = np.fromiter(map(len, machine.edges), dtype=np.int64, count=num_nodes)
    total = int(counts.sum())
    pairs = list(chain.from_iterable(machine.edges))
    labels: tuple[tuple[Value, ...], ...] = tuple(map(itemgetter(0), pairs))
    succ = np.fromiter(map(itemgetter(1), pairs), dtype=np.int64, count=total)
    src = np.repeat(np.arange(num_nodes, dtype=np.int64), counts)
    _, first, which = np.unique(np.fromiter(map(id, labels), dtype=np.uint64, count=total),
                                return_index=True, return_inverse=True)
    per_label = np.asarray(
        [sum(c.code(labels[e][k]) * c.stride for k, c in label_pos) for e in first.tolist()],
        dtype=np.int64)
    code = per_label[which.reshape(-1)] if total else np.zeros(0, dtype=np.int64)
    # each node's edges sorted by input code (then target); a node may have no edge at all:
    # the environment has no legal move there (it loses)
    order = np.lexsort((succ, code, src))
    code, succ, src = code[order], succ[order], src[order]
    twice = np.zeros(total, dtype=np.bool_)
    twice[:-1] = (code[1:] == code[:-1]) & (src[1:] == src[:-1])
    target_in = node_in[succ]
    other = target_in != code
    if transient:
        other &= key(target_in) != key(code)
    bad = np.flatnonzero(twice | other)
    if bad.size:
        e = int(bad[0])
        if twice[e]:
            raise ValueError(f"node {int(src[e])} has two edges for one input")
        raise ValueError(f"edge {int(src[e])} -> {int(succ[e])}: the label is not the "
                         "successor's input")
    edge_start = [0, *np.cumsum(counts).tolist()]
    edge_input = code.tolist()
    edge_target = succ.tolist()
    init = sorted((node_input[n], n) for n in dict.fromkeys(machine.initial))
    return Tables(
        name=ident,
        variables=tuple(sorted((*inputs, *outputs), key=lambda c: position[c.name])),
        inputs=tuple(inputs),
        outputs=tuple(outputs),
        input_space=in_space,
        output_space=out_space,
        node_input=node_input,
        node_output=node_output,
        goal=machine.goal,
        edge_start=tuple(edge_start),
        edge_input=tuple(edge_input),
        edge_target=tuple(edge_target),
        init_input=tuple(i for i, _ in init),
        init_node=tuple(n for _, n in init),
        transient=tuple(c.name for c in transient),
    )
