"""``stride explain FILE``: why a game is unrealizable, pointed at the lines that cause it.

For an unrealizable game (a mission or a SLUGS file) it computes a minimal unrealizable core of
the guarantees (:func:`stride.compiler.core.unrealizable_core`), shows every core conjunct at its
source line with carets and its label, lists the assumptions the system relies on, and plays
the environment's counter-strategy to show a losing run.  A realizable game is summarised by
what it consists of.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter

from stride.commands.common import add_solver_options
from stride.compiler.core import unrealizable_core
from stride.compiler.counter import CounterStrategy
from stride.compiler.ir import Conjunct, InitSemantics, Section, Value
from stride.compiler.pipeline import check, load
from stride.dsl.diagnostics import Diagnostic, Severity, render, use_colour
from stride.dsl.world import Grid

SECTION_WORDS = {
    Section.ENV_INIT: "assumption (initial)",
    Section.ENV_SAFETY: "assumption (always)",
    Section.ENV_LIVENESS: "assumption (always eventually)",
    Section.SYS_INIT: "guarantee (initial)",
    Section.SYS_SAFETY: "guarantee (always)",
    Section.SYS_LIVENESS: "guarantee (always eventually)",
}


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "explain",
        help="explain an unrealizable specification: its core, at the source lines",
        description=(
            "Explain why a mission or GR(1) specification is unrealizable: a minimal set of "
            "guarantees that cannot be met together, shown at their source lines, the "
            "assumptions they rely on, and a losing run played by the environment."
        ),
    )
    p.add_argument("file", help="mission (.stride) or specification file")
    add_solver_options(p)
    p.add_argument("--steps", type=int, default=12,
                   help="length of the counter-strategy run shown (default 12)")
    p.set_defaults(func=run)


def _note(section: Section, conjunct: Conjunct) -> Diagnostic:
    label = conjunct.label or "conjunct"
    return Diagnostic(Severity.NOTE, f"{SECTION_WORDS[section]}: {label}", conjunct.span)


def _format_values(values: dict[str, Value]) -> str:
    return ", ".join(f"{k}={v}" for k, v in values.items())


def _mission_grid(path: str) -> tuple[Grid, dict[str, str]] | None:
    """The world grid of a mission file and a one-letter mark for every agent and obstacle,
    for drawing plays on the map; ``None`` for other files."""
    if not path.endswith(".stride"):
        return None
    from stride.dsl.check import parse_mission

    with open(path, encoding="utf-8") as fh:
        mission = parse_mission(fh.read(), path)
    if mission.grid is None:
        return None
    marks: dict[str, str] = {}
    for i, agent in enumerate(mission.agents):
        marks[agent.name] = agent.name[:1].upper() or str(i)
    for obstacle in mission.obstacles:
        letter = obstacle.name[:1].lower() or "o"
        marks[obstacle.name] = letter if letter not in marks.values() else "o"
    return mission.grid, marks


def draw_steps(grid: Grid, marks: dict[str, str], steps: list[dict[str, Value]],
               per_row: int = 4) -> list[str]:
    """Each step's positions drawn on the map (walls as in the file, ``*`` where two meet),
    ``per_row`` maps side by side."""
    frames: list[list[str]] = []
    for k, values in enumerate(steps):
        rows = [list(r) for r in grid.chars]
        for name, mark in marks.items():
            x, y = values.get(f"{name}.x"), values.get(f"{name}.y")
            if isinstance(x, int) and isinstance(y, int) and 0 <= y < grid.rows \
                    and 0 <= x < grid.cols:
                rows[y][x] = "*" if rows[y][x] in marks.values() else mark
        title = f"step {k}".ljust(grid.cols)
        frames.append([title] + ["".join(r) for r in rows])
    out: list[str] = []
    for start in range(0, len(frames), per_row):
        group = frames[start:start + per_row]
        for line in zip(*group, strict=True):
            out.append("    " + "   ".join(line))
        out.append("")
    return out


def explain_text(path: str, *, backend: str = "oxidd",
                 init: InitSemantics = InitSemantics.FORALL_EXISTS, ordering: str = "auto",
                 steps: int = 12, colour: bool = False) -> str:
    """The explanation of the game in ``path`` as text (what ``stride explain`` prints)."""
    game = load(path)
    result = check(game, backend=backend, init=init, ordering=ordering, strategy=False)
    out: list[str] = []
    if result.realizable:
        out.append(f"{path}: REALIZABLE — nothing to explain.")
        counts = Counter(s for s, _, _ in game.conjuncts())
        out.append("  the game: " + ", ".join(
            f"{counts[s]} {SECTION_WORDS[s]}" for s in Section if counts[s]))
        return "\n".join(out)
    core = unrealizable_core(result.sym, init)
    out.append(f"{path}: UNREALIZABLE — these {len(core.guarantees)} guarantee"
               f"{'s' if len(core.guarantees) != 1 else ''} cannot all be met "
               "(removing any one of them makes the game realizable):")
    for section, _, conjunct in core.guarantees:
        out.append(render(_note(section, conjunct), colour=colour))
    if core.assumptions:
        out.append("given these assumptions, on which the system relies:")
        for section, _, conjunct in core.assumptions:
            out.append(render(_note(section, conjunct), colour=colour))
    elif core.assumptions_checked:
        out.append("no assumption helps the system here: strengthening one will not repair it.")
    play = CounterStrategy(result.sym).play(init, max_steps=steps)
    if play.steps:
        out.append("a losing run, played by the environment:")
        for k, step in enumerate(play.steps):
            mark = " <- loop starts" if play.loop_start == k else ""
            out.append(f"  step {k}: {_format_values(step.values)}{mark}")
        drawing = _mission_grid(path)
        if drawing is not None:
            grid, marks = drawing
            legend = ", ".join(f"{m} = {n}" for n, m in marks.items())
            out.append(f"  on the map ({legend}):")
            out += draw_steps(grid, marks, [s.values for s in play.steps])
        if play.outcome == "deadlock":
            out.append(f"  then the environment plays {_format_values(play.last_input)} and "
                       "the system has no move that keeps its guarantees.")
        elif play.outcome == "lasso":
            out.append("  and the loop repeats forever: the environment keeps its assumptions, "
                       "the system misses a goal.")
    else:
        out.append("the system has no initial state that satisfies its initial guarantees.")
    return "\n".join(out)


def run(args: argparse.Namespace) -> int:
    text = explain_text(args.file, backend=args.bdd, init=InitSemantics(args.init),
                        ordering=args.order, steps=args.steps,
                        colour=use_colour(sys.stdout))
    print(text)
    return 0
