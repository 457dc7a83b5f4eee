"""Verify an explicit controller (``stride.compiler.machine.Machine``) against its game.

A machine is correct for the game (thesis eq. 2.7) when, under the chosen initial semantics:

1. its shape matches the game (variables, inputs, outputs, values within their domains);
2. every initial node satisfies θe ∧ θs; under ``"forall-exists"`` every environment valuation e
   with ∃s. θe(e, s) has an initial node whose environment part is e; under ``"robotics"`` every
   state satisfying θe ∧ θs is an initial node;
3. every edge (n, e′, m) keeps ρe(vₙ, v′) and ρs(vₙ, v′), where v′ is vₘ with its environment
   part e′, and vₘ's environment part is e′ — except in the inputs whose current value no
   formula of ρe, ρs, Ji, Gj reads (transient inputs: their stored value is never read);
4. every reachable node answers every move e′ with ρe(vₙ, e′) (completeness);
5. no reachable cycle meets every Ji infinitely often while missing some Gj forever: for each j,
   drop the edges satisfying Gj; a non-trivial strongly connected component of the rest whose
   edges cover every Ji is a run the environment plays by its assumptions and the system loses.

Ji and Gj are judged on edges, i.e. on (source valuation, target valuation with the label's
inputs).  The check shares no
code with the compiler; it reports what it finds as plain messages naming the node, the edge and
the conjunct's label.  Usage::

    from reference.check_machine import check_machine

    assert check_machine(game, machine) == []
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

from stride.compiler.ir import Conjunct, Game, InitSemantics, Value
from stride.compiler.machine import Machine

from .evaluate import Evaluator, PartialState, valuations

Edge = tuple[int, tuple[Value, ...], int]


class _Conjuncts:
    """A section's conjuncts, each with its evaluator, to name the ones a valuation breaks."""

    def __init__(self, section: str, conjuncts: Sequence[Conjunct], names: Sequence[str]) -> None:
        self.items = [
            (
                f"{section} #{k} {c.label!r}" if c.label else f"{section} #{k}",
                Evaluator(c.formula, names),
            )
            for k, c in enumerate(conjuncts)
        ]

    def broken(self, cur: PartialState, nxt: PartialState | None = None) -> list[str]:
        return [name for name, ev in self.items if not ev.holds(cur, nxt)]

    def __len__(self) -> int:
        return len(self.items)


