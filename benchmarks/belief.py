"""Belief game benchmark (issue "Partial observability", thesis §3.4.1, §3.5, §3.6.4).

Targets: the two-obstacle joint-belief CDC mission end to end (parse → certified controller →
emitted C and Python) in under 30 s (the thesis: 34 min with SLUGS); joint versus individual
beliefs' synthesis time beside the thesis' ratio (joint took 40% of individual); the belief game
exported to slugsin and solved by stride's importer at least 20× faster than SLUGS' 177 s on the
authors' own one-obstacle belief spec (benchmarks/README.md).

The missions are ``examples/belief_cdc.stride`` (one obstacle) and, for two obstacles, the same
text with a second obstacle ``other`` (start l41) in ``belief joint`` or ``belief individual``
mode; with two obstacles the per-obstacle "eventually leaves" is replaced by one assumption that
both are out of sight together infinitely often (the authors' □◇ st = 91, for both) — with one
"leaves" assumption per obstacle the game is unrealizable, as the authors' multi_obs spec is.
All figures are measured in one run, side by side; medians over repeats (the two-obstacle
games, which take minutes here, once).
"""

from __future__ import annotations

import hashlib
import multiprocessing as mp
import resource
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from stride.compiler.abstractions import lower
from stride.compiler.emit.build import compile_game
from stride.compiler.emit.render import Provenance
from stride.compiler.ir import Game
from stride.compiler.pipeline import CheckResult, check
from stride.compiler.slugs import parse_slugsin, to_slugsin
from stride.dsl.check import parse_mission

ROOT = Path(__file__).resolve().parent.parent
ONE = ROOT / "examples" / "belief_cdc.stride"
SLUGS_BELIEF_SECONDS = 177.0
"""SLUGS' CPU seconds on Belief_Evasion_coarse_cdc_map (benchmarks/README.md)."""
THESIS_TWO_OBSTACLE_SECONDS = 34 * 60.0
THESIS_JOINT_RATIO = 0.40
TARGET_END_TO_END = 30.0
JOINT_REPEATS = 3
"""End-to-end runs of the joint mission (the target's); the report takes the median."""


def two_obstacles(mode: str) -> str:
    """The one-obstacle mission with a second obstacle and ``belief MODE`` (module doc)."""
    text = ONE.read_text(encoding="utf-8")
    text = text.replace("mission belief_cdc", f"mission belief_cdc_two_{mode}")
    text = text.replace("\nbelief joint\n", f"\nbelief {mode}\n")
    text = text.replace("  eventually leaves beyond 2 cells\n", "")
    text = text.replace("agent cassie", "obstacle other {\n  start l41\n  moves 1\n"
                        "  avoids stopped robot\n}\n\nagent cassie")
    text = text.replace("  task visit pickup then dropoff forever\n",
                        "  task visit pickup then dropoff forever\n"
                        "  assume always eventually !mover.seen & !other.seen\n")
    assert text.count("\nobstacle ") == 2 and f"\nbelief {mode}\n" in text
    return text


def _median(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    times, last = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        last = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), last


def solve_text(text: str, name: str) -> tuple[Game, CheckResult]:
    game = lower(parse_mission(text, name))
    return game, check(game, strategy=False)


def end_to_end(text: str, name: str, rival: bool = True) -> dict[str, object]:
    """parse → lower → solve → extract → minimise → certify → emit C and Python, as ``stride
    compile`` runs it (with the rival process on large games: compiler/portfolio.py), with the
    wall seconds of each phase and this process's CPU seconds (its children's apart)."""
    cpu0 = resource.getrusage(resource.RUSAGE_SELF)
    kids0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    game = lower(parse_mission(text, name))
    lowered = time.perf_counter() - t0
    prov = Provenance(source=name, source_sha256=hashlib.sha256(text.encode()).hexdigest())
    compiled = compile_game(game, Path(name).stem, prov, rival=rival)
    seconds = time.perf_counter() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_SELF)
    kids1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    bdd = compiled.stats
    return {"seconds": seconds, "timings": {"parse + lower": lowered, **compiled.timings},
            "cpu": (cpu1.ru_utime + cpu1.ru_stime) - (cpu0.ru_utime + cpu0.ru_stime),
            "child_cpu": (kids1.ru_utime + kids1.ru_stime) - (kids0.ru_utime + kids0.ru_stime),
            "rss_mb": cpu1.ru_maxrss / 1024.0, "realizable": True,
            "by_rival": compiled.by_rival,
            "nodes": compiled.machine.num_nodes, "edges": compiled.machine.num_edges,
            "certified": compiled.report.summary(), "files": sorted(compiled.files),
            "rho_e": bdd["env_trans_nodes"], "rho_s": bdd["sys_trans_nodes"],
            "winning": bdd["winning"], "bdd_vars": bdd["bdd_vars"]}


