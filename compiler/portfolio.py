"""The rival: a second compile of the same game, under the other sifted order, on the other core.

The ``auto`` order race (:func:`stride.compiler.pipeline.encode_ordered`) chooses between the
static order and the order CUDD's sifting finds *while it builds* the relations (dynamic
reordering during the build), by a probe of the solver's first steps.  Sifting once *after* a
build in the declaration order is far cheaper and gives, on some games, a far faster solve and
on others a far slower one, and no probe of the first steps tells which in advance.  Measured
(CPU s, sifting search / whole solve, each order alone on a quiet machine):

    game                                  during the build     after the build
    two obstacles, joint belief           6.2 / 14.1           1.3 / 6.5
    two obstacles, one belief each        6.1 /  9.3           1.3 / 15.6
    the authors' fine-grid action spec    1.7 /  4.1           0.8 / 13.4
    the authors' coarse CDC spec          1.7 /  2.0           3.2 /  4.8
    one obstacle (examples/belief_cdc)    0.9 /  1.5           0.7 /  2.1

(The probe of the joint game's first steps, 1.9 against 3.2 CPU s, favours the slower order.)
So :func:`~stride.compiler.emit.build.compile_game` runs both on large games (those that start
the race's sifting early): a spawned process — the rival — sifts after the build, solves,
extracts and minimises, while this process runs the usual path; the first machine wins and the
other process stops (the solver and extraction ask between steps).  The machine does not depend
on the variable order (:mod:`stride.compiler.strategy` picks least moves in the declaration
order of the outputs, whatever the BDD order), so both would give the same one, and this
process certifies whichever arrives against the game, with its own encoding.

The rival is spawned (a fresh interpreter), not forked: it creates OxiDD managers, and a fork
of a process whose OxiDD threads exist could inherit locks held by them.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import resource
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from stride.compiler.ir import Game, InitSemantics
from stride.compiler.machine import Machine

Progress = Callable[[str], None]

RIVAL_CPU_SECONDS = 1800
"""The rival's CPU limit (``RLIMIT_CPU``): far beyond any game this process would finish; it
is killed as soon as this process has a machine anyway."""


@dataclass
class RivalResult:
    """What the rival sends back: its machine, its phase seconds and BDD statistics."""

    machine: Machine
    timings: dict[str, float]
    stats: dict[str, object] = field(default_factory=dict)


def wanted(game: Game, backend: str, ordering: str) -> bool:
    """A rival pays off where the order race starts its sifting early (the large games, with
    :data:`~stride.compiler.pipeline.EARLY_SIFT_CONJUNCTS` safety conjuncts or more), on oxidd
    with the ``auto`` order, and only with a second core to run on."""
    from stride.compiler.pipeline import EARLY_SIFT_CONJUNCTS

    return (backend == "oxidd" and ordering == "auto" and (os.cpu_count() or 1) >= 2
            and len(game.env_safety) + len(game.sys_safety) >= EARLY_SIFT_CONJUNCTS)


def _rival_main(sender: Any, game: Game, init: str, minimised: bool) -> None:
    """The rival process: sift after the build, encode, solve, extract (and minimise); send a
    :class:`RivalResult`, or ``None`` when unrealizable or anything failed (this process then
    finishes on its own and reports it)."""
    resource.setrlimit(resource.RLIMIT_CPU, (RIVAL_CPU_SECONDS, RIVAL_CPU_SECONDS + 1))
    result: RivalResult | None = None
    try:
        from stride.compiler.encode import encode
        from stride.compiler.order import sifted_levels
        from stride.compiler.pipeline import game_manager
        from stride.compiler.solve import solve
        from stride.compiler.strategy import extract, minimise

        t0 = time.perf_counter()
        levels = sifted_levels(game, during_build=False)
        sym = encode(game, game_manager(game, "oxidd", None), levels=levels)
        t1 = time.perf_counter()
        solution = solve(sym, init=InitSemantics(init), strategy=True, reachable=True)
        t2 = time.perf_counter()
        if solution.realizable:
            machine, _ = extract(solution)
            if minimised:
                machine = minimise(machine)
            result = RivalResult(machine, {"encode": t1 - t0, "solve": t2 - t1,
                                           "extract": time.perf_counter() - t2},
                                 {**sym.stats, "winning": solution.stats.winning_nodes})
    except Exception:  # the rival is an optimisation: this process does the work anyway
        result = None
    try:
        sender.send(result)
    except (OSError, ValueError):  # this process finished first and closed the pipe
        pass


class Rival:
    """The rival process for one game; :meth:`ready` polls it (cheap: the solver asks it
    between steps), :meth:`cancel` ends it."""

    def __init__(self, game: Game, init: InitSemantics, minimised: bool) -> None:
        ctx = mp.get_context("spawn")
        self._receiver, sender = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_rival_main, args=(sender, game, init.value, minimised),
                                 daemon=True)
        self.started = time.perf_counter()
        self._proc.start()
        sender.close()
        self._result: RivalResult | None = None
        self._over = False

    def ready(self) -> bool:
        """The rival's machine has arrived (a rival that failed or found the game
        unrealizable never is)."""
        if not self._over:
            try:
                if self._receiver.poll(0):
                    self._result = self._receiver.recv()
                    self._over = True
            except (EOFError, OSError):
                self._over = True
        return self._result is not None

    def result(self) -> RivalResult:
        if self._result is None:
            raise RuntimeError("the rival has no machine (ask ready() first)")
        return self._result

    def cancel(self) -> None:
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join()
        self._receiver.close()
