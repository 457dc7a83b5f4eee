"""The orchestrator: named stages over a game, each callable and testable alone.

    load ──▶ Game IR ──encode──▶ SymbolicGame ──solve──▶ Solution ──extract──▶ Machine

:func:`load` reads any input stride accepts (``.structuredslugs``, ``.slugsin``, mission files
once the language exists) into a Game; :func:`check` runs encode and solve and reports the
verdict with timings and BDD statistics.
"""

from __future__ import annotations

import math
import os
import resource
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from stride.compiler.bdd import Manager, make_manager
from stride.compiler.encode import SymbolicGame, encode
from stride.compiler.ir import Game, InitSemantics
from stride.compiler.order import bits_for, sifted_levels
from stride.compiler.solve import Solution, SolveStopped, solve
from stride.dsl.diagnostics import Diagnostic, StrideError

Progress = Callable[[str], None]

GAME_SUFFIXES = (".structuredslugs", ".slugsin")
MISSION_SUFFIX = ".stride"


def load(path: str | Path) -> Game:
    """Read a game from a file, chosen by its suffix."""
    p = Path(path)
    if p.suffix in GAME_SUFFIXES:
        from stride.compiler.slugs import load_game

        return load_game(p)
    if p.suffix == MISSION_SUFFIX:
        from stride.compiler.abstractions import load_mission

        return load_mission(str(p))
    raise StrideError(Diagnostic.error(
        f"cannot tell what kind of file '{p}' is",
        hint="stride reads .stride missions, .structuredslugs and .slugsin files",
    ))


@dataclass
class CheckResult:
    game: Game
    sym: SymbolicGame
    solution: Solution
    backend: str
    timings: dict[str, float] = field(default_factory=dict)
    fallback_from: str | None = None
    """The back end that ran out of memory before ``backend`` solved the game, if any."""

    @property
    def realizable(self) -> bool:
        return self.solution.realizable

    def summary(self) -> dict[str, object]:
        s = self.solution.stats
        return {
            "game": self.game.name,
            "realizable": self.realizable,
            "init": self.solution.init_semantics.value,
            "backend": self.backend,
            "fallback_from": self.fallback_from,
            "seconds": round(sum(self.timings.values()), 6),
            "timings": {k: round(v, 6) for k, v in self.timings.items()},
            "variables": {"env": len(self.game.env_vars), "sys": len(self.game.sys_vars)},
            "bdd": {
                **self.sym.stats,
                "winning_nodes": s.winning_nodes,
                "peak_live_nodes": s.peak_live_nodes,
            },
            "iterations": {"z": s.z_iterations, "y": s.y_iterations, "x": s.x_iterations},
            "peak_rss_mb": round(peak_rss_mb(), 1),
        }


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


AUTO_SIFT_NODES = 2_000
"""``auto`` ordering: when the relations (ρe + ρs nodes) under the static interleaved order are
larger than this, a sifted order is tried too, and the faster of the two on a probe of the
solver's first steps is kept."""


SIFT_SECONDS = 8.0
"""``auto`` ordering: the CPU seconds the search for a sifted order may take (measured: 1–5 s
on the games where sifting pays, 16 s on the two-obstacle navigation game, where the static
order is the better one anyway)."""


