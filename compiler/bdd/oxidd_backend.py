"""The default BDD back end on OxiDD (``oxidd`` package), complement-edge BCDDs by default.

Functions are OxiDD's own ``BCDDFunction`` (or ``BDDFunction``) objects: they support
``& | ^ ~``, and ``==``/``hash`` compare the (node, tag) edge, which is canonical function
equality because the diagrams are reduced and ordered.  The adapter adds no wrapper.

Sizing (measured with OxiDD 0.13 on the 2-core development machine, by VmRSS/VmHWM):

* ``inner_node_capacity`` is a hard limit and does not pre-allocate (2^28 adds nothing to the
  RSS); nodes cost about 35 bytes each when used: an 8.4 M-node BDD (12.6 M stored with the
  dead ones) peaked at 464 MB.  OxiDD collects garbage by itself only when the store is full,
  so with a large capacity dead nodes would pile up to the limit; the adapter collects at a
  threshold of its own instead — max(2^20, 2 · live nodes after the last collection), the
  CUDD policy — checked at every quantification and renaming.
* ``apply_cache_capacity`` is allocated and touched at once, about 20 bytes per entry: 2^22
  entries are 82 MB and take 0.18 s to create, 2^24 are 328 MB; the default 2^20 is 20 MB.
* The capacity must stay below 2^32: OxiDD aborts the whole process otherwise, so it is
  checked here.
* Threads: one by default.  On the benchmark two workers used the same CPU time; their wall
  time depends on a free second core, which this machine (2 cores, shared) rarely has.
* Complement edges (BCDD) and plain BDDs took the same CPU time on ``benchmarks/bdd_backends.py``
  within noise (16×16 grid: 1.87–1.90 s vs 1.67–1.91 s; ``benchmarks/reports/``).  BCDD is the
  default for its O(1) negation — the solver negates in every cpre — and smaller diagrams.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import oxidd.bcdd
import oxidd.bdd
from oxidd.util import BooleanOperator
from stride.compiler.bdd.common import (
    AssignmentWalk,
    all_paths,
    all_paths_any_order,
    check_index,
    check_indices,
    check_over,
    least_by_cofactors,
    least_path,
    renaming_pairs,
    uncovered_error,
)
from stride.compiler.bdd.protocol import Renaming, VarSet

Function = Any
Kind = Literal["bcdd", "bdd"]

DEFAULT_NODE_CAPACITY = 1 << 25
"""33.5 M inner nodes (≈ 1.1 GB when full): room for games of ~10^7 live nodes."""
DEFAULT_CACHE_CAPACITY = 1 << 20
"""Apply-cache entries, allocated up front (≈ 20 MB)."""
DEFAULT_GC_THRESHOLD = 1 << 20
"""Stored inner nodes (live + dead) above which the adapter collects garbage."""
_MAX_CAPACITY = (1 << 32) - 2

_AND = BooleanOperator.AND


@dataclass(slots=True, eq=False)
class OxiddVarSet:
    """A variable set with its positive cube ⋀_{v ∈ vars} v, as OxiDD's quantifiers take it."""

    vars: frozenset[int]
    cube: Function = field(repr=False)


@dataclass(slots=True, eq=False)
class OxiddRenaming:
    """A simultaneous substitution ``x ↦ y`` prepared as an OxiDD substitution object
    (which lets OxiDD reuse apply-cache entries across calls)."""

    pairs: tuple[tuple[int, int], ...]
    subst: Any = field(repr=False)


