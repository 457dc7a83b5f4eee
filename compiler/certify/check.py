"""The certificate: the emitted machine is a winning controller for its game.

Checks, in order (each failure is a compiler bug, reported with a counterexample trace):

1. shape: the machine's variables are the game's, its values lie in their domains, every edge's
   label is its successor's input part — except for the game's *transient inputs*, those whose
   current value no formula of ρe, ρs, Ji or Gj mentions (decided here from the IR by the
   certifier's own walk, :func:`unread_inputs`; the machine may declare no other) — and no node
   has two edges for one input;
2. initial nodes satisfy θe ∧ θs, and there is one for every environment valuation with
   ∃s. θe (forall-exists semantics) or every state satisfying θe ∧ θs (robotics);
3. every edge keeps ρe and ρs (vectorised evaluation over all edges, grouped by source node:
   a subformula that reads no next value — the guards of case-by-case rules — is evaluated
   once per node, and its edges' other operands only where it leaves them undecided);
4. every reachable node answers every input ρe allows: the number of valid next inputs that ρe
   allows at the node's state (a BDD count in the certifier's own encoding, once per distinct
   value of the variables ρe reads) equals its number of edges — with 1 and 3 this means the
   edge labels are exactly the allowed inputs;
5. liveness: for each Gj, drop the edges satisfying Gj; no non-trivial strongly connected
   component of the reachable rest may contain, for every Ji, an edge satisfying Ji.

Ji and Gj are judged on edges (source values current, target values next).  An edge's next
values are its label's for the inputs (which for a transient input may differ from the value its
target stores: no formula reads that stored value) and its target's for the outputs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from itertools import chain
from operator import itemgetter

import numpy as np
import numpy.typing as npt
from stride.compiler.bdd import Function
from stride.compiler.certify import graph
from stride.compiler.certify.evaluate import (
    EvaluationError,
    Grouping,
    SymbolTable,
    evaluate,
    subexpressions,
)
from stride.compiler.certify.expressions import Shapes
from stride.compiler.certify.symbolic import Encoding
from stride.compiler.ir import (
    Conjunct,
    Const,
    Expr,
    Game,
    InitSemantics,
    Section,
    Var,
    conj,
)
from stride.compiler.machine import Machine
from stride.dsl.diagnostics import Diagnostic, Note, StrideError

TRACE_LIMIT = 30
"""Longest trace printed in a diagnostic (its middle is elided)."""


class CertificationError(StrideError):
    """The emitted machine breaks its game: a bug in stride, never in the user's spec."""


@dataclass
class CertifyReport:
    nodes: int
    edges: int
    reachable: int
    seconds: float = 0.0
    timings: dict[str, float] = field(default_factory=dict)

    def summary(self) -> str:
        return (f"certified: {self.reachable} reachable of {self.nodes} nodes, {self.edges} edges "
                f"in {self.seconds:.3f} s")


def _current_reads(e: Expr, out: set[str]) -> None:
    """Add the variables whose current value ``e`` mentions to ``out``."""
    out.update(n.name for n in subexpressions(e) if isinstance(n, Var) and not n.primed)


_READING = (Section.ENV_SAFETY, Section.SYS_SAFETY, Section.ENV_LIVENESS, Section.SYS_LIVENESS)
"""The sections whose current reads decide the transient inputs."""


def _reads(game: Game) -> dict[Section, set[str]]:
    """Per section of ρe, ρs, Ji and Gj, the variables whose current value it mentions."""
    out: dict[Section, set[str]] = {}
    for section in _READING:
        read = out[section] = set()
        for c in game.section(section):
            _current_reads(c.formula, read)
    return out


def _scan(game: Game) -> tuple[set[str], dict[Section, set[str]]]:
    """The string constants of every formula and :func:`_reads`, in one walk."""
    symbols: set[str] = set()
    reads: dict[Section, set[str]] = {section: set() for section in _READING}
    for section, _, c in game.conjuncts():
        nodes = subexpressions(c.formula)
        symbols.update(n.value for n in nodes
                       if isinstance(n, Const) and isinstance(n.value, str))
        if section in reads:
            reads[section].update(n.name for n in nodes if isinstance(n, Var) and not n.primed)
    return symbols, reads


