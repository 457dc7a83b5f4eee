"""The thesis' own SLUGS specifications: stride's import + solve time against SLUGS' CPU seconds.

Run: ``.venv/bin/python -m benchmarks.thesis_specs [--quick] [--timeout S]``; writes
``benchmarks/reports/thesis_specs.md``.

Every ``.structuredslugs`` / ``.slugsin`` file under ``thesis-specs/{navigation,action,toy}`` of
the shared folder (``$STRIDE_SHARED``, else ``../shared`` beside the repository root) is imported
with :func:`stride.compiler.pipeline.load` and checked for realizability (SLUGS' default
∀-∃ initial semantics, no strategy) on both BDD back ends.  SLUGS' verdicts and CPU seconds are
read from the table in ``benchmarks/README.md`` of the shared folder (measured there with SLUGS
on a machine of the same kind, CUDD 3.0, dynamic reordering on); they are not re-measured here.

Measurement: every run in a fresh subprocess; seconds = import (parse + lowering) + encode +
solve, median of 3 when a run takes under 10 s (else 1); peak RSS = ``ru_maxrss`` of that process.
Speed-up = SLUGS CPU seconds / stride seconds.  A run that exceeds the timeout is reported as such
(with the speed-up bound it implies).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from benchmarks.child import run_child

ROOT = Path(__file__).resolve().parent.parent
REPORT = ROOT / "benchmarks" / "reports" / "thesis_specs.md"
BACKENDS = ("oxidd", "cudd")
SUBDIRS = {"navigation": (".structuredslugs", ".slugsin"), "action": (".structuredslugs",),
           "toy": (".slugsin",)}
TIMEOUT_S = 90.0  # per run; `make bench` has to finish in about 15 minutes on two shared cores
QUICK_TIMEOUT_S = 30.0
BUDGET_S = 480.0  # the whole benchmark; later runs get what is left
QUICK_BUDGET_S = 150.0
REPEAT_BELOW_S = 10.0


def shared_dir() -> Path | None:
    env = os.environ.get("STRIDE_SHARED")
    for cand in ([Path(env)] if env else []) + [ROOT.parent / "shared"]:
        if (cand / "benchmarks" / "thesis-specs").is_dir():
            return cand
    return None


def spec_files(shared: Path) -> list[Path]:
    base = shared / "benchmarks" / "thesis-specs"
    out = []
    for sub, suffixes in SUBDIRS.items():
        out += [p for p in (base / sub).glob("*") if p.suffix in suffixes]
    return sorted(out, key=lambda p: (p.stat().st_size, p.name))  # small ones first


# --------------------------------------------------------------------------------------------
# SLUGS' figures, parsed from the shared README's table


@dataclass
class SlugsFigure:
    verdict: str  # "realizable" | "unrealizable"
    cpu_s: float
    upper_bound: bool  # the README says "< cpu_s"
    text: str  # the cell as written


def slugs_figures(readme: Path) -> dict[str, SlugsFigure]:
    """``relative path -> SlugsFigure`` from the table rows ``| file | what | verdict | cpu |``.

    A file cell may name several files (``a, b``) or add a sibling (``x.structuredslugs (+
    .slugsin)``); the CPU cell's first number is the realizability time.
    """
    figures: dict[str, SlugsFigure] = {}
    for line in readme.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 4 or cells[2] not in ("realizable", "unrealizable"):
            continue
        m = re.search(r"(<)?\s*([0-9][0-9,]*(?:\.[0-9]+)?)", cells[3])
        if not m:
            continue
        fig = SlugsFigure(cells[2], float(m.group(2).replace(",", "")), bool(m.group(1)),
                          cells[3])
        for name in cells[0].split(","):
            name = name.strip()
            sibling = re.match(r"(\S+?)(\.\w+)\s*\(\+\s*(\.\w+)\)", name)
            if sibling:
                stem, ext, other = sibling.groups()
                figures[stem + ext] = fig
                figures[stem + other] = fig
            else:
                figures[name.split()[0]] = fig
    return figures


# --------------------------------------------------------------------------------------------
# One measured run (child process)


def _run_once(path: str, backend: str) -> dict[str, Any]:
    from stride.compiler.pipeline import check, load

    t0 = time.perf_counter()
    c0 = _cpu()
    game = load(path)
    t_load = time.perf_counter() - t0
    result = check(game, backend=backend, strategy=False, verdict_only=True)
    total = time.perf_counter() - t0
    return {"realizable": result.realizable, "seconds": total, "load": t_load,
            "cpu": _cpu() - c0,
            "encode": result.timings["encode"], "solve": result.timings["solve"],
            "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def _cpu() -> float:
    """CPU seconds (user + system) of this process and of its finished children (the `auto`
    order's sifting search runs in one)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _child(path: Path, backend: str, timeout: float) -> dict[str, Any]:
    return run_child("benchmarks.thesis_specs", [str(path), backend], timeout)


@dataclass
class Run:
    status: str  # ok | timeout | error | skipped
    realizable: bool | None = None
    seconds: float | None = None
    load: float | None = None
    encode: float | None = None
    solve: float | None = None
    rss_mb: float | None = None
    cpu: float | None = None
    runs: int = 0
    error: str = ""
    timeout: float = TIMEOUT_S


def measure(path: Path, backend: str, *, repeats: int, timeout: float,
            deadline: float | None = None) -> Run:
    first = _child(path, backend, timeout)
    if first["status"] != "ok":
        return Run(first["status"], error=first.get("error", ""), timeout=timeout)
    runs = [first]
    if first["seconds"] < REPEAT_BELOW_S:
        for _ in range(repeats - 1):
            if deadline is not None and time.perf_counter() + 3 * first["seconds"] > deadline:
                break
            again = _child(path, backend, timeout)
            if again["status"] != "ok":
                break
            runs.append(again)
    if len({r["realizable"] for r in runs}) != 1:
        return Run("error", error="verdict changed between runs")

    def med(key: str) -> float:
        return statistics.median(r[key] for r in runs)

    return Run("ok", runs[0]["realizable"], med("seconds"), med("load"), med("encode"),
               med("solve"), max(r["rss_mb"] for r in runs), med("cpu"), len(runs),
               timeout=timeout)


# --------------------------------------------------------------------------------------------
# Report


def _verdict(r: Run) -> str:
    if r.status != "ok":
        return r.status
    return "realizable" if r.realizable else "unrealizable"


def _secs(r: Run, timeout: float) -> str:
    if r.status == "timeout":
        return f"> {r.timeout:.0f} (timeout)"
    if r.status == "skipped":
        return f"not run ({r.error})"
    if r.status != "ok" or r.seconds is None:
        return "error"
    text = f"{r.seconds:.3f}" if r.seconds < 10 else f"{r.seconds:.1f}"
    return text + ("" if r.runs >= 3 or r.seconds >= REPEAT_BELOW_S else f" ({r.runs} run)")


def _speedup(r: Run, fig: SlugsFigure | None, timeout: float) -> str:
    if fig is None:
        return "—"
    if r.status == "timeout":
        return f"< {fig.cpu_s / r.timeout:.1f}× (wall)"
    if r.status != "ok" or r.seconds is None or r.cpu is None:
        return "—"
    if fig.upper_bound:
        return f"n/a (SLUGS {fig.text})"
    return f"{fig.cpu_s / r.cpu:.1f}× / {fig.cpu_s / r.seconds:.1f}×"


def _speedup_value(r: Run, fig: SlugsFigure | None, wall: bool = False) -> float | None:
    """SLUGS CPU s / stride CPU s (``wall``: / stride wall-clock s)."""
    if fig is None or fig.upper_bound or r.status != "ok" or not r.seconds or not r.cpu:
        return None
    return fig.cpu_s / (r.seconds if wall else r.cpu)


def render(results: list[tuple[str, SlugsFigure | None, dict[str, Run]]], timeout: float,
           quick: bool, wall: float, figures_from: str) -> str:
    lines = [
        "# Thesis specifications: stride vs SLUGS",
        "",
        "Generated by `python -m benchmarks.thesis_specs" + (" --quick" if quick else "") + "` "
        f"({wall:.0f} s wall, on {os.cpu_count()} cores shared with other work).  stride "
        "seconds = import + encode + solve (verdict only: `check(..., strategy=False, "
        "verdict_only=True)`, which stops once the initial states leave the shrinking Z), each "
        "run in a fresh process, median of 3 when under 10 s (else 1); timeout "
        f"{timeout:.0f} s per run (less when the benchmark's time budget runs out).  SLUGS "
        "verdicts and CPU seconds are not measured here: they "
        f"are read from {figures_from} (SLUGS with CUDD 3.0, dynamic reordering on, on a machine "
        "of the same kind, one run each).  stride CPU s = user + system seconds of the run's "
        "process and its sifting child (the `auto` order searches a sifted order in a second "
        "process, in parallel).  Speed-up = SLUGS CPU s / stride CPU s (like for like; the "
        "targets are judged on it) and, after the slash, SLUGS CPU s / stride wall-clock s "
        "(which the load of the shared machine inflates).",
        "",
        "| file | SLUGS verdict | SLUGS CPU s | backend | stride verdict | equal | import s | "
        "encode s | solve s | total s | CPU s | speed-up CPU / wall | peak RSS MB |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, fig, runs in results:
        for backend, r in runs.items():
            equal = "—"
            if fig is not None and r.status == "ok":
                equal = "yes" if _verdict(r) == fig.verdict else "**NO**"

            def f(x: float | None) -> str:
                return "—" if x is None else f"{x:.2f}"

            lines.append(
                f"| {name} | {fig.verdict if fig else '—'} | {fig.text if fig else '—'} | "
                f"{backend} | {_verdict(r)} | {equal} | {f(r.load)} | {f(r.encode)} | "
                f"{f(r.solve)} | {_secs(r, timeout)} | {f(r.cpu)} | "
                f"{_speedup(r, fig, timeout)} | "
                f"{'—' if r.rss_mb is None else f'{r.rss_mb:.0f}'} |")
    lines += ["", "## Targets", ""]
    with_fig = [(n, fig, r) for n, fig, runs in results for r in runs.values() if fig]
    decided = [(n, fig, r) for n, fig, r in with_fig if r.status == "ok"]
    wrong = sorted({n for n, fig, r in decided if _verdict(r) != fig.verdict})
    undecided = sorted({n for n, fig, rs in results if fig
                        and not any(r.status == "ok" for r in rs.values())})
    if wrong:
        lines.append(f"- verdicts equal SLUGS': NOT met (differ on {', '.join(wrong)})")
    elif undecided:
        lines.append("- verdicts equal SLUGS': not established — equal where decided, no verdict "
                     f"within the timeout on {', '.join(undecided)}")
    else:
        lines.append("- verdicts equal SLUGS' on every thesis spec: met")
    for backend in BACKENDS:
        timed = [(n, fig, runs[backend]) for n, fig, runs in results
                 if fig and not fig.upper_bound and backend in runs]
        if not timed:
            continue
        vals = [(n, _speedup_value(r, fig), r) for n, fig, r in timed]
        below20 = [n for n, v, r in vals if v is None or v < 20]
        below100 = [n for n, v, r in vals if v is None or v < 100]
        lowest = min((v for _, v, _ in vals if v is not None), default=None)
        walls = [_speedup_value(r, fig, wall=True) for _, fig, r in timed]
        low_wall = min((v for v in walls if v is not None), default=None)
        low = (f"lowest measured {lowest:.1f}× in CPU seconds, {low_wall:.1f}× in wall-clock "
               "seconds" if lowest is not None and low_wall is not None else "no spec finished")
        lines.append(f"- {backend}: ≥ 20× faster than SLUGS: "
                     + ("met" if not below20 else f"NOT met on {', '.join(below20)}")
                     + "; ≥ 100×: " + ("met" if not below100 else
                                        f"NOT met on {', '.join(below100)}") + f" ({low})")
    peak = max((r.rss_mb for _, _, runs in results for r in runs.values() if r.rss_mb),
               default=0.0)
    lines.append(f"- peak memory under 2 GB: {'met' if peak < 2048 else 'NOT met'} (largest "
                 f"{peak:.0f} MB among finished runs)")
    errors = [(n, b, r) for n, _, runs in results for b, r in runs.items() if r.status == "error"]
    if errors:
        lines += ["", "Errors:", ""] + [f"- {n} ({b}): {r.error}" for n, b, r in errors]
    return "\n".join(lines) + "\n"


def main(quick: bool = False, timeout: float | None = None, budget: float | None = None) -> str:
    """Run the benchmark, write ``reports/thesis_specs.md`` and return its text.

    ``timeout``: seconds per run; ``budget``: seconds for the whole benchmark (a run gets at most
    what is left; none starts with less than 5 s left)."""
    t0 = time.perf_counter()
    deadline = t0 + (budget or (QUICK_BUDGET_S if quick else BUDGET_S))
    shared = shared_dir()
    if shared is None:
        text = ("# Thesis specifications: stride vs SLUGS\n\nSkipped: the shared folder was not "
                "found (set `$STRIDE_SHARED` or place it at `../shared` beside the repository).\n")
        REPORT.parent.mkdir(parents=True, exist_ok=True)
        REPORT.write_text(text)
        return text
    if timeout is None:
        timeout = QUICK_TIMEOUT_S if quick else TIMEOUT_S
    readme = shared / "benchmarks" / "README.md"
    figures = slugs_figures(readme) if readme.is_file() else {}
    base = shared / "benchmarks" / "thesis-specs"
    results = []
    for path in spec_files(shared):
        name = str(path.relative_to(base))
        runs = {}
        for backend in BACKENDS:
            left = deadline - time.perf_counter()
            if left < 5:
                runs[backend] = Run("skipped", error="time budget spent")
                continue
            r = measure(path, backend, repeats=1 if quick else 3, timeout=min(timeout, left),
                        deadline=deadline)
            print(f"  {name} {backend}: {_verdict(r)} {_secs(r, timeout)} s", file=sys.stderr,
                  flush=True)
            runs[backend] = r
        results.append((name, figures.get(name), runs))
    text = render(results, timeout, quick, time.perf_counter() - t0,
                  "the table in the shared `benchmarks/README.md`")
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    REPORT.write_text(text)
    return text


def _cli(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.thesis_specs", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="one run each, short timeout")
    ap.add_argument("--timeout", type=float, help=f"seconds per run (default {TIMEOUT_S:.0f})")
    ap.add_argument("--budget", type=float, help=f"seconds in all (default {BUDGET_S:.0f})")
    ap.add_argument("--child", nargs=2, metavar=("PATH", "BACKEND"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(_run_once(*args.child)))
        return 0
    print(main(args.quick, args.timeout, args.budget))
    return 0


if __name__ == "__main__":
    raise SystemExit(_cli())
