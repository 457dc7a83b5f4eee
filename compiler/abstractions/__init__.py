"""Abstractions: a checked mission becomes a finite-domain GR(1) game (Game IR).

:func:`lower` picks the abstraction: the fully observable navigation game
(:mod:`.navigation`, thesis §3.1/§3.4) for a mission with an agent, the team game
(:mod:`.multiagent`, ch. 4: all agents' games side by side) for a mission with several agents
or resolvable obstacles, or the raw game of a ``game`` block (:mod:`.raw`).  Missions that need
a lowering not written yet get a diagnostic, never a wrong game.
"""

from __future__ import annotations

from stride.compiler.abstractions.common import LoweringContext
from stride.compiler.abstractions.multiagent import is_team_mission, lower_team
from stride.compiler.abstractions.navigation import lower_navigation
from stride.compiler.abstractions.raw import lower_game
from stride.compiler.ir import Game
from stride.dsl.check import Mission
from stride.dsl.diagnostics import Diagnostic, Note, StrideError

__all__ = ["lower", "lower_game", "lower_navigation", "lower_team"]


def lower(mission: Mission) -> Game:
    """The Game IR of ``mission``; raises :class:`StrideError` for what cannot be lowered."""
    ctx = LoweringContext()
    if mission.agents and mission.games:
        raise StrideError(Diagnostic.error(
            "a mission with an agent cannot also hold a game block yet", mission.games[0].span,
            notes=[Note("the agent is here", mission.agents[0].span)],
            hint="put the raw game in a file of its own"))
    if mission.agents and is_team_mission(mission):
        return lower_team(mission, ctx)
    if mission.agents:
        return lower_navigation(mission, ctx)
    if len(mission.games) > 1:
        raise StrideError(Diagnostic.error(
            "a file holds one game block", mission.games[1].span,
            notes=[Note("the first game is here", mission.games[0].span)]))
    return lower_game(mission.games[0], ctx, mission.file)


def load_mission(path: str) -> Game:
    """Read, parse, check and lower the mission file at ``path``."""
    from stride.dsl.check import parse_mission

    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as err:
        raise StrideError(Diagnostic.error(f"cannot read mission file '{path}': {err}")) from None
    return lower(parse_mission(text, path))
