"""Explicit strategy extraction: the reachable Mealy machine of a realizable game.

Nodes are (state, goal) pairs; from the initial nodes, every environment move that ρe allows is
answered by the symbolic strategy (:mod:`stride.compiler.solve`), breadth first.

Deterministic choice, documented: in a node pursuing goal j whose state is first covered by
strategy entry e, for each allowed input the system takes, among the moves e allows, a move
that reaches Gj ∧ Z′ when one exists (the memory then becomes j + 1 mod n), otherwise any; of
those, the least output in the order of the outputs' declaration with each output's code
compared most significant bit first — the same answer on every BDD back end.  Inputs are
enumerated in the same least-first order, so node numbers are deterministic.

Initial nodes: under ``forall-exists`` semantics one per initial input valuation, with the least
winning initial output; under ``robotics`` semantics every state satisfying θe ∧ θs.

Transient inputs (:mod:`stride.compiler.transient`): a non-initial node is keyed by its state
with the transient inputs' bits masked, and by its goal; it stores the valuation of the first
edge that reached it (breadth first, so deterministic) and is expanded once.  Initial nodes are
keyed by their whole state (one per initial valuation, as without transient inputs); successors
reach them through their masked key.  A game without transient inputs gets the same machine as
keying by the whole state.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from operator import itemgetter

import numpy as np
from stride.compiler.bdd.protocol import Function, VarSet
from stride.compiler.encode import SymbolicGame, code_value
from stride.compiler.ir import BoolDomain, EnumDomain, InitSemantics, IntDomain, Value
from stride.compiler.machine import Machine
from stride.compiler.solve import Solution
from stride.compiler.transient import transient_inputs
from stride.dsl.diagnostics import Diagnostic, StrideError

Domain = BoolDomain | IntDomain | EnumDomain


@dataclass
class ExtractStats:
    nodes: int = 0
    edges: int = 0
    seconds: float = 0.0


def bits_msb_first(sym: SymbolicGame, names: list[str], primed: bool) -> list[int]:
    """The BDD variables of ``names`` (current or next), each most significant bit first."""
    out: list[int] = []
    for name in names:
        vb = sym.bits[name]
        idx = vb.nxt if primed else vb.cur
        out += list(reversed(idx))
    return out


def enumerate_assignments(sym: SymbolicGame, f: Function, over: list[int]) -> list[dict[int, bool]]:
    """Every assignment to ``over`` satisfying ``f`` (which mentions nothing else), least first."""
    mgr = sym.mgr
    out: list[dict[int, bool]] = []
    rest = f
    while rest != mgr.false:
        a = mgr.pick(rest, over)
        assert a is not None
        out.append(a)
        cube = mgr.true
        for b, val in a.items():
            cube = cube & (mgr.var(b) if val else ~mgr.var(b))
        rest = rest & ~cube
    return out


@dataclass(frozen=True, eq=False)
class _Input:
    """One input valuation, as extraction meets it at many nodes (made once per valuation, so
    compared and hashed by identity)."""

    key: tuple[bool, ...]
    """The env′ bits, most significant first: the successor's env bits in that order."""
    masked: tuple[bool, ...]
    """``key`` with the transient inputs' bits false: the successor's key's env part."""
    cube: Function
    label: tuple[Value, ...]
    """The edge label: the input's values in the order of the inputs."""
    order: tuple[tuple[int, object], ...]
    """The label's sort key (edges are sorted by label)."""


@dataclass(frozen=True, eq=False)
class _Inputs:
    """The inputs a node's state allows, least first, and how its edges list them."""

    inputs: list[_Input]
    by_label: list[int]
    """Positions in ``inputs`` sorted by label (a node's edges are in label order)."""
    labels: tuple[tuple[Value, ...], ...]
    """The inputs' labels in label order."""


_Successor = tuple[tuple[bool, ...], int, int]
"""A successor: its state's bits, the number of its key (masked bits, goal: see
:meth:`Extractor._key_id`) and its goal."""


