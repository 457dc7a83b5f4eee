"""``stride coordinate MISSION --out DIR``: run a team mission under the coordination layer.

The mission's agents get per-agent controllers (synthesised, certified, emitted, loaded), run
in the actual environment (the map with its doors and uncertain regions) while synthesis
assumed it free; violations are detected, resolved by a capable agent and the objectives
replanned (thesis ch. 4, Figure 4.1).  Writes ``DIR/events.txt`` (the event log),
``DIR/run.json`` (every step; both byte-identical for the same mission), ``DIR/timings.txt``
(every synthesis's wall time) and, unless ``--no-pictures``, one PNG per step, an animated GIF
and a storyboard of the events.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from stride.compiler.abstractions.multiagent import team_of
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.runtime.coordination import METHODS, Run, coordinate


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "coordinate",
        help="run a team mission under the coordination layer (thesis ch. 4)",
        description=__doc__.split("\n\n")[1] if __doc__ else None,
    )
    p.add_argument("mission", help="a .stride mission with several agents")
    p.add_argument("-o", "--output", "--out", dest="out", metavar="DIR", required=True, type=Path,
                   help="directory for the log and pictures")
    p.add_argument("--method", choices=METHODS, default="resynthesis",
                   help="task replanning: resynthesis with a stack of objectives (Algorithm 2, "
                        "default) or runtime-assignable goals without resynthesis (Algorithm 3)")
    p.add_argument("--steps", type=int, default=80, help="steps to run (default 80)")
    p.add_argument("--no-pictures", action="store_true", help="write the log only")
    p.add_argument("--keep-controllers", action="store_true",
                   help="keep every synthesised controller under DIR/controllers")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    p.set_defaults(func=run)


def log_text(run: Run) -> str:
    lines = [f"# {run.mission}: {run.method}, {len(run.steps)} steps"]
    for e in run.events:
        lines.append(f"step {e.step:3d}  {e.kind:<11} {e.text}")
    for agent in run.team.agents:
        lines.append(f"{agent.name}: " + " ".join(run.team.name_of(c)
                                                   for c in run.cells(agent.name)))
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    if args.steps < 1:
        raise StrideError(Diagnostic.error(f"--steps must be at least 1, not {args.steps}"))
    path = Path(args.mission)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise StrideError(Diagnostic.error(f"cannot read mission file '{path}': {err}")) from None
    team = team_of(parse_mission(text, str(path)))
    if len(team.agents) < 2:
        raise StrideError(Diagnostic.error(
            f"'{path}' has {len(team.agents)} agent; coordination needs a team",
            team.agents[0].span if team.agents else None,
            hint="add a second agent with the capabilities the first one lacks"))
    start = time.perf_counter()

    def progress(message: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - start:7.2f}s] {message}", file=sys.stderr,
                  flush=True)

    args.out.mkdir(parents=True, exist_ok=True)
    workdir = args.out / "controllers" if args.keep_controllers else None
    result = coordinate(team, args.steps, args.method, workdir=workdir, progress=progress)
    (args.out / "events.txt").write_text(log_text(result), encoding="utf-8")
    (args.out / "run.json").write_text(result.to_json() + "\n", encoding="utf-8")
    (args.out / "timings.txt").write_text(result.timings(), encoding="utf-8")
    written = [args.out / "events.txt", args.out / "run.json", args.out / "timings.txt"]
    if not args.no_pictures:
        from stride.runtime.coordination.render import write_run

        progress(f"drawing {len(result.steps)} frames")
        written += write_run(result, args.out, path.stem)[-2:]
    for p in written:
        print(p)
    return 0
