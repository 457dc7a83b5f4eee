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
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

from stride.compiler.bdd.protocol import Function
from stride.compiler.encode import SymbolicGame
from stride.compiler.ir import InitSemantics, Value
from stride.compiler.machine import Machine
from stride.compiler.solve import Solution
from stride.dsl.diagnostics import Diagnostic, StrideError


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


class Extractor:
    def __init__(self, solution: Solution) -> None:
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
        z_next = sym.prime(solution.winning)
        self.reach = [g & z_next for g in sym.sys_live]
        self.entries: list[list[tuple[Function, Function]]] = [[] for _ in sym.sys_live]
        for e in solution.entries:
            self.entries[e.goal].append((e.states, e.target))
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
        self.env_next_literals = [(*self.literals[b], self.mgr.varset([b]))
                                  for b in self.env_next_bits]

    def _inputs(self, allowed: Function) -> list[dict[int, bool]]:
        """``enumerate_assignments(allowed, env′ bits)`` by one depth-first walk in the same
        least-first order: each bit cofactored once per prefix instead of once per pick."""
        false, true = self.mgr.false, self.mgr.true
        and_exists = self.mgr.and_exists
        literals = self.env_next_literals
        bits = self.env_next_bits
        out: list[dict[int, bool]] = []
        values: list[bool] = []

        def walk(f: Function, k: int) -> None:
            if k == len(bits):
                if f != true:
                    raise ValueError("the allowed inputs depend on more than the inputs")
                out.append(dict(zip(bits, values, strict=True)))
                return
            low_lit, high_lit, var = literals[k]
            for value, lit in ((False, low_lit), (True, high_lit)):
                g = and_exists(f, lit, var)
                if g != false:
                    values.append(value)
                    walk(g, k + 1)
                    values.pop()

        walk(allowed, 0)
        return out

    def _cube(self, assignment: dict[int, bool]) -> Function:
        """χ_A, the conjunction of the literals of ``assignment``."""
        cube = self.mgr.true
        for b, val in assignment.items():
            cube = cube & self.literals[b][val]
        return cube

    def _entry(self, goal: int, state: Function) -> int:
        """The first strategy entry of ``goal`` whose states include the cube ``state`` (the
        least i whose prefix union meets it: binary search, the prefixes only grow)."""
        covers, false = self.covers[goal], self.mgr.false
        if not covers or covers[-1] & state == false:
            raise _no_answer()
        lo, hi = 0, len(covers) - 1
        while lo < hi:
            mid = (lo + hi) // 2
            if covers[mid] & state == false:
                lo = mid + 1
            else:
                hi = mid
        return lo

    def _moves(self, state: dict[int, bool], goal: int) -> tuple[Function, Function, Function]:
        """For one node: the inputs ρe allows (over e′), and the moves its strategy entry
        allows and those that reach Gj ∧ Z′ (over e′ and s′), all cofactored by the state
        once (by the state's cube at once, not bit by bit), so that one input's answer is a
        cofactor by the input alone."""
        mgr = self.mgr
        chi = self._cube(state)
        cur = self.cur_varset

        def at(f: Function) -> Function:
            return mgr.and_exists(f, chi, cur)

        allowed = mgr.true
        for part in self.sym.env_trans.parts:
            allowed = allowed & at(part)
        if allowed == mgr.false:  # no input, so nothing to answer
            return allowed, allowed, allowed
        move = self.entries[goal][self._entry(goal, chi)][1]
        options = at(move)
        for part in self.sym.sys_trans.parts:
            options = options & at(part)
        return allowed, options, options & at(self.reach[goal])

    def _answer(self, options: Function, towards: Function, goal: int, inp: dict[int, bool]
                ) -> tuple[dict[int, bool], int]:
        mgr = self.mgr
        chi = self._cube(inp)
        here = mgr.and_exists(options, chi, self.env_next_varset)
        if here == mgr.false:
            raise _no_answer()
        preferred = mgr.and_exists(towards, chi, self.env_next_varset)
        if preferred != mgr.false:
            choice = mgr.pick(preferred, self.sys_next_bits)
            assert choice is not None
            return choice, (goal + 1) % len(self.entries)
        choice = mgr.pick(here, self.sys_next_bits)
        assert choice is not None
        return choice, goal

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
        to_cur = {n: c for vb in sym.bits.values() for c, n in zip(vb.cur, vb.nxt, strict=True)}
        index: dict[tuple[tuple[bool, ...], int], int] = {}
        states: list[dict[int, bool]] = []
        goals: list[int] = []
        edges: list[list[tuple[tuple[Value, ...], int]]] = []
        queue: deque[int] = deque()
        labels: dict[tuple[bool, ...], tuple[Value, ...]] = {}

        def node(state: dict[int, bool], goal: int) -> int:
            key = (tuple(state[b] for b in cur_bits), goal)
            found = index.get(key)
            if found is not None:
                return found
            n = len(states)
            index[key] = n
            states.append(state)
            goals.append(goal)
            edges.append([])
            queue.append(n)
            if limit is not None and n >= limit:
                raise StrideError(Diagnostic.error(
                    f"the explicit strategy exceeds {limit} nodes",
                    hint="raise the node limit or keep the controller symbolic",
                ))
            return n

        initial = [node(s, 0) for s in self.initial_states()]
        done = 0
        while queue:
            n = queue.popleft()
            state, goal = states[n], goals[n]
            allowed, options, towards = self._moves(state, goal)
            for inp in self._inputs(allowed):
                answer, new_goal = self._answer(options, towards, goal, inp)
                succ = {to_cur[b]: v for b, v in {**inp, **answer}.items()}
                inp_key = tuple(inp[b] for b in self.env_next_bits)
                label = labels.get(inp_key)
                if label is None:
                    label = tuple(sym.decode(inp, self.env_names, primed=True).values())
                    labels[inp_key] = label
                edges[n].append((label, node(succ, new_goal)))
            done += 1
            if progress and done % 2000 == 0:
                progress(f"strategy extraction: {done} nodes expanded, {len(queue)} queued")
        machine = Machine(
            variables=sym.game.variables,
            inputs=tuple(self.env_names),
            outputs=tuple(self.sys_names),
            values=tuple(
                tuple(sym.decode(s, [v.name for v in sym.game.variables]).values())
                for s in states
            ),
            goal=tuple(goals),
            edges=tuple(tuple(sorted(e, key=lambda x: _sort_key(x[0]))) for e in edges),
            initial=tuple(initial),
        )
        stats = ExtractStats(machine.num_nodes, machine.num_edges, time.perf_counter() - t0)
        if progress:
            progress(f"strategy: {stats.nodes} nodes, {stats.edges} edges in {stats.seconds:.2f} s")
        return machine, stats


