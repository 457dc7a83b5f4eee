"""Action planner and hierarchy benchmark (thesis §3.2–3.6, issue "Action planner and
hierarchical planning"): ``python -m benchmarks.run --only action_planner``.

Measured here, on the chapter 3 world (``examples/ch3_pick_and_place.stride``) and on the
plain 26 × 26 flat cell game of the same library:

* action planner synthesis + certification + emission time (target < 20 s; SLUGS needs 460 s
  of CPU on the authors' fine-grid spec), median over repeats;
* automaton node counts of the navigation and action planners beside the thesis' 20,545 and
  21,447 and SLUGS' 14,379 on the authors' spec;
* simulated walking steps per wall second of the whole hierarchy without rendering (target
  ≥ 100), median over runs, with the Table 3.1 columns of each run.
"""

from __future__ import annotations

import re
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from stride.compiler.machine import Machine
    from stride.dsl.check import Mission
    from stride.runtime.hierarchy import Planners
    from stride.runtime.hierarchy.run import RunLog

ROOT = Path(__file__).resolve().parent.parent
MISSION = ROOT / "examples" / "ch3_pick_and_place.stride"
THESIS_NAV, THESIS_ACT, SLUGS_ACT, SLUGS_CPU = 20_545, 21_447, 14_379, 460.0
FIGURE = ROOT / "benchmarks" / "reports" / "action_planner_synthesis.png"
WALKS = ROOT / "benchmarks" / "reports" / "action_planner_figure_3_4a.png"
ENCODING_NOTE = """Before issue #8's encoding (crossings as the environment's wrap flags, the step
height decided with the action: `compiler/abstractions/action/{motion,heights}.py`), side by side in
one process (`python -m benchmarks.action_planner --before flat|stairs`; the direct encoding
of `tests/reference/action_game_direct.py` under the `auto` ordering, the current one under
its declaration order; same solver, extractor, certifier and emitter; another helper's jobs
on the second core, 00:00 UTC 2026-12-15):

| game | encoding | total (wall) | CPU | solve | extract | certify | emit | nodes |
| --- | --- | --- | --- | --- | --- | --- | --- | --- |
| flat | before | 146.6 s | 86.5 s | 44.6 s | 93.7 s | 1.5 s | 0.7 s | 13,008 |
| flat | after | 10.8 s | 5.9 s | 2.6 s | 5.2 s | 1.7 s | 1.0 s | 13,872 |
| stairs | before | 804.8 s | 293.3 s | 463.5 s | 319.1 s | 2.4 s | 1.6 s | 19,364 |
| stairs | after | 25.3 s | 15.8 s | 5.5 s | 13.2 s | 4.1 s | 2.0 s | 21,764 |
"""


TRANSIENT_NOTE = """Before the transient inputs (t_nd, lateral, wrap_x, wrap_y: inputs whose
current value no rule reads, so non-initial nodes are keyed by the state up to them,
`compiler/transient.py`) and the node walk that enumerates a node's inputs
(`Manager.assignments`), side by side: commit 438b35e against the transient-input commits,
`_compile_action` below in a fresh process per compile, run alternately three times, medians;
another helper's jobs on the second core (load 2–2.6), so wall seconds are noisy and CPU
seconds are the figure to compare (04:42 UTC 2026-12-15):

| game | code | nodes | edges | synthesis wall | synthesis CPU | process CPU | peak RSS |
| --- | --- | --- | --- | --- | --- | --- | --- |
| chapter 3 world | before | 43,036 | 146,296 | 18.1 s | 15.4 s | 18.3 s | 456 MB |
| chapter 3 world | after | 21,456 | 77,508 | 16.5 s | 12.4 s | 14.6 s | 303 MB |
| first_turn odd | before | 50,600 | – | 30.4 s | 21.9 s | 24.8 s | 506 MB |
| first_turn odd | after | 26,404 | 104,688 | 20.9 s | 16.1 s | 18.4 s | 338 MB |

The merged machines certify against the game (and the direct-way game); the 12 walks below give
the same Table 3.1 columns as with the unmerged machine (the report before this change).
"""


