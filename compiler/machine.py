"""The explicit controller: a Mealy machine over full valuations, the unit that is emitted.

A node is a state of the game (a value for every variable, in ``variables`` order) together with
the strategy's memory ``goal`` (the index j of the system liveness goal being pursued).  An edge
is labelled by the environment's next values (in ``inputs`` order); it leads to the node whose
environment part is that input and whose system part is the system's answer.  Mealy semantics:
the answer may depend on the input just read.

``initial`` lists the initial nodes: under the default initial-state semantics one per initial
input valuation (the system chose its initial outputs for it), under robotics semantics every
state that satisfies both initial conditions.

``transient`` names the game's transient inputs (:mod:`stride.compiler.transient`): inputs whose
current value no rule reads.  Non-initial nodes are then states up to those inputs: a node's
stored value of a transient input is the one of the first edge that reached it, and an edge's
label may differ from its successor's input part there (only there).  Initial nodes keep their
full valuation.  Compare a node's input part with given inputs on the other inputs only.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from stride.compiler.ir import Value, Variable


@dataclass(frozen=True)
class Machine:
    variables: tuple[Variable, ...]
    """All variables; a node's ``values`` follow this order."""
    inputs: tuple[str, ...]
    """Names of the environment variables, the order of an edge's input tuple."""
    outputs: tuple[str, ...]
    """Names of the system variables."""
    values: tuple[tuple[Value, ...], ...]
    """Per node: the full valuation."""
    goal: tuple[int, ...]
    """Per node: the memory, the index of the pursued system liveness goal."""
    edges: tuple[tuple[tuple[tuple[Value, ...], int], ...], ...]
    """Per node: ``(input values, successor)`` pairs sorted by input values."""
    initial: tuple[int, ...]
    transient: tuple[str, ...] = ()
    """The inputs whose current value no rule reads (see the module docstring)."""

    @property
    def num_nodes(self) -> int:
        return len(self.values)

    @property
    def num_edges(self) -> int:
        return sum(len(e) for e in self.edges)

    def valuation(self, node: int) -> dict[str, Value]:
        return {v.name: x for v, x in zip(self.variables, self.values[node], strict=True)}

    def outputs_of(self, node: int) -> dict[str, Value]:
        full = self.valuation(node)
        return {name: full[name] for name in self.outputs}

    def successor(self, node: int, inputs: tuple[Value, ...]) -> int | None:
        for label, succ in self.edges[node]:
            if label == inputs:
                return succ
        return None

    def iter_edges(self) -> Iterator[tuple[int, tuple[Value, ...], int]]:
        for src, out in enumerate(self.edges):
            for label, dst in out:
                yield src, label, dst
