"""The compile pipeline: load → check → extract (→ minimise) → certify → emit."""

from __future__ import annotations

import hashlib
import pickle
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from stride.compiler.certify import CertifyReport, certify
from stride.compiler.emit import Provenance, Tables, build_tables, emit
from stride.compiler.ir import Game, InitSemantics
from stride.compiler.machine import Machine
from stride.compiler.pipeline import CheckResult, check, load
from stride.compiler.portfolio import Rival, wanted
from stride.compiler.solve import SolveStopped
from stride.compiler.strategy import extract, minimise
from stride.dsl.diagnostics import Diagnostic, StrideError

Progress = Callable[[str], None]


class Unrealizable(StrideError):
    """The specification has no controller (diagnosed; see ``stride explain``)."""


@dataclass
class Compiled:
    game: Game
    machine: Machine
    tables: Tables
    files: dict[str, str]
    report: CertifyReport
    timings: dict[str, float] = field(default_factory=dict)
    stats: dict[str, object] = field(default_factory=dict)
    """BDD statistics of the solve that produced the machine (``env_trans_nodes``, …,
    ``winning``)."""
    by_rival: bool = False
    """The machine came from the rival process (:mod:`stride.compiler.portfolio`)."""


def compile_game(game: Game, name: str, provenance: Provenance, *,
                 backend: str = "oxidd", init: InitSemantics = InitSemantics.FORALL_EXISTS,
                 ordering: str = "auto", minimised: bool = True, annotate: bool = True,
                 dot: bool | None = None, progress: Progress | None = None,
                 rival: bool = True) -> Compiled:
    """Solve, extract, certify and emit ``game``; :class:`StrideError` when unrealizable.

    ``rival``: on a large game, also compile it in a second process under the other sifted
    order and keep the first machine (:mod:`stride.compiler.portfolio`; the same machine
    either way, certified here)."""
    opponent: Rival | None = None
    try:
        if rival and wanted(game, backend, ordering):
            try:
                opponent = Rival(game, init, minimised)
            except (OSError, pickle.PicklingError, TypeError, AttributeError) as err:
                if progress:  # the rival is an optimisation: compile without it
                    progress(f"rival: not started ({err})")
            if opponent is not None and progress:
                progress("rival: a second process compiles the game under the order sifted "
                         "after the build; the first machine wins")
        stop = opponent.ready if opponent is not None else None
        try:
            res = check(game, backend=backend, init=init, ordering=ordering, strategy=True,
                        progress=progress, stop=stop)
            return compile_result(res, name, provenance, minimised=minimised,
                                  annotate=annotate, dot=dot, progress=progress, stop=stop)
        except (SolveStopped, ExtractionStopped):
            assert opponent is not None
            won = opponent.result()
        if progress:
            progress(f"rival finished first: {won.machine.num_nodes} nodes (its encode "
                     f"{won.timings['encode']:.2f} s, solve {won.timings['solve']:.2f} s, "
                     f"extract {won.timings['extract']:.2f} s, "
                     f"{time.perf_counter() - opponent.started:.2f} s since it started)")
        out = finish(game, init, won.machine, name, provenance, dict(won.timings),
                     minimised=minimised, annotate=annotate, dot=dot, progress=progress,
                     stats=won.stats)
        out.by_rival = True
        return out
    finally:
        if opponent is not None:
            opponent.cancel()


class ExtractionStopped(Exception):
    """Extraction gave up because ``stop()`` turned true (a rival's machine arrived)."""


def compile_result(res: CheckResult, name: str, provenance: Provenance, *,
                   minimised: bool = True, annotate: bool = True, dot: bool | None = None,
                   progress: Progress | None = None,
                   stop: Callable[[], bool] | None = None) -> Compiled:
    """Extract, certify and emit the controller of an already solved game (solved with
    ``strategy=True``); :class:`StrideError` when it is unrealizable.  ``stop`` is asked at
    extraction's progress points (every few thousand nodes): true raises
    :class:`ExtractionStopped`."""
    game, init = res.game, res.solution.init_semantics
    timings: dict[str, float] = dict(res.timings)
    if not res.realizable:
        raise Unrealizable(Diagnostic.error(
            f"'{game.name}' is unrealizable: no controller can guarantee it",
            hint=f"run `stride explain {provenance.source or game.name}` to see why",
        ))
    t0 = time.perf_counter()
    watched = progress
    if stop is not None:
        def watched(message: str) -> None:
            if stop():
                raise ExtractionStopped
            if progress:
                progress(message)
    machine, _ = extract(res.solution, watched)
    if minimised:
        machine = minimise(machine)
    timings["extract"] = time.perf_counter() - t0
    stats: dict[str, object] = {**res.sym.stats, "winning": res.solution.stats.winning_nodes}
    return finish(game, init, machine, name, provenance, timings, minimised=minimised,
                  annotate=annotate, dot=dot, progress=progress, stats=stats)


def finish(game: Game, init: InitSemantics, machine: Machine, name: str,
           provenance: Provenance, timings: dict[str, float], *, minimised: bool = True,
           annotate: bool = True, dot: bool | None = None, progress: Progress | None = None,
           stats: dict[str, object] | None = None) -> Compiled:
    """Certify ``machine`` against ``game`` and emit it."""
    if progress:
        progress(f"machine: {machine.num_nodes} nodes, {machine.num_edges} edges"
                 + (" (minimised)" if minimised else ""))
    report = certify(game, machine, init)
    timings["certify"] = report.seconds
    if progress:
        progress(report.summary())
    t0 = time.perf_counter()
    tables = build_tables(machine, name)
    prov = Provenance(provenance.source, provenance.source_sha256, game.name, init.value,
                      minimised, provenance.extra)
    files = emit(machine, name, prov, annotate=annotate, dot=dot, tables=tables)
    timings["emit"] = time.perf_counter() - t0
    if progress:
        progress(f"emitted {len(files)} files in {timings['emit']:.3f} s, "
                 f"{tables.bytes_per_edge():.2f} table bytes per edge")
    return Compiled(game, machine, tables, files, report, timings, dict(stats or {}))


def compile_file(path: str | Path, name: str | None = None, *, source_name: str | None = None,
                 **options: object) -> Compiled:
    """:func:`compile_game` on a specification file; ``source_name`` is the path recorded in
    the provenance (default: ``path`` as given)."""
    p = Path(path)
    game = load(p)
    digest = hashlib.sha256(p.read_bytes()).hexdigest()
    prov = Provenance(source=source_name if source_name is not None else str(path),
                      source_sha256=digest)
    return compile_game(game, name or p.stem, prov, **options)  # type: ignore[arg-type]
