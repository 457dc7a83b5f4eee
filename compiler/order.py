"""Static variable orders for the encoder, and CUDD's sifting as an order search.

The static order interleaves current and next copies of each bit.  Heuristics
(:data:`ORDERINGS`): ``"declaration"`` keeps each variable's bits
together in declaration order; ``"interleave"`` (default) additionally interleaves, bit by
bit, variables that are compared or added together often enough (robot and obstacle cells),
with groups that select other variables' updates case by case on top, most significant bit on
top.  :func:`sifted_levels` lets CUDD's sifting find an order instead.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable
from typing import Any, cast

from stride.compiler.ir import (
    Add,
    BoolDomain,
    Compare,
    Const,
    EnumDomain,
    Expr,
    Game,
    IntDomain,
    Section,
    Sub,
    Var,
    children,
)

# ---------------------------------------------------------------------------------------------
# Variable order

ORDERINGS = ("interleave", "declaration", "blocks", "sift")


def bits_for(domain: BoolDomain | IntDomain | EnumDomain) -> int:
    """The bits of a variable with this domain (offset binary; one for a boolean)."""
    n = domain.size()
    return max(1, (n - 1).bit_length())


class _VarMasks:
    """Bit masks of the variables under every expression node — current (bit 2k) and next
    (bit 2k+1) copies of variable k — computed once, bottom up, over the whole game: shared
    sub-formulas (SLUGS' ``$`` buffers) are visited once, not once per use."""

    def __init__(self, game: Game) -> None:
        self.game = game
        self.index = {v.name: k for k, v in enumerate(game.variables)}
        self.mask: dict[int, int] = {}
        self.relational: set[int] = set()
        """Nodes (by id) with a comparison or sum of two non-constant terms below them."""
        self._keep: list[Expr] = []

    def of(self, root: Expr) -> int:
        mask, relational, keep = self.mask, self.relational, self._keep
        done = mask.get(id(root))
        if done is not None:
            return done
        # (node, its children once expanded); each node's children are computed once
        stack: list[tuple[Expr, tuple[Expr, ...] | None]] = [(root, None)]
        while stack:
            node, kids = stack.pop()
            nid = id(node)
            if nid in mask:
                continue
            if kids is None:
                kids = children(node)
                if kids:
                    stack.append((node, kids))
                    stack.extend((c, None) for c in kids if id(c) not in mask)
                    continue
            m = 0
            rel = False
            if kids:
                for c in kids:
                    cid = id(c)
                    m |= mask[cid]
                    rel = rel or cid in relational
                if not rel and isinstance(node, Compare | Add | Sub):
                    rel = not any(isinstance(c, Const) for c in kids)
            elif isinstance(node, Var) and node.name in self.index:
                m = 1 << (2 * self.index[node.name] + int(node.primed))
            mask[nid] = m
            if rel:
                relational.add(nid)
            keep.append(node)
        return mask[id(root)]

    def nodes(self) -> list[Expr]:
        """Every node of every conjunct of the game, once."""
        for _, _, conjunct in self.game.conjuncts():
            self.of(conjunct.formula)
        return self._keep

    def names(self, m: int, primed: bool | None = None) -> list[str]:
        names = list(self.index)
        out = []
        for k, name in enumerate(names):
            cur, nxt = m >> (2 * k) & 1, m >> (2 * k + 1) & 1
            if (primed is None and (cur or nxt)) or (primed is True and nxt) or (
                primed is False and cur
            ):
                out.append(name)
        return out


def _interacting_groups(game: Game, masks: _VarMasks) -> list[list[str]]:
    """Variables compared with or added to each other, grouped (union–find); groups in
    declaration order of their first member.

    With :data:`WEIGHED_GROUPS`, a pair is grouped only when it is compared often relative to
    how often it merely occurs together: in a case-by-case table such as
    ``(s_c = 14 ∧ st0 = 14) → st0' = 27 ∨ …`` the cells are only ever compared with constants,
    and one stray ``st0' ≠ s_c`` among thousands of such lines should not interleave their
    bits (the thesis' two-obstacle navigation game: interleaved, no verdict in 300 s; in
    blocks, 13 s).  Groups then go top down by :func:`_guard_scores`."""
    parent = {v.name: v.name for v in game.variables}
    order = {v.name: i for i, v in enumerate(game.variables)}
    index = {v.name: k for k, v in enumerate(game.variables)}

    def find(x: str) -> str:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def union(a: str, b: str) -> None:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb, key=order.__getitem__)] = min(ra, rb, key=order.__getitem__)

    numeric = 0
    for k, v in enumerate(game.variables):
        if not isinstance(v.domain, BoolDomain):
            numeric |= 0b11 << (2 * k)
    compared: dict[tuple[str, str], int] = {}
    seen_masks: set[int] = set()
    for node in masks.nodes():
        if isinstance(node, Compare | Add | Sub):
            m = masks.mask[id(node)] & numeric
            if not WEIGHED_GROUPS and m in seen_masks:
                continue
            seen_masks.add(m)
            for pair in itertools.pairwise(masks.names(m)):
                compared[pair] = compared.get(pair, 0) + 1
    together = _co_occurrences(game, masks, compared) if WEIGHED_GROUPS else {}
    for (a, b), n in compared.items():
        if not WEIGHED_GROUPS or n * COMPARED_SHARE >= together.get((a, b), 0):
            union(a, b)
    groups: dict[str, list[str]] = {}
    for v in game.variables:
        groups.setdefault(find(v.name), []).append(v.name)
    out = sorted(groups.values(), key=lambda g: order[g[0]])
    if WEIGHED_GROUPS:
        guards = _guard_scores(game, masks)
        floor = GUARD_SHARE * (len(game.env_safety) + len(game.sys_safety))
        score = {id(g): max(guards[index[n]] for n in g) for g in out}
        top = [g for g in out if score[id(g)] >= max(floor, 1)]
        top.sort(key=lambda g: -score[id(g)])  # stable: ties keep declaration order
        out = top + [g for g in out if score[id(g)] < max(floor, 1)]
    return out


