"""Cold start of the hierarchy (issue #8, session 5): ``python -m benchmarks.hierarchy_cold``.

``stride simulate`` on the chapter 3 mission from a fresh controllers directory: both planners
synthesised, then the walks.  The keyframe decision maker asks, before every step that may end
in a stand, which standing states a walk can restart from (``runtime/locomotion/restart.py``);
before session 5 a fresh directory's first path decided them as it walked, now the planners'
build decides every standing state of every walk the action planner may command after a stand
(``controllers.build_restart_table``).  Measured side by side in one process, each variant from
its own fresh directory (memos cleared): *before* (table left to the walks) and *after* (built
with the planners), for the example's options (``first_turn odd``) and for ``first_turn any``.
Targets: every path, the first included, ≥ 100 walking steps (stands not counted) per wall
second; every walking step within b_safety with no violation and no collision.
"""

from __future__ import annotations

import shutil
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from benchmarks.action_planner import MISSION, _any_variant

ROOT = Path(__file__).resolve().parent.parent
REPORT = ROOT / "benchmarks" / "reports" / "hierarchy_cold.md"
FIGURE = ROOT / "benchmarks" / "reports" / "hierarchy_cold.png"


@dataclass
class Path_:
    seed: int
    wall: float
    cpu: float
    steps: int
    over: int
    violations: int
    collisions: int
    new_decisions: int


@dataclass
class Variant:
    name: str
    synthesis: float
    table: float
    walks: int
    before: list[Path_]
    after: list[Path_]


def _clear() -> None:
    from stride.runtime.hierarchy import walker
    from stride.runtime.locomotion import restart

    restart._MEMO.clear()
    restart._BUILT.clear()
    walker._SHIFTS.clear()
    walker._PLANS.clear()


def _walk(p: object, seeds: list[int]) -> list[Path_]:
    from stride.runtime.hierarchy import RunConfig, run
    from stride.runtime.locomotion import restart

    out = []
    for seed in seeds:
        d0 = restart.decided()
        t0, c0 = time.perf_counter(), time.process_time()
        log = run(p, RunConfig(steps=200, seed=seed))  # type: ignore[arg-type]
        out.append(Path_(seed, time.perf_counter() - t0, time.process_time() - c0,
                         log.walking_steps, log.over_b_safety, len(log.violations),
                         len(log.collisions) + len(log.coarse_collisions),
                         restart.decided() - d0))
        print(f"  seed {seed}: {log.walking_steps / out[-1].wall:.0f} walking steps/s, "
              f"{log.over_b_safety} beyond b_safety", file=sys.stderr, flush=True)
    return out


def _variant(name: str, text: str, tmp: Path, seeds: list[int]) -> Variant:
    from stride.runtime.hierarchy import planners
    from stride.runtime.hierarchy.preview import standing_walks
    from stride.runtime.hierarchy.walker import HORIZON, padded

    d = tmp / name.replace(" ", "_")
    d.mkdir()
    mission = d / MISSION.name
    mission.write_text(text)
    _clear()
    print(f"{name}: synthesising both planners …", file=sys.stderr, flush=True)
    fresh = planners(mission, d / "before", restart_table=False)
    synthesis = sum(fresh.seconds.values())
    # the same controllers, copied before any walk wrote a table: the "after" directory is as
    # fresh as the "before" one
    shutil.copytree(d / "before", d / "after")
    print(f"{name}: before (table left to the walks)", file=sys.stderr, flush=True)
    before = _walk(fresh, seeds)
    _clear()
    built = planners(mission, d / "after")
    params = built.mission.keyframes[built.mission.agents[0].keyframes or ""]
    mid = params.library.to_params().middle_step_length  # type: ignore[attr-defined]
    walks = len({(tuple(padded(k, HORIZON, mid)), s)
                 for k, s in standing_walks(built.action.info, built.spec, HORIZON)})
    print(f"{name}: after (table built in {built.seconds.get('restart_table', 0):.1f} s)",
          file=sys.stderr, flush=True)
    after = _walk(built, seeds)
    return Variant(name, synthesis, built.seconds.get("restart_table", 0.0), walks, before,
                   after)