class Extractor:
    def __init__(self, solution: Solution, merge_transient: bool = True) -> None:
        """``merge_transient=False`` keys every node by its whole state (the machine of which
        the merged one is the quotient; for tests and comparisons)."""
        if not solution.realizable:
            raise ValueError("an unrealizable game has no strategy; use the counter-strategy")
        self.sol = solution
        self.sym = sym = solution.sym
        self.mgr = sym.mgr
        self.env_names = [v.name for v in sym.game.env_vars]
        self.sys_names = [v.name for v in sym.game.sys_vars]
        self.env_next_bits = bits_msb_first(sym, self.env_names, True)
        self.sys_next_bits = bits_msb_first(sym, self.sys_names, True)
        self.sys_cur_bits = bits_msb_first(sym, self.sys_names, False)
        self.env_cur_bits = bits_msb_first(sym, self.env_names, False)
        self.transient = transient_inputs(sym.game) if merge_transient else ()
        transient_bits = set(bits_msb_first(sym, list(self.transient), False))
        self._check_transient(transient_bits)
        self.transient_positions = frozenset(
            k for k, b in enumerate(self.env_cur_bits) if b in transient_bits)
        """Positions, in the env bits, of the transient inputs' bits."""
        self._kept_runs: list[tuple[int, int, tuple[bool, ...]]] = []
        """The env bits as runs (start, end, zeros): kept bits ``[start:end]`` followed by the
        masked run ``zeros`` (see :meth:`_mask`)."""
        k, n_env = 0, len(self.env_cur_bits)
        while k < n_env:
            j = k
            while j < n_env and j not in self.transient_positions:
                j += 1
            z = j
            while z < n_env and z in self.transient_positions:
                z += 1
            self._kept_runs.append((k, j, (False,) * (z - j)))
            k = z
        z_next = sym.prime(solution.winning)
        self.reach = [g & z_next for g in sym.sys_live]
        self.entries: list[list[tuple[Function, Function]]] = [[] for _ in sym.sys_live]
        entry_bound: list[list[frozenset[int]]] = [[] for _ in sym.sys_live]
        """Per entry, current bits its target may mention: (Gj ∧ Z′) ∨ Y′ ∨ (¬Ji ∧ X′) mentions
        no current bit outside Gj and Ji (checked below before it is relied on)."""
        support_memo: dict[tuple[str, int], frozenset[int]] = {}

        def supports(side: str, k: int) -> frozenset[int]:
            """The support of Gk (``side`` "sys") or Jk ("env"), computed once."""
            found = support_memo.get((side, k))
            if found is None:
                live = sym.sys_live if side == "sys" else sym.env_live
                found = support_memo[(side, k)] = self.mgr.support(live[k])
            return found

        for e in solution.entries:
            self.entries[e.goal].append((e.states, e.target))
            bound = supports("sys", e.goal)
            if e.assumption >= 0:
                bound |= supports("env", e.assumption)
            entry_bound[e.goal].append(bound)
        self.covers: list[list[Function]] = []
        """Per goal, the union of the states of its first 1, 2, … entries."""
        for goal_entries in self.entries:
            union, prefixes = self.mgr.false, []
            for states, _ in goal_entries:
                union = union | states
                prefixes.append(union)
            self.covers.append(prefixes)
        self.cur_varset = self.mgr.varset(self.env_cur_bits + self.sys_cur_bits)
        self.env_next_varset = self.mgr.varset(self.env_next_bits)
        self.literals = {b: (~self.mgr.var(b), self.mgr.var(b))
                         for b in self.env_cur_bits + self.sys_cur_bits + self.env_next_bits}
        """Each current and input variable's negative and positive literal."""
        self.sys_cur_varset = self.mgr.varset(self.sys_cur_bits)
        self.env_cur_varset = self.mgr.varset(self.env_cur_bits)
        cur_bits = self.env_cur_bits + self.sys_cur_bits
        self._cur_position = {b: k for k, b in enumerate(cur_bits)}
        """Each current bit's position in a node's state (env bits, then sys bits)."""
        self._first_get: dict[object, Callable[[tuple[bool, ...]], tuple[bool, ...]]] = {}
        self._second_get: dict[object, Callable[[tuple[bool, ...]], tuple[bool, ...]]] = {}
        """Per function key, the values of its first and second bits read off a node's state."""
        self._all_sys_get = _getter([self._cur_position[b] for b in self.sys_cur_bits])
        self._first_varset: dict[object, VarSet] = {}
        self._second_varset: dict[object, VarSet] = {}
        """Per function key, its first and second bits as variable sets: quantifying only the
        bits a cofactor assigns stops OxiDD's walk below the lowest of them (the function
        mentions no other current bit, so the cofactor is the same)."""
        self._first: dict[tuple[object, tuple[bool, ...]], Function] = {}
        """Cofactors by the system's current bits, per function key and their values."""
        self._first_bits: dict[object, list[int]] = {}
        """Per function key, the system bits its first cofactor is keyed by, when they are
        fewer than all (the bits the function mentions: transition clusters, goals)."""
        self._second_bits: dict[object, list[int]] = {}
        """Per function key, the environment bits its second cofactor is keyed by."""
        self._second: dict[tuple[object, tuple[bool, ...], tuple[bool, ...]], Function] = {}
        """Cofactors by the whole state, for the keys whose functions mention few bits."""
        self._by_env: dict[tuple[Function, Function], Function] = {}
        """The other functions' second cofactors, per first cofactor and χ of the env bits:
        first cofactors repeat (the prefix unions of a goal's entries at the nodes' robot
        states: 391 distinct at 82,640 lookups on the joint belief game), and with them
        whole cofactors (45 % of the lookups there)."""
        keyed = [(("env", k), p) for k, p in enumerate(sym.env_trans.parts)]
        keyed += [(("sys", k), p) for k, p in enumerate(sym.sys_trans.parts)]
        keyed += [(("reach", j), r) for j, r in enumerate(self.reach)]
        for key, f in keyed:
            self._key_by(key, self.mgr.support(f), second=True)
        cur_all = frozenset(self.cur_varset.vars)
        for j, goal_entries in enumerate(self.entries):
            for k, (_, target) in enumerate(goal_entries):
                bound = entry_bound[j][k] & cur_all
                others = self.mgr.varset(sorted(cur_all - bound))
                if self.mgr.exists(target, others) == target:  # independent of the others
                    self._key_by(("entry", j, k), bound, second=True)
        self._walk = self.mgr.assignment_walk(self.env_next_bits)
        """The allowed inputs' walk, shared by all nodes (their ρe cofactors share nodes)."""
        self._input_memo: dict[Function, _Inputs] = {}
        self._and_memo: dict[tuple[Function, Function], Function] = {}
        self._env_cubes: dict[tuple[bool, ...], Function] = {}
        """χ of the env current bits per their values (few distinct, 1,923 for 24,998 nodes on
        the two-obstacle joint belief game)."""
        self._pick_memo: dict[Function, tuple[bool, ...]] = {}
        self._answer_memo: dict[tuple[Function, Function, int], dict[_Input, _Successor]] = {}
        """Per (options, towards, goal), the successor each input is answered with.  Nodes
        share few distinct cofactored (options, towards) pairs (254 for 24,998 nodes on the
        two-obstacle joint belief game), so most answers are looked up, not computed."""
        self._key_ids: dict[tuple[tuple[bool, ...], int], int] = {}
        """Node keys (masked state bits, goal) numbered as answers meet them."""
        self._input_records: dict[tuple[bool, ...], _Input] = {}
        self.entry_found = -1
        self._label_layout = self._layout(self.env_names, self.env_next_bits, primed=True)
        """How an input's label is decoded from its env′ bits (as :meth:`_decode_states`)."""
        self._label_slices: list[tuple[int, int]] = []
        """Per input, the slice of the env′ bits holding it (msb first)."""
        k = 0
        for name in self.env_names:
            width = len(sym.bits[name].nxt)
            self._label_slices.append((k, k + width))
            k += width
        self._values: list[dict[tuple[bool, ...], Value]] = [{} for _ in self.env_names]
        """Per input, its value by its bits (decoded once per value)."""
        self._cube_memo: dict[tuple[tuple[int, ...], tuple[bool, ...]], Function] = {}
        """χ of one variable's bits (by position in a bit list) at given values, and of every
        prefix of a state's variables: nodes and inputs share most variables' values, so a
        cube costs a few conjunctions instead of one per bit."""
        self._groups: dict[int, list[tuple[int, int, tuple[int, ...], tuple[int, ...]]]] = {}
        """Per bit list (by id), its variables' slices."""

    def _check_transient(self, bits: set[int]) -> None:
        """The syntactic transient inputs are unread by the encoding too: no part of ρe, ρs,
        Ji or Gj mentions their current bits."""
        if not bits:
            return
        sym = self.sym
        for f in (*sym.env_trans.parts, *sym.sys_trans.parts, *sym.env_live, *sym.sys_live):
            if self.mgr.support(f) & bits:
                raise StrideError(Diagnostic.error(
                    f"internal error: the encoding of '{sym.game.name}' reads an input the "
                    f"lowering found transient ({', '.join(self.transient)}); please report "
                    "it with the specification"))

    def _key_by(self, key: object, support: frozenset[int], second: bool) -> None:
        """Key the cofactors of function ``key``, which mentions no current bit outside
        ``support``, by the bits it does mention (and, with ``second``, cache its cofactor by
        the whole state too)."""
        bits = self._first_bits[key] = [b for b in self.sys_cur_bits if b in support]
        self._first_get[key] = _getter([self._cur_position[b] for b in bits])
        self._first_varset[key] = self.mgr.varset(bits)
        if second:
            bits = self._second_bits[key] = [b for b in self.env_cur_bits if b in support]
            self._second_get[key] = _getter([self._cur_position[b] for b in bits])
            self._second_varset[key] = self.mgr.varset(bits)

    def _inputs(self, allowed: Function) -> _Inputs:
        """``enumerate_assignments(allowed, env′ bits)``, the same inputs in the same
        least-first order, by the manager's walk of the function's nodes
        (:meth:`~stride.compiler.bdd.protocol.Manager.assignment_walk`: no BDD operation, and
        the sub-diagrams the nodes' functions share walked once).  Memoised by the function:
        nodes whose states allow the same inputs share the work."""
        found = self._input_memo.get(allowed)
        if found is None:
            inputs = [self._input(values) for values in self._walk(allowed)]
            by_label = sorted(range(len(inputs)), key=lambda k: inputs[k].order)
            found = _Inputs(inputs, by_label, tuple(inputs[k].label for k in by_label))
            self._input_memo[allowed] = found
        return found

    def _input(self, key: tuple[bool, ...]) -> _Input:
        """The record of one input (env′ bits, most significant first), made once."""
        found = self._input_records.get(key)
        if found is None:
            label = tuple(self._value_of(k, key[start:end])
                          for k, (start, end) in enumerate(self._label_slices))
            found = _Input(key, self._mask(key), self._state_cube(self.env_next_bits, key), label,
                           _sort_key(label))
            self._input_records[key] = found
        return found

    def _value_of(self, k: int, bits: tuple[bool, ...]) -> Value:
        """Input k's value at its env′ bits ``bits`` (msb first), as :meth:`_decode_states`."""
        found = self._values[k].get(bits)
        if found is None:
            dom, top, weights = self._label_layout[k]
            start = self._label_slices[k][0]
            code = sum(w for pos, w in weights if bits[pos - start])
            found = self._values[k][bits] = code_value(dom, min(code, top))
        return found

    def _mask(self, env_bits: tuple[bool, ...]) -> tuple[bool, ...]:
        """Env bits (most significant first) with the transient inputs' bits false."""
        if not self.transient_positions:
            return env_bits
        out: tuple[bool, ...] = ()
        for start, end, zeros in self._kept_runs:
            out += env_bits[start:end] + zeros
        return out

    def _cube(self, assignment: dict[int, bool]) -> Function:
        """χ_A, the conjunction of the literals of ``assignment``."""
        cube = self.mgr.true
        for b, val in assignment.items():
            cube = cube & self.literals[b][val]
        return cube

    def _state_cube(self, bits: list[int], values: tuple[bool, ...]) -> Function:
        """χ of ``bits`` (a list of whole variables, each most significant bit first, as
        :func:`bits_msb_first`) at ``values``: the same function as :meth:`_cube`, built from
        each variable's value cube and memoised per prefix of variables."""
        groups = self._groups.get(id(bits))
        if groups is None:
            groups, k = [], 0
            by_bit = {b: name for name, vb in self.sym.bits.items() for b in (*vb.cur, *vb.nxt)}
            while k < len(bits):
                j = k
                while j < len(bits) and by_bit[bits[j]] == by_bit[bits[k]]:
                    j += 1
                groups.append((k, j, tuple(bits[:j]), tuple(bits[k:j])))
                k = j
            self._groups[id(bits)] = groups
        memo, cube = self._cube_memo, self.mgr.true
        for k, j, prefix, own in groups:
            key = (prefix, values[:j])
            found = memo.get(key)
            if found is None:
                part_key = (own, values[k:j])
                part = memo.get(part_key)
                if part is None:
                    part = self._cube(dict(zip(own, values[k:j], strict=True)))
                    memo[part_key] = part
                found = memo[key] = cube & part
            cube = found
        return cube

    def _at(self, key: object, f: Function, state: tuple[bool, ...],
            chi_env: Function) -> Function:
        """The cofactor of ``f`` by the node's current state (its bits in the order of the
        env then sys current bits), in two steps: by the system's current bits (cached per
        ``key`` and the values of the bits ``f`` mentions, which few distinct robot states
        share), then by the environment's (the node's cube ``chi_env``; cached too for the
        functions that mention few environment bits, and skipped for those that mention
        none; the other functions' second cofactors per first cofactor and ``chi_env``).
        Equal to the cofactor by the whole state's cube at once."""
        values = self._first_get.get(key, self._all_sys_get)(state)
        env_get = self._second_get.get(key)
        if env_get is not None:
            env_values = env_get(state)
            whole = self._second.get((key, values, env_values))
            if whole is not None:
                return whole
        g = self._first.get((key, values))
        if g is None:
            bits = self._first_bits.get(key, self.sys_cur_bits)
            g = self.mgr.and_exists(f, self._cube(dict(zip(bits, values, strict=True))),
                                    self._first_varset.get(key, self.sys_cur_varset))
            self._first[(key, values)] = g
        if env_get is None:
            found = self._by_env.get((g, chi_env))
            if found is None:
                found = self._by_env[(g, chi_env)] = self.mgr.and_exists(g, chi_env,
                                                                         self.env_cur_varset)
            return found
        # f mentions no environment bit but those it is keyed by (none: no second step)
        if len(env_values) == len(self.env_cur_bits):
            out = self.mgr.and_exists(g, chi_env, self.env_cur_varset)
        elif env_values:
            cube = self._cube(dict(zip(self._second_bits[key], env_values, strict=True)))
            out = self.mgr.and_exists(g, cube, self._second_varset[key])
        else:
            out = g
        self._second[(key, values, env_values)] = out
        return out

    def _entry(self, goal: int, state: tuple[bool, ...], chi_env: Function,
               hint: int | None = None) -> int:
        """The first strategy entry of ``goal`` whose states include the node's state (the
        least i whose prefix union holds there; the prefixes only grow).  ``hint``, an index
        to try first (the entry of the node's parent: moves mostly stay in its entry or go to
        the one before), only narrows the search: the entry before the hint is tried first,
        then the hint; below them the search gallops down, above them it bisects.  The answer
        is the same as a plain binary search's."""
        covers, false = self.covers[goal], self.mgr.false
        first, by_env, sys_values = self._first, self._by_env, self._all_sys_get(state)

        def holds(i: int) -> bool:
            """Whether union i holds at the state: :meth:`_at`'s answer, looked up in its
            caches directly when they have it (most checks)."""
            key = ("cover", goal, i)
            g = first.get((key, sys_values))
            if g is not None:
                if g == false:
                    return False
                found = by_env.get((g, chi_env))
                if found is not None:
                    return bool(found != false)
            return bool(self._at(key, covers[i], state, chi_env) != false)

        if not covers:
            raise _no_answer()
        last = len(covers) - 1
        lo, hi = 0, last  # the answer is in [lo, hi] if the union holds at hi
        known = False  # whether it is known to hold at hi
        if hint is not None and 0 <= hint <= last:
            if hint > 0 and holds(hint - 1):
                hi, step, known = hint - 1, 1, True
                while hi - step >= 0 and holds(hi - step):
                    hi -= step
                    step *= 2
                lo = max(hi - step + 1, 0)  # hi - step fails (or is below 0)
            elif holds(hint):
                return hint  # and hint - 1 fails
            else:
                lo = hint + 1
        if not known and (lo > last or not holds(last)):
            raise _no_answer()
        while lo < hi:
            mid = (lo + hi) // 2
            if not holds(mid):
                lo = mid + 1
            else:
                hi = mid
        return lo

    def _moves(self, state: tuple[bool, ...], goal: int, hint: int | None = None
               ) -> tuple[Function, Function, Function]:
        """For one node: the inputs ρe allows (over e′), and the moves its strategy entry
        allows and those that reach Gj ∧ Z′ (over e′ and s′), all cofactored by the state
        (:meth:`_at`), so that one input's answer is a cofactor by the input alone.  The
        node's strategy entry is left in ``self.entry_found`` (``hint``: see :meth:`_entry`)."""
        mgr, conj = self.mgr, self._and
        env_values = state[:len(self.env_cur_bits)]
        chi_env = self._env_cubes.get(env_values)
        if chi_env is None:
            chi_env = self._env_cubes[env_values] = self._state_cube(self.env_cur_bits,
                                                                     env_values)
        allowed = mgr.true
        for k, part in enumerate(self.sym.env_trans.parts):
            allowed = conj(allowed, self._at(("env", k), part, state, chi_env))
        if allowed == mgr.false:  # no input, so nothing to answer
            return allowed, allowed, allowed
        entry = self.entry_found = self._entry(goal, state, chi_env, hint)
        options = self._at(("entry", goal, entry), self.entries[goal][entry][1], state, chi_env)
        for k, part in enumerate(self.sym.sys_trans.parts):
            options = conj(options, self._at(("sys", k), part, state, chi_env))
        return allowed, options, conj(options, self._at(("reach", goal), self.reach[goal],
                                                        state, chi_env))

    def _and(self, f: Function, g: Function) -> Function:
        """f ∧ g, memoised: nodes share few distinct cofactors, so their conjunctions repeat."""
        found = self._and_memo.get((f, g))
        if found is None:
            found = self._and_memo[(f, g)] = f & g
        return found

    def _pick(self, f: Function) -> tuple[bool, ...]:
        """``pick(f, s′ bits)`` as values in that order, memoised by the function (answers
        repeat across nodes)."""
        choice = self._pick_memo.get(f)
        if choice is None:
            picked = self.mgr.pick(f, self.sys_next_bits)
            assert picked is not None
            choice = self._pick_memo[f] = tuple(picked[b] for b in self.sys_next_bits)
        return choice

    def _answers(self, options: Function, towards: Function, goal: int
                 ) -> dict[_Input, _Successor]:
        """The table of the successors :meth:`_answer` gives inputs at (options, towards),
        pursuing ``goal``, filled as inputs meet it."""
        key = (options, towards, goal)
        table = self._answer_memo.get(key)
        if table is None:
            table = self._answer_memo[key] = {}
        return table

    def _answer(self, options: Function, towards: Function, goal: int, inp: _Input
                ) -> _Successor:
        """The system's answer to ``inp`` (values of the s′ bits) and the next memory, as the
        successor's bits, its key and the goal it pursues."""
        mgr = self.mgr
        # towards ⊆ options, so a preferred move settles the answer without ``here``; most
        # nodes have none (towards is ⊥: 252 of the 254 pairs on the joint belief game)
        preferred = (mgr.false if towards == mgr.false
                     else mgr.and_exists(towards, inp.cube, self.env_next_varset))
        if preferred != mgr.false:
            answer, reached = self._pick(preferred), True
        else:
            here = mgr.and_exists(options, inp.cube, self.env_next_varset)
            if here == mgr.false:
                raise _no_answer()
            answer, reached = self._pick(here), False
        new_goal = (goal + 1) % len(self.entries) if reached else goal
        return inp.key + answer, self._key_id((inp.masked + answer, new_goal)), new_goal

    def _key_id(self, key: tuple[tuple[bool, ...], int]) -> int:
        """A number for a node key (masked state bits, goal), the same for equal keys: edges
        find their successors by it (a small int hashes faster than the key, and each key is
        numbered once per answer, not once per edge)."""
        return self._key_ids.setdefault(key, len(self._key_ids))

    def initial_states(self) -> list[dict[int, bool]]:
        sym, mgr = self.sym, self.mgr
        w = self.sol.winning
        cur_bits = self.env_cur_bits + self.sys_cur_bits
        if self.sol.init_semantics is InitSemantics.ROBOTICS:
            return enumerate_assignments(sym, sym.env_init & sym.sys_init, cur_bits)
        sys_cur = mgr.varset(self.sys_cur_bits)
        inputs = enumerate_assignments(sym, mgr.exists(sym.env_init, sys_cur), self.env_cur_bits)
        out = []
        for e in inputs:
            options = mgr.restrict(sym.env_init & sym.sys_init & w, e)
            s = mgr.pick(options, self.sys_cur_bits)
            assert s is not None, "realizable game without a winning initial output"
            out.append({**e, **s})
        return out

    def extract(self, progress: Callable[[str], None] | None = None,
                limit: int | None = None) -> tuple[Machine, ExtractStats]:
        t0 = time.perf_counter()
        sym = self.sym
        cur_bits = self.env_cur_bits + self.sys_cur_bits
        # a successor's current bits are the input's and the answer's next bits, in this order
        index: dict[int, int] = {}
        """Node by the number of its key (:meth:`_key_id`)."""
        states: list[tuple[bool, ...]] = []
        goals: list[int] = []
        allows: list[_Inputs | None] = []
        """Per node, its inputs (``None`` until it is expanded)."""
        successors: list[list[int]] = []
        """Per node, the successor of each of its inputs, in the order of ``allows``."""
        hints: list[int | None] = []
        """Per node, the strategy entry to try first: its first parent's, when the parent
        pursued the same goal (a search hint only, see :meth:`_entry`)."""
        queue: deque[int] = deque()

        def new(bits: tuple[bool, ...], goal: int, hint: int | None) -> int:
            n = len(states)
            states.append(bits)
            goals.append(goal)
            hints.append(hint)
            allows.append(None)
            successors.append([])
            queue.append(n)
            if limit is not None and n >= limit:
                raise StrideError(Diagnostic.error(
                    f"the explicit strategy exceeds {limit} nodes",
                    hint="raise the node limit or keep the controller symbolic",
                ))
            return n

        initial: list[int] = []
        n_env = len(self.env_cur_bits)
        for s in self.initial_states():  # distinct states: a node each
            bits = tuple(s[b] for b in cur_bits)
            initial.append(new(bits, 0, None))
            # successors reach the first initial node of each masked key
            index.setdefault(self._key_id((self._mask(bits[:n_env]) + bits[n_env:], 0)),
                             initial[-1])
        done = 0
        while queue:
            n = queue.popleft()
            goal = goals[n]
            allowed, options, towards = self._moves(states[n], goal, hints[n])
            hint = self.entry_found
            out = successors[n]
            table = self._answers(options, towards, goal)
            inputs = allows[n] = self._inputs(allowed)
            for inp in inputs.inputs:
                found = table.get(inp)
                if found is None:
                    found = table[inp] = self._answer(options, towards, goal, inp)
                bits, key, new_goal = found
                succ = index.get(key)
                if succ is None:
                    succ = index[key] = new(bits, new_goal, hint if new_goal == goal else None)
                out.append(succ)
            done += 1
            if progress and done % 2000 == 0:
                progress(f"strategy extraction: {done} nodes expanded, {len(queue)} queued")
        machine = Machine(
            variables=sym.game.variables,
            inputs=tuple(self.env_names),
            outputs=tuple(self.sys_names),
            values=self._decode_states(cur_bits, states),
            goal=tuple(goals),
            edges=tuple(_edges(allow, succs) for allow, succs in zip(allows, successors,
                                                                    strict=True)),
            initial=tuple(initial),
            transient=self.transient,
        )
        stats = ExtractStats(machine.num_nodes, machine.num_edges, time.perf_counter() - t0)
        if progress:
            progress(f"strategy: {stats.nodes} nodes, {stats.edges} edges in {stats.seconds:.2f} s")
        return machine, stats


    def _layout(self, names: list[str], bits: list[int], primed: bool
                ) -> list[tuple[Domain, int, tuple[tuple[int, int], ...]]]:
        """Per variable of ``names``: its domain, its largest code, and for each of its
        (current or next) bits the bit's position in ``bits`` and its weight in the code."""
        position = {b: k for k, b in enumerate(bits)}
        out = []
        for name in names:
            vb = self.sym.bits[name]
            dom = vb.variable.domain
            out.append((dom, dom.size() - 1,
                        tuple((position[b], 1 << k)
                              for k, b in enumerate(vb.nxt if primed else vb.cur))))
        return out

    def _decode_states(self, cur_bits: list[int], states: list[tuple[bool, ...]]
                       ) -> tuple[tuple[Value, ...], ...]:
        """Every node's valuation, as :meth:`SymbolicGame.decode` of its bits (the same
        values): each variable's codes for all nodes at once, each distinct code decoded
        once."""
        layout = self._layout([v.name for v in self.sym.game.variables], cur_bits,
                              primed=False)
        if not states:
            return ()
        bits = np.array(states, dtype=np.int64).reshape(len(states), len(cur_bits))
        columns: list[list[Value]] = []
        for dom, top, weights in layout:
            code = np.zeros(len(states), dtype=np.int64)
            for pos, w in weights:
                code += bits[:, pos] * w
            distinct, where = np.unique(np.minimum(code, top), return_inverse=True)
            values = [code_value(dom, int(c)) for c in distinct.tolist()]
            columns.append([values[i] for i in where.reshape(-1).tolist()])
        return tuple(zip(*columns, strict=True))


