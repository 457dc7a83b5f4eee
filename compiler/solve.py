"""The symbolic GR(1) solver.

Winning region (Piterman, Pnueli, Sa'ar 2006; thesis §2.2), with Gj and Ji over the transition:

    W = νZ. ⋀j μY. ⋁i νX. cpre((Gj ∧ Z′) ∨ Y′ ∨ (¬Ji ∧ X′))
    cpre(T) = ∀e′. (ρe → ∃s′. (ρs ∧ T))             (Mealy: the system answers knowing e′)

Realizability: ``forall-exists`` ∀e. (∃s. θe) → ∃s. (θe ∧ θs ∧ W);
``robotics`` ∀e ∀s. (θe ∧ θs) → W.

In the last iteration of Z every νX fixpoint is recorded as a strategy entry (j, r, i): the states
X_{j,r,i} it newly covers and the target it was computed for.  The system, pursuing goal j in a
state first covered by entry (j, r, i), answers with a move into that target; reaching Gj ∧ Z′
switches the memory to j + 1.  (Every X_{j,r,i} is covered by entries up to (j, r, i), so a play
that never reaches the goal nor a lower ring eventually stays in one entry with ¬Ji forever, and
the environment has broken its assumption i.)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from stride.compiler.bdd.protocol import Function
from stride.compiler.cluster import Clusters
from stride.compiler.encode import SymbolicGame
from stride.compiler.ir import InitSemantics

Progress = Callable[[str], None]


class SolveStopped(Exception):
    """:func:`solve` was stopped by its ``stop`` callback before it finished."""


@dataclass
class StrategyEntry:
    goal: int
    ring: int
    assumption: int
    """The assumption i whose X fixpoint this is, or -1 for an attractor ring (the target is
    then just (Gj ∧ Z′) ∨ Y′: every move makes progress)."""
    states: Function
    """Current states this entry covers first."""
    target: Function
    """(Gj ∧ Z′) ∨ Y′ ∨ (¬Ji ∧ X′): the moves this entry allows, over current and next bits."""


@dataclass
class SolveStats:
    z_iterations: int = 0
    y_iterations: int = 0
    x_iterations: int = 0
    attractor_rings: int = 0
    """Y rings that grew by cpre(live) alone, without X fixpoints (counted in y_iterations)."""
    replayed_goals: int = 0
    """Goals whose μY a Z iteration took over from the previous one unchanged (see
    :func:`solve`: same target Gj ∧ Z′ and the previous Y inside Z)."""
    seconds: float = 0.0
    winning_nodes: int = 0
    peak_live_nodes: int = 0


@dataclass
class Solution:
    """The outcome of :func:`solve`; ``realizable`` decides which fields are meaningful."""

    sym: SymbolicGame
    realizable: bool
    winning: Function
    init_semantics: InitSemantics
    entries: list[StrategyEntry] = field(default_factory=list)
    stats: SolveStats = field(default_factory=SolveStats)
    complete: bool = True
    """``winning`` is the winning region; ``False`` when ``verdict_only`` stopped the solver early
    on an unrealizable game (``winning`` is then a superset of it)."""

    @property
    def num_goals(self) -> int:
        return len(self.sym.sys_live)


def cpre(sym: SymbolicGame, target: Function, deadline: float | None = None,
         stop: Callable[[], bool] | None = None) -> Function:
    """∀e′. (ρe → ∃s′. (ρs ∧ target)) = ¬∃e′. (ρe ∧ ¬∃s′. (ρs ∧ target)).  ``deadline``,
    ``stop``: see :meth:`Clusters.exists_and` (raises
    :class:`~stride.compiler.cluster.OutOfTime`)."""
    a = sym.sys_trans.exists_and(target, deadline, stop)
    return ~sym.env_trans.exists_and(~a, deadline, stop)


def winning_initial(sym: SymbolicGame, winning: Function, semantics: InitSemantics) -> bool:
    mgr = sym.mgr
    sys_cur = mgr.varset(sym.state_vars("sys"))
    if semantics is InitSemantics.ROBOTICS:
        return bool((sym.env_init & sym.sys_init & ~winning) == mgr.false)
    # ∀e. (∃s. θe) → ∃s. (θe ∧ θs ∧ W)
    env_ok = mgr.exists(sym.env_init, sys_cur)
    good = mgr.exists(sym.env_init & sym.sys_init & winning, sys_cur)
    return bool((env_ok & ~good) == mgr.false)


def reachable_states(sym: SymbolicGame, deadline: float | None = None,
                     clock: Callable[[], float] = time.perf_counter,
                     stop: Callable[[], bool] | None = None) -> Function | None:
    """μR. (θe ∧ θs) ∨ post(R), post(R) = (∃V. R ∧ ρe ∧ ρs)[V′ ↦ V]: every state some play
    from an initial state can visit, whoever moves.  ``None`` once ``clock()`` passes
    ``deadline`` or ``stop()`` returns true (checked between image steps).  Computed once per
    game (cached)."""
    if sym.reach is not None:
        return sym.reach
    mgr = sym.mgr
    # never ρe ∧ ρs, nor a partitioned ρ whole: either can explode.  The image is a chain of
    # relational products, each current variable quantified right after the last part that
    # mentions it (early quantification: 7× faster than and-ing the parts first on the
    # thesis' two-obstacle navigation game, whose intermediate products reached 10^6 nodes)
    parts = sym.env_trans.parts + sym.sys_trans.parts
    supports = sym.env_trans.part_supports() + sym.sys_trans.part_supports()
    cur = frozenset(sym.cur_vars)
    later: set[int] = set()
    schedule = []
    for sup in reversed(supports):
        support = sup & cur
        schedule.append(mgr.varset(support - later))
        later |= support
    schedule.reverse()
    unmentioned = mgr.varset(cur - later)
    reach = frontier = sym.env_init & sym.sys_init
    while frontier != mgr.false:
        f = mgr.exists(frontier, unmentioned)
        for part, q in zip(parts, schedule, strict=True):
            f = mgr.and_exists(part, f, q)
        post = sym.unprime(f)
        frontier = post & ~reach
        reach = reach | post
        if (deadline is not None and clock() > deadline) or (stop is not None and stop()):
            return None
    sym.reach = reach
    return reach


def solve(
    sym: SymbolicGame,
    *,
    init: InitSemantics = InitSemantics.FORALL_EXISTS,
    progress: Progress | None = None,
    strategy: bool = True,
    reachable: bool = False,
    verdict_only: bool = False,
    stop: Callable[[], bool] | None = None,
) -> Solution:
    """Solve the GR(1) game; record strategy entries when ``strategy`` is set.  ``stop`` is
    asked before every ring and fixpoint step; when it answers true the solver gives up by
    raising :class:`SolveStopped` (a rival found the answer first, see
    :mod:`stride.compiler.portfolio`).

    With ``verdict_only`` the solver stops as soon as the verdict is known: Z only shrinks and
    always contains W, so once the initial condition fails on Z the game is unrealizable.  The
    solution's ``winning`` is then that Z, a superset of W (``complete`` is ``False``).

    With ``reachable`` the fixpoint runs inside the states reachable from the initial states
    (Z starts there instead of at ``true``): every successor of a reachable state is
    reachable, so the result is exactly W ∩ Reach, the verdict is the same, and the
    strategy covers every state a play can visit — usually at a fraction of the cost.

    A goal's μY is a function of its target Gj ∧ Z′ and of Z, which only clips what the rings
    add.  When a Z iteration meets goal j with the same target as the previous iteration did,
    and that iteration's Y for j lies inside the current Z, the rings would come out the same:
    every attractor ring's and X fixpoint's result lay inside that Y, so clipping them by the
    smaller Z changes nothing, and each X fixpoint, warm-started from its own previous value,
    stops at its first step.  The previous Y and strategy entries are then taken over instead
    of recomputed (``stats.replayed_goals``) — typically the last, confirming Z iteration.
    """
    mgr = sym.mgr
    t0 = time.perf_counter()
    stats = SolveStats()
    goals, assumptions = sym.sys_live, sym.env_live
    z = mgr.true
    if reachable:
        reach = reachable_states(sym, stop=stop)
        if reach is None:
            raise SolveStopped
        z = reach
    entries: list[StrategyEntry] = []
    stopped_early = False
    previous_x: dict[tuple[int, int, int], Function] = {}
    # goal j → (its target Gj ∧ Z′, its μY, its strategy entries, its rings) in the last
    # Z iteration that computed it (see the docstring)
    previous_y: dict[int, tuple[Function, Function, list[StrategyEntry], int]] = {}
    # Which assumptions can leave the quantifiers (see the X step below): those that do not
    # mention next-state system bits commute with ∃s′; those that mention no next-state bit
    # at all also commute with ∃e′.
    sys_next, env_next = sym.sys_next.vars, sym.env_next.vars
    supports = [mgr.support(a) for a in assumptions]
    free_of_sys_next = [not (sup & sys_next) for sup in supports]
    free_of_next = [ok and not (sup & env_next) for ok, sup in zip(free_of_sys_next, supports,
                                                                    strict=True)]
    while True:
        stats.z_iterations += 1
        z_start = z
        record: list[StrategyEntry] = []
        for j, g in enumerate(goals):
            reach_goal = g & sym.prime(z)
            before = previous_y.get(j)
            if before is not None and before[0] == reach_goal and (before[1] & ~z) == mgr.false:
                stats.replayed_goals += 1
                _, y, entries_j, ring = before
                record.extend(entries_j)
                z = z & y
                if verdict_only and not winning_initial(sym, z, init):
                    stopped_early = True
                    break
                if progress:
                    progress(f"Z iteration {stats.z_iterations}, goal {j + 1}/{len(goals)}: "
                             f"same target and Y inside Z, {ring} rings taken over")
                continue
            first_entry = len(record)
            y = mgr.false
            ring = 0  # rings of either kind, numbering the strategy entries
            x_ring = 0  # rings that ran the X fixpoints, keying their warm starts
            covered = mgr.false
            while True:
                stats.y_iterations += 1
                if stop is not None and stop():
                    raise SolveStopped
                live = reach_goal | sym.prime(y)
                # ∃s′ distributes over ∨, so the live part of every X step's target is the
                # same: cpre(live ∨ (¬Ji ∧ X′)) = ¬∃e′. (ρe ∧ ¬Lp ∧ ¬Stay) with
                # Lp = ∃s′. (ρs ∧ live) computed once per ring, and ¬Lp and-ed into ρe once.
                # (Keeping Lp incrementally, Lp(Y ∪ F) = Lp(Y) ∨ Lp(F), and imaging X ∖ Y
                # instead of X in the X steps are both correct and were measured: 1.5x faster
                # on the two-obstacle joint belief game, 1.2-1.4x slower on the thesis' coarse
                # CDC navigation spec, so neither is used.  Measured again once large games got
                # a larger apply cache (pipeline.game_manager), same sifted order, CPU s: the
                # joint game 16.8/13.1 in full, 15.1/13.6 incremental with X ∖ Y, 18.5/17.0
                # incremental only in the ring after an X ring — no gain left.)
                live_pre = sym.sys_trans.exists_and(live)
                escape = sym.env_trans.exists_and(~live_pre)  # ∃e′. (ρe ∧ ¬Lp)
                # Attractor ring: cpre(live) = ¬escape is part of every X fixpoint of this
                # ring, and y ∪ cpre(live) still lies below μY (the Kleene chain from ∅ may
                # take any steps that stay below the next iterate).  While it grows Y, the X
                # fixpoints — dozens of steps each — are not needed: one ring costs one cpre.
                forced = ~escape & z
                if (forced & ~y) != mgr.false:
                    stats.attractor_rings += 1
                    new_y = y | forced
                    if strategy:
                        fresh = forced & ~covered
                        if fresh != mgr.false:
                            record.append(StrategyEntry(j, ring, -1, fresh, live))
                        covered = covered | forced
                    ring += 1
                    y = new_y
                    if (z & ~y) == mgr.false:
                        break
                    continue
                new_y = y
                env_rel: Clusters | None = None
                for i, a in enumerate(assumptions):
                    not_a = ~a
                    if not_a == mgr.false:  # Ji = true: X = cpre(live), which adds nothing now
                        continue
                    if env_rel is None:
                        env_rel = sym.env_trans.conjoin_first(~live_pre)
                    # warm start: Z only shrinks, so last iteration's X for (j, x_ring, i)
                    # bounds this one from above (the rings before it are monotone in Z)
                    bound = previous_x.get((j, x_ring, i), z) & z
                    # states where Ji holds and the environment can avoid live are never in X
                    # (X ∧ Ji ⊆ cpre(live) when Ji reads current bits only): they leave the
                    # bound before the first step, the largest one, instead of after it
                    lost = free_of_next[i]
                    if lost:
                        bound = bound & ~(a & escape)
                    x = bound
                    while True:
                        stats.x_iterations += 1
                        if stop is not None and stop():
                            raise SolveStopped
                        if free_of_sys_next[i]:
                            # Stay = ∃s′. (ρs ∧ ¬Ji ∧ X′) = ¬Ji ∧ ∃s′. (ρs ∧ X′)
                            succ = sym.sys_trans.exists_and(sym.prime(x))
                            if lost:
                                # ∃e′. (ρe ∧ ¬Lp ∧ (Ji ∨ ¬S)) = (Ji ∧ ∃e′. ρe ∧ ¬Lp) ∨ …,
                                # and the bound excludes the first part already
                                new_x = ~env_rel.exists_and(~succ) & bound
                            else:
                                new_x = ~env_rel.exists_and(~(not_a & succ)) & bound
                        else:
                            stay = sym.sys_trans.exists_and(not_a & sym.prime(x))
                            new_x = ~env_rel.exists_and(~stay) & bound
                        if new_x == x:
                            break
                        x = new_x
                    previous_x[(j, x_ring, i)] = x
                    if strategy:
                        fresh = x & ~covered
                        if fresh != mgr.false:
                            target = live | (not_a & sym.prime(x))
                            record.append(StrategyEntry(j, ring, i, fresh, target))
                        covered = covered | x
                    new_y = new_y | x
                ring += 1
                x_ring += 1
                # done when Y is a fixpoint, or already covers Z (more rings change nothing)
                if new_y == y or (z & ~new_y) == mgr.false:
                    y = new_y
                    break
                y = new_y
            previous_y[j] = (reach_goal, y, record[first_entry:], ring)
            z = z & y  # later goals of this iteration work in the smaller Z (still ⊇ W)
            if verdict_only and not winning_initial(sym, z, init):
                stopped_early = True
                break
            if progress:
                progress(
                    f"Z iteration {stats.z_iterations}, goal {j + 1}/{len(goals)}: "
                    f"{ring} rings, |Z| = {mgr.node_count(z)} nodes"
                )
        stats.peak_live_nodes = max(stats.peak_live_nodes, mgr.live_nodes())
        if stopped_early:
            if progress:
                progress(f"Z iteration {stats.z_iterations}: the initial states are no longer "
                         "all winning, so the game is unrealizable (stopping early)")
            break
        if z == z_start:
            entries = record
            break
    stats.seconds = time.perf_counter() - t0
    stats.winning_nodes = mgr.node_count(z)
    realizable = False if stopped_early else winning_initial(sym, z, init)
    if progress:
        progress(
            f"fixpoint after {stats.z_iterations} Z iterations in {stats.seconds:.3f} s: "
            f"{'realizable' if realizable else 'unrealizable'}"
        )
    return Solution(sym, realizable, z, init, entries, stats, complete=not stopped_early)