def isolated(fn: Callable[[], dict[str, object]]) -> dict[str, object]:
    """``fn()`` in a forked child, so that its peak RSS is its own."""
    ctx = mp.get_context("fork")
    receiver, sender = ctx.Pipe(duplex=False)

    def child() -> None:
        sender.send(fn())

    proc = ctx.Process(target=child)
    proc.start()
    sender.close()
    out: dict[str, object] = receiver.recv()
    proc.join()
    return out


def _say(message: str) -> None:
    print(f"[belief] {message}", file=sys.stderr, flush=True)


PHASES = ("parse + lower", "encode", "solve", "extract", "certify", "emit")


def phase_table(runs: dict[str, dict[str, object]]) -> list[str]:
    """One column per run: wall seconds per phase, totals, CPU, memory, sizes."""
    names = list(runs)
    lines = ["| phase | " + " | ".join(names) + " |", "| --- |" + " --- |" * len(names)]

    def row(label: str, cell: Callable[[dict[str, object]], str]) -> None:
        lines.append(f"| {label} | " + " | ".join(cell(runs[n]) for n in names) + " |")

    for ph in PHASES:
        row(f"{ph} (s)", lambda r, ph=ph: f"{r['timings'].get(ph, 0.0):.2f}")  # type: ignore[attr-defined]
    row("**end to end (s, wall)**", lambda r: f"**{float(r['seconds']):.1f}**")  # type: ignore[arg-type]
    row("machine from", lambda r: "the rival (sifted after the build)" if r.get("by_rival")
        else "this process")
    row("CPU s (this process + children: sifting, rival)",
        lambda r: f"{float(r['cpu']):.1f} + {float(r['child_cpu']):.1f}")  # type: ignore[arg-type]
    row("peak RSS (MB)", lambda r: f"{float(r['rss_mb']):.0f}")  # type: ignore[arg-type]
    row("BDD variables; ρe / ρs nodes", lambda r: f"{r['bdd_vars']}; {r['rho_e']} / {r['rho_s']}")
    row("winning region (BDD nodes)", lambda r: f"{r['winning']}")
    row("controller nodes / edges", lambda r: f"{r['nodes']} / {r['edges']}")
    return lines