def _flat_variant(text: str) -> str:
    """The chapter 3 mission without its stairs and second floor (one flat floor)."""
    return (text.replace("    's': stairs(up 0.2 m)\n", "").replace("'u': free(height 0.6 m)",
                                                                     "'u': free")
            .replace("....suuuuu", "....uuuuuu"))


def _any_variant(text: str) -> str:
    """The chapter 3 mission with the keyframes option ``first_turn any`` (the action game
    without the first-turn rule: the example's options before session 5)."""
    out = re.sub(r"^  first_turn odd\b.*\n", "", text, count=1, flags=re.M)
    assert out != text, "the chapter 3 example no longer says first_turn odd"
    return out


@dataclass
class Synthesis:
    """One action-planner compile: wall and CPU seconds, the phases, the machine."""

    wall: float
    cpu: float
    nodes: int
    edges: int
    timings: dict[str, float]
    certified: int
    """Machine nodes certify checked (reachable from the initial nodes); certify raises on a
    machine that breaks its game, so a measured compile is a certified one."""
    direct: float
    """Seconds to certify the same machine against the game written the direct way
    (``tests/reference/action_game_direct.py``: crossings compared x with x′, the step height
    checked on execution); certify raises if it is not a controller of that game."""


def _compile_action(path: Path) -> Synthesis:
    from stride.compiler.abstractions.action import ORDERING, lower_action_mission
    from stride.compiler.emit import Provenance
    from stride.compiler.emit.build import compile_game
    from stride.dsl.check import parse_mission

    m = parse_mission(path.read_text(), str(path))
    t0, c0 = time.perf_counter(), time.process_time()
    game, _ = lower_action_mission(m)
    lowered = time.perf_counter() - t0
    comp = compile_game(game, f"{m.name}_action", Provenance(source=path.name),
                        ordering=ORDERING)
    timings = {"lower": lowered, **comp.timings}
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return Synthesis(wall, cpu, comp.machine.num_nodes, comp.machine.num_edges, timings,
                     comp.report.reachable, _certify_direct(m, comp.machine))


def _certify_direct(m: Mission, machine: Machine) -> float:
    import sys

    from stride.compiler.abstractions.action import action_spec
    from stride.compiler.abstractions.common import LoweringContext
    from stride.compiler.certify import certify

    sys.path.insert(0, str(ROOT / "tests"))
    from reference import action_game_direct

    t0 = time.perf_counter()
    direct = action_game_direct.lower_action(action_spec(m), LoweringContext(), "direct", None,
                                             None)
    certify(direct, action_game_direct.projected(machine, direct))
    return time.perf_counter() - t0


