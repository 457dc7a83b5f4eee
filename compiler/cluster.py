"""Clustered transition relations and early quantification.

A transition relation ρ = C1 ∧ … ∧ Cn is kept as clusters: conjuncts are and-ed together in order
until a cluster would exceed ``limit`` nodes.  The relational product with a target T,

    ∃Q. (C1 ∧ … ∧ Cn ∧ T),

is then computed as a chain of relational products in which each variable of Q is quantified
right after the last cluster that mentions it (early quantification), so the full relation is
never built.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

from stride.compiler.bdd.protocol import Function, Manager, VarSet


class OutOfTime(Exception):
    """A relational product passed its deadline (see :meth:`Clusters.exists_and`)."""


@dataclass
class Clusters:
    mgr: Manager
    parts: list[Function]
    quantified: frozenset[int]
    """The variables this relation's products quantify (its next-state variables)."""
    _schedule: list[VarSet] = field(default_factory=list)
    _first: VarSet | None = None
    """The quantified variables no cluster mentions (``None`` when there are none)."""

    _supports: list[frozenset[int]] = field(default_factory=list)
    """Every part's support, when known (see :meth:`part_supports`)."""

    def __post_init__(self) -> None:
        if self._schedule:  # a copy made by :meth:`conjoin_first`
            return
        self._supports = [self.mgr.support(p) for p in self.parts]
        supports = [sup & self.quantified for sup in self._supports]
        later: set[int] = set()
        schedule: list[frozenset[int]] = [frozenset()] * len(self.parts)
        for i in reversed(range(len(self.parts))):
            schedule[i] = frozenset(supports[i] - later)
            later |= supports[i]
        self._schedule = [self.mgr.varset(s) for s in schedule]
        # variables no cluster mentions can go at once
        only_target = self.quantified - later
        self._first = self.mgr.varset(only_target) if only_target else None

    def node_count(self) -> int:
        return sum(self.mgr.node_count(p) for p in self.parts)

    def conjunction(self) -> Function:
        f = self.mgr.true
        for p in self.parts:
            f = f & p
        return f

    def restrict(self, assignment: Mapping[int, bool]) -> Function:
        """The relation's cofactor by a (partial) assignment, built part by part."""
        f = self.mgr.true
        for part in self.parts:
            f = f & self.mgr.restrict(part, assignment)
        return f

    def conjoin_first(self, extra: Function) -> Clusters:
        """The relation ρ ∧ ``extra``, with ``extra`` and-ed into the first cluster, for a
        factor that many products share (the solver's per-ring ¬∃s′. ρs ∧ live).  Quantified
        variables no cluster mentions are quantified with the first cluster's, so ``extra``
        may mention any variable."""
        mgr = self.mgr
        schedule = list(self._schedule)
        if self._first is not None:
            schedule[0] = mgr.varset(schedule[0].vars | self._first.vars)
        return replace(self, parts=[self.parts[0] & extra, *self.parts[1:]],
                       _schedule=schedule, _first=None, _supports=[])

    def part_supports(self) -> list[frozenset[int]]:
        """The variables each part mentions."""
        if len(self._supports) != len(self.parts):
            self._supports = [self.mgr.support(p) for p in self.parts]
        return self._supports

    def exists_and(self, target: Function, deadline: float | None = None,
                   stop: Callable[[], bool] | None = None) -> Function:
        """∃Q. (ρ ∧ target) by early quantification.  With ``deadline`` (a
        :func:`time.process_time` value) :class:`OutOfTime` is raised once it has passed, and
        with ``stop`` once it returns true, checked after every cluster's product, so one
        product bounds the overshoot."""
        mgr = self.mgr
        f = target if self._first is None else mgr.exists(target, self._first)
        for part, q in zip(self.parts, self._schedule, strict=True):
            f = mgr.and_exists(part, f, q)
            if deadline is not None and time.process_time() > deadline:
                raise OutOfTime
            if stop is not None and stop():
                raise OutOfTime
        return f


def make_clusters(
    mgr: Manager, conjuncts: Sequence[Function], quantified: Sequence[int], limit: int
) -> Clusters:
    """Partition ``conjuncts`` for early quantification.

    A relation whose conjunction stays within ``limit`` nodes is kept monolithic (measured:
    2–4× faster than any partition on the thesis' navigation game).  Otherwise:

    Conjuncts are grouped by the quantified variables they mention (their *signature*), so that
    constraints on one next-state variable end up together, and each group is and-ed into
    clusters of at most ``limit`` nodes (a single larger conjunct forms its own cluster).
    Clusters are ordered by signature size, then by size, so that products quantify the
    variables private to small clusters first and meet the large clusters with a smaller
    target.  Constant-true conjuncts are dropped.
    """
    qset = frozenset(quantified)
    whole = mgr.true
    for c in conjuncts:
        whole = whole & c
        if mgr.node_count(whole) > limit:
            break
    else:  # small enough: one monolithic relation beats any chain of products
        return Clusters(mgr, [whole], qset)
    groups: dict[frozenset[int], list[Function]] = {}
    for c in conjuncts:
        if c == mgr.true:
            continue
        groups.setdefault(frozenset(mgr.support(c) & qset), []).append(c)
    parts: list[tuple[int, int, int, Function]] = []
    for sig, items in groups.items():
        current = mgr.true
        for c in items:
            candidate = current & c
            if current != mgr.true and mgr.node_count(candidate) > limit:
                parts.append((len(sig), mgr.node_count(current), len(parts), current))
                current = c
            else:
                current = candidate
        parts.append((len(sig), mgr.node_count(current), len(parts), current))
    parts.sort(key=lambda p: (p[0], p[1], p[2]))
    ordered = [p[3] for p in parts] or [mgr.true]
    return Clusters(mgr, ordered, qset)
