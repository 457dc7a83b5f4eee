"""Back-end-independent pieces of the BDD adapters: argument checks and the least pick.

Both adapters answer :meth:`~stride.compiler.bdd.protocol.Manager.pick` with the same
assignment, because the answer is defined by the function and the order alone:

    pick(f, (v₁, …, vₙ)) = (b₁, …, bₙ)  with
    bₖ = False  if  f|_{v₁=b₁, …, vₖ₋₁=bₖ₋₁, vₖ=False} ≢ ⊥,  else True,

i.e. the lexicographically least satisfying assignment when False < True and v₁ is the most
significant position.  When ``over`` lists variables in level order (top first) the least
assignment is found by one walk from the root (:func:`least_path`); otherwise by successive
cofactors (:func:`least_by_cofactors`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

Function = Any


def check_index(index: int, num_vars: int) -> None:
    """Raise :class:`ValueError` unless ``0 <= index < num_vars``."""
    if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < num_vars:
        raise ValueError(
            f"BDD variable {index!r} does not exist: the manager has {num_vars} variables "
            f"(indices 0..{num_vars - 1})"
        )


def check_indices(indices: Iterable[int], num_vars: int) -> frozenset[int]:
    """The indices as a set, each checked by :func:`check_index`."""
    out = frozenset(indices)
    for i in out:
        check_index(i, num_vars)
    return out


def renaming_pairs(
    pairs: Mapping[int, int] | Sequence[tuple[int, int]], num_vars: int
) -> tuple[tuple[int, int], ...]:
    """Normalise a substitution ``x ↦ y`` to sorted pairs; sources must be distinct.

    Targets need not be distinct (``x ↦ z, y ↦ z`` is a legitimate substitution), and a target
    may be a source (``x ↦ y, y ↦ x`` swaps: the substitution is simultaneous).
    """
    items = list(pairs.items()) if isinstance(pairs, Mapping) else [tuple(p) for p in pairs]
    seen: set[int] = set()
    for item in items:
        if len(item) != 2:
            raise ValueError(f"a renaming pair must be (source, target), got {item!r}")
        src, dst = item
        check_index(src, num_vars)
        check_index(dst, num_vars)
        if src in seen:
            raise ValueError(f"variable {src} is renamed twice in one renaming")
        seen.add(src)
    return tuple(sorted((int(s), int(d)) for s, d in items))


def check_over(over: Sequence[int], num_vars: int) -> None:
    """``over`` must list existing variables, each once."""
    if len(set(over)) != len(over):
        raise ValueError(f"the variables to count or pick over repeat a variable: {list(over)}")
    for i in over:
        check_index(i, num_vars)


def uncovered_error(f_support: Iterable[int], over: Sequence[int]) -> ValueError:
    """The error for a pick or count whose ``over`` misses part of the support."""
    missing = sorted(set(f_support) - set(over))
    return ValueError(
        f"the function depends on variables {missing} that are not among those to count or "
        f"pick over {list(over)}"
    )


def least_path(
    f: Function,
    over: Sequence[int],
    top_var: Callable[[Function], int | None],
    cofactors: Callable[[Function], tuple[Function, Function]],
    false: Function,
    true: Function,
) -> dict[int, bool] | None:
    """The least assignment by one root-to-true walk; ``over`` must be in level order.

    With ``over`` sorted by level, a variable vₖ that is not the top variable of the current
    node lies above it and does not occur below, so bₖ = False; at the top variable the walk
    takes the low edge whenever the low cofactor is not ⊥.  ``cofactors(g)`` returns
    ``(g|_{top=False}, g|_{top=True})``; ``top_var(g)`` is ``None`` at a terminal.
    Returns ``None`` when the walk cannot reach ⊤ through ``over`` (the caller decides why).
    """
    if f == false:
        return None
    out: dict[int, bool] = {}
    g = f
    for v in over:
        if top_var(g) == v:
            low, high = cofactors(g)
            if low == false:
                out[v] = True
                g = high
            else:
                out[v] = False
                g = low
        else:
            out[v] = False
    return out if g == true else None


def all_paths(
    f: Function,
    over: Sequence[int],
    top_var: Callable[[Function], int | None],
    cofactors: Callable[[Function], tuple[Function, Function]],
    false: Function,
    true: Function,
) -> list[tuple[bool, ...]] | None:
    """Every satisfying assignment to ``over`` (in level order) by one depth-first walk of the
    nodes, least first (``False`` before ``True``, ``over[0]`` most significant): at the
    current node's top variable the walk takes the low edge, then the high one; a variable
    above it (which the node does not mention) takes both values.  ``None`` when ``f``
    depends on a variable outside ``over``.  ``top_var``/``cofactors`` as for
    :func:`least_path`."""
    position = {v: k for k, v in enumerate(over)}
    n = len(over)
    out: list[tuple[bool, ...]] = []
    stack: list[tuple[Function, int, tuple[bool, ...]]] = [(f, 0, ())]
    pop, push = stack.pop, stack.append
    while stack:
        g, k, prefix = pop()
        if g == false:
            continue
        if k == n:
            if g != true:
                return None
            out.append(prefix)
            continue
        top = top_var(g)
        if top == over[k]:
            low, high = cofactors(g)
            push((high, k + 1, (*prefix, True)))
            push((low, k + 1, (*prefix, False)))
        elif top is None or position.get(top, -1) > k:
            push((g, k + 1, (*prefix, True)))
            push((g, k + 1, (*prefix, False)))
        else:
            return None  # a variable outside ``over``
    return out


def all_paths_any_order(
    f: Function,
    over: Sequence[int],
    levels: Sequence[int],
    top_var: Callable[[Function], int | None],
    cofactors: Callable[[Function], tuple[Function, Function]],
    false: Function,
    true: Function,
) -> list[tuple[bool, ...]] | None:
    """:func:`all_paths` for ``over`` in any order (``levels``: each variable's level): the walk
    runs over the variables sorted by level, each assignment is read back in the order of
    ``over`` and the list sorted, which is least first there (tuples of bools compare
    ``False`` before ``True``, the first element most significant).  The same list as
    successive cofactors in the order of ``over`` would give, without a BDD operation."""
    by_level = sorted(range(len(over)), key=lambda k: levels[k])
    walked = all_paths(f, [over[k] for k in by_level], top_var, cofactors, false, true)
    if walked is None:
        return None
    where = [0] * len(over)
    for pos, k in enumerate(by_level):
        where[k] = pos
    return sorted(tuple(path[pos] for pos in where) for path in walked)


_MISSING: Any = object()


class AssignmentWalk:
    """:func:`all_paths_any_order` for many functions over the same ``over``, sharing the walk
    of their common sub-diagrams: the assignments of a node to the walk's variables from
    position k on are listed once per (node, k) and kept while the walk is (the caller's memo,
    released with it).  Each call returns the list :func:`all_paths_any_order` (in level order:
    :func:`all_paths`) returns — ``None`` when ``f`` depends on a variable outside ``over``.

    Inside, an assignment is an integer with the walk's position k (level order) at bit
    n − 1 − k, so that a node's list is its low child's followed by its high child's with bit
    n − 1 − k set — ascending, least first.  Each distinct integer is read back once into its
    tuple in the order of ``over`` and that order's integer, by which a call's list is sorted.

    ``levels`` are the variables' levels when the walk is made; the diagram must not be
    reordered while it is in use (a back end that reorders makes a new walk after a
    reordering).  ``top_var``/``cofactors`` as for :func:`least_path`."""

    def __init__(
        self,
        over: Sequence[int],
        levels: Sequence[int],
        top_var: Callable[[Function], int | None],
        cofactors: Callable[[Function], tuple[Function, Function]],
        false: Function,
        true: Function,
    ) -> None:
        self.over = tuple(over)
        self.levels = tuple(levels)
        n = len(over)
        self._by_level = sorted(range(n), key=lambda k: levels[k])
        """Positions in ``over`` of the walk's variables, top level first."""
        self._vars = [over[k] for k in self._by_level]
        self._position = {v: k for k, v in enumerate(self._vars)}
        self._in_order = self._by_level == list(range(n))
        self._top_var, self._cofactors = top_var, cofactors
        self._false, self._true = false, true
        self._memo: dict[tuple[Function, int], list[int] | None] = {}
        self._read: dict[int, tuple[int, tuple[bool, ...]]] = {}
        """Per walked integer: the same assignment as an integer in the order of ``over``
        (its first variable most significant) and as a tuple in that order."""

    def __call__(self, f: Function) -> list[tuple[bool, ...]] | None:
        walked = self._walk(f)
        if walked is None:
            return None
        read = self._read
        try:
            pairs = [read[x] for x in walked]
        except KeyError:
            pairs = [read[x] if x in read else self._read_back(x) for x in walked]
        if not self._in_order:
            pairs.sort()  # the integers differ, so no tuple is compared
        return [values for _, values in pairs]

    def _read_back(self, x: int) -> tuple[int, tuple[bool, ...]]:
        """Walked integer ``x`` in the order of ``over`` (see :attr:`_read`)."""
        n = len(self._vars)
        values = [False] * n
        for pos, k in enumerate(self._by_level):
            values[k] = bool(x >> (n - 1 - pos) & 1)
        code = 0
        for value in values:
            code = code << 1 | value
        found = self._read[x] = (code, tuple(values))
        return found

    def _walk(self, f: Function) -> list[int] | None:
        """Every satisfying assignment to the walk's variables (level order), least first, as
        :func:`all_paths` finds them, coded as integers (see the class docstring)."""
        memo = self._memo
        if (f, 0) in memo:
            return memo[(f, 0)]
        variables, position, n = self._vars, self._position, len(self._vars)
        top_var, cofactors, false, true = self._top_var, self._cofactors, self._false, self._true
        stack: list[tuple[Function, int]] = [(f, 0)]
        while stack:
            key = stack[-1]
            if key in memo:
                stack.pop()
                continue
            g, k = key
            if g == false:
                memo[key] = []
                stack.pop()
                continue
            if k == n:
                memo[key] = [0] if g == true else None
                stack.pop()
                continue
            top = top_var(g)
            if top == variables[k]:
                low, high = cofactors(g)
            elif top is None or position.get(top, -1) > k:
                low = high = g
            else:  # a variable outside ``over``
                memo[key] = None
                stack.pop()
                continue
            low_key, high_key = (low, k + 1), (high, k + 1)
            lows, highs = memo.get(low_key, _MISSING), memo.get(high_key, _MISSING)
            if lows is _MISSING or highs is _MISSING:
                if lows is _MISSING:
                    stack.append(low_key)
                if highs is _MISSING and high_key != low_key:
                    stack.append(high_key)
                continue
            stack.pop()
            if lows is None or highs is None:
                memo[key] = None
            else:
                bit = 1 << (n - 1 - k)
                memo[key] = lows + [s | bit for s in highs]
        return memo[(f, 0)]


def least_by_cofactors(
    f: Function,
    over: Sequence[int],
    cofactor: Callable[[Function, int, bool], Function],
    false: Function,
    true: Function,
) -> dict[int, bool] | None:
    """The least assignment in any order by successive cofactors (module docstring).

    Returns ``None`` if ``f`` is ⊥ or if ``over`` does not cover the support of ``f``.
    """
    if f == false:
        return None
    out: dict[int, bool] = {}
    g = f
    for v in over:
        low = cofactor(g, v, False)
        if low == false:
            out[v] = True
            g = cofactor(g, v, True)
        else:
            out[v] = False
            g = low
    return out if g == true else None