def main(quick: bool) -> str:
    repeat = 1 if quick else 3
    one_text = ONE.read_text(encoding="utf-8")
    lines = ["# Belief game (thesis §3.4.1, §3.5, §3.6.4)", ""]

    _say(f"one obstacle: parse → verdict, {repeat} run(s)")
    t_one, out = _median(lambda: solve_text(one_text, str(ONE)), repeat)
    game_one, res_one = out  # type: ignore[misc]
    slugsin = to_slugsin(game_one)

    def imported() -> CheckResult:
        return check(parse_slugsin(slugsin, "belief_cdc.slugsin"), strategy=False)

    _say(f"one obstacle: exported slugsin ({len(slugsin)} characters), import → verdict")
    t_import, res_import = _median(imported, repeat)
    assert isinstance(res_import, CheckResult)
    same = res_import.realizable == res_one.realizable
    rows = [("one obstacle, parse → verdict", t_one, res_one.realizable, repeat),
            ("one obstacle, exported slugsin, import → verdict", t_import,
             res_import.realizable, repeat)]
    runs: dict[str, dict[str, object]] = {}
    if not quick:
        _say("one obstacle: end to end")
        runs["one obstacle"] = isolated(lambda: end_to_end(one_text, "belief_cdc.stride"))
        for mode, rival, times in (("joint", True, JOINT_REPEATS), ("individual", True, 1),
                                   ("joint", False, 1)):
            label = f"two obstacles, {mode}" + ("" if rival else ", no rival")
            _say(f"{label}: end to end, {times} run(s) (up to a minute each)")
            done = []
            for _ in range(times):
                done.append(isolated(
                    lambda mode=mode, rival=rival: end_to_end(  # type: ignore[misc]
                        two_obstacles(mode), f"belief_cdc_two_{mode}.stride", rival=rival)))
                _say(f"  {float(done[-1]['seconds']):.1f} s: {done[-1]['certified']}")  # type: ignore[arg-type]
            done.sort(key=lambda r: float(r["seconds"]))  # type: ignore[arg-type]
            runs[label] = done[len(done) // 2]  # the median run
            if times > 1:
                runs[label]["all_seconds"] = [round(float(r["seconds"]), 1)  # type: ignore[arg-type]
                                              for r in done]
        for name, r in runs.items():
            rows.append((f"{name}, end to end (certified C + Python)", float(r["seconds"]),  # type: ignore[arg-type]
                         bool(r["realizable"]), len(r.get("all_seconds", [0]))))  # type: ignore[arg-type]

    lines += ["## Targets", ""]
    speed = SLUGS_BELIEF_SECONDS / t_import
    lines.append(f"- exported belief game, import + solve: {t_import:.2f} s vs SLUGS "
                 f"{SLUGS_BELIEF_SECONDS:.0f} s on the authors' one-region spec → "
                 f"{speed:.0f}× (target ≥ 20×): {'met' if speed >= 20 else 'NOT met'}; "
                 f"verdicts equal: {same}")
    if runs:
        joint, indiv = runs["two obstacles, joint"], runs["two obstacles, individual"]
        s = float(joint["seconds"])  # type: ignore[arg-type]
        alone = float(runs["two obstacles, joint, no rival"]["seconds"])  # type: ignore[arg-type]
        lines.append(f"- two-obstacle joint CDC end to end: {s:.1f} s, the median of "
                     f"{JOINT_REPEATS} runs {joint.get('all_seconds')} (target < "
                     f"{TARGET_END_TO_END:.0f} s: {'met' if s < TARGET_END_TO_END else 'NOT met'}"
                     f"; without the rival process {alone:.1f} s"
                     f"; thesis 34 min → {THESIS_TWO_OBSTACLE_SECONDS / s:.0f}× faster); "
                     f"{joint['certified']} ({joint['nodes']} controller nodes; certify raises "
                     "on any violation)")

        def synthesis(r: dict[str, object]) -> float:
            t = r["timings"]
            return float(t["encode"] + t["solve"])  # type: ignore[index]

        ratio = synthesis(joint) / synthesis(indiv)
        e2e_ratio = s / float(indiv["seconds"])  # type: ignore[arg-type]
        solve_ratio = float(joint["timings"]["solve"]) / float(  # type: ignore[index]
            indiv["timings"]["solve"])  # type: ignore[index]
        lines.append(f"- joint / individual synthesis time (encode + solve, strategy recorded): "
                     f"{synthesis(joint):.1f} s / {synthesis(indiv):.1f} s = {ratio:.0%}; the "
                     f"solve alone {solve_ratio:.0%}; end to end {e2e_ratio:.0%} (thesis: "
                     f"{THESIS_JOINT_RATIO:.0%}; reproduced only where at or below it).  Each "
                     "phase is the process's whose machine came first: in this process the "
                     "encode phase "
                     "includes the order race (the static order's probe runs while the child "
                     "sifts and stops when it is done, then the sifted order's probe); in the "
                     "rival, the sifting after the build")
    else:
        lines.append("- two-obstacle figures: not measured in --quick mode (minutes each)")
    lines += ["", "## Measurements", "", "| game | seconds (median) | realizable | repeats |",
              "| --- | --- | --- | --- |"]
    lines += [f"| {n} | {t:.2f} | {r} | {k} |" for n, t, r, k in rows]
    if runs:
        lines += ["", "### End to end, per phase (one run each, side by side, each in its own "
                  "forked process)", "", *phase_table(runs), "",
                  "Files: " + ", ".join(runs["two obstacles, joint"]["files"])]  # type: ignore[arg-type]
    lines += ["", "Commands: `.venv/bin/python -m benchmarks.run --only belief` "
              "(`--quick` skips the end-to-end runs); one phase at a time: "
              "`.venv/bin/python -c \"from benchmarks.belief import two_obstacles; "
              "open('/tmp/two_joint.stride','w').write(two_obstacles('joint'))\"` then "
              "`/usr/bin/time -v .venv/bin/stride compile /tmp/two_joint.stride -o /tmp/out`.", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    print(main(quick=False))