def minimise(machine: Machine) -> Machine:
    """Merge equivalent nodes: the coarsest partition of nodes with equal valuations such that
    merged nodes send every input to merged successors (partition refinement).  The merged node
    keeps the least goal index; initial nodes map to their blocks."""
    block: dict[int, int] = {}
    ids: dict[object, int] = {}
    for n in range(machine.num_nodes):
        block[n] = ids.setdefault(machine.values[n], len(ids))
    while True:
        ids = {}
        new_block: dict[int, int] = {}
        for n in range(machine.num_nodes):
            sig = (block[n], tuple((lbl, block[s]) for lbl, s in machine.edges[n]))
            new_block[n] = ids.setdefault(sig, len(ids))
        if len(ids) == len(set(block.values())):
            break
        block = new_block
    # renumber blocks in order of their first node, so output stays deterministic
    order: dict[int, int] = {}
    for n in range(machine.num_nodes):
        order.setdefault(block[n], len(order))
    first: dict[int, int] = {}
    for n in range(machine.num_nodes):
        first.setdefault(order[block[n]], n)
    count = len(first)
    reps = [first[b] for b in range(count)]
    goal = [min(machine.goal[n] for n in range(machine.num_nodes) if order[block[n]] == b)
            for b in range(count)] if count < 2000 else [machine.goal[r] for r in reps]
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
    )


def _no_answer() -> StrideError:
    return StrideError(Diagnostic.error(
        "internal error: the strategy has no answer in a winning state (a solver bug); "
        "please report it with the specification"
    ))


def _sort_key(values: tuple[Value, ...]) -> tuple[tuple[int, object], ...]:
    return tuple((0, v) if isinstance(v, bool | int) else (1, v) for v in values)


def extract(solution: Solution, progress: Callable[[str], None] | None = None,
            limit: int | None = None) -> tuple[Machine, ExtractStats]:
    """The reachable explicit Mealy machine of a realizable solution."""
    return Extractor(solution).extract(progress, limit)
