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

The rival is a fresh interpreter (``python -m stride.compiler.portfolio``), not a fork: it
creates OxiDD managers, and a fork of a process whose OxiDD threads exist could inherit locks
held by them.
"""

from __future__ import annotations

import os
import pickle
import resource
import select
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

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
    from stride.compiler.pipeline import many_conjuncts

    return (backend == "oxidd" and ordering == "auto" and (os.cpu_count() or 1) >= 2
            and many_conjuncts(game))


def rival_main(game: Game, init: str, minimised: bool,
               parent: int | None = None) -> RivalResult | None:
    """The rival's work: sift after the build, encode, solve, extract (and minimise); ``None``
    when unrealizable or when anything failed (this process then finishes on its own and
    reports it).  ``parent``: the id of the process that started the rival; once that process
    is gone, the solver and extraction give up (a second guard beside :func:`_die_with`)."""
    resource.setrlimit(resource.RLIMIT_CPU, (RIVAL_CPU_SECONDS, RIVAL_CPU_SECONDS + 1))

    def orphaned() -> bool:
        return parent is not None and os.getppid() != parent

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
        solution = solve(sym, init=InitSemantics(init), strategy=True, reachable=True,
                         stop=orphaned)
        t2 = time.perf_counter()
        if not solution.realizable:
            return None

        def progress(_: str) -> None:
            if orphaned():
                raise SystemExit(0)

        machine, _ = extract(solution, progress)
        if minimised:
            machine = minimise(machine)
        return RivalResult(machine, {"encode": t1 - t0, "solve": t2 - t1,
                                     "extract": time.perf_counter() - t2},
                           {**sym.stats, "winning": solution.stats.winning_nodes})
    except Exception:  # the rival is an optimisation: this process does the work anyway
        return None


class Rival:
    """The rival process for one game: ``python -m stride.compiler.portfolio`` reading the
    pickled game on its standard input and writing its pickled :class:`RivalResult` on its
    standard output (a fresh interpreter: no fork of a process with OxiDD threads, and no
    re-import of the caller's main module).  :meth:`ready` polls it (cheap: the solver asks
    between steps), :meth:`cancel` ends it."""

    def __init__(self, game: Game, init: InitSemantics, minimised: bool) -> None:
        self.started = time.perf_counter()
        blob = pickle.dumps((game, init.value, minimised, os.getpid()),
                            protocol=pickle.HIGHEST_PROTOCOL)
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "stride.compiler.portfolio"], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        self._writer = threading.Thread(target=self._send, args=(blob,), daemon=True)
        self._writer.start()  # the child reads it once its imports are done
        self._result: RivalResult | None = None
        self._over = False

    def _send(self, blob: bytes) -> None:
        stdin = self._proc.stdin
        assert stdin is not None
        try:
            stdin.write(blob)
            stdin.close()
        except (OSError, ValueError):  # the rival is gone already
            pass

    def ready(self) -> bool:
        """The rival's machine has arrived (a rival that failed or found the game
        unrealizable never is)."""
        if not self._over:
            stdout = self._proc.stdout
            assert stdout is not None
            try:
                readable, _, _ = select.select([stdout], [], [], 0)
                if readable:
                    data = stdout.read()  # the child writes it all, then exits
                    self._over = True
                    found = pickle.loads(data) if data else None
                    self._result = found if isinstance(found, RivalResult) else None
            except (OSError, ValueError, EOFError, AttributeError, ImportError,
                    pickle.UnpicklingError):
                self._over = True
        return self._result is not None

    def result(self) -> RivalResult:
        if self._result is None:
            raise RuntimeError("the rival has no machine (ask ready() first)")
        return self._result

    def cancel(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()
        for stream in (self._proc.stdout, self._proc.stdin):
            if stream is not None:
                try:
                    stream.close()
                except OSError:
                    pass


def _die_with(parent: int) -> None:
    """Ask Linux to kill this process when its parent dies (``PR_SET_PDEATHSIG``), so that a
    compile killed by a signal leaves no rival behind; elsewhere the solver's and extraction's
    checks of the parent's id end it."""
    try:
        import ctypes
        import signal

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the parent died before the request
        os._exit(0)


def _main() -> None:
    """The rival process: game in on stdin, result out on stdout.  Standard output is
    moved aside first so that nothing printed on the way can corrupt the result."""
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    from stride.compiler import portfolio  # this file runs as __main__: pickle the real class

    game, init, minimised, parent = pickle.load(sys.stdin.buffer)
    _die_with(parent)
    result = portfolio.rival_main(game, init, minimised, parent)
    try:
        out.write(pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL))
        out.close()
    except (OSError, ValueError):  # this process finished first and closed the pipe
        pass


if __name__ == "__main__":
    _main()