def _median_run(runs: list[Synthesis]) -> Synthesis:
    """The run of median wall time (its phases are reported), with the median CPU time."""
    ordered = sorted(runs, key=lambda r: r.wall)
    mid = ordered[len(ordered) // 2]
    return Synthesis(mid.wall, statistics.median(r.cpu for r in runs), mid.nodes, mid.edges,
                     mid.timings, mid.certified, mid.direct)


PHASES = ("lower", "encode", "solve", "extract", "certify", "emit")


def _figure(rows: list[tuple[str, Synthesis]], out: Path) -> None:
    """Stacked bars: the phases of each game's synthesis (wall seconds)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.0, 2.4 + 0.5 * len(rows)))
    for i, (_, r) in enumerate(rows):
        left = 0.0
        for k, phase in enumerate(PHASES):
            w = r.timings.get(phase, 0.0)
            ax.barh(i, w, left=left, color=f"C{k}", label=phase if i == 0 else None)
            left += w
        ax.text(left + 0.2, i, f"{r.wall:.1f} s, {r.nodes:,} nodes", va="center", fontsize=8)
    ax.axvline(20.0, color="k", ls="--", lw=1)
    ax.text(20.2, -0.45, "target 20 s", fontsize=8)
    ax.set_xlim(0, 1.45 * max(20.0, *(r.wall for _, r in rows)))
    ax.set_yticks(range(len(rows)), [label for label, _ in rows], fontsize=8)
    ax.set_xlabel("wall seconds (median run)")
    ax.set_title("Action planner: lower → encode → solve → extract → certify → emit", fontsize=9)
    ax.legend(fontsize=7, ncol=6, loc="upper center", bbox_to_anchor=(0.5, -0.28), frameon=False)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def _authors_spec(quick: bool) -> tuple[float, int] | None:
    spec = (ROOT.parent / "shared" / "benchmarks" / "thesis-specs" / "action" /
            "Belief_Evasion_fine_abstraction.structuredslugs")
    if quick or not spec.exists():
        return None
    from stride.compiler.emit.build import compile_file

    t0 = time.perf_counter()
    comp = compile_file(spec)
    return time.perf_counter() - t0, comp.machine.num_nodes


def main(quick: bool = False) -> str:
    from stride.runtime.hierarchy import RunConfig, planners, run

    lines = ["# Action planner and hierarchy", ""]
    repeats = 1 if quick else 3
    with tempfile.TemporaryDirectory() as tmp:
        flat = Path(tmp) / "ch3_flat.stride"
        flat.write_text(_flat_variant(MISSION.read_text()))
        games = [("26 × 26, flat (no terrain variables)", flat)]
        if not quick:
            games.append(("26 × 26, chapter 3 world (stairs terrain)", MISSION))
            any_turn = Path(tmp) / MISSION.name
            any_turn.write_text(_any_variant(MISSION.read_text()))
            games.append(("26 × 26, first_turn any (the chapter 3 world without the "
                          "first-turn rule)", any_turn))
        rows: list[tuple[str, Synthesis]] = []
        for label, path in games:
            rows.append((label, _median_run([_compile_action(path) for _ in range(repeats)])))
        t0 = time.perf_counter()
        # shared with `stride simulate`: reused while the mission is unchanged
        world = flat if quick else MISSION
        p = planners(world, (Path(tmp) if quick else ROOT / "out" / MISSION.stem) /
                     "controllers")
        compile_both = time.perf_counter() - t0
        from stride.runtime.locomotion import restart

        loaded = restart.decided()
        runs = []
        for seed in SEEDS:
            t0, c0 = time.perf_counter(), time.process_time()
            log = run(p, RunConfig(steps=200, seed=seed))
            runs.append((seed, log, time.perf_counter() - t0, time.process_time() - c0))
        gaits = [] if quick else _gaits(Path(tmp), p)
    authors = _authors_spec(quick)
    rates = [lg.walking_steps / w for _, lg, w, _ in runs]
    rate, slowest = statistics.median(rates), min(rates)
    inside = sum(1 for _, lg, _, _ in runs if lg.ok)
    worst = max(r.wall for _, r in rows)
    _figure(rows, FIGURE)
    lines += ["## Targets", "",
              "- action planner synthesis + certification + emission: "
              + ", ".join(f"{r.wall:.1f} s ({label.split(',')[1].split('(')[0].strip()})"
                          for label, r in rows)
              + f" (target < 20 s: {'met' if worst < 20 else 'NOT met'}; SLUGS {SLUGS_CPU:.0f} s "
              "CPU on the authors' spec)",
              f"- simulated walking: {slowest:.0f} walking steps (stands not counted) per wall "
              f"second on the slowest of {len(runs)} paths, {rates[0]:.0f} on the first "
              f"(later paths of one process reuse the walker's memoised plans: median "
              f"{rate:.0f}) (target ≥ 100: {'met' if slowest >= 100 else 'NOT met'})",
              f"- every walking step inside the safety criteria (Theorems 2.1.1–2.1.2, "
              f"b_safety), no collision: {inside} of {len(runs)} paths ("
              + (", ".join(f"seed {sd}: {lg.over_b_safety} beyond b_safety"
                           for sd, lg, _, _ in runs if lg.over_b_safety)
                 or "no step beyond b_safety") + ")", ""]
    lines += [f"## Action planner synthesis (median of {repeats}, one process, this machine; "
              "wall seconds per phase of the median run)", "",
              "| game | total (wall) | CPU | nodes | edges | certified | " +
              " | ".join(PHASES) + " |", "| --- " * (6 + len(PHASES)) + "|"]
    for label, r in rows:
        lines.append(f"| {label} | {r.wall:.1f} s | {r.cpu:.1f} s | {r.nodes:,} | {r.edges:,} | "
                     f"{r.certified:,} of {r.nodes:,} | " + " | ".join(
                         f"{r.timings[k]:.1f} s" if k in r.timings else "–" for k in PHASES)
                     + " |")
    lines += ["", "Every machine is also certified against the game written the direct way "
              "(`tests/reference/action_game_direct.py`: crossings compared x with x′, the step "
              "height checked on execution, as before issue #8): " + ", ".join(
                  f"{label.split(',')[1].split('(')[0].strip()} in {r.direct:.1f} s"
                  for label, r in rows) + ".", "",
              f"![phases]({FIGURE.name})", "", ENCODING_NOTE, "", TRANSIENT_NOTE]
    lines += ["", "## Automaton sizes", "",
              "| planner | stride | thesis | SLUGS on the authors' spec |",
              "| --- | --- | --- | --- |",
              f"| navigation ({'flat variant of ' if quick else ''}{p.mission.name}) | "
              f"{p.nodes['navigation']:,} | {THESIS_NAV:,} | – |",
              f"| action ({'flat variant' if quick else 'stairs world'}) | {p.nodes['action']:,} "
              f"| {THESIS_ACT:,} | {SLUGS_ACT:,} |", "",
              (f"stride on the authors' own fine-grid spec: {authors[1]:,} nodes, solved, "
               f"extracted, certified and emitted in {authors[0]:.1f} s (SLUGS: 14,379 nodes, "
               f"{SLUGS_CPU:.0f} s CPU)." if authors else
               "(the authors' spec is not measured in quick mode or without the shared folder)"),
              "", "The thesis' world is fully observable here, with two obstacles each kept to a "
              "corner of its room.", "",
              f"Both planners compiled in {compile_both:.1f} s for the runs below.", "",
              "## Simulated pick-and-place runs (200 high-level actions each, no rendering)", "",
              "| seed | steps | turns | waypoint corrections | pushes | visits | collisions | "
              "safety violations | steps over b_safety | walking steps | walking steps/s | "
              "walking steps/CPU s |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for seed, lg, wall, cpu in runs:
        lines.append(f"| {seed} | {lg.steps} | {lg.turns} | {lg.corrections} | {lg.pushes} | "
                     f"{lg.visits} | {len(lg.collisions)} | {len(lg.violations)} | "
                     f"{lg.over_b_safety} | {lg.walking_steps} | {lg.walking_steps / wall:.0f} "
                     f"| {lg.walking_steps / cpu:.0f} |")
    lines += ["", "Thesis Table 3.1: 200 steps / 9 turns / 4 corrections, 260 / 17 / 12, "
              "500 / 29 / 22. The standing states the walks restart from "
              "(`runtime/locomotion/restart.py`) are decided once and kept beside the planners "
              f"(`restart_table.json`): {loaded:,} decisions were loaded before the first path "
              "here" + ("" if loaded else " (none: the first paths decide them, so they are "
                        "the slowest)") + "; a path that meets a standing state no earlier walk "
              "met decides it then.", ""]
    if not quick:
        from stride.runtime.hierarchy.plot import figure

        figure(p.mission, [lg for _, lg, _, _ in runs[:3]], WALKS)
        lines += [f"![Figure 3.4(a): CoM, feet and the coarse abstraction, seeds "
                  f"{runs[0][0]}–{runs[2][0]}]({WALKS.name})", "",
                  "(the first three paths above, drawn by `runtime/hierarchy/plot.py` as "
                  "`stride simulate` draws its `figure_3_4a.png`)", ""]
    if gaits:
        lines += _gait_lines(gaits)
    return "\n".join(lines)


SEEDS = tuple(range(12))
"""The obstacle paths walked (as `stride simulate --paths 12`)."""


Gait = tuple[str, int, list[tuple[int, "RunLog", float]]]


def _gaits(tmp: Path, after: Planners) -> list[Gait]:
    """Issue #8's sessions side by side in one process: the chapter 3 action planner without
    the first-turn rule extracted with ``gait shortest`` and walked without planning for
    stands (before session 4), the same game with ``gait middle`` and stands planned for
    (session 4's example), and the example (``first_turn odd``) — nodes and every path's log
    with its CPU seconds."""
    from stride.runtime.hierarchy import RunConfig, planners, run

    any_text = _any_variant(MISSION.read_text())
    made = []
    for name, text in (("gait_shortest", any_text.replace(
            "  turn_start away", "  gait shortest\n  turn_start away", 1)),
                       ("first_turn_any", any_text)):
        d = tmp / name
        d.mkdir()
        (d / MISSION.name).write_text(text)
        made.append(planners(d / MISSION.name, d / "controllers"))
    out: list[Gait] = []
    for label, p, stands in (("before: gait shortest, first_turn any, stands not planned",
                              made[0], False),
                             ("session 4: gait middle, first_turn any, stands planned",
                              made[1], True),
                             ("the example: gait middle, first_turn odd, stands planned",
                              after, True)):
        logs = []
        for seed in SEEDS:
            c1 = time.process_time()
            log = run(p, RunConfig(steps=200, seed=seed, plan_stands=stands))
            logs.append((seed, log, time.process_time() - c1))
        out.append((label, p.nodes["action"], logs))
    return out


def _gait_lines(gaits: list[Gait]) -> list[str]:
    lines = ["## Before / after: gait, stands planned for, the first-turn rule", "",
             "Measured side by side in this run (200 actions per path, pushes as "
             "`stride simulate`): the chapter 3 action planner without the first-turn rule "
             "(`first_turn any`) extracted with `gait shortest` (among winning moves the "
             "shortest step) and walked with the preview padded by straight steps only; the "
             "same game with `gait middle` (the library's middle step length first) and the "
             "keyframe decision maker planning each step for a stand the action planner may "
             "command after a crossing or before a standing keyframe "
             "(`runtime/locomotion/restart.py`); and the example, whose keyframes also say "
             "`first_turn odd` (a stricter game: the first turn after a stand starts after an "
             "odd number of straight steps). Same solver and certifier; every machine "
             "certified.", "",
             "| variant | action nodes | seed | turns | corrections | collisions | "
             "violations | steps > b_safety | walking steps/CPU s |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label, nodes, logs in gaits:
        for seed, lg, cpu in logs:
            lines.append(f"| {label} | {nodes:,} | {seed} | {lg.turns} | {lg.corrections} | "
                         f"{len(lg.collisions)} | {len(lg.violations)} | {lg.over_b_safety} | "
                         f"{lg.walking_steps / cpu:.0f} |")
    lines.append("")
    for label, _, logs in gaits:
        over = [lg.over_b_safety for _, lg, _ in logs]
        coll = sum(len(lg.collisions) for _, lg, _ in logs)
        rate = statistics.median(lg.walking_steps / c for _, lg, c in logs)
        lines.append(f"* {label}: {sum(over)} steps beyond b_safety over {len(over)} paths "
                     f"(median {statistics.median(over):g} per path), {coll} collisions, "
                     f"median {rate:.0f} walking steps per CPU second.")
    return lines + [""]


def before_after(game: str) -> None:
    """Compile ``game`` (flat or stairs) in both encodings, the current one first."""
    import sys

    from stride.compiler.abstractions.action import action_spec
    from stride.compiler.abstractions.common import LoweringContext
    from stride.compiler.emit import Provenance
    from stride.compiler.emit.build import compile_game
    from stride.dsl.check import parse_mission

    sys.path.insert(0, str(ROOT / "tests"))
    from reference import action_game_direct

    text = MISSION.read_text()
    if game == "flat":
        text = _flat_variant(text)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"ch3_{game}.stride"
        path.write_text(text)
        r = _compile_action(path)
        print(f"{game} after: {r.wall:.1f} s wall, {r.cpu:.1f} s CPU, {r.nodes:,} nodes, "
              + ", ".join(f"{k} {v:.1f} s" for k, v in r.timings.items()), flush=True)
        m = parse_mission(text, str(path))
        t0, c0 = time.perf_counter(), time.process_time()
        direct = action_game_direct.lower_action(action_spec(m), LoweringContext(), "direct",
                                                 None, None)
        comp = compile_game(direct, "direct", Provenance(source=path.name))
        print(f"{game} before: {time.perf_counter() - t0:.1f} s wall, "
              f"{time.process_time() - c0:.1f} s CPU, {comp.machine.num_nodes:,} nodes, "
              + ", ".join(f"{k} {v:.1f} s" for k, v in comp.timings.items()), flush=True)


CORRECTIONS_REPORT = ROOT / "benchmarks" / "reports" / "action_planner_corrections.md"


def corrections(paths: int = 3, steps: int = 200, seeds: tuple[int, ...] = (0, 3)) -> str:
    """The chapter 3 world with the keyframes block's ``corrections turns`` (as written) and
    ``corrections straight`` side by side in one process: action planner synthesis (CPU s,
    nodes, certified) and the walked paths' Table 3.1 columns, collisions, violations and
    steps beyond b_safety (``python -m benchmarks.action_planner --corrections``)."""
    from stride.runtime.hierarchy import RunConfig, planners, run

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for mode in ("turns", "straight"):
            text = MISSION.read_text().replace(
                "  turn_start away", f"  corrections {mode}\n  turn_start away", 1)
            d = Path(tmp) / mode
            d.mkdir()
            path = d / MISSION.name
            path.write_text(text)
            c0 = time.process_time()
            p = planners(path, d / "controllers", "c")
            synth = time.process_time() - c0
            for first in seeds:
                for seed in range(first, first + paths):
                    c1 = time.process_time()
                    log = run(p, RunConfig(steps=steps, seed=seed))
                    cpu = time.process_time() - c1
                    rows.append((mode, synth, p.nodes["action"], seed, log, steps / cpu))
                    print(f"corrections {mode}, seed {seed}: {log.over_b_safety} steps beyond "
                          f"b_safety, {len(log.collisions)} collisions", flush=True)
    lines = ["# Lateral waypoint corrections on straight steps (issue #8)", "",
             "`python -m benchmarks.action_planner --corrections`: the chapter 3 world with "
             "`corrections turns` (the example as written) and `corrections straight` (the "
             "environment may also shift the waypoint laterally on a straight cardinal step "
             "after a nominal one; the runtime reports it when |Δy1 + Δy2| comes within a fine "
             "cell of b_safety), both synthesised, certified and walked in one process "
             f"({steps} steps per path, pushes as `stride simulate`).", "",
             "| corrections | synthesis (both planners, CPU s) | action nodes | seed | turns | "
             "corrections | collisions | violations | steps > b_safety | steps/CPU s |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for mode, synth, nodes, seed, log, rate in rows:
        lines.append(f"| {mode} | {synth:.1f} | {nodes:,} | {seed} | {log.turns} | "
                     f"{log.corrections} | {len(log.collisions)} | {len(log.violations)} | "
                     f"{log.over_b_safety} | {rate:.0f} |")
    for mode in ("turns", "straight"):
        over = [r[4].over_b_safety for r in rows if r[0] == mode]
        coll = sum(len(r[4].collisions) for r in rows if r[0] == mode)
        lines.append("")
        lines.append(f"* `{mode}`: median {statistics.median(over):g} steps beyond b_safety "
                     f"per path, {coll} collisions over {len(over)} paths.")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    import sys

    if len(sys.argv) == 3 and sys.argv[1] == "--before":
        before_after(sys.argv[2])
        raise SystemExit(0)
    if len(sys.argv) == 2 and sys.argv[1] == "--corrections":
        text = corrections()
        CORRECTIONS_REPORT.write_text(text, encoding="utf-8")
        print(text)
        raise SystemExit(0)
    out = main(quick=False)
    (ROOT / "benchmarks" / "reports" / "action_planner.md").write_text(out, encoding="utf-8")
    print(out)
