"""Strategy extraction written plainly from the rule documented in ``compiler/strategy.py``:
every node's moves are cofactors of the whole relations by the node's whole state, inputs are
picked one by one, nothing is cached.  The compiler's extractor caches cofactors, walks and
picks; it must build the same machine, node for node.  Transient inputs: a non-initial node is
found by its state with their bits false and its goal, and keeps the state that first reached
it; initial nodes are one per initial state, and successors find the first of each key."""

from __future__ import annotations

from collections import deque

from stride.compiler.bdd.protocol import Function
from stride.compiler.ir import InitSemantics, Value
from stride.compiler.machine import Machine
from stride.compiler.solve import Solution
from stride.compiler.strategy import bits_msb_first
from stride.compiler.transient import transient_inputs


def _cube(mgr, assignment: dict[int, bool]) -> Function:  # type: ignore[no-untyped-def]
    cube = mgr.true
    for b, v in assignment.items():
        cube = cube & (mgr.var(b) if v else ~mgr.var(b))
    return cube


def _all(mgr, f: Function, over: list[int]) -> list[dict[int, bool]]:  # type: ignore[no-untyped-def]
    out = []
    while f != mgr.false:
        a = mgr.pick(f, over)
        out.append(a)
        f = f & ~_cube(mgr, a)
    return out


def _key(values: tuple[Value, ...]) -> tuple[tuple[int, object], ...]:
    return tuple((0, v) if isinstance(v, bool | int) else (1, v) for v in values)


def extract_naive(sol: Solution) -> Machine:
    sym, mgr = sol.sym, sol.sym.mgr
    env = [v.name for v in sym.game.env_vars]
    sys_ = [v.name for v in sym.game.sys_vars]
    names = [v.name for v in sym.game.variables]
    e_cur, s_cur = bits_msb_first(sym, env, False), bits_msb_first(sym, sys_, False)
    e_nxt, s_nxt = bits_msb_first(sym, env, True), bits_msb_first(sym, sys_, True)
    cur = e_cur + s_cur
    to_cur = dict(zip(e_nxt + s_nxt, e_cur + s_cur, strict=True))
    rho_e = sym.env_trans.conjunction()
    rho_s = sym.sys_trans.conjunction()
    goals = len(sym.sys_live)
    reach = [g & sym.prime(sol.winning) for g in sym.sys_live]
    entries: list[list[tuple[Function, Function]]] = [[] for _ in range(goals)]
    for e in sol.entries:
        entries[e.goal].append((e.states, e.target))
    if sol.init_semantics is InitSemantics.ROBOTICS:
        starts = _all(mgr, sym.env_init & sym.sys_init, cur)
    else:
        starts = []
        for e in _all(mgr, mgr.exists(sym.env_init, mgr.varset(s_cur)), e_cur):
            s = mgr.pick(mgr.restrict(sym.env_init & sym.sys_init & sol.winning, e), s_cur)
            starts.append({**e, **s})
    index: dict[tuple[tuple[bool, ...], int], int] = {}
    states: list[dict[int, bool]] = []
    goal_of: list[int] = []
    edges: list[list[tuple[tuple[Value, ...], int]]] = []
    queue: deque[int] = deque()

    unread = set(bits_msb_first(sym, list(transient_inputs(sym.game)), False))

    def node(state: dict[int, bool], goal: int, first: bool = False) -> int:
        key = (tuple(False if b in unread else state[b] for b in cur), goal)
        if key not in index or first:
            index.setdefault(key, len(states))
            states.append(state)
            goal_of.append(goal)
            edges.append([])
            queue.append(len(states) - 1)
            return len(states) - 1
        return index[key]

    initial = [node(s, 0, first=True) for s in starts]
    while queue:
        n = queue.popleft()
        state, goal = states[n], goal_of[n]
        allowed = mgr.restrict(rho_e, state)
        if allowed == mgr.false:
            continue
        target = next(t for s, t in entries[goal] if mgr.restrict(s, state) != mgr.false)
        options = mgr.restrict(target & rho_s, state)
        towards = options & mgr.restrict(reach[goal], state)
        for inp in _all(mgr, allowed, e_nxt):
            preferred = mgr.restrict(towards, inp)
            if preferred != mgr.false:
                answer, new_goal = mgr.pick(preferred, s_nxt), (goal + 1) % goals
            else:
                answer, new_goal = mgr.pick(mgr.restrict(options, inp), s_nxt), goal
            succ = {to_cur[b]: v for b, v in {**inp, **answer}.items()}
            label = tuple(sym.decode(inp, env, primed=True).values())
            edges[n].append((label, node(succ, new_goal)))
    return Machine(
        variables=sym.game.variables, inputs=tuple(env), outputs=tuple(sys_),
        values=tuple(tuple(sym.decode(s, names).values()) for s in states),
        goal=tuple(goal_of),
        edges=tuple(tuple(sorted(e, key=lambda x: _key(x[0]))) for e in edges),
        initial=tuple(initial), transient=transient_inputs(sym.game))