class OxiddManager:
    """:class:`~stride.compiler.bdd.protocol.Manager` on OxiDD.

    ``kind`` selects ``"bcdd"`` (complement edges, the default) or ``"bdd"`` (plain BDDs);
    ``threads`` is the size of OxiDD's worker pool.
    """

    name = "oxidd"

    def __init__(
        self,
        kind: Kind = "bcdd",
        *,
        node_capacity: int = DEFAULT_NODE_CAPACITY,
        cache_capacity: int = DEFAULT_CACHE_CAPACITY,
        threads: int = 1,
        gc_threshold: int = DEFAULT_GC_THRESHOLD,
    ) -> None:
        if kind not in ("bcdd", "bdd"):
            raise ValueError(f"unknown OxiDD diagram kind {kind!r}: choose 'bcdd' or 'bdd'")
        for label, value in (("node_capacity", node_capacity), ("cache_capacity", cache_capacity)):
            if not 1 <= value <= _MAX_CAPACITY:
                raise ValueError(f"OxiDD {label} must be between 1 and 2^32 - 2, got {value}")
        if threads < 1:
            raise ValueError(f"OxiDD needs at least one thread, got {threads}")
        self.kind: Kind = kind
        module = oxidd.bcdd if kind == "bcdd" else oxidd.bdd
        ctor = module.BCDDManager if kind == "bcdd" else module.BDDManager
        self._mgr: Any = ctor(node_capacity, cache_capacity, threads)
        self._function_type: Any = (
            module.BCDDFunction if kind == "bcdd" else module.BDDFunction
        )
        self._true: Function = self._mgr.true()
        self._false: Function = self._mgr.false()
        self._vars: list[Function] = []
        self._names: list[str] = []
        self._index_of_name: dict[str, int] = {}
        self._gc_floor = gc_threshold
        self._gc_threshold = gc_threshold

    # -- constants and variables ------------------------------------------------------------

    @property
    def true(self) -> Function:
        return self._true

    @property
    def false(self) -> Function:
        return self._false

    @property
    def num_vars(self) -> int:
        return len(self._vars)

    def add_var(self, name: str) -> int:
        """A new variable at the bottom of the order; its index is its creation number."""
        if name in self._index_of_name:
            raise ValueError(
                f"BDD variable name {name!r} is already taken by variable "
                f"{self._index_of_name[name]}"
            )
        (index,) = self._mgr.add_named_vars([name])
        if index != len(self._vars):
            raise RuntimeError(f"OxiDD numbered a new variable {index}, not {len(self._vars)}")
        self._vars.append(self._mgr.var(index))
        self._names.append(name)
        self._index_of_name[name] = index
        return int(index)

    def var(self, index: int) -> Function:
        try:
            return self._vars[index]
        except (IndexError, TypeError):
            check_index(index, len(self._vars))
            raise

    def var_name(self, index: int) -> str:
        check_index(index, len(self._vars))
        return self._names[index]

    def ite(self, cond: Function, then: Function, orelse: Function) -> Function:
        """(cond ∧ then) ∨ (¬cond ∧ orelse)."""
        return cond.ite(then, orelse)

    # -- quantification ---------------------------------------------------------------------

    def varset(self, variables: Iterable[int]) -> OxiddVarSet:
        vs = check_indices(variables, len(self._vars))
        cube = self._true
        for i in sorted(vs, reverse=True):
            cube = self._vars[i] & cube
        return OxiddVarSet(vs, cube)

    # The prepared objects are this module's OxiddVarSet/OxiddRenaming; the protocol types them
    # by their public fields only, hence the attr-defined ignores on the private ones.

    def exists(self, f: Function, variables: VarSet) -> Function:
        """∃V. f = ⋁ over assignments to V of the cofactors of f."""
        self._maybe_gc()
        return f.exists(variables.cube)  # type: ignore[attr-defined]

    def forall(self, f: Function, variables: VarSet) -> Function:
        """∀V. f = ⋀ over assignments to V of the cofactors of f."""
        self._maybe_gc()
        return f.forall(variables.cube)  # type: ignore[attr-defined]

    def and_exists(self, f: Function, g: Function, variables: VarSet) -> Function:
        """The relational product ∃V. (f ∧ g) in one pass (OxiDD ``apply_exists``)."""
        self._maybe_gc()
        return f.apply_exists(_AND, g, variables.cube)  # type: ignore[attr-defined]

    # -- substitution -----------------------------------------------------------------------

    def renaming(self, pairs: Mapping[int, int] | Sequence[tuple[int, int]]) -> OxiddRenaming:
        norm = renaming_pairs(pairs, len(self._vars))
        subst = self._function_type.make_substitution([(s, self._vars[d]) for s, d in norm])
        return OxiddRenaming(norm, subst)

    def rename(self, f: Function, renaming: Renaming) -> Function:
        """f[x ↦ y for (x, y) in pairs], all pairs at once."""
        self._maybe_gc()
        return f.substitute(renaming.subst)  # type: ignore[attr-defined]

    def restrict(self, f: Function, assignment: Mapping[int, bool]) -> Function:
        """The cofactor f|_A = ∃V. (f ∧ χ_A), with χ_A the cube of the literals of A over V."""
        if not assignment:
            return f
        check_indices(assignment, len(self._vars))
        literals = self._true
        cube = self._true
        for i in sorted(assignment, reverse=True):
            x = self._vars[i]
            literals = (x if assignment[i] else ~x) & literals
            cube = x & cube
        return f.apply_exists(_AND, literals, cube)

    # -- inspection -------------------------------------------------------------------------

    def support(self, f: Function) -> frozenset[int]:
        """The variables labelling the inner nodes reachable from ``f``."""
        found: set[int] = set()
        seen = {f}
        stack = [f]
        n = len(self._vars)
        while stack:
            g = stack.pop()
            pair = g.cofactors()
            if pair is None:
                continue
            found.add(g.node_var())
            if len(found) == n:
                break
            for child in pair:
                if child not in seen:
                    seen.add(child)
                    stack.append(child)
        return frozenset(found)

    def sat_count(self, f: Function, over: Sequence[int]) -> int:
        """|{a ∈ 𝔹^over : f(a)}| = #f over all n variables / 2^(n − |over|), exact."""
        n = len(self._vars)
        check_over(over, n)
        chosen = set(over)
        rest = [i for i in range(n) if i not in chosen]
        if rest and f.exists(self.varset(rest).cube) != f:
            raise uncovered_error(self.support(f), over)
        return int(f.sat_count(n)) >> (n - len(over))

    def pick(self, f: Function, over: Sequence[int]) -> dict[int, bool] | None:
        """The least satisfying assignment to ``over`` (see :mod:`.common`)."""
        n = len(self._vars)
        check_over(over, n)
        if f == self._false:
            return None
        levels = [self._mgr.var_to_level(v) for v in over]
        if all(a < b for a, b in zip(levels, levels[1:], strict=False)):
            out = least_path(f, over, _node_var, _low_high, self._false, self._true)
        else:
            out = least_by_cofactors(f, over, self._cofactor, self._false, self._true)
        if out is None:
            raise uncovered_error(self.support(f), over)
        return out

    def assignments(self, f: Function, over: Sequence[int]) -> list[tuple[bool, ...]]:
        """Every satisfying assignment to ``over``, least first (see :mod:`.common`)."""
        n = len(self._vars)
        check_over(over, n)
        levels = [self._mgr.var_to_level(v) for v in over]
        if all(a < b for a, b in zip(levels, levels[1:], strict=False)):
            out = all_paths(f, over, _node_var, _low_high, self._false, self._true)
        else:
            out = all_paths_any_order(f, over, levels, _node_var, _low_high, self._false,
                                      self._true)
        if out is None:
            raise uncovered_error(self.support(f), over)
        return out

    def assignment_walk(self, over: Sequence[int]) -> Callable[[Function], list[tuple[bool, ...]]]:
        """``f ↦ assignments(f, over)`` sharing one walk's sub-diagram lists
        (:class:`~.common.AssignmentWalk`; OxiDD does not reorder, so the levels stay put)."""
        over = tuple(over)
        check_over(over, len(self._vars))
        walk = AssignmentWalk(over, [self._mgr.var_to_level(v) for v in over], _node_var,
                              _low_high, self._false, self._true)

        def assignments(f: Function) -> list[tuple[bool, ...]]:
            out = walk(f)
            if out is None:
                raise uncovered_error(self.support(f), over)
            return out

        return assignments

    def _cofactor(self, f: Function, v: int, value: bool) -> Function:
        x = self._vars[v]
        return f.apply_exists(_AND, x if value else ~x, x)

    def node_count(self, f: Function) -> int:
        """Inner nodes of ``f`` plus its terminals (BCDD: one terminal; BDD: ⊤ and ⊥)."""
        return int(f.node_count())

    def live_nodes(self) -> int:
        """Inner nodes stored, including dead ones not yet collected."""
        return int(self._mgr.num_inner_nodes())

    def level_order(self) -> list[int]:
        return [int(self._mgr.level_to_var(level)) for level in range(len(self._vars))]

    def collect_garbage(self) -> None:
        self._mgr.gc()
        self._gc_threshold = max(self._gc_floor, 2 * self._mgr.num_inner_nodes())

    def set_reordering(self, enabled: bool) -> None:
        """OxiDD has no dynamic reordering: only ``False`` is accepted."""
        if enabled:
            raise ValueError(
                "the oxidd back end has no dynamic reordering; use the cudd back end "
                "for sifting, or choose a static variable order"
            )

    def _maybe_gc(self) -> None:
        """Collect when the store passes the threshold, which then becomes max(floor, 2·live)."""
        if self._mgr.approx_num_inner_nodes() > self._gc_threshold:
            self.collect_garbage()


def _node_var(g: Function) -> int | None:
    v: int | None = g.node_var()
    return v


def _low_high(g: Function) -> tuple[Function, Function]:
    high, low = g.cofactors()
    return low, high
