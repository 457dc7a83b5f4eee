"""One interface over either form of a controller, with violation reports and backtracking.

Backtracking (thesis §4.3.2, safe action replanning): when the executive rejects the action the
controller just chose (a runtime observation shows it unsafe), :meth:`Controller.replan` returns
to the previous node and looks for a *known-safe* replacement: a successor, for the same inputs,
of any node with the same valuation as the previous node.  Every such transition is an edge of
the certified machine from an identical state, so it keeps ρs; and the machine's guarantees hold
from every reachable node, so the run continues correctly from the replacement.  With transient
inputs (no rule reads their current value) "the same valuation" is the same up to them
(:meth:`ControllerInfo.input_key`): no rule tells such states apart.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import IntEnum

from stride.runtime.controller.backends import Backend
from stride.runtime.controller.meta import (
    AssumptionViolation,
    BadInput,
    ControllerError,
    ControllerInfo,
    NoSafeAction,
    Value,
)

Outputs = dict[str, Value]


class Status(IntEnum):
    OK = 0
    ASSUMPTION_VIOLATED = 1
    BAD_INPUT = 2


@dataclass(frozen=True)
class Violation:
    """An environment move the assumptions did not allow."""

    step: int
    node: int
    inputs: dict[str, object]
    message: str


class Controller:
    """``init`` once, then ``step`` per environment move; both return the outputs.

    A move the assumptions exclude raises :class:`AssumptionViolation` and is recorded in
    ``violations`` (the controller keeps its node, so the caller may recover); a bad value or
    name raises :class:`BadInput`."""

    def __init__(self, info: ControllerInfo, backend: Backend) -> None:
        self.info = info
        self.backend = backend
        self.violations: list[Violation] = []
        self.steps = 0
        self._prev: int | None = None
        self._last_inputs: dict[str, object] | None = None
        self._by_valuation: dict[tuple[int, int], list[int]] | None = None

    @property
    def kind(self) -> str:
        return self.backend.kind

    @property
    def node(self) -> int:
        """The current node (-1 before init)."""
        return self.backend.node

    def _check(self, result: tuple[int, Outputs | None, str], inputs: Mapping[str, object],
               node: int) -> Outputs:
        status, out, msg = result
        if status == Status.OK:
            assert out is not None
            return out
        if status == Status.BAD_INPUT:
            raise BadInput(msg)
        self.violations.append(Violation(self.steps, node, dict(inputs), msg))
        raise AssumptionViolation(msg)

    def init(self, inputs: Mapping[str, object]) -> Outputs:
        out = self._check(self.backend.init(inputs), inputs, -1)
        self._prev, self._last_inputs, self.steps = None, dict(inputs), 0
        return out

    def step(self, inputs: Mapping[str, object]) -> Outputs:
        node = self.backend.node
        out = self._check(self.backend.step(inputs), inputs, node)
        self._prev, self._last_inputs = node, dict(inputs)
        self.steps += 1
        return out

    def status_step(self, inputs: Mapping[str, object]) -> tuple[Status, Outputs | None]:
        """``step`` without exceptions (violations are still recorded)."""
        try:
            return Status.OK, self.step(inputs)
        except AssumptionViolation:
            return Status.ASSUMPTION_VIOLATED, None
        except BadInput:
            return Status.BAD_INPUT, None

    def outputs(self) -> Outputs:
        if self.node < 0:
            raise ControllerError("the controller has not been initialised")
        return self.info.outputs_of(self.node)

    # -- backtracking ------------------------------------------------------------------------

    def alternatives(self) -> list[int]:
        """Known-safe replacements for the current node (see the module docstring), in node
        order, excluding nodes whose outputs equal the current ones."""
        if self._last_inputs is None or self.node < 0:
            raise ControllerError("nothing to replan: the controller has not moved yet")
        info = self.info
        code = info.input_code(self._last_inputs)
        if self._prev is None:
            cands = {n for n in range(info.num_nodes) if n in set(info.initial)
                     and info.node_input[n] == code}
        else:
            if self._by_valuation is None:
                self._by_valuation = {}
                for n in range(info.num_nodes):
                    key = (info.input_key(info.node_input[n]), info.node_output[n])
                    self._by_valuation.setdefault(key, []).append(n)
            p = self._prev
            twins = self._by_valuation[(info.input_key(info.node_input[p]),
                                        info.node_output[p])]
            cands = {s for q in twins if (s := info.successor(q, code)) is not None}
        current = info.node_output[self.node]
        return sorted(n for n in cands if info.node_output[n] != current)

    def replan(self, is_safe: Callable[[Outputs], bool]) -> Outputs:
        """Replace the action just taken by the first known-safe one that ``is_safe`` accepts;
        the controller moves to that node.  :class:`NoSafeAction` when there is none."""
        rejected = self.info.outputs_of(self.node)
        tried: set[int] = set()
        for n in self.alternatives():
            out_code = self.info.node_output[n]
            if out_code in tried:
                continue
            tried.add(out_code)
            out = self.info.outputs_of(n)
            if is_safe(out):
                self.backend.set_node(n)
                return out
        raise NoSafeAction(
            f"no known-safe replacement for {rejected!r} at step {self.steps}: "
            f"{len(tried)} alternative action(s) from the previous state, none accepted")