def minimise(machine: Machine) -> Machine:
    """Merge equivalent nodes: the coarsest partition of nodes with equal valuations such that
    merged nodes send every input to merged successors (partition refinement).  The merged node
    keeps the least goal index; initial nodes map to their blocks.  With transient inputs,
    non-initial nodes with valuations equal up to them may merge (the merged node keeps its
    first node's valuation); an initial node merges only with initial nodes of its whole
    valuation (so it keeps it; at most one node more per initial node than merging it up to the
    transient inputs too)."""
    nodes = range(machine.num_nodes)
    ids: dict[object, int] = {}
    if machine.transient:
        initial = set(machine.initial)
        keep = [k for k, v in enumerate(machine.variables) if v.name not in machine.transient]
        block = [ids.setdefault((tuple(vals[k] for k in keep), vals if n in initial else None),
                                len(ids)) for n, vals in enumerate(machine.values)]
    else:
        block = [ids.setdefault(vals, len(ids)) for vals in machine.values]
    count = len(ids)
    if count == machine.num_nodes:  # every node its own block already: nothing merges
        return Machine(variables=machine.variables, inputs=machine.inputs,
                       outputs=machine.outputs, values=machine.values, goal=machine.goal,
                       edges=machine.edges, initial=tuple(dict.fromkeys(machine.initial)),
                       transient=machine.transient)
    # a node's signature is its block, its labels (one id per distinct label sequence) and its
    # successors' blocks: as fine a partition as (block, ((label, successor's block), ...))
    labels: dict[tuple[tuple[Value, ...], ...], int] = {}
    label_ids = [labels.setdefault(tuple(lbl for lbl, _ in e), len(labels))
                 for e in machine.edges]
    succs = [tuple(s for _, s in e) for e in machine.edges]
    while True:
        ids = {}
        at = block.__getitem__
        new_block = [ids.setdefault((block[n], label_ids[n], tuple(map(at, succs[n]))), len(ids))
                     for n in nodes]
        if len(ids) == count:
            break
        block, count = new_block, len(ids)
    # renumber blocks in order of their first node, so output stays deterministic
    order: dict[int, int] = {}
    for n in range(machine.num_nodes):
        order.setdefault(block[n], len(order))
    first: dict[int, int] = {}
    for n in range(machine.num_nodes):
        first.setdefault(order[block[n]], n)
    count = len(first)
    reps = [first[b] for b in range(count)]
    goal = [machine.goal[r] for r in reps]
    for n in range(machine.num_nodes):  # the least goal index of each block's nodes
        b = order[block[n]]
        if machine.goal[n] < goal[b]:
            goal[b] = machine.goal[n]
    return Machine(
        variables=machine.variables,
        inputs=machine.inputs,
        outputs=machine.outputs,
        values=tuple(machine.values[r] for r in reps),
        goal=tuple(goal),
        edges=tuple(
            tuple((lbl, order[block[s]]) for lbl, s in machine.edges[r]) for r in reps
        ),
        initial=tuple(dict.fromkeys(order[block[n]] for n in machine.initial)),
        transient=machine.transient,
    )