def _figure(variants: list[Variant]) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(variants), figsize=(6 * len(variants), 3.6), squeeze=False)
    for ax, v in zip(axes[0], variants, strict=True):
        xs = range(len(v.before))
        ax.bar([x - 0.2 for x in xs], [r.steps / r.wall for r in v.before], 0.4,
               label="before: table decided by the walks")
        ax.bar([x + 0.2 for x in xs], [r.steps / r.wall for r in v.after], 0.4,
               label="after: built with the planners")
        ax.axhline(100, color="k", lw=0.8, ls="--")
        ax.set_xticks(list(xs), [f"{r.seed}" for r in v.before])
        ax.set_xlabel("seed (paths in order, the first from a fresh directory)")
        ax.set_ylabel("walking steps per wall second")
        ax.set_title(v.name)
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(FIGURE, dpi=110)
    plt.close(fig)
    return FIGURE


def _rate(r: Path_) -> float:
    return r.steps / r.wall


def report(variants: list[Variant]) -> str:
    lines = ["# Hierarchy cold start", "", "## Targets", ""]
    for v in variants:
        first = v.after[0]
        low = min(v.after, key=_rate)
        flagged = [r for r in v.after if r.over or r.violations or r.collisions]
        lines.append(
            f"- {v.name}: first path from a fresh directory {_rate(first):.0f} walking steps "
            f"per wall second ({first.steps / first.cpu:.0f} per CPU second; before: "
            f"{_rate(v.before[0]):.0f}), slowest path {_rate(low):.0f} (target ≥ 100 on every "
            f"path: {'met' if _rate(low) >= 100 else 'not met'}); restart table built with the "
            f"planners in {v.table:.1f} s ({v.walks} walks after a stand; synthesis "
            f"{v.synthesis:.1f} s)")
        lines.append(
            f"- {v.name}: every walking step within b_safety, no violation, no collision: "
            f"{len(v.after) - len(flagged)} of {len(v.after)} paths (steps beyond b_safety "
            f"{'/'.join(str(r.over) for r in v.after)}, violations "
            f"{'/'.join(str(r.violations) for r in v.after)})")
    lines += ["", "Side by side in one process; each variant's planners synthesised once into a "
              "fresh directory, copied before any walk, then walked with the restart table left "
              "to the walks (before) and built with the planners (after).  The walks are the "
              "same either way (the table is a cache of the same decisions).", ""]
    for v in variants:
        lines += [f"## {v.name}", "",
                  "| seed | before walking steps/s | before per CPU s | before new decisions | "
                  "after walking steps/s | after per CPU s | after new decisions | "
                  "steps > b_safety | violations | collisions |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for b, a in zip(v.before, v.after, strict=True):
            lines.append(f"| {a.seed} | {_rate(b):.0f} | {b.steps / b.cpu:.0f} | "
                         f"{b.new_decisions} | {_rate(a):.0f} | {a.steps / a.cpu:.0f} | "
                         f"{a.new_decisions} | {a.over} | {a.violations} | {a.collisions} |")
        ratio = statistics.median(b.cpu / a.cpu for b, a in zip(v.before, v.after, strict=True))
        lines += ["", f"First path CPU before/after: {v.before[0].cpu / v.after[0].cpu:.2f}×; "
                  f"median over paths {ratio:.2f}×.", ""]
    lines += [f"![walking steps per wall second, before and after]({FIGURE.name})", ""]
    return "\n".join(lines)


def main(quick: bool = False) -> str:
    seeds = [0, 1] if quick else list(range(12))
    with tempfile.TemporaryDirectory() as tmp:
        text = MISSION.read_text()
        variants = [_variant("example options (first_turn odd)", text, Path(tmp), seeds)]
        if not quick:
            variants.append(_variant("first_turn any", _any_variant(text), Path(tmp), seeds))
    _figure(variants)
    out = report(variants)
    REPORT.write_text(out + "\n", encoding="utf-8")
    return out


if __name__ == "__main__":
    print(main("--quick" in sys.argv[1:]))
