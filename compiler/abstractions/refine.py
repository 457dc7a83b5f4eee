"""Counter-example guided refinement of the belief regions (CEGAR, thesis §3.4.1).

§3.4.1: "It is also possible to start with a coarse partition and automatically refine the
abstraction using counter example guided abstraction refinement (CEGAR) until a guaranteed
winning strategy can be synthesized."  The loop, up to ``limit`` refinements:

1. lower the belief game with the current partition and solve it; realizable → done;
2. play the environment's counter-strategy (``stride.compiler.counter``) against the system
   and read off the belief regions it *exploits*: the regions held in the belief along the
   losing play, weighted by how many steps hold them;
3. split the coarsest exploited region (most cells; ties: most steps) that has more than one
   cell: first along the visibility boundary of the play — the cells some robot cell of the
   play sees versus the rest (the over-approximation is coarsest where part of a region is in
   view) — and, when that does not cut it, into two halves along its longer side; go to 1.

Each step is reported through ``progress`` and recorded as a :class:`RefineStep`.  Refinement
only makes the abstraction finer, so the belief stays an over-approximation and every game
solved on the way is sound; it stops when the game is realizable, when the limit is reached, or
when every exploited region is a single cell (nothing left to split).
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

from stride.compiler import ir
from stride.compiler.abstractions.belief import BeliefLayout, layout, lower_belief
from stride.compiler.abstractions.common import LoweringContext
from stride.compiler.counter import CounterStrategy
from stride.compiler.pipeline import CheckResult, check
from stride.dsl.check import Mission
from stride.dsl.diagnostics import Diagnostic, StrideError

Progress = Callable[[str], None]


@dataclass(frozen=True)
class RefineStep:
    index: int
    regions: int
    realizable: bool
    seconds: float
    exploited: tuple[tuple[str, int], ...] = ()
    """(region, steps of the losing play whose belief holds it), coarsest region first."""
    split: str | None = None
    """What was split, e.g. "r2 (9 cells) → r2a (4), r2b (5) along the visibility boundary"."""


@dataclass
class RefineResult:
    steps: list[RefineStep] = field(default_factory=list)
    partition: tuple[frozenset[int], ...] = ()
    names: tuple[str, ...] = ()
    game: ir.Game | None = None
    result: CheckResult | None = None

    @property
    def realizable(self) -> bool:
        return bool(self.steps) and self.steps[-1].realizable


def exploited(lay: BeliefLayout, play_values: list[dict[str, ir.Value]]) -> Counter[int]:
    """Per region, the number of steps of the play whose belief (any group's) holds it."""
    count: Counter[int] = Counter()
    for values in play_values:
        held = {i for g in lay.groups for i, bit in enumerate(g.bits) if values.get(bit)}
        count.update(held)
    return count


def split_region(lay: BeliefLayout, region: int, robot_cells: set[int]
                 ) -> tuple[frozenset[int], frozenset[int], str]:
    """Split ``region`` in two: along what the play's robot cells see, else in halves."""
    world = lay.world
    cells = world.regions[region]
    seen = frozenset().union(*(world.visible(r) for r in robot_cells)) if robot_cells \
        else frozenset()
    a, b = cells & seen, cells - seen
    if a and b:
        return a, b, "along the visibility boundary"
    cols = world.cols
    xs = sorted(c % cols for c in cells)
    ys = sorted(c // cols for c in cells)
    if xs[-1] - xs[0] >= ys[-1] - ys[0]:
        mid = xs[len(xs) // 2]
        a = frozenset(c for c in cells if c % cols < mid)
    else:
        mid = ys[len(ys) // 2]
        a = frozenset(c for c in cells if c // cols < mid)
    if not a or a == cells:  # a degenerate median: split off the first cell in reading order
        a = frozenset([min(cells)])
    return a, cells - a, "in halves"


def refine(m: Mission, limit: int, *, backend: str = "oxidd", steps: int = 40,
           progress: Progress | None = None) -> RefineResult:
    """Solve the mission's belief game, refining its regions up to ``limit`` times."""
    say = progress or (lambda _s: None)
    if not m.agents or m.agents[0].sees is None:
        raise StrideError(Diagnostic.error(
            "refinement needs a belief game: the mission's agent has no 'sees' line",
            m.agents[0].span if m.agents else m.span,
            hint="add 'sees 4 cells, blocked by wall' and belief regions"))
    lay = layout(m)
    if lay.mode == "none":
        raise StrideError(Diagnostic.error(
            "'belief none' has no regions to refine", m.belief[1] if m.belief else None,
            hint="write 'belief joint' or 'belief individual' with 'regions …'"))
    partition = list(lay.world.regions)
    names = list(lay.region_names)
    out = RefineResult()
    for index in range(limit + 1):
        t0 = time.perf_counter()
        game = lower_belief(m, LoweringContext(), partition, names)
        lay = layout(m, partition, names)
        result = check(game, backend=backend, strategy=False)
        seconds = time.perf_counter() - t0
        out.game, out.result = game, result
        out.partition, out.names = tuple(partition), tuple(names)
        if result.realizable:
            out.steps.append(RefineStep(index, len(partition), True, seconds))
            say(f"refinement {index}: {len(partition)} regions: realizable ({seconds:.2f} s)")
            return out
        play = CounterStrategy(result.sym).play(result.solution.init_semantics, max_steps=steps)
        values = [s.values for s in play.steps]
        count = exploited(lay, values)
        ranked = sorted(count.items(), key=lambda kv: (-len(partition[kv[0]]), -kv[1], kv[0]))
        used = tuple((names[i], n) for i, n in ranked)
        a = lay.robot
        robot_cells = {int(v[f"{a}.y"]) * lay.world.cols + int(v[f"{a}.x"])
                       for v in values}
        target = next((i for i, _ in ranked if len(partition[i]) > 1), None)
        if index == limit or target is None:
            why = "limit reached" if target is not None else "no exploited region left to split"
            out.steps.append(RefineStep(index, len(partition), False, seconds, used))
            say(f"refinement {index}: {len(partition)} regions: unrealizable ({seconds:.2f} s); "
                f"exploited {_fmt(used)}; stopping: {why}")
            return out
        part_a, part_b, how = split_region(lay, target, robot_cells)
        old = names[target]
        split = (f"{old} ({len(partition[target])} cells) → {old}a ({len(part_a)}), "
                 f"{old}b ({len(part_b)}) {how}")
        out.steps.append(RefineStep(index, len(partition), False, seconds, used, split))
        say(f"refinement {index}: {len(partition)} regions: unrealizable ({seconds:.2f} s); "
            f"exploited {_fmt(used)}; split {split}")
        partition[target:target + 1] = [part_a, part_b]
        names[target:target + 1] = [f"{old}a", f"{old}b"]
    raise AssertionError("unreachable")


def _fmt(used: tuple[tuple[str, int], ...]) -> str:
    return ", ".join(f"{n} ({k} steps)" for n, k in used) if used else "no region"


def refine_command(args: argparse.Namespace, progress: Progress | None) -> int:
    """``stride check MISSION --refine N``: the refinement loop, one line per step."""
    import json

    from stride.dsl.check import parse_mission

    path = str(args.file)
    if not path.endswith(".stride"):
        raise StrideError(Diagnostic.error(
            f"--refine works on belief missions (.stride), not '{path}'",
            hint="drop --refine for SLUGS specifications"))
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as err:
        raise StrideError(Diagnostic.error(f"cannot read mission file '{path}': {err}")) from None
    lines: list[str] = []

    def say(line: str) -> None:
        if line.startswith("refinement "):
            lines.append(line)
            if not args.json:
                print(line, flush=True)
        elif progress is not None:
            progress(line)

    out = refine(parse_mission(text, path), int(args.refine),
                 backend=str(args.bdd), progress=say)
    if args.json:
        print(json.dumps({
            "realizable": out.realizable,
            "steps": [{"index": s.index, "regions": s.regions, "realizable": s.realizable,
                       "seconds": round(s.seconds, 3), "split": s.split,
                       "exploited": [list(e) for e in s.exploited]} for s in out.steps],
            "regions": {n: sorted(r) for n, r in zip(out.names, out.partition, strict=True)},
        }, sort_keys=True))
        return 0
    verdict = "REALIZABLE" if out.realizable else "UNREALIZABLE"
    print(f"{path}: {verdict} after {len(out.steps) - 1} refinement"
          f"{'s' if len(out.steps) != 2 else ''}, {len(out.partition)} belief regions")
    for n, r in zip(out.names, out.partition, strict=True):
        print(f"  {n}: " + " ".join(f"l{c}" for c in sorted(r)))
    return 0