def _edges(allow: _Inputs | None, successors: list[int]
           ) -> tuple[tuple[tuple[Value, ...], int], ...]:
    """A node's edges (label, successor) in label order."""
    if allow is None:
        return ()
    return tuple(zip(allow.labels, [successors[k] for k in allow.by_label], strict=True))


def _getter(positions: list[int]) -> Callable[[tuple[bool, ...]], tuple[bool, ...]]:
    """The values at ``positions`` of a tuple, as a tuple."""
    if not positions:
        return lambda values: ()
    if len(positions) == 1:
        (k,) = positions
        return lambda values: (values[k],)
    return itemgetter(*positions)


def _no_answer() -> StrideError:
    return StrideError(Diagnostic.error(
        "internal error: the strategy has no answer in a winning state (a solver bug); "
        "please report it with the specification"
    ))


def _sort_key(values: tuple[Value, ...]) -> tuple[tuple[int, object], ...]:
    return tuple((0, v) if isinstance(v, bool | int) else (1, v) for v in values)


def extract(solution: Solution, progress: Callable[[str], None] | None = None,
            limit: int | None = None, merge_transient: bool = True
            ) -> tuple[Machine, ExtractStats]:
    """The reachable explicit Mealy machine of a realizable solution (non-initial nodes up to
    the transient inputs unless ``merge_transient`` is false)."""
    return Extractor(solution, merge_transient).extract(progress, limit)
