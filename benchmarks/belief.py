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
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from stride.compiler.abstractions import lower
from stride.compiler.emit.build import compile_result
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


def end_to_end(text: str, name: str) -> dict[str, object]:
    """parse → lower → solve → extract → minimise → certify → emit C and Python."""
    t0 = time.perf_counter()
    game = lower(parse_mission(text, name))
    res = check(game, strategy=True)
    prov = Provenance(source=name, source_sha256=hashlib.sha256(text.encode()).hexdigest())
    compiled = compile_result(res, Path(name).stem, prov)
    seconds = time.perf_counter() - t0
    return {"seconds": seconds, "timings": compiled.timings,
            "nodes": compiled.machine.num_nodes, "certified": compiled.report.summary(),
            "files": sorted(compiled.files)}


def _say(message: str) -> None:
    print(f"[belief] {message}", file=sys.stderr, flush=True)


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
    e2e: dict[str, object] | None = None
    joint_solve = indiv_solve = None
    if not quick:
        _say("two obstacles, joint belief: end to end (minutes)")
        e2e = end_to_end(two_obstacles("joint"), "belief_cdc_two_joint.stride")
        _say(f"  end to end {float(e2e['seconds']):.1f} s; joint parse → verdict")  # type: ignore[arg-type]
        joint_solve, jres = _median(lambda: solve_text(two_obstacles("joint"), "j.stride"), 1)
        _say(f"  joint {joint_solve:.1f} s; individual beliefs: parse → verdict")
        indiv_solve, ires = _median(lambda: solve_text(two_obstacles("individual"),
                                                       "i.stride"), 1)
        rows += [("two obstacles, joint belief, parse → verdict", joint_solve,
                  jres[1].realizable, 1),  # type: ignore[index]
                 ("two obstacles, individual beliefs, parse → verdict", indiv_solve,
                  ires[1].realizable, 1),  # type: ignore[index]
                 ("two obstacles, joint, end to end (certified C + Python)",
                  float(e2e["seconds"]), True, 1)]  # type: ignore[arg-type]

    lines += ["## Targets", ""]
    speed = SLUGS_BELIEF_SECONDS / t_import
    lines.append(f"- exported belief game, import + solve: {t_import:.2f} s vs SLUGS "
                 f"{SLUGS_BELIEF_SECONDS:.0f} s on the authors' one-region spec → "
                 f"{speed:.0f}× (target ≥ 20×): {'met' if speed >= 20 else 'NOT met'}; "
                 f"verdicts equal: {same}")
    if e2e is not None and joint_solve is not None and indiv_solve is not None:
        s = float(e2e["seconds"])  # type: ignore[arg-type]
        lines.append(f"- two-obstacle joint CDC end to end: {s:.1f} s (target < "
                     f"{TARGET_END_TO_END:.0f} s: {'met' if s < TARGET_END_TO_END else 'NOT met'}"
                     f"; thesis 34 min → {THESIS_TWO_OBSTACLE_SECONDS / s:.1f}× faster); "
                     f"{e2e['certified']} ({e2e['nodes']} controller nodes; certify raises "
                     "on any violation)")
        ratio = joint_solve / indiv_solve
        lines.append(f"- joint / individual synthesis time: {joint_solve:.1f} s / "
                     f"{indiv_solve:.1f} s = {ratio:.0%} (thesis: {THESIS_JOINT_RATIO:.0%})")
    else:
        lines.append("- two-obstacle figures: not measured in --quick mode (minutes each)")
    lines += ["", "## Measurements", "", "| game | seconds (median) | realizable | repeats |",
              "| --- | --- | --- | --- |"]
    lines += [f"| {n} | {t:.2f} | {r} | {k} |" for n, t, r, k in rows]
    if e2e is not None:
        lines += ["", "End-to-end phases (s): " + ", ".join(
            f"{k} {v:.2f}" for k, v in e2e["timings"].items()),  # type: ignore[attr-defined]
            "", "Files: " + ", ".join(e2e["files"])]  # type: ignore[arg-type]
    lines += ["", "Commands: `.venv/bin/python -m benchmarks.run --only belief` "
              "(`--quick` skips the two-obstacle games).", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    print(main(quick=False))
