"""Transient inputs: the environment variables whose current value no rule reads.

An input ``x`` is *transient* in a game when no formula of ρe, ρs or the liveness sections
(Ji, Gj) mentions its current value ``x`` — they may mention ``x′``, which the environment sets
together with the other inputs (the initial conditions θe, θs may mention ``x`` too).  Two
states that differ only in transient inputs then have the same future: every formula gives the
same value at both, so every fixpoint set of the solver (a function of the bits the formulas
read, intersected with sets holding both states) contains both or neither, and the strategy
answers both alike.  Extraction therefore keys non-initial nodes by the state with the
transient inputs masked (:mod:`stride.compiler.strategy`); an edge's label still carries the
input's full value, and the successor keeps the first valuation that reached it.

Decided syntactically from the IR here; extraction checks it against the BDD supports of the
solver's encoding, and the certifier decides it again by its own walk.
"""

from __future__ import annotations

from stride.compiler.ir import Game, Section, variables_of

READING_SECTIONS = (Section.ENV_SAFETY, Section.SYS_SAFETY, Section.ENV_LIVENESS,
                    Section.SYS_LIVENESS)
"""The sections whose formulas, read on every step, decide whether an input is transient."""


def read_currently(game: Game) -> set[str]:
    """The variables whose current value some formula of ρe, ρs, Ji or Gj mentions."""
    read: set[str] = set()
    for section in READING_SECTIONS:
        for c in game.section(section):
            read |= {name for name, primed in variables_of(c.formula) if not primed}
    return read


def transient_inputs(game: Game) -> tuple[str, ...]:
    """The game's transient inputs, in the order of the game's inputs."""
    read = read_currently(game)
    return tuple(v.name for v in game.env_vars if v.name not in read)