def strongly_connected_components(
    nodes: Sequence[int], succ: dict[int, list[int]]
) -> list[list[int]]:
    """Tarjan's algorithm (iterative), over ``nodes`` and the successor lists ``succ``."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    components: list[list[int]] = []
    for root in nodes:
        if root in index:
            continue
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        work = [(root, 0)]
        while work:
            v, k = work[-1]
            out = succ.get(v, [])
            if k < len(out):
                work[-1] = (v, k + 1)
                w = out[k]
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, 0))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
            if low[v] == index[v]:
                component: list[int] = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.append(w)
                    if w == v:
                        break
                components.append(sorted(component))
    return components


class _Checker:
    def __init__(self, game: Game, machine: Machine, semantics: InitSemantics) -> None:
        self.game = game
        self.m = machine
        self.semantics = semantics
        self.names = [v.name for v in game.variables]
        self.env_pos = [k for k, v in enumerate(game.variables) if v.owner == "env"]
        self.sys_pos = [k for k, v in enumerate(game.variables) if v.owner == "sys"]
        self.env_vals = valuations(game.env_vars)
        self.sys_vals = valuations(game.sys_vars)
        self.theta_e = _Conjuncts("env_init", game.env_init, self.names)
        self.theta_s = _Conjuncts("sys_init", game.sys_init, self.names)
        self.rho_e = _Conjuncts("env_safety", game.env_safety, self.names)
        self.rho_s = _Conjuncts("sys_safety", game.sys_safety, self.names)
        self.assumptions = _Conjuncts("env_liveness", game.env_liveness, self.names)
        self.goals = _Conjuncts("sys_liveness", game.sys_liveness, self.names)
        read = {k for part in (self.rho_e, self.rho_s, self.assumptions, self.goals)
                for _, ev in part.items for k in ev.support_current}
        self.exact_pos = [k for k in self.env_pos if k in read]
        """Inputs whose current value is read: a node's value must be its edges' label's."""
        self.errors: list[str] = []

    # -- descriptions ---------------------------------------------------------------------

    def node(self, n: int) -> str:
        vals = ", ".join(f"{k}={x}" for k, x in zip(self.names, self.m.values[n], strict=True))
        return f"node {n} ({vals})"

    def inputs(self, label: tuple[Value, ...]) -> str:
        return "(" + ", ".join(f"{k}={x}" for k, x in zip(self.m.inputs, label, strict=True)) + ")"

    def edge(self, src: int, label: tuple[Value, ...], dst: int) -> str:
        return f"edge {self.node(src)} --{self.inputs(label)}--> node {dst}"

    def partial(self, env: tuple[Value, ...], sys: tuple[Value, ...] | None) -> PartialState:
        full: list[Value | None] = [None] * len(self.names)
        for k, x in zip(self.env_pos, env, strict=True):
            full[k] = x
        if sys is not None:
            for k, x in zip(self.sys_pos, sys, strict=True):
                full[k] = x
        return tuple(full)

    def next_of(self, label: tuple[Value, ...], dst: int) -> tuple[Value, ...]:
        """The next valuation of an edge: the label's inputs, the target's outputs."""
        full = list(self.m.values[dst])
        for k, x in zip(self.env_pos, label, strict=True):
            full[k] = x
        return tuple(full)

    # -- the checks -----------------------------------------------------------------------

    def shape(self) -> bool:
        """Check 1; False when the machine is too malformed to check further."""
        m, g = self.m, self.game
        if [(v.name, v.domain, v.owner) for v in m.variables] != [
            (v.name, v.domain, v.owner) for v in g.variables
        ]:
            self.errors.append(
                f"machine variables {[v.name for v in m.variables]} do not match the game's "
                f"{self.names} (names, domains, owners, order)"
            )
            return False
        if list(m.inputs) != [g.variables[k].name for k in self.env_pos]:
            self.errors.append(f"machine inputs {list(m.inputs)} are not the env variables")
            return False
        if list(m.outputs) != [g.variables[k].name for k in self.sys_pos]:
            self.errors.append(f"machine outputs {list(m.outputs)} are not the sys variables")
            return False
        n = m.num_nodes
        if len(m.goal) != n or len(m.edges) != n:
            self.errors.append(f"{n} nodes but {len(m.goal)} goals and {len(m.edges)} edge lists")
            return False
        ok = True
        for k, vals in enumerate(m.values):
            if len(vals) != len(self.names):
                self.errors.append(
                    f"node {k} has {len(vals)} values for {len(self.names)} variables"
                )
                ok = False
                continue
            for v, x in zip(g.variables, vals, strict=True):
                if type(x) is not type(v.domain.values()[0]) or x not in v.domain.values():
                    self.errors.append(f"node {k}: {v.name}={x!r} is outside its domain {v.domain}")
                    ok = False
            if not 0 <= m.goal[k] < max(1, len(self.goals)):
                self.errors.append(f"node {k}: goal index {m.goal[k]} out of range")
        for src, _, dst in m.iter_edges():
            if not 0 <= dst < n:
                self.errors.append(f"node {src}: edge to nonexistent node {dst}")
                ok = False
        for k in m.initial:
            if not 0 <= k < n:
                self.errors.append(f"initial node {k} does not exist")
                ok = False
        return ok

    def initial(self) -> None:
        """Check 2."""
        m = self.m
        for k in m.initial:
            v = m.values[k]
            for name in self.theta_e.broken(v) + self.theta_s.broken(v):
                self.errors.append(f"initial {self.node(k)} violates {name}")
        present = {m.values[k] for k in m.initial}
        present_env = {tuple(v[p] for p in self.env_pos) for v in present}
        reads_sys = any(
            k in self.sys_pos for _, ev in self.theta_e.items for k in ev.support_current
        )
        for e in self.env_vals:
            if self.semantics is InitSemantics.FORALL_EXISTS:
                # ∃s. θe(e, s): one system valuation suffices when θe does not read outputs
                candidates = self.sys_vals if reads_sys else self.sys_vals[:1]
                if e not in present_env and any(
                    not self.theta_e.broken(self.partial(e, y)) for y in candidates
                ):
                    self.errors.append(f"no initial node for the initial input {self.inputs(e)}")
                continue
            if not reads_sys and self.theta_e.broken(self.partial(e, self.sys_vals[0])):
                continue
            for y in self.sys_vals:
                if self.theta_e.broken(self.partial(e, y)):
                    continue
                state = self.partial(e, y)
                if not self.theta_s.broken(state) and state not in present:
                    vals = ", ".join(f"{k}={x}" for k, x in zip(self.names, state, strict=True))
                    self.errors.append(f"no initial node for the initial state ({vals})")

    def edges(self) -> None:
        """Check 3, and that each node's edges have distinct labels sorted by input values."""
        m = self.m
        for src, out in enumerate(m.edges):
            labels = [label for label, _ in out]
            if len(set(labels)) != len(labels):
                self.errors.append(f"{self.node(src)} has two edges with the same input")
            elif labels != sorted(labels) and labels != sorted(labels, key=self.domain_order):
                self.errors.append(f"{self.node(src)}: edges are not sorted by input values")
            for label, dst in out:
                cur, nxt = m.values[src], self.next_of(label, dst)
                if any(m.values[dst][p] != nxt[p] for p in self.exact_pos):
                    self.errors.append(
                        f"{self.edge(src, label, dst)}: successor's inputs differ from the label"
                    )
                    continue
                for name in self.rho_e.broken(cur, nxt) + self.rho_s.broken(cur, nxt):
                    self.errors.append(f"{self.edge(src, label, dst)} violates {name}")

    def domain_order(self, label: tuple[Value, ...]) -> tuple[int, ...]:
        """A label's values as positions in their domains (enumerations in declared order)."""
        domains = [self.game.variables[k].domain.values() for k in self.env_pos]
        return tuple(list(d).index(x) for d, x in zip(domains, label, strict=True))

    def reachable(self) -> list[int]:
        seen = set(self.m.initial)
        queue = deque(sorted(seen))
        while queue:
            n = queue.popleft()
            for _, dst in self.m.edges[n]:
                if dst not in seen:
                    seen.add(dst)
                    queue.append(dst)
        return sorted(seen)

    def complete(self, reachable: list[int]) -> None:
        """Check 4."""
        for n in reachable:
            answered = {tuple(label) for label, _ in self.m.edges[n]}
            cur = self.m.values[n]
            for e in self.env_vals:
                if e not in answered and not self.rho_e.broken(cur, self.partial(e, None)):
                    self.errors.append(f"{self.node(n)} does not answer the input {self.inputs(e)}")

    def live(self, reachable: list[int]) -> None:
        """Check 5: for each j, an SCC of the ¬Gj edges covering every Ji is a violation."""
        m = self.m
        inside = set(reachable)
        edges = [(s, lab, d) for s, lab, d in m.iter_edges() if s in inside]
        # With no guarantee, the single trivially true Gj holds on every edge: nothing to find.
        for name, goal in self.goals.items:
            kept = [e for e in edges
                    if not goal.holds(m.values[e[0]], self.next_of(e[1], e[2]))]
            succ: dict[int, list[int]] = {}
            for s, _, d in kept:
                succ.setdefault(s, []).append(d)
            for component in strongly_connected_components(reachable, succ):
                members = set(component)
                internal = [e for e in kept if e[0] in members and e[2] in members]
                if not internal:
                    continue
                uncovered = [
                    a_name
                    for a_name, a in self.assumptions.items
                    if not any(a.holds(m.values[s], self.next_of(lab, d))
                               for s, lab, d in internal)
                ]
                if uncovered:
                    continue
                self.errors.append(
                    f"{name} is never met on a reachable cycle through nodes {component} "
                    f"that meets every env liveness assumption (e.g. "
                    f"{self.edge(*internal[0])})"
                )


def check_machine(
    game: Game, machine: Machine, semantics: InitSemantics | str = InitSemantics.FORALL_EXISTS
) -> list[str]:
    """Every way ``machine`` fails to be a winning controller for ``game``; empty when it is one."""
    checker = _Checker(game, machine, InitSemantics(semantics))
    if not checker.shape():
        return checker.errors
    checker.initial()
    checker.edges()
    reachable = checker.reachable()
    checker.complete(reachable)
    checker.live(reachable)
    return checker.errors