WEIGHED_GROUPS = True
"""Group by :func:`_interacting_groups`' weighed rule and order groups by guard score (the
old rule — every compared pair interleaved, groups in declaration order — when off)."""
COMPARED_SHARE = 200
"""Two variables are interleaved when at least one in this many of the safety conjuncts that
mention both compares (or adds) them.  Measured: the thesis' obstacle tables compare cells
with each other once in 1,207–2,584 shared conjuncts (interleaving them: no verdict in 300 s);
``belief_cdc.stride`` compares Cassie's and the mover's coordinates about once in 100 (in
blocks its solve takes twice as long)."""
GUARD_SHARE = 0.05
"""Groups whose guard score (:func:`_guard_scores`) reaches this share of the safety conjuncts
go on top, highest first; the others keep declaration order below them."""


def _safety_masks(game: Game, masks: _VarMasks) -> list[int]:
    return [masks.of(c.formula) for sec in (Section.ENV_SAFETY, Section.SYS_SAFETY)
            for c in game.section(sec)]


def _co_occurrences(game: Game, masks: _VarMasks, pairs: Iterable[tuple[str, str]]
                    ) -> dict[tuple[str, str], int]:
    """For each pair, how many safety conjuncts mention both (either copy)."""
    index = {v.name: k for k, v in enumerate(game.variables)}
    wanted = {(a, b): (0b11 << 2 * index[a], 0b11 << 2 * index[b]) for a, b in pairs}
    counts = dict.fromkeys(wanted, 0)
    for m in _safety_masks(game, masks):
        for pair, (ma, mb) in wanted.items():
            if m & ma and m & mb:
                counts[pair] += 1
    return counts


def _guard_scores(game: Game, masks: _VarMasks) -> list[int]:
    """For each variable, in how many table-like safety conjuncts it is read (current copy
    only) while another variable's next value is constrained: a variable that selects the
    updates of others case by case (the robot cell in the thesis' obstacle tables,
    ``(s_c = 14 ∧ st0 = 14) → st0' = 27 ∨ …``) goes above them.  Table-like: every comparison
    is with a constant (relations such as ``s' = s + 4`` want interleaving instead)."""
    n = len(game.variables)
    scores = [0] * n
    for sec in (Section.ENV_SAFETY, Section.SYS_SAFETY):
        for conjunct in game.section(sec):
            m = masks.of(conjunct.formula)
            if id(conjunct.formula) not in masks.relational:
                _score_guards(m, n, scores)
    return scores


def _score_guards(m: int, n: int, scores: list[int]) -> None:
    if m:
        primed = [k for k in range(n) if m >> (2 * k + 1) & 1]
        for k in range(n):
            if m >> (2 * k) & 3 == 1 and any(p != k for p in primed):
                scores[k] += 1


def variable_order(game: Game, ordering: str, masks: _VarMasks | None = None
                   ) -> list[tuple[str, int]]:
    """(variable, bit) pairs from the top level down; each is followed by its next copy."""
    if ordering not in ORDERINGS:
        raise ValueError(f"unknown variable ordering {ordering!r}; choose one of {ORDERINGS}")
    widths = {v.name: bits_for(v.domain) for v in game.variables}
    slots: list[tuple[str, int]] = []
    if ordering in ("declaration", "blocks", "sift"):
        for v in game.variables:
            slots += [(v.name, k) for k in reversed(range(widths[v.name]))]
        return slots
    for group in _interacting_groups(game, masks or _VarMasks(game)):
        top = max(widths[n] for n in group)
        for level in reversed(range(top)):
            slots += [(n, level) for n in group if level < widths[n]]
    return slots


SIFT_MAX_SWAPS = 200_000
"""Bound on the variable swaps of one CUDD reordering while searching an order (CUDD's default
is 2,000,000; the bound keeps the search to seconds on the thesis' largest games)."""


def sifted_levels(game: Game, *, seconds_hint: Callable[[str], None] | None = None,
                  during_build: bool = True) -> list[str]:
    """A variable order found by CUDD's sifting on the game's relations: encode on a CUDD
    manager (from the declaration order), sift once more, read the levels (bit names, top
    first).  ``during_build``: with dynamic reordering on while the relations are built (the
    ``auto`` order race's candidate); otherwise the relations are built in the declaration
    order and sifted once at the end (cheaper, and on some games a much faster order, on others
    a much slower one: see :mod:`stride.compiler.portfolio`)."""
    from stride.compiler.bdd import make_manager
    from stride.compiler.encode import encode

    mgr = make_manager("cudd", reordering=during_build)
    dd_bdd = cast(Any, mgr).dd_bdd
    dd_bdd.configure(max_swaps=SIFT_MAX_SWAPS)
    sym = encode(game, mgr, ordering="declaration")  # kept alive: sifting sizes its BDDs
    if not during_build:
        dd_bdd.configure(reordering=True)
    cast(Any, mgr).reorder()
    levels = [mgr.var_name(i) for i in mgr.level_order()]
    if seconds_hint:
        seconds_hint(f"sifting: ρe {sym.env_trans.node_count()}, "
                     f"ρs {sym.sys_trans.node_count()} nodes")
    return levels
