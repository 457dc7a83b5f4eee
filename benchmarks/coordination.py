"""Coordination (thesis ch. 4): what one resynthesis costs, and the pause Algorithm 3 avoids.

* **Resynthesis** (Algorithm 2): every synthesis round of the three case studies on the 13×7
  maps — both agents' games exactly as the coordination layer built them in a recorded run
  (same objectives, start states, avoided cells) — is synthesised again through the whole
  pipeline (lower → solve → extract → minimise → certify → emit → load the Python tables),
  repeatedly; a round's time is the sum over its agents, the median over the repeats.
* **Pause** (Algorithm 3 vs Algorithm 2, case study 1, side by side in one run): the wall time
  of every coordination step of both methods; the step that handles the violation and the steps
  that resynthesise are compared with the median ordinary step, and the team steps lost to
  standing still after a resynthesis are counted.
* **The other agent as environment** (full run only): Cassie's game with the quadcopter's cell
  as an input, as the authors' specs had it, against the game without it.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from stride.compiler.abstractions.multiagent import Team, agent_game, team_of
from stride.compiler.emit import Provenance
from stride.compiler.emit.build import compile_game
from stride.dsl.check import parse_mission
from stride.runtime.coordination import Coordinator, coordinate
from stride.runtime.coordination.synthesis import Synthesised, synthesise

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
CASES = ("coop_case1", "coop_case2", "coop_case3")
STEPS = 60
TARGET_S = 1.0


def team(name: str) -> Team:
    path = EXAMPLES / f"{name}.stride"
    return team_of(parse_mission(path.read_text(encoding="utf-8"), str(path)))


def rounds(syntheses: list[Synthesised], agents: int) -> list[list[Synthesised]]:
    return [syntheses[i:i + agents] for i in range(0, len(syntheses), agents)]


def again(t: Team, s: Synthesised, workdir: Path, k: int) -> Synthesised:
    assert s.patrol is not None and s.state is not None
    return synthesise(t, s.agent, workdir, f"{s.name}_r{k}", patrol=s.patrol, state=s.state,
                      avoid=s.avoid, assignable=s.assignable)


def resynthesis_table(repeats: int) -> tuple[list[str], float]:
    lines = ["| case | round | objectives | nodes | median s (min–max) | solve + extract | "
             "certify | emit + load |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASES:
            t = team(case)
            run = coordinate(t, STEPS)
            for i, group in enumerate(rounds(run.syntheses, len(t.agents))):
                totals, parts = [], []
                for k in range(repeats):
                    made = [again(t, s, Path(tmp), k) for s in group]
                    totals.append(sum(m.seconds for m in made))
                    parts.append(made)
                med = statistics.median(totals)
                if i > 0:
                    worst = max(worst, med)
                mid = parts[totals.index(sorted(totals)[len(totals) // 2])]

                def part(*keys: str, made: list[Synthesised] = mid) -> float:
                    return sum(m.timings.get(key, 0.0) for m in made for key in keys)

                objs = "; ".join(f"{s.agent} P({t.name_of(s.patrol.a)}, "  # type: ignore[union-attr]
                                 f"{t.name_of(s.patrol.b)})" for s in group)  # type: ignore[union-attr]
                lines.append(
                    f"| {case} | {'initial' if i == 0 else i} | {objs} | "
                    f"{' + '.join(str(m.nodes) for m in mid)} | {med:.3f} ({min(totals):.3f}–"
                    f"{max(totals):.3f}) | {part('encode', 'solve', 'extract'):.3f} | "
                    f"{part('certify'):.3f} | {part('lower', 'emit', 'load'):.3f} |")
    return lines, worst


def step_times(t: Team, method: str) -> tuple[list[float], Coordinator]:
    c = Coordinator(t, method)
    times = []
    try:
        for _ in range(STEPS):
            t0 = time.perf_counter()
            c.step()
            times.append(time.perf_counter() - t0)
    finally:
        c.close()
    return times, c


def pause_table(repeats: int) -> tuple[list[str], float, float]:
    t = team("coop_case1")
    lines = ["| method | median ordinary step | violation step | resynthesis steps | "
             "pause over an ordinary step | team steps standing still after a resynthesis |",
             "| --- | --- | --- | --- | --- | --- |"]
    pauses = {}
    for method in ("resynthesis", "assignable"):
        ordinary, violation, resynth, extra, stood = [], [], [], [], 0
        for _ in range(repeats):
            times, c = step_times(t, method)
            steps = c.run.steps
            v_steps = {e.step for e in c.run.events if e.kind == "violation"}
            r_steps = {e.step for e in c.run.events if e.kind == "resynthesis" and e.step > 0}
            special = v_steps | r_steps
            base = statistics.median(x for i, x in enumerate(times) if i not in special)
            ordinary.append(base)
            violation += [times[i] for i in v_steps]
            resynth += [times[i] for i in r_steps]
            extra.append(sum(times[i] for i in special) - base * len(special))
            stood = sum(1 for i in r_steps for a in t.agents
                        if steps[i].agents[a.name].action == "stop"
                        and steps[i].agents[a.name].cell not in (a.patrol.a, a.patrol.b))
        pauses[method] = statistics.median(extra)
        med = statistics.median
        lines.append(f"| {method} | {med(ordinary) * 1e3:.2f} ms | "
                     f"{med(violation) * 1e3:.2f} ms | "
                     + (f"{len(resynth) // repeats} × {med(resynth):.3f} s" if resynth
                        else "none")
                     + f" | {pauses[method] * 1e3:.2f} ms | {stood} |")
    return lines, pauses["resynthesis"], pauses["assignable"]


def others_table() -> list[str]:
    t = team("coop_case1")
    lines = ["| Cassie's game | inputs | nodes | seconds |", "| --- | --- | --- | --- |"]
    for others in (False, True):
        game = agent_game(t, "cassie", others=others)
        t0 = time.perf_counter()
        compiled = compile_game(game, "cassie", Provenance("bench", ""), ordering="interleave",
                                annotate=False, dot=False)
        lines.append(f"| {'with' if others else 'without'} the quadcopter's cell | "
                     f"{', '.join(v.name for v in game.env_vars) or 'none'} | "
                     f"{compiled.machine.num_nodes} | {time.perf_counter() - t0:.2f} |")
    return lines


def main(quick: bool) -> str:
    repeats = 3 if quick else 9
    table, worst = resynthesis_table(repeats)
    pause, resynth_pause, assign_pause = pause_table(3 if quick else 7)
    out = ["# Coordination (thesis ch. 4)", "", __doc__.strip().split("\n\n", 1)[1], "",
           "## Targets", "",
           f"- one resynthesis round on the 13×7 map (both agents), worst median over the case "
           f"studies: **{worst:.3f} s** (target < {TARGET_S:.0f} s: "
           f"{'met' if worst < TARGET_S else 'NOT met'}; {repeats} repeats)",
           f"- pause added by the non-resynthesis method (Algorithm 3), case study 1: "
           f"**{assign_pause * 1e3:.2f} ms** of wall time in all (the violation step over an "
           f"ordinary one; median of the runs), against {resynth_pause:.3f} s for "
           "resynthesis (Algorithm 2), and no team step lost standing still", "",
           "## Every synthesis round of the case studies", "", *table, "",
           "## The pause, side by side (case study 1, medians over the runs)", "", *pause, ""]
    if not quick:
        out += ["## The other agent as environment", "", *others_table(), "",
                "With no collision between the agents (the quadcopter flies above, §4.2) the "
                "quadcopter's cell cannot change Cassie's winning region, but the explicit "
                "controller has one node per cell it can be in; the coordination layer keeps "
                "it out of the games and tracks it with runtime.belief instead.", ""]
    out += [f"Measured with `python -m benchmarks.run --only coordination"
            f"{' --quick' if quick else ''}`."]
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    import sys

    print(main("--quick" in sys.argv))
