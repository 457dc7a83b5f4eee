"""The narrow BDD protocol the solver is written against.

A back end provides a :class:`Manager`; functions (BDD nodes) are the back end's own objects and
support ``&``, ``|``, ``^``, ``~`` and ``==`` (function equality, canonical) and are hashable.
Variables are integers ``0..n-1`` handed out by :meth:`Manager.add_var` in creation order; the
level order is the creation order unless the back end reorders dynamically.

Everything else goes through the manager, so that the solver never touches a back end's API:
quantification over a prepared variable set, the relational product ∃V.(f ∧ g), renaming
(a simultaneous substitution of variables by variables), support, counting and a deterministic
pick.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, Protocol, TypeAlias, runtime_checkable

Function: TypeAlias = Any
"""A back end's BDD node: supports & | ^ ~ ==, hashable."""


@runtime_checkable
class VarSet(Protocol):
    """A prepared set of variables for quantification (a cube in most back ends).

    Only the manager that prepared it may use it."""

    vars: frozenset[int]


@runtime_checkable
class Renaming(Protocol):
    """A prepared simultaneous variable-to-variable substitution (``pairs`` sorted by source).

    Only the manager that prepared it may use it."""

    pairs: tuple[tuple[int, int], ...]


class Manager(Protocol):
    name: str
    """``"oxidd"`` or ``"cudd"``."""

    @property
    def true(self) -> Function: ...

    @property
    def false(self) -> Function: ...

    @property
    def num_vars(self) -> int: ...

    def add_var(self, name: str) -> int:
        """A new variable at the bottom of the order; returns its index."""
        ...

    def var(self, index: int) -> Function: ...

    def var_name(self, index: int) -> str: ...

    def ite(self, cond: Function, then: Function, orelse: Function) -> Function: ...

    def varset(self, variables: Iterable[int]) -> VarSet: ...

    def exists(self, f: Function, variables: VarSet) -> Function: ...

    def forall(self, f: Function, variables: VarSet) -> Function: ...

    def and_exists(self, f: Function, g: Function, variables: VarSet) -> Function:
        """The relational product ∃variables. (f ∧ g), without building f ∧ g."""
        ...

    def renaming(self, pairs: Mapping[int, int] | Sequence[tuple[int, int]]) -> Renaming:
        """A simultaneous substitution ``x ↦ y`` for each pair; sources must be distinct
        (:class:`ValueError` otherwise), targets need not be, so ``{x: y, y: x}`` swaps."""
        ...

    def rename(self, f: Function, renaming: Renaming) -> Function: ...

    def restrict(self, f: Function, assignment: Mapping[int, bool]) -> Function:
        """The cofactor of ``f`` by a partial assignment."""
        ...

    def support(self, f: Function) -> frozenset[int]: ...

    def sat_count(self, f: Function, over: Sequence[int]) -> int:
        """The number of assignments to ``over`` (a superset of the support) satisfying ``f``,
        exact.  :class:`ValueError` if ``over`` repeats a variable or misses the support."""
        ...

    def pick(self, f: Function, over: Sequence[int]) -> dict[int, bool] | None:
        """The least satisfying assignment to ``over`` in the order given: each variable in turn
        takes ``False`` if that still leaves ``f`` satisfiable.  Deterministic across back ends.
        ``None`` when ``f`` is false.  ``over`` must cover the support of ``f``
        (:class:`ValueError` otherwise)."""
        ...

    def assignments(self, f: Function, over: Sequence[int]) -> list[tuple[bool, ...]]:
        """Every satisfying assignment to ``over``, as values in that order, least first (the
        order of repeated :meth:`pick` with each pick excluded).  ``over`` must cover the
        support of ``f`` (:class:`ValueError` otherwise)."""
        ...

    def assignment_walk(self, over: Sequence[int]) -> Callable[[Function], list[tuple[bool, ...]]]:
        """``f ↦ assignments(f, over)`` for many functions over the same ``over``: the walk
        keeps what it found per sub-diagram while the caller keeps it (functions sharing
        nodes share the work).  The same lists, the same :class:`ValueError`."""
        ...

    def node_count(self, f: Function) -> int:
        """Inner nodes of ``f`` plus its terminals, as the back end counts them (one terminal
        with complement edges, i.e. oxidd's default and cudd; two for oxidd's plain BDDs)."""
        ...

    def live_nodes(self) -> int:
        """Nodes currently stored in the manager (for statistics)."""
        ...

    def level_order(self) -> list[int]:
        """Variable indices from the top level to the bottom."""
        ...

    def collect_garbage(self) -> None: ...

    def set_reordering(self, enabled: bool) -> None:
        """Dynamic reordering (sifting) on or off; back ends without it accept ``False`` only."""
        ...
