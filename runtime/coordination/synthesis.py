"""Synthesis of one agent's controller through the real pipeline, timed.

lower (``compiler.abstractions.multiagent.agent_game``) → solve (``pipeline.check``) → extract,
minimise, certify and emit (``emit.build.compile_result``) → load the emitted Python tables
(``runtime.controller.load``).  Every controller the coordination layer runs has been certified
against its game; the timings are what one resynthesis costs (Algorithm 2).
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass
from pathlib import Path

from stride.compiler.abstractions.multiagent import (
    AgentState,
    Assignable,
    Patrol,
    Team,
    agent_game,
)
from stride.compiler.emit import Provenance, write
from stride.compiler.emit.build import Unrealizable, compile_result
from stride.compiler.pipeline import check
from stride.dsl.diagnostics import Diagnostic
from stride.dsl.world import Cell
from stride.runtime.controller import Controller, load
from stride.runtime.coordination.tasks import CoordinationError

ORDERING = "interleave"
"""The static interleaved order: these games are small, so the order race of ``auto`` (which
only starts above 2k relation nodes) is never worth its probe."""


@dataclass(frozen=True)
class Synthesised:
    controller: Controller
    name: str
    nodes: int
    seconds: float
    """Wall time from the game to a loaded controller."""
    timings: dict[str, float]
    agent: str = ""
    patrol: Patrol | None = None
    state: AgentState | None = None
    avoid: frozenset[Cell] = frozenset()
    assignable: Assignable | None = None
    """What was synthesised (so a benchmark can synthesise it again)."""


def provenance(team: Team) -> Provenance:
    path = Path(team.mission.file)
    digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else ""
    return Provenance(source=team.mission.file, source_sha256=digest)


def synthesise(team: Team, agent: str, workdir: Path, name: str, *, patrol: Patrol,
               state: AgentState, avoid: frozenset[Cell] = frozenset(),
               assignable: Assignable | None = None) -> Synthesised:
    """Agent ``agent``'s controller for ``patrol`` from ``state``, written under
    ``workdir/name`` and loaded (Python tables)."""
    t0 = time.perf_counter()
    game = agent_game(team, agent, patrol=patrol, state=state, avoid=avoid,
                      assignable=assignable, game_name=name)
    t1 = time.perf_counter()
    res = check(game, ordering=ORDERING, strategy=True)
    try:
        compiled = compile_result(res, name, provenance(team), annotate=False, dot=False)
    except Unrealizable:
        n = team.name_of
        avoided = ", ".join(n(c) for c in sorted(avoid, key=team.grid.index)) or "none"
        raise CoordinationError(Diagnostic.error(
            f"{agent} cannot be given Patrol({n(patrol.a)}, {n(patrol.b)}) from "
            f"{n(state.cell)}: its game is unrealizable (cells it must avoid now: {avoided})",
            team.agent(agent).task_span,
            hint="a resolved obstacle may have cut the patrol's targets off; change the "
                 "targets or the map")) from None
    t2 = time.perf_counter()
    paths = write(compiled.files, workdir / name)
    controller = load(next(p for p in paths if p.suffix == ".json"), "python")
    t3 = time.perf_counter()
    timings = {"lower": t1 - t0, **compiled.timings, "load": t3 - t2}
    return Synthesised(controller, name, compiled.machine.num_nodes, t3 - t0, timings, agent,
                       patrol, state, avoid, assignable)
