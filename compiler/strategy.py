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

    def _answer(self, state: dict[int, bool], goal: int, inp: dict[int, bool]
                ) -> tuple[dict[int, bool], int]:
        mgr = self.mgr
        for states, move in self.entries[goal]:
            if mgr.restrict(states, state) == mgr.false:
                continue
            here = {**state, **inp}
            options = self.sym.sys_trans.restrict(here) & mgr.restrict(move, here)
            if options == mgr.false:
                break
            towards = mgr.restrict(self.reach[goal], {**state, **inp})
            preferred = options & towards
            if preferred != mgr.false:
                choice = mgr.pick(preferred, self.sys_next_bits)
                assert choice is not None
                return choice, (goal + 1) % len(self.entries)
            choice = mgr.pick(options, self.sys_next_bits)
            assert choice is not None
            return choice, goal
        raise StrideError(Diagnostic.error(
            "internal error: the strategy has no answer in a winning state (a solver bug); "
            "please report it with the specification"
        ))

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
            allowed = sym.env_trans.restrict(state)
            for inp in enumerate_assignments(sym, allowed, self.env_next_bits):
                answer, new_goal = self._answer(state, goal, inp)
                succ = {to_cur[b]: v for b, v in {**inp, **answer}.items()}
                label = tuple(sym.decode(inp, self.env_names, primed=True).values())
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


def _sort_key(values: tuple[Value, ...]) -> tuple[tuple[int, object], ...]:
    return tuple((0, v) if isinstance(v, bool | int) else (1, v) for v in values)


def extract(solution: Solution, progress: Callable[[str], None] | None = None,
            limit: int | None = None) -> tuple[Machine, ExtractStats]:
    """The reachable explicit Mealy machine of a realizable solution."""
    return Extractor(solution).extract(progress, limit)
