"""The second BDD back end on CUDD through ``dd.cudd``, with dynamic reordering (group sifting).

``dd.cudd.Function`` supports ``& | ~ ==`` and hashing on the CUDD node pointer (canonical:
CUDD's diagrams are reduced, ordered, with complement edges) but has no ``^``, and its type is
immutable, so the protocol's ``^`` needs a wrapper: :class:`CuddFunction`, one slot holding
the ``dd.cudd.Function``.  The wrapper adds one Python call and one allocation per operation:
on a cached ``f & g`` of tiny functions 1.4 µs against 0.5–0.9 µs for the bare dd call, on a
loaded 2-core machine; negligible once the BDDs have more than a few hundred nodes.

Variables: protocol index ``i`` is CUDD index ``i``; the dd name is the name given to
:meth:`CuddManager.add_var`.  Levels move under reordering, indices never do.

Memory: ``memory_estimate`` (passed to ``Cudd_Init``) sizes CUDD's tables and cache policy and
does not pre-allocate; ``max_memory`` is CUDD's hard limit, beyond which operations fail and
raise :class:`MemoryError` here; ``max_cache`` caps the computed table (dd leaves it unbounded).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import dd.cudd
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

GiB = 1 << 30
DEFAULT_MEMORY_ESTIMATE = 1 * GiB
DEFAULT_MAX_MEMORY = 4 * GiB
DEFAULT_MAX_CACHE = 1 << 22
"""Computed-table entries at most (CUDD entries are 40 bytes: ≤ 160 MB)."""
_EXACT_DOUBLE_BITS = 53


def _physical_memory() -> int | None:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def _out_of_memory(err: ValueError) -> Exception:
    if "NULL" in str(err):
        return MemoryError(
            "CUDD ran out of memory (its max_memory limit); pass a larger max_memory to "
            "the cudd back end, or use a better variable order"
        )
    return err


class CuddFunction:
    """A CUDD BDD: a ``dd.cudd.Function`` in one slot, adding ``^``.

    ``==`` is function equality (node pointer identity); ``hash`` agrees with it.
    """

    __slots__ = ("node",)

    def __init__(self, node: dd.cudd.Function) -> None:
        self.node = node

    # dd raises ValueError on the NULL that CUDD returns past max_memory; the try blocks cost
    # nothing until then (Python 3.11 zero-cost exceptions).

    def __and__(self, other: CuddFunction) -> CuddFunction:
        try:
            return CuddFunction(self.node & other.node)
        except ValueError as err:
            raise _out_of_memory(err) from None

    def __or__(self, other: CuddFunction) -> CuddFunction:
        try:
            return CuddFunction(self.node | other.node)
        except ValueError as err:
            raise _out_of_memory(err) from None

    def __xor__(self, other: CuddFunction) -> CuddFunction:
        """u ⊕ v = ite(u, ¬v, v): ``BDD.ite`` is a direct call, ``apply("xor")`` parses."""
        u, v = self.node, other.node
        try:
            return CuddFunction(u.bdd.ite(u, ~v, v))
        except ValueError as err:
            raise _out_of_memory(err) from None

    def __invert__(self) -> CuddFunction:
        return CuddFunction(~self.node)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CuddFunction):
            return NotImplemented
        result: bool = self.node == other.node
        return result

    def __ne__(self, other: object) -> bool:
        if not isinstance(other, CuddFunction):
            return NotImplemented
        result: bool = self.node != other.node
        return result

    def __hash__(self) -> int:
        return hash(self.node)

    def __repr__(self) -> str:
        return f"<CuddFunction {self.node}>"


@dataclass(slots=True, eq=False)
class CuddVarSet:
    """A variable set: the indices, the dd names and the positive cube ⋀_{v ∈ vars} v."""

    vars: frozenset[int]
    names: frozenset[str] = field(repr=False)
    cube: Any = field(repr=False)


@dataclass(slots=True, eq=False)
class CuddRenaming:
    """A simultaneous substitution, prepared as dd's name ↦ variable-node map
    (``Cudd_bddVectorCompose`` replaces all at once)."""

    pairs: tuple[tuple[int, int], ...]
    compose: dict[str, Any] = field(repr=False)


class CuddManager:
    """:class:`~stride.compiler.bdd.protocol.Manager` on ``dd.cudd``."""

    name = "cudd"

    def __init__(
        self,
        *,
        reordering: bool = True,
        memory_estimate: int | None = None,
        max_memory: int | None = None,
        max_cache: int = DEFAULT_MAX_CACHE,
    ) -> None:
        total = _physical_memory()
        if memory_estimate is None:
            memory_estimate = DEFAULT_MEMORY_ESTIMATE
            if total is not None:
                memory_estimate = min(memory_estimate, total // 4)
        if max_memory is None:
            max_memory = DEFAULT_MAX_MEMORY
            if total is not None:
                max_memory = min(max_memory, total // 2)
        if total is not None and memory_estimate >= total:
            raise ValueError(
                f"the cudd memory estimate {memory_estimate} bytes is not below the physical "
                f"memory {total} bytes; pass a smaller memory_estimate"
            )
        self._bdd: Any = dd.cudd.BDD(memory_estimate=memory_estimate)
        self._bdd.configure(
            reordering=bool(reordering), max_memory=max_memory, max_cache_hard=max_cache
        )
        self._true = CuddFunction(self._bdd.true)
        self._false = CuddFunction(self._bdd.false)
        self._vars: list[CuddFunction] = []
        self._names: list[str] = []
        self._index_of_name: dict[str, int] = {}

    # -- constants and variables ------------------------------------------------------------

    @property
    def true(self) -> CuddFunction:
        return self._true

    @property
    def false(self) -> CuddFunction:
        return self._false

    @property
    def num_vars(self) -> int:
        return len(self._vars)

    @property
    def dd_bdd(self) -> Any:
        """The underlying ``dd.cudd.BDD`` (for statistics and tests; not for the solver)."""
        return self._bdd

    def add_var(self, name: str) -> int:
        """A new variable at the bottom of the order; its index is its creation number."""
        if not isinstance(name, str):
            raise ValueError(f"a BDD variable name must be a string, got {name!r}")
        if name in self._index_of_name:
            raise ValueError(
                f"BDD variable name {name!r} is already taken by variable "
                f"{self._index_of_name[name]}"
            )
        index = len(self._vars)
        got = self._bdd.add_var(name, index=index)
        if got != index:
            raise RuntimeError(f"CUDD numbered a new variable {got}, not {index}")
        self._vars.append(CuddFunction(self._bdd.var(name)))
        self._names.append(name)
        self._index_of_name[name] = index
        return index

    def var(self, index: int) -> CuddFunction:
        try:
            return self._vars[index]
        except (IndexError, TypeError):
            check_index(index, len(self._vars))
            raise

    def var_name(self, index: int) -> str:
        check_index(index, len(self._vars))
        return self._names[index]

    def ite(self, cond: CuddFunction, then: CuddFunction, orelse: CuddFunction) -> CuddFunction:
        """(cond ∧ then) ∨ (¬cond ∧ orelse)."""
        try:
            return CuddFunction(self._bdd.ite(cond.node, then.node, orelse.node))
        except ValueError as err:
            raise _out_of_memory(err) from None

    # -- quantification ---------------------------------------------------------------------

    def varset(self, variables: Iterable[int]) -> CuddVarSet:
        vs = check_indices(variables, len(self._vars))
        names = frozenset(self._names[i] for i in vs)
        return CuddVarSet(vs, names, self._bdd.cube(names))

    # The prepared objects are this module's CuddVarSet/CuddRenaming; the protocol types them
    # by their public fields only, hence the attr-defined ignores on the private ones.

    def exists(self, f: CuddFunction, variables: VarSet) -> CuddFunction:
        """∃V. f (``Cudd_bddExistAbstract`` with the prepared cube)."""
        cube = variables.cube  # type: ignore[attr-defined]
        try:
            return CuddFunction(self._bdd.apply("exists", cube, f.node))
        except ValueError as err:
            raise _out_of_memory(err) from None

    def forall(self, f: CuddFunction, variables: VarSet) -> CuddFunction:
        """∀V. f (``Cudd_bddUnivAbstract`` with the prepared cube)."""
        cube = variables.cube  # type: ignore[attr-defined]
        try:
            return CuddFunction(self._bdd.apply("forall", cube, f.node))
        except ValueError as err:
            raise _out_of_memory(err) from None

    def and_exists(self, f: CuddFunction, g: CuddFunction, variables: VarSet) -> CuddFunction:
        """The relational product ∃V. (f ∧ g) in one pass (``Cudd_bddAndAbstract``)."""
        names = variables.names  # type: ignore[attr-defined]
        try:
            return CuddFunction(dd.cudd.and_exists(f.node, g.node, names))
        except ValueError as err:
            raise _out_of_memory(err) from None

    # -- substitution -----------------------------------------------------------------------

    def renaming(self, pairs: Mapping[int, int] | Sequence[tuple[int, int]]) -> CuddRenaming:
        norm = renaming_pairs(pairs, len(self._vars))
        compose = {self._names[s]: self._vars[d].node for s, d in norm}
        return CuddRenaming(norm, compose)

    def rename(self, f: CuddFunction, renaming: Renaming) -> CuddFunction:
        """f[x ↦ y for (x, y) in pairs], all pairs at once."""
        compose = renaming.compose  # type: ignore[attr-defined]
        if not compose:
            return f
        try:
            return CuddFunction(self._bdd.let(compose, f.node))
        except ValueError as err:
            raise _out_of_memory(err) from None

    def restrict(self, f: CuddFunction, assignment: Mapping[int, bool]) -> CuddFunction:
        """The cofactor f|_A (``Cudd_Cofactor`` by the cube of A's literals)."""
        if not assignment:
            return f
        check_indices(assignment, len(self._vars))
        values = {self._names[i]: bool(b) for i, b in assignment.items()}
        try:
            return CuddFunction(self._bdd.let(values, f.node))
        except ValueError as err:
            raise _out_of_memory(err) from None

    # -- inspection -------------------------------------------------------------------------

    def support(self, f: CuddFunction) -> frozenset[int]:
        index = self._index_of_name
        return frozenset(index[name] for name in self._bdd.support(f.node))

    def sat_count(self, f: CuddFunction, over: Sequence[int]) -> int:
        """|{a ∈ 𝔹^over : f(a)}|, exact.

        ``Cudd_CountMinterm`` works in doubles; its values are 2^|over| · k / 2^d with d at most
        |support| ≤ |over|, so they are exact when |over| ≤ 53.  Beyond that the count is done
        here on Python integers: for an edge u at level ℓ over the levels ℓ..n−1,
        #u = #low · 2^(ℓ_low − ℓ − 1) + #high · 2^(ℓ_high − ℓ − 1), and #¬u = 2^(n−ℓ) − #u.
        """
        n = len(self._vars)
        check_over(over, n)
        support = self.support(f)
        if not support <= set(over):
            raise uncovered_error(support, over)
        if len(over) <= _EXACT_DOUBLE_BITS:
            return int(self._bdd.count(f.node, nvars=len(over)))
        return self._exact_count(f.node) >> (n - len(over))

    def _exact_count(self, root: Any) -> int:
        """#root over all n variables, on Python integers (see :meth:`sat_count`)."""
        n = len(self._vars)
        one = self._bdd.true
        memo: dict[Any, int] = {}  # regular node -> count over levels ≥ its level

        def level(u: Any) -> int:
            return n if u.var is None else int(u.level)

        def edge(u: Any) -> tuple[Any, bool]:
            return (~u, True) if u.negated else (u, False)

        stack = [edge(root)[0]]
        while stack:
            u = stack[-1]
            if u in memo:
                stack.pop()
                continue
            if u == one:
                memo[u] = 1
                stack.pop()
                continue
            (lo, lo_neg), (hi, hi_neg) = edge(u.low), edge(u.high)
            todo = [c for c in (lo, hi) if c not in memo]
            if todo:
                stack.extend(todo)
                continue
            stack.pop()
            lev = level(u)
            total = 0
            for child, negated in ((lo, lo_neg), (hi, hi_neg)):
                c_lev = level(child)
                count = memo[child]
                if negated:
                    count = (1 << (n - c_lev)) - count
                total += count << (c_lev - lev - 1)
            memo[u] = total
        reg, negated = edge(root)
        count = memo[reg]
        if negated:
            count = (1 << (n - level(reg))) - count
        return count << level(reg)

    def pick(self, f: CuddFunction, over: Sequence[int]) -> dict[int, bool] | None:
        """The least satisfying assignment to ``over`` (see :mod:`.common`)."""
        n = len(self._vars)
        check_over(over, n)
        if f == self._false:
            return None
        bdd = self._bdd
        levels = [bdd.level_of_var(self._names[v]) for v in over]
        if all(a < b for a, b in zip(levels, levels[1:], strict=False)):
            out = least_path(
                f.node, over, self._top_var, _low_high, bdd.false, bdd.true
            )
        else:
            out = least_by_cofactors(f, over, self._cofactor, self._false, self._true)
        if out is None:
            raise uncovered_error(self.support(f), over)
        return out

    def assignments(self, f: CuddFunction, over: Sequence[int]) -> list[tuple[bool, ...]]:
        """Every satisfying assignment to ``over``, least first (see :mod:`.common`)."""
        n = len(self._vars)
        check_over(over, n)
        bdd = self._bdd
        levels = [bdd.level_of_var(self._names[v]) for v in over]
        if all(a < b for a, b in zip(levels, levels[1:], strict=False)):
            out = all_paths(f.node, over, self._top_var, _low_high, bdd.false, bdd.true)
        else:
            out = all_paths_any_order(f.node, over, levels, self._top_var, _low_high, bdd.false,
                                      bdd.true)
        if out is None:
            raise uncovered_error(self.support(f), over)
        return out

    def assignment_walk(
        self, over: Sequence[int]
    ) -> Callable[[CuddFunction], list[tuple[bool, ...]]]:
        """``f ↦ assignments(f, over)`` sharing one walk's sub-diagram lists
        (:class:`~.common.AssignmentWalk`), made afresh when CUDD has reordered since."""
        over = tuple(over)
        check_over(over, len(self._vars))
        bdd = self._bdd
        names = [self._names[v] for v in over]
        walks: list[AssignmentWalk] = []

        def assignments(f: CuddFunction) -> list[tuple[bool, ...]]:
            levels = tuple(bdd.level_of_var(name) for name in names)
            if not walks or walks[0].levels != levels:
                walks[:] = [AssignmentWalk(over, levels, self._top_var, _low_high, bdd.false,
                                           bdd.true)]
            out = walks[0](f.node)
            if out is None:
                raise uncovered_error(self.support(f), over)
            return out

        return assignments

    def _top_var(self, u: Any) -> int | None:
        name = u.var
        return None if name is None else self._index_of_name[name]

    def _cofactor(self, f: CuddFunction, v: int, value: bool) -> CuddFunction:
        return CuddFunction(self._bdd.let({self._names[v]: value}, f.node))

    def node_count(self, f: CuddFunction) -> int:
        """Inner nodes of ``f`` plus its one terminal (``Cudd_DagSize``)."""
        return int(f.node.dag_size)

    def live_nodes(self) -> int:
        """Live nodes in CUDD's unique table (``Cudd_ReadNodeCount``)."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            stats = self._bdd.statistics(exact_node_count=True)
        return int(stats["n_nodes"])

    def level_order(self) -> list[int]:
        bdd = self._bdd
        return [self._index_of_name[bdd.var_at_level(lev)] for lev in range(len(self._vars))]

    def collect_garbage(self) -> None:
        """CUDD reclaims dead nodes itself when its tables fill; this clears its death row."""
        self.live_nodes()

    def set_reordering(self, enabled: bool) -> None:
        """Automatic group sifting on or off (CUDD ``Cudd_AutodynEnable``)."""
        self._bdd.configure(reordering=bool(enabled))

    @property
    def reordering(self) -> bool:
        return bool(self._bdd.configure()["reordering"])

    def reorder(self) -> None:
        """Sift once now (``Cudd_ReduceHeap`` with group sifting), whatever the setting."""
        self._bdd.reorder()


def _low_high(u: Any) -> tuple[Any, Any]:
    """The cofactors of a dd node: CUDD's then/else children, complemented with the edge."""
    lo, hi = u.low, u.high
    if u.negated:
        return ~lo, ~hi
    return lo, hi