def _unread(game: Game, reads: dict[Section, set[str]]) -> tuple[str, ...]:
    read = set().union(*reads.values())
    return tuple(v.name for v in game.env_vars if v.name not in read)


def unread_inputs(game: Game) -> tuple[str, ...]:
    """The game's transient inputs: the environment variables whose current value no formula of
    ρe, ρs, Ji or Gj mentions (θe and θs may), in the game's order."""
    return _unread(game, _reads(game))


def conjunct_name(section: Section, k: int, c: Conjunct) -> str:
    text = f"{section.slugs_name} #{k}"
    return f"{text} '{c.label}'" if c.label else text


class _Certifier:
    def __init__(self, game: Game, machine: Machine, init: InitSemantics) -> None:
        self.game, self.m, self.init = game, machine, init
        try:
            symbols, self.reads = _scan(game)
            self.table = SymbolTable(game.variables, symbols=symbols)
            self.transient = _unread(game, self.reads)
        except EvaluationError as err:
            raise CertificationError(Diagnostic.error(
                f"cannot certify '{game.name}': {err}")) from None
        self.timings: dict[str, float] = {}
        self.shapes = Shapes()
        """Expression shapes, shared by the edge evaluation and the symbolic encoding."""

    # -- reporting ---------------------------------------------------------------------------

    def describe(self, node: int) -> str:
        vals = ", ".join(f"{k}={v}" for k, v in self.m.valuation(node).items())
        return f"node {node} (goal {self.m.goal[node]}): {vals}"

    def trace_notes(self, nodes: list[int], title: str) -> list[Note]:
        shown = nodes if len(nodes) <= TRACE_LIMIT else (
            nodes[: TRACE_LIMIT // 2] + [-1] + nodes[-TRACE_LIMIT // 2:])
        lines = [f"{title} ({len(nodes)} nodes):"]
        for n in shown:
            lines.append("  ..." if n == -1 else "  " + self.describe(n))
        return [Note("\n".join(lines))]

    def fail(self, message: str, conjunct: Conjunct | None = None,
             trace: list[int] | None = None, title: str = "trace from an initial node",
             extra: list[str] = ()) -> CertificationError:  # type: ignore[assignment]
        notes = self.trace_notes(trace, title) if trace else []
        notes += [Note(x) for x in extra]
        return CertificationError(Diagnostic.error(
            f"compiler bug: the controller for '{self.game.name}' {message}",
            conjunct.span if conjunct else None, notes=notes,
            hint="this is a bug in stride, not in your specification; please report it with "
                 "the specification (the controller was not trusted)",
        ))

    # -- set-up ------------------------------------------------------------------------------

    def shape(self) -> None:
        m, g = self.m, self.game
        if [(v.name, v.domain, v.owner) for v in m.variables] != [
                (v.name, v.domain, v.owner) for v in g.variables]:
            raise self.fail("has other variables than its game")
        if list(m.inputs) != [v.name for v in g.env_vars] or list(m.outputs) != [
                v.name for v in g.sys_vars]:
            raise self.fail("orders its inputs or outputs unlike the game")
        read = [n for n in m.transient if n not in self.transient]
        if read:
            raise self.fail(f"declares the input '{read[0]}' transient, but a formula of ρe, "
                            "ρs or the liveness sections reads its current value")
        if len(m.edges) != len(m.values) or len(m.goal) != len(m.values):
            raise self.fail(f"has {len(m.values)} node valuations, {len(m.edges)} edge lists "
                            f"and {len(m.goal)} goals (one each per node)")
        try:
            self.cols = self.table.columns(m.variables, m.values)
        except EvaluationError as err:
            raise self.fail(f"has a node value outside its domain: {err}") from None
        counts = np.fromiter(map(len, m.edges), dtype=np.int64, count=len(m.edges))
        total = int(counts.sum())
        pairs = list(chain.from_iterable(m.edges))
        edge_labels = list(map(itemgetter(0), pairs))
        succs = list(map(itemgetter(1), pairs))
        src_arr = np.repeat(np.arange(len(m.edges), dtype=np.int64), counts)
        # labels are numbered per label object (extraction shares one tuple among the edges
        # with the same input), so each object's values are checked and numbered once
        _, first, which = np.unique(np.fromiter(map(id, edge_labels), dtype=np.uint64,
                                                count=total),
                                    return_index=True, return_inverse=True)
        which = which.reshape(-1).astype(np.int64)
        objects: list[tuple[object, ...]] = [edge_labels[e] for e in first.tolist()]
        # a label holds one value per input, no more and no fewer (tuple equality below
        # would otherwise tell apart labels that agree on every input)
        in_pos = [k for k, v in enumerate(m.variables) if v.owner == "env"]
        n_in = len(in_pos)
        malformed = np.asarray([not isinstance(lbl, tuple) or len(lbl) != n_in
                                for lbl in objects], dtype=np.bool_)
        if total and malformed.any():
            e = int(np.flatnonzero(malformed[which])[0])
            raise self.fail(f"has an edge label at node {int(src_arr[e])} with other than "
                            f"{n_in} values, one per input: {edge_labels[e]!r}")
        # the first node with two edges for one input (equal labels, whichever objects) or an
        # edge to a missing node, in node order (the repeat first at one node)
        alike: dict[tuple[object, ...], int] = {}
        value = np.asarray([alike.setdefault(lbl, len(alike)) for lbl in objects],
                           dtype=np.int64)[which] if total else np.zeros(0, dtype=np.int64)
        order = np.lexsort((value, src_arr))
        twice = src_arr[order][1:][(value[order][1:] == value[order][:-1])
                                   & (src_arr[order][1:] == src_arr[order][:-1])]
        n_nodes = m.num_nodes
        if set(map(type, succs)) <= {int}:
            dst_arr = np.asarray(succs, dtype=np.int64).reshape(total)
            missing = np.flatnonzero((dst_arr < 0) | (dst_arr >= n_nodes))
        else:
            fine = [isinstance(x, (int, np.integer)) and 0 <= x < n_nodes for x in succs]
            missing = np.flatnonzero(~np.asarray(fine, dtype=np.bool_).reshape(total))
            dst_arr = np.asarray([x if ok else -1 for x, ok in zip(succs, fine, strict=True)],
                                 dtype=np.int64).reshape(total)
        first_twice = int(twice.min()) if twice.size else n_nodes
        first_missing = int(src_arr[missing[0]]) if missing.size else n_nodes
        if first_twice <= first_missing and first_twice < n_nodes:
            raise self.fail(f"has two edges for one input at node {first_twice}")
        if missing.size:
            raise self.fail(f"has an edge from node {first_missing} to a missing node "
                            f"{succs[int(missing[0])]}")
        bad_init = [n for n in m.initial
                    if not (isinstance(n, (int, np.integer)) and 0 <= n < n_nodes)]
        if bad_init:
            raise self.fail(f"starts in a missing node {bad_init[0]}")
        self.src, self.dst = src_arr, dst_arr
        start = [0, *np.cumsum(counts).tolist()]
        dst = dst_arr.tolist()
        src = src_arr.tolist()
        self.start, self.target = start, dst
        label_of: dict[str, npt.NDArray[np.int64]] = {}
        """Per transient input, its value in each edge's label (its next value on the edge)."""
        for j, p in enumerate(in_pos):
            var = m.variables[p]
            try:
                number = self.table.number_of(var)
                per_object = np.fromiter((number(lbl[j]) for lbl in objects),  # type: ignore[arg-type]
                                         dtype=np.int64, count=len(objects))
            except (EvaluationError, IndexError) as err:
                raise self.fail(f"has an edge label outside its domain: {err}") from None
            labels = per_object[which]
            if var.name in self.transient:
                label_of[var.name] = labels
                continue
            bad = np.flatnonzero(labels != self.cols[var.name][self.dst])
            if bad.size:
                e = int(bad[0])
                raise self.fail(
                    f"has an edge {src[e]} -> {dst[e]} whose label is not the successor's "
                    f"value of '{var.name}'",
                    extra=[f"'{var.name}' is not a transient input (a formula of ρe, ρs or "
                           "the liveness sections reads its current value), so a node's value "
                           "of it must be the input of every edge into the node"])
        self.edge_cur = {k: c[self.src] for k, c in self.cols.items()}
        self.by_source = Grouping(self.cols, np.asarray(start, dtype=np.int64), self.shapes)
        """The edges grouped by their source node (whose values are their current ones)."""
        self.edge_nxt = {k: label_of.get(k, c[self.dst]) for k, c in self.cols.items()}
        seen, self.parent = graph.reachable(start, dst, list(dict.fromkeys(m.initial)))
        self.seen = np.asarray(seen, dtype=np.bool_)
        self.reach_nodes = [n for n in range(m.num_nodes) if seen[n]]

    def holds(self, c: Conjunct, cur: dict[str, npt.NDArray[np.int64]],
              nxt: dict[str, npt.NDArray[np.int64]], length: int,
              grouping: Grouping | None = None) -> npt.NDArray[np.bool_]:
        try:
            return evaluate(c.formula, self.table, cur, nxt, length, grouping).astype(np.bool_)
        except EvaluationError as err:
            raise CertificationError(Diagnostic.error(
                f"cannot certify '{self.game.name}': {err}", c.span)) from None

    def on_edges(self, c: Conjunct) -> npt.NDArray[np.bool_]:
        """Whether ``c`` holds on each edge."""
        return self.holds(c, self.edge_cur, self.edge_nxt, len(self.src), self.by_source)

    # -- checks ------------------------------------------------------------------------------

    def initial(self) -> None:
        init = np.asarray(sorted(set(self.m.initial)), dtype=np.int64)
        cur = {k: c[init] for k, c in self.cols.items()}
        for section in (Section.ENV_INIT, Section.SYS_INIT):
            for k, c in enumerate(self.game.section(section)):
                ok = self.holds(c, cur, {}, len(init))
                if not ok.all():
                    n = int(init[int(np.flatnonzero(~ok)[0])])
                    raise self.fail(f"starts in node {n}, which breaks "
                                    f"{conjunct_name(section, k, c)}", c, [n])
        names = [v.name for v in self.game.variables]
        env = [v.name for v in self.game.env_vars]
        enc = Encoding(self.game.variables, (), self.table, shapes=self.shapes)
        theta_e = enc.formula(conj(c.formula for c in self.game.env_init)) & enc.valid(names, False)
        cur_bits = [b for n in names for b in enc.bits[(n, False)]]
        if self.init is InitSemantics.FORALL_EXISTS:
            sys_bits = [b for v in self.game.sys_vars for b in enc.bits[(v.name, False)]]
            wanted = enc.mgr.exists(theta_e, enc.mgr.varset(sys_bits))
            have = {tuple(self.m.values[n][p] for p, v in enumerate(self.m.variables)
                          if v.owner == "env") for n in init.tolist()}
            count = enc.mgr.sat_count(wanted, [b for n in env for b in enc.bits[(n, False)]])
            what = "initial environment valuations with ∃s. θe"
        else:
            theta_s = enc.formula(conj(c.formula for c in self.game.sys_init))
            count = enc.mgr.sat_count(theta_e & theta_s, cur_bits)
            have = {self.m.values[n] for n in init.tolist()}
            what = "states satisfying θe ∧ θs"
        if len(have) != count:
            raise self.fail(f"has initial nodes for {len(have)} of the {count} {what}")

    def safety(self) -> None:
        for section in (Section.ENV_SAFETY, Section.SYS_SAFETY):
            for k, c in enumerate(self.game.section(section)):
                ok = self.on_edges(c)
                if not ok.all():
                    e = int(np.flatnonzero(~ok)[0])
                    s, d = int(self.src[e]), int(self.dst[e])
                    raise self.fail(f"takes the edge {s} -> {d}, which breaks "
                                    f"{conjunct_name(section, k, c)}", c,
                                    graph.path_to(self.parent, s) + [d])

    def complete(self) -> None:
        env = [v.name for v in self.game.env_vars]
        enc = Encoding(self.game.variables, env, self.table, shapes=self.shapes)
        mgr = enc.mgr
        rho_e = enc.formula(conj(c.formula for c in self.game.env_safety)) & enc.valid(env, True)
        nxt_bits = [b for n in env for b in enc.bits[(n, True)]]
        # the allowed inputs of a node depend on the current values of the variables ρe reads
        # (a superset of its support): a node's *key*; ρe restricted to a key in two steps, by
        # the system's variables (few distinct robot states, cached), then by the environment's
        read = self.reads[Section.ENV_SAFETY]
        sys_vars = [(p, v.name) for p, v in enumerate(self.m.variables)
                    if v.name in read and v.owner == "sys"]
        env_vars = [(p, v.name) for p, v in enumerate(self.m.variables)
                    if v.name in read and v.owner != "sys"]
        cur_vars = sys_vars + env_vars
        reach = np.asarray(self.reach_nodes, dtype=np.int64)
        if cur_vars:
            keys, which = np.unique(np.stack([self.cols[name][reach] for _, name in cur_vars],
                                             axis=1), axis=0, return_inverse=True)
        else:
            keys = np.zeros((min(len(reach), 1), 0), dtype=np.int64)
            which = np.zeros(len(reach), dtype=np.intp)
        which = which.reshape(-1)
        sys_bits = mgr.varset([b for _, n in sys_vars for b in enc.bits[(n, False)]])
        env_bits = mgr.varset([b for _, n in env_vars for b in enc.bits[(n, False)]])
        cubes = [enc.var_term(name, False) for _, name in cur_vars]
        """Per key variable, the cube of each of its values (by the evaluator's number)."""
        ns = len(sys_vars)
        # ``allowed`` below depends on next bits only (the key's bits are quantified, the other
        # current bits are not read), so its count over every bit is 2^spare times the count
        # over the next bits: one count without a projection per key
        every = list(range(mgr.num_vars))
        spare = len(every) - len(nxt_bits)
        by_sys: dict[tuple[int, ...], Function] = {}
        counts: dict[Function, int] = {}
        key_count = np.empty(len(keys), dtype=np.int64)
        prefix: list[Function] = []
        """Cubes of the environment values of the previous key: prefix[i] fixes its first
        i + 1 (keys come sorted, so consecutive keys share most of them)."""
        previous: list[int] = []
        for k, row in enumerate(keys.tolist()):
            sys_key = tuple(row[:ns])
            part = by_sys.get(sys_key)
            if part is None:
                cube = mgr.true
                for j in range(ns):
                    cube = cube & cubes[j][row[j]]
                part = by_sys[sys_key] = mgr.and_exists(rho_e, cube, sys_bits)
            same = 0
            while same < len(previous) and previous[same] == row[ns + same]:
                same += 1
            del prefix[same:]
            for j in range(ns + same, len(row)):
                prefix.append(cubes[j][row[j]] & (prefix[-1] if prefix else mgr.true))
            previous = row[ns:]
            allowed = mgr.and_exists(part, prefix[-1], env_bits) if prefix else part
            count = counts.get(allowed)
            if count is None:
                full = mgr.sat_count(allowed, every)
                if full % (1 << spare):  # it reads a current bit outside the key after all
                    raise self.fail("cannot be checked for completeness: the certifier's own "
                                    "encoding of ρe reads a current bit its node keys miss")
                count = counts[allowed] = full >> spare
            key_count[k] = count
        have = np.asarray([len(self.m.edges[n]) for n in self.reach_nodes], dtype=np.int64)
        wrong = np.flatnonzero(key_count[which] != have)
        for n in reach[wrong[:1]].tolist():
            vals = self.m.values[n]
            count = int(key_count[which[int(wrong[0])]])
            if count != len(self.m.edges[n]):
                assignment = {}
                for p, name in cur_vars:
                    assignment.update(enc.assignment(name, False, enc.code_of(name, vals[p])))
                allowed = mgr.restrict(rho_e, assignment)
                for lbl, _ in self.m.edges[n]:
                    cube = mgr.true
                    for name, value in zip(env, lbl, strict=True):
                        cube = cube & enc.code_cube(name, True, enc.code_of(name, value))
                    allowed = allowed & ~cube
                pick = mgr.pick(allowed, nxt_bits)
                extra = []
                if pick is not None:
                    move = ", ".join(f"{name}'={self._decode(enc, name, pick)}" for name in env)
                    extra.append(f"an allowed input without an edge: {move}")
                raise self.fail(f"does not answer every input ρe allows at node {n} "
                                f"({len(self.m.edges[n])} edges, ρe allows {count})",
                                trace=graph.path_to(self.parent, n), extra=extra)

    def _decode(self, enc: Encoding, name: str, pick: dict[int, bool]) -> object:
        code = sum(1 << b for b, idx in enumerate(enc.bits[(name, True)]) if pick.get(idx))
        var = enc.vars[name]
        return var.domain.values()[code] if code < var.domain.size() else f"code {code}"

    def live(self) -> None:
        if not self.game.sys_liveness:
            return
        reach_edge = self.seen[self.src]
        js = [self.on_edges(c) & reach_edge
              for c in self.game.env_liveness]
        for j, gc in enumerate(self.game.sys_liveness):
            g = self.on_edges(gc)
            keep = reach_edge & ~g
            comp = np.asarray(graph.strongly_connected(self.start, self.target, keep.tolist(),
                                                       self.reach_nodes), dtype=np.int64)
            if not keep.any():
                continue
            internal = keep & (comp[self.src] == comp[self.dst])
            bad = set(np.unique(comp[self.src[internal]]).tolist())
            for ji in js:
                bad &= set(np.unique(comp[self.src[internal & ji]]).tolist())
            if bad:
                c0 = min(bad)
                raise self._lasso(j, gc, c0, comp, internal, js)

    def _lasso(self, j: int, gc: Conjunct, c0: int, comp: npt.NDArray[np.int64],
               internal: npt.NDArray[np.bool_], js: list[npt.NDArray[np.bool_]]
               ) -> CertificationError:
        allowed = (internal & (comp[self.src] == c0)).tolist()
        entry = int(self.src[int(np.flatnonzero(internal & (comp[self.src] == c0))[0])])
        stem = graph.path_to(self.parent, entry)
        cycle = [entry]
        here = entry
        for ji in [*js, None]:
            goal = ({int(k) for k in np.flatnonzero(ji & np.asarray(allowed))} if ji is not None
                    else {k for k in range(len(allowed)) if allowed[k] and self.target[k] == entry})
            edges = graph.bfs_within(self.start, self.target, allowed, here, goal)
            assert edges is not None, "a strongly connected component reaches all its edges"
            cycle += [self.target[k] for k in edges]
            here = cycle[-1]
        return self.fail(
            f"lets a run satisfy every environment liveness assumption while missing "
            f"{conjunct_name(Section.SYS_LIVENESS, j, gc)} forever", gc,
            stem, extra=["then forever the cycle: " + " -> ".join(map(str, cycle)),
                         *(self.describe(n) for n in dict.fromkeys(cycle[:TRACE_LIMIT]))])


def certify(game: Game, machine: Machine,
            init: InitSemantics = InitSemantics.FORALL_EXISTS) -> CertifyReport:
    """Check ``machine`` against ``game``; raises :class:`CertificationError` on a violation."""
    t0 = time.perf_counter()
    c = _Certifier(game, machine, init)
    for name, stage in (("shape", c.shape), ("initial", c.initial), ("safety", c.safety),
                        ("complete", c.complete), ("live", c.live)):
        t = time.perf_counter()
        try:
            stage()
        except EvaluationError as err:  # a formula the certifier's encoding cannot read
            raise CertificationError(Diagnostic.error(
                f"cannot certify '{game.name}': {err}")) from None
        c.timings[name] = time.perf_counter() - t
    return CertifyReport(machine.num_nodes, machine.num_edges, len(c.reach_nodes),
                         time.perf_counter() - t0, c.timings)