class SiftSearch:
    """:func:`sifted_levels` running in a forked child process (CUDD's sifting cannot be
    interrupted in-process), so that the parent can encode the static order meanwhile (the
    machine has two cores); :meth:`result` waits for it, :meth:`cancel` ends it.

    Budgets are the child's CPU seconds, so whether the search finishes does not depend on
    how loaded the machine is: ``cpu_seconds`` when the static order is usable, up to
    ``rescue_seconds`` (the child's hard ``RLIMIT_CPU``) when the static order's probe showed
    it hopeless and the sifted order is all there is (:meth:`result`).  The parent reads the
    child's CPU time from ``/proc`` and also waits at most ``SIFT_WALL_FACTOR`` times the
    budget in wall time."""

    def __init__(self, game: Game, cpu_seconds: float,
                 rescue_seconds: float | None = None) -> None:
        import multiprocessing as mp

        ctx = mp.get_context("fork")
        self._receiver, sender = ctx.Pipe(duplex=False)
        self.cpu_seconds = cpu_seconds
        self.rescue_seconds = max(cpu_seconds, SIFT_RESCUE_SECONDS if rescue_seconds is None
                                  else rescue_seconds)
        limit = max(1, math.ceil(self.rescue_seconds))

        def child() -> None:
            resource.setrlimit(resource.RLIMIT_CPU, (limit, limit + 1))
            try:
                sender.send(sifted_levels(game))
            except BaseException:  # the parent falls back to the static order
                sender.send(None)

        self._proc = ctx.Process(target=child, daemon=True)
        self.started = time.perf_counter()
        self._proc.start()
        sender.close()  # the child's death then reads as end of file here

    def child_cpu(self) -> float | None:
        """The child's CPU seconds so far (user + system), ``None`` where ``/proc`` cannot
        tell (the wall-clock bound then applies alone)."""
        try:
            with open(f"/proc/{self._proc.pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        except (OSError, ValueError, IndexError):
            return None

    def result(self, patient: bool = False,
               stop: Callable[[], bool] | None = None) -> list[str] | None:
        """The levels; ``None`` when the search ran out of time (or failed), or when
        ``stop()`` turned true while waiting.  ``patient``: allow it ``rescue_seconds`` of
        CPU instead of ``cpu_seconds``."""
        levels: list[str] | None = None
        budget = self.rescue_seconds if patient else self.cpu_seconds
        deadline = self.started + budget * SIFT_WALL_FACTOR
        try:
            while True:
                remaining = deadline - time.perf_counter()
                if remaining <= 0:
                    break
                if self._receiver.poll(min(remaining, SIFT_POLL_SECONDS)):
                    levels = self._receiver.recv()
                    break
                cpu = self.child_cpu()
                if (cpu is not None and cpu > budget) or (stop is not None and stop()):
                    break
        except EOFError:  # killed at its CPU limit
            levels = None
        self.cancel()
        return levels

    def done(self) -> bool:
        """The search has ended (found an order, failed or was killed): :meth:`result` would
        not wait."""
        return bool(self._receiver.poll(0)) or not self._proc.is_alive()

    def cancel(self) -> None:
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join()
        self._receiver.close()


SIFT_RESCUE_SECONDS = 40.0
"""``auto`` ordering: the CPU seconds the sifting search may take when the static order is
hopeless (its probe used up :data:`STATIC_PROBE_SECONDS`): there the sifted order is the only
usable one, and giving up at :data:`SIFT_SECONDS` kept a static order whose solve ran for more
than ten minutes (the two-obstacle joint belief game, whose search takes 6–8 CPU s, on a busy
machine)."""


SIFT_POLL_SECONDS = 0.05
"""How often the parent checks the sifting child's CPU time while it waits."""


SIFT_WALL_FACTOR = 4.0
"""How much longer than its CPU budget, in wall time, the parent waits for the sifting child."""


EARLY_SIFT_CONJUNCTS = 200
"""``auto`` ordering: games with at least this many safety conjuncts (the thesis' case-by-case
specifications have thousands, the hand-written ones tens) start the sifting search before the
static encoding, in parallel with it, rather than after it."""


LARGE_GAME_CACHE = 1 << 23
"""OxiDD apply-cache entries for a *large* game (:func:`game_manager`): 8.4 M, about 170 MB
allocated up front (0.24 s), against the back end's default 2^20 (20 MB)."""
LARGE_GAME_GC_NODES = 1 << 24
"""Stored nodes (live + dead) below which the OxiDD adapter does not collect garbage on a
large game: 16.8 M, about 590 MB at 35 bytes a node, against the default 2^20.  Each
collection also costs the apply cache its entries, and the solver's fixpoint steps on the
belief games reuse many of them: the two-obstacle joint belief solve (sifted order, CPU s)
took 43 with the defaults, 29 with only the floor at 2^23, 15 with 2^22 cache entries and the
floor at 2^24, 12 with 2^23 entries."""


LARGE_GAME_STATE_BITS = 32
"""A game whose state takes at least this many bits (current copy) is large too, however few
its conjuncts: the chapter 3 action game (39 bits, 36 conjuncts) solved in 7.2–8.0 s with the
defaults and 3.6–3.8 s with the large settings (side by side, its ``first_turn odd`` variant,
alternating runs); the navigation games of the examples take 20–27 bits."""


def state_bits(game: Game) -> int:
    """Bits of one copy of the game's state, as the encoding spends them (:func:`bits_for`)."""
    return sum(bits_for(v.domain) for v in game.variables)


def many_conjuncts(game: Game) -> bool:
    """The game has :data:`EARLY_SIFT_CONJUNCTS` safety conjuncts or more: generated
    case-by-case tables and the belief games' per-cell rules (hand-written games have tens)."""
    return len(game.env_safety) + len(game.sys_safety) >= EARLY_SIFT_CONJUNCTS


def large_game(game: Game) -> bool:
    """The games sized as large: those with :data:`EARLY_SIFT_CONJUNCTS` safety conjuncts or
    more (generated case-by-case tables and the belief games' per-cell rules; hand-written
    games have tens), or whose state takes :data:`LARGE_GAME_STATE_BITS` bits or more."""
    return many_conjuncts(game) or state_bits(game) >= LARGE_GAME_STATE_BITS


def game_manager(game: Game, backend: str, reordering: bool | None) -> Manager:
    """A fresh BDD manager for ``game``: on oxidd, a large game (:func:`large_game`) gets a
    larger apply cache and garbage-collection floor (:data:`LARGE_GAME_CACHE`,
    :data:`LARGE_GAME_GC_NODES`); everything else the back end's defaults."""
    if backend == "oxidd" and not reordering and large_game(game):
        from stride.compiler.bdd.oxidd_backend import OxiddManager

        return OxiddManager(cache_capacity=LARGE_GAME_CACHE, gc_threshold=LARGE_GAME_GC_NODES)
    return make_manager(backend, reordering=reordering)


def encode_ordered(
    game: Game,
    mgr: Manager,
    ordering: str,
    *,
    reordering: bool | None = None,
    progress: Progress | None = None,
    early: SiftSearch | None = None,
    stop: Callable[[], bool] | None = None,
) -> SymbolicGame:
    """Encode under an ordering heuristic: a static one, ``sift`` (CUDD's sifting finds the
    order) or ``auto`` (static interleaved; when its relations are not tiny, also the sifted
    order, keeping whichever runs the solver's first steps faster).  ``early``: a sifting
    search the caller started already (see :func:`early_sift_search`).  ``stop``: as the
    solver's, asked while the race waits (:class:`~stride.compiler.solve.SolveStopped`)."""
    if ordering == "sift":
        levels = sifted_levels(game, seconds_hint=progress)
        return encode(game, mgr, levels=levels, progress=progress)
    if ordering != "auto":
        return encode(game, mgr, ordering=ordering, progress=progress)
    may_sift = not (mgr.name == "cudd" and reordering is not False)
    if early is None:
        early = early_sift_search(game, mgr.name, reordering)
    try:
        sym = encode(game, mgr, ordering="interleave", progress=progress)
    except BaseException:
        if early is not None:
            early.cancel()
        raise
    size = sym.stats["env_trans_nodes"] + sym.stats["sys_trans_nodes"]
    if size <= AUTO_SIFT_NODES or not may_sift:
        if early is not None:
            early.cancel()
        return sym
    if progress:
        progress(f"relations have {size} nodes under the static order; sifting for a better one "
                 f"(at most {SIFT_SECONDS:.0f} CPU s)")
    search = early or SiftSearch(game, SIFT_SECONDS)
    # Smaller relations do not mean faster fixpoints (on grid worlds the sifted order is
    # smaller and ten times slower): race both orders on the solver's own first steps, in CPU
    # seconds (wall clock depends on the load).  The static probe runs while the child sifts,
    # and stops early when the child is done first (see _decide).
    try:
        # bounded (the two-obstacle belief game's static probe: ~50 CPU s unbounded)
        static_s, stopped = probe_seconds(
            sym, budget=STATIC_PROBE_SECONDS,
            stop=search.done if stop is None else lambda: search.done() or stop()), False
    except ProbeStopped as early_stop:
        static_s, stopped = early_stop.seconds, True
    except BaseException:
        search.cancel()
        raise
    if stop is not None and stop():
        search.cancel()
        raise SolveStopped
    hopeless = static_s == float("inf") and not stopped
    if hopeless and progress and not search.done():
        progress(f"the static order used up its probe's {STATIC_PROBE_SECONDS:.0f} CPU s; "
                 f"waiting for the sifting (at most {search.rescue_seconds:.0f} CPU s)")
    found = search.result(patient=hopeless, stop=stop)
    if stop is not None and stop():
        raise SolveStopped
    if found is None:
        if progress:
            hint = (" (its first fixpoint steps were slow: expect a long solve, or try "
                    "--bdd cudd --order interleave, which reorders dynamically)")
            progress("sifting did not finish in time; keeping the static order"
                     + (hint if hopeless else ""))
        return sym
    fresh = game_manager(game, mgr.name, reordering)
    sifted = encode(game, fresh, levels=found, progress=progress)
    return _decide(sym, sifted, static_s, stopped, progress)


def _decide(static: SymbolicGame, sifted: SymbolicGame, static_s: float, stopped: bool,
            progress: Progress | None) -> SymbolicGame:
    """The order race's verdict: the sifted order when its probe is :data:`SIFT_MARGIN` times
    faster than the static one's.  A static probe that used up its budget (infinite) loses to
    any sifted order without probing it (the sifted probe would be unbounded and finish).  A
    static probe ``stopped`` when the sifting child was done took more than ``static_s``: the
    sifted order wins when its probe beats that by the margin; otherwise both probes run again
    in full, from scratch (no cached reachable states), so the verdict is always the one of the
    plain race."""
    inf = float("inf")
    sifted_s: float | None = None
    if stopped:
        sifted_s = probe_seconds(sifted, budget=static_s / SIFT_MARGIN)
        if sifted_s != inf:
            if progress:
                progress(f"order race: static > {static_s:.3f} s (stopped: the sifting was "
                         f"done), sifted {sifted_s:.3f} s CPU over {PROBE_STEPS} fixpoint steps")
            return sifted
        static.reach = sifted.reach = None
        static_s = probe_seconds(static, budget=STATIC_PROBE_SECONDS)
        sifted_s = None
    if sifted_s is None and static_s != inf:
        sifted_s = probe_seconds(sifted, budget=static_s / SIFT_MARGIN)
    if progress:
        if sifted_s is None:
            progress(f"order race: static > {STATIC_PROBE_SECONDS:.3f} s CPU over "
                     f"{PROBE_STEPS} fixpoint steps; keeping the sifted order")
        else:
            limit = static_s / SIFT_MARGIN
            shown = f"{sifted_s:.3f} s" if sifted_s != inf else f"> {limit:.3f} s"
            progress(f"order race: static {static_s:.3f} s, sifted {shown} CPU "
                     f"over {PROBE_STEPS} fixpoint steps")
    if sifted_s is None:
        return sifted
    return sifted if sifted_s * SIFT_MARGIN < static_s else static


STATIC_PROBE_SECONDS = SIFT_SECONDS
"""``auto`` ordering: the CPU seconds the static order's probe may take (infinite beyond): the
probe runs while the child sifts, so a static order whose first steps take longer than the
search for another one loses to a found one."""


SIFT_MARGIN = 1.25
"""``auto`` ordering keeps the sifted order only when its probe is this many times faster than
the static order's: near ties (where CPU-time noise could decide) go to the static order."""


PROBE_STEPS = 3
"""Fixpoint steps of the order race in :func:`encode_ordered`."""


def early_sift_search(game: Game, backend: str, reordering: bool | None) -> SiftSearch | None:
    """The ``auto`` order's sifting search, started now when the game is one that starts it
    before the static encoding (:data:`EARLY_SIFT_CONJUNCTS`).  :func:`check` calls this before
    it creates its BDD manager, so the child is forked before OxiDD starts any thread."""
    if backend == "cudd" and reordering is not False:
        return None
    if not many_conjuncts(game):
        return None
    return SiftSearch(game, SIFT_SECONDS)


AUTO_CUDD_REORDERING = False
"""``auto`` ordering on cudd with reordering left unspecified: dynamic reordering off (the order
race picks the order, as on oxidd).  Measured on the thesis specs (CPU s): action planner 72
with reordering from the static order, 16.5 without; two-obstacle navigation > 51 (no verdict
in 100 s) against 22.6; one-obstacle navigation 14.9 against 15.1.  Dynamic reordering stays
for ``reordering=True`` and for the oxidd → cudd fallback.  (Grid worlds with two obstacles are
about twice as slow without it: 16 → 32 CPU s at N = 12.)"""


class ProbeStopped(Exception):
    """:func:`probe_seconds` was stopped by its ``stop`` callback after ``seconds`` CPU
    seconds, within its budget."""

    def __init__(self, seconds: float) -> None:
        super().__init__(f"probe stopped after {seconds:.3f} CPU s")
        self.seconds = seconds


def probe_seconds(sym: SymbolicGame, steps: int = PROBE_STEPS,
                  budget: float | None = None,
                  stop: Callable[[], bool] | None = None) -> float:
    """The CPU seconds of the reachable states and the first ``steps`` steps of the solver's
    first X fixpoint (goal 0, ring 0, assumption 0): a cheap sample of the real work under an
    order.  Infinite once more than ``budget`` CPU seconds have gone (checked between image
    steps of the reachable states and between the cluster products of every step, so one
    product bounds the overshoot: a single step of a bad order can take tens of seconds).
    Raises :class:`ProbeStopped` when ``stop()``, checked at the same points, returns true
    first."""
    from stride.compiler.cluster import OutOfTime
    from stride.compiler.solve import cpre, reachable_states

    t0 = time.process_time()
    deadline = None if budget is None else t0 + budget

    def out_of_time() -> float:
        elapsed = time.process_time() - t0
        if (budget is None or elapsed <= budget) and stop is not None and stop():
            raise ProbeStopped(elapsed)
        return float("inf")

    z = reachable_states(sym, deadline, clock=time.process_time, stop=stop)
    if z is None:
        return out_of_time()
    reach_goal = sym.sys_live[0] & sym.prime(z)
    not_a = ~sym.env_live[0]
    x = z
    for _ in range(steps):
        if (deadline is not None and time.process_time() > deadline) or (
                stop is not None and stop()):
            return out_of_time()
        try:
            new_x = cpre(sym, reach_goal | (not_a & sym.prime(x)), deadline, stop) & z
        except OutOfTime:
            return out_of_time()
        if new_x == x:
            break
        x = new_x
    elapsed = time.process_time() - t0
    return elapsed if budget is None or elapsed <= budget else float("inf")


def check(
    game: Game,
    *,
    backend: str = "oxidd",
    init: InitSemantics = InitSemantics.FORALL_EXISTS,
    ordering: str = "auto",
    reordering: bool | None = None,
    strategy: bool = True,
    reachable: bool = True,
    fallback: bool = True,
    progress: Progress | None = None,
    verdict_only: bool = False,
    stop: Callable[[], bool] | None = None,
) -> CheckResult:
    """Encode and solve ``game``; ``strategy`` records what extraction needs; ``reachable``
    solves inside the reachable states (same verdict; the winning region is W ∩ Reach);
    ``verdict_only`` lets the solver stop as soon as an unrealizable verdict is certain (the
    solution's ``winning`` is then only a superset of the winning region, see
    :func:`~stride.compiler.solve.solve`); ``stop`` is the solver's (it raises
    :class:`~stride.compiler.solve.SolveStopped` when ``stop()`` turns true).

    oxidd has no dynamic reordering, so a game whose BDDs explode under the chosen static
    order exhausts its node store; with ``fallback`` the game is then solved again on cudd with
    dynamic reordering (said through ``progress`` and recorded in the result)."""
    try:
        return _check(game, backend, init, ordering, reordering, strategy, reachable, progress,
                      verdict_only, stop)
    except MemoryError as err:
        if not fallback or backend != "oxidd":
            raise
        if progress:
            progress(f"oxidd ran out of memory ({err}); solving again on cudd with dynamic "
                     "reordering")
    result = _check(game, "cudd", init, ordering, True, strategy, reachable, progress,
                    verdict_only, stop)
    result.fallback_from = "oxidd"
    return result


def _check(
    game: Game,
    backend: str,
    init: InitSemantics,
    ordering: str,
    reordering: bool | None,
    strategy: bool,
    reachable: bool,
    progress: Progress | None,
    verdict_only: bool = False,
    stop: Callable[[], bool] | None = None,
) -> CheckResult:
    timings: dict[str, float] = {}
    if backend == "cudd" and reordering is None and ordering == "auto":
        reordering = AUTO_CUDD_REORDERING
    t0 = time.perf_counter()
    early = early_sift_search(game, backend, reordering) if ordering == "auto" else None
    try:
        mgr = game_manager(game, backend, reordering)
    except BaseException:
        if early is not None:
            early.cancel()
        raise
    sym = encode_ordered(game, mgr, ordering, reordering=reordering, progress=progress,
                         early=early, stop=stop)
    timings["encode"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    solution = solve(sym, init=init, progress=progress, strategy=strategy, reachable=reachable,
                     verdict_only=verdict_only, stop=stop)
    timings["solve"] = time.perf_counter() - t0
    return CheckResult(game, sym, solution, backend, timings)
