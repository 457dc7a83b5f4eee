"""A controller's description, read from its JSON file: variables, codecs and the graph.

A controller with *transient inputs* (inputs whose current value no rule reads; the JSON's
``transient_inputs``) stores in each non-initial node the first input that reached it: compare a
node's input part with given inputs by :meth:`ControllerInfo.input_key`, and follow an edge by
its own input (:meth:`ControllerInfo.successor`, ``edge_input``), not by its target's.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

Value = bool | int | str


class ControllerError(Exception):
    """Base of the runtime's controller errors."""


class BadInput(ControllerError, ValueError):
    """An unknown or missing input name, or a value outside its variable's domain."""


class AssumptionViolation(ControllerError):
    """The environment broke its assumptions: no move of the controller answers these inputs."""


class NoSafeAction(ControllerError):
    """Backtracking found no known-safe replacement for the rejected action."""


@dataclass(frozen=True)
class VarInfo:
    name: str
    ident: str
    owner: str
    kind: str
    lo: int
    size: int
    stride: int
    symbols: tuple[str, ...]
    domain: str

    def value(self, code: int) -> Value:
        if self.kind == "bool":
            return bool(code)
        if self.kind == "int":
            return self.lo + code
        return self.symbols[code]

    def c_value(self, value: object) -> int:
        """The int32 the C interface takes for ``value`` (BadInput when it has none)."""
        if self.kind == "bool":
            if value is True or value is False or (type(value) is int and value in (0, 1)):
                return int(value)  # type: ignore[arg-type,unused-ignore]
        elif self.kind == "int":
            if type(value) is int and self.lo <= value < self.lo + self.size:
                return value
        elif isinstance(value, str) and value in self.symbols:
            return self.symbols.index(value)
        raise BadInput(f"input {self.name!r} = {value!r} is outside its domain {self.domain}")

    def code(self, value: object) -> int:
        return self.c_value(value) - (self.lo if self.kind == "int" else 0)


@dataclass(frozen=True)
class ControllerInfo:
    name: str
    path: Path
    variables: tuple[VarInfo, ...]
    inputs: tuple[VarInfo, ...]
    outputs: tuple[VarInfo, ...]
    node_input: tuple[int, ...]
    node_output: tuple[int, ...]
    goal: tuple[int, ...]
    trans: tuple[tuple[int, ...], ...]
    initial: tuple[int, ...]
    metadata: dict[str, Any]
    edge_input: tuple[tuple[int, ...], ...] = ()
    """Per node, the input code of each of its ``trans`` edges."""
    transient: tuple[str, ...] = ()
    """The transient inputs (see the module docstring)."""

    @property
    def num_nodes(self) -> int:
        return len(self.node_input)

    def check_names(self, inputs: Mapping[str, object]) -> None:
        if not isinstance(inputs, Mapping):
            raise BadInput(f"inputs must be a mapping of names to values, not {inputs!r}")
        names = [v.name for v in self.inputs]
        for k in inputs:
            if k not in names:
                raise BadInput(f"unknown input {k!r}; the inputs are {', '.join(names)}")
        for n in names:
            if n not in inputs:
                raise BadInput(f"missing input {n!r}; the inputs are {', '.join(names)}")

    def input_code(self, inputs: Mapping[str, object]) -> int:
        self.check_names(inputs)
        return sum(v.code(inputs[v.name]) * v.stride for v in self.inputs)

    def decode(self, side: tuple[VarInfo, ...], code: int) -> dict[str, Value]:
        return {v.name: v.value((code // v.stride) % v.size) for v in side}

    def outputs_of(self, node: int) -> dict[str, Value]:
        return self.decode(self.outputs, self.node_output[node])

    def inputs_of(self, node: int) -> dict[str, Value]:
        return self.decode(self.inputs, self.node_input[node])

    def input_key(self, code: int) -> int:
        """The input code ``code`` with the transient inputs' digits zero: equal for a node's
        input part and the input of every edge into it."""
        for v in self.inputs:
            if v.name in self.transient:
                code -= (code // v.stride) % v.size * v.stride
        return code

    def edge_inputs(self, node: int) -> list[dict[str, Value]]:
        """The inputs of ``node``'s edges, in the order of ``trans[node]``."""
        return [self.decode(self.inputs, c) for c in self.edge_input[node]]

    def successor(self, node: int, code: int) -> int | None:
        for c, s in zip(self.edge_input[node], self.trans[node], strict=True):
            if c == code:
                return s
        return None


FORMAT_VERSION = 2
"""The newest controller JSON format this reader knows (2: transient inputs, ``edge_input``)."""


def read_info(path: str | Path) -> ControllerInfo:
    """Read a controller's JSON file (as written by ``stride compile``)."""
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
        meta = data["stride"]
        if meta.get("format") != "stride-controller":
            raise KeyError("format")
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise ControllerError(f"{p}: not a stride controller JSON file ({err})") from None
    version = meta.get("format_version", 1)
    if not isinstance(version, int) or version > FORMAT_VERSION:
        raise ControllerError(f"{p}: controller format version {version!r}; this stride reads "
                              f"versions up to {FORMAT_VERSION} (recompile it with this stride)")
    if meta.get("transient_inputs") and meta.get("edge_input") is None:
        raise ControllerError(f"{p}: the controller has transient inputs but no 'edge_input' "
                              "table (its nodes' inputs do not give the edges'; recompile it)")
    variables = tuple(
        VarInfo(v["name"], v["ident"], v["owner"], v["kind"], v["lo"], v["size"], v["stride"],
                tuple(v["symbols"]), v["domain"])
        for v in meta["variables"]
    )
    by_name = {v.name: v for v in variables}
    nodes = data["nodes"]
    count = meta["num_nodes"]
    node_input = tuple(meta["node_input"])
    trans = tuple(tuple(nodes[str(n)]["trans"]) for n in range(count))
    labels = meta.get("edge_input")
    if labels is None:  # no transient inputs: an edge's input is its target's
        edge_input = tuple(tuple(node_input[s] for s in row) for row in trans)
    else:
        edge_input = tuple(tuple(row) for row in labels)
        if [len(r) for r in edge_input] != [len(r) for r in trans]:
            raise ControllerError(f"{p}: 'edge_input' does not match the nodes' 'trans' lists")
    return ControllerInfo(
        name=meta["name"],
        path=p,
        variables=variables,
        inputs=tuple(by_name[n] for n in meta["inputs"]),
        outputs=tuple(by_name[n] for n in meta["outputs"]),
        node_input=node_input,
        node_output=tuple(meta["node_output"]),
        goal=tuple(nodes[str(n)]["rank"] for n in range(count)),
        trans=trans,
        initial=tuple(meta["initial"]),
        metadata=meta,
        edge_input=edge_input,
        transient=tuple(meta.get("transient_inputs", ())),
    )
