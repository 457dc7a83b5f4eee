"""Run the benchmarks: ``python -m benchmarks.run [--quick] [--only NAME]`` (``make bench``).

Each benchmark is a module ``benchmarks/<name>.py`` exposing ``main(quick: bool) -> str`` that
returns a markdown report; this runner writes it to ``benchmarks/reports/<name>.md`` and prints a
short summary (each report's "Targets" section, or its first lines) to stdout.  The modules are
listed in :data:`BENCHMARKS`; one that is missing, or lacks that signature, is reported as
skipped and the others still run.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import subprocess
import sys
import time
import traceback
from pathlib import Path

REPORTS = Path(__file__).resolve().parent / "reports"
BENCHMARKS = ("gridworld", "thesis_specs", "bdd_backends", "mission_language", "controllers",
              "locomotion", "robots", "coordination", "belief", "action_planner",
              "hierarchy_cold")
"""Benchmark modules, run in this order (the GR(1) engine's first)."""


def summary_of(report: str, max_lines: int = 14) -> str:
    """The report's "## Targets" section if it has one, else its first lines."""
    lines = report.splitlines()
    for i, line in enumerate(lines):
        if line.strip().lower().startswith("## targets"):
            body = []
            for rest in lines[i + 1:]:
                if rest.startswith("## "):
                    break
                body.append(rest)
            return "\n".join(b for b in body if b.strip())
    return "\n".join(lines[:max_lines])


def run_one(name: str, quick: bool) -> tuple[str, str]:
    """``(status, summary)`` of benchmark ``name``; status is ok, skipped or failed."""
    try:
        module = importlib.import_module(f"benchmarks.{name}")
    except ModuleNotFoundError as err:
        if err.name in (f"benchmarks.{name}", "benchmarks"):
            return "skipped", "module not present"
        return "failed", f"import failed: {err}"
    except Exception as err:  # noqa: BLE001 - a broken module must not stop the others
        return "failed", f"import failed: {type(err).__name__}: {err}"
    main = getattr(module, "main", None)
    if main is None:
        return "skipped", "has no main()"
    if "quick" not in inspect.signature(main).parameters:
        # a module with its own command line writes reports/<name>.md itself
        proc = subprocess.run([sys.executable, "-m", f"benchmarks.{name}"],
                              capture_output=True, text=True)
        report_file = REPORTS / f"{name}.md"
        if proc.returncode != 0 or not report_file.exists():
            return "failed", (proc.stderr or proc.stdout)[-2000:].rstrip()
        return "ok", summary_of(report_file.read_text())
    try:
        report = main(quick=quick)
    except Exception:  # noqa: BLE001
        return "failed", traceback.format_exc(limit=4).rstrip()
    if not isinstance(report, str):
        return "failed", f"main() returned {type(report).__name__}, not a markdown str"
    REPORTS.mkdir(parents=True, exist_ok=True)
    (REPORTS / f"{name}.md").write_text(report if report.endswith("\n") else report + "\n")
    return "ok", summary_of(report)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="smaller sizes, fewer repeats")
    ap.add_argument("--only", action="append", metavar="NAME", choices=BENCHMARKS,
                    help="run only this benchmark (repeatable)")
    args = ap.parse_args(argv)
    names = args.only or list(BENCHMARKS)
    failed = False
    t_all = time.perf_counter()
    for name in names:
        print(f"== {name}", flush=True)
        t0 = time.perf_counter()
        status, text = run_one(name, args.quick)
        took = time.perf_counter() - t0
        if status == "ok":
            print(f"{text}\n(report: benchmarks/reports/{name}.md, {took:.0f} s)", flush=True)
        else:
            print(f"{status}: {text}", flush=True)
            failed = failed or status == "failed"
    print(f"== all done in {time.perf_counter() - t_all:.0f} s", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
