"""Mission language benchmark: compile time of the CDC mission and front-end speed.

Targets (issue 4): the fully observable CDC mission compiles (parse → verdict) in under 2 s;
parsing and checking a 1,000-line mission takes under 0.5 s.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from stride.compiler.abstractions import lower
from stride.compiler.pipeline import check, load
from stride.dsl.check import parse_mission

ROOT = Path(__file__).resolve().parent.parent
CDC = ROOT / "examples" / "cdc_pickup.stride"
CDC_SLUGS = ROOT / "examples" / "cdc_pickup.structuredslugs"


def long_mission(lines: int = 1000) -> str:
    """A synthetic mission of about ``lines`` lines: the CDC world, many places, an obstacle
    and an agent with many guarantee lines over places (every line is parsed and checked)."""
    head = CDC.read_text(encoding="utf-8").split("place start")[0]
    grid_rows = ["#############", "#.#....##...#", "#......##...#", "#...#.......#",
                 "#......##...#", "#...#..##...#", "#############"]
    free = [(c, r) for r in range(7) for c in range(13) if grid_rows[r][c] == "."]
    body = [head]
    n_places = (lines - 40) // 2
    for k in range(n_places):
        c, r = free[k % len(free)]
        body.append(f"place p{k} = ({c}, {r})\n")
    body.append("obstacle mover {\n  start l28\n  moves 1\n  avoids stopped robot\n"
                "  eventually leaves beyond 2 cells\n}\n")
    body.append("agent cassie : biped {\n  start l62 heading east\n"
                "  task visit l37 then l53 forever\n")
    k = 0
    while "".join(body).count("\n") < lines - 1:
        place = f"p{k % n_places}"
        body.append(f"  guarantee always (cassie.cell' = {place} -> cassie.heading' != north) "
                    f"| mover.x != {k % 13}\n")
        k += 1
    body.append("}\n")
    return "".join(body)


def _best(fn: object, repeat: int) -> tuple[float, float]:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()  # type: ignore[operator]
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times)


def main(quick: bool) -> str:
    repeat = 1 if quick else 3
    text = long_mission(1000)
    n_lines = text.count("\n")
    parse_best, parse_med = _best(lambda: parse_mission(text, "long.stride"), repeat + 2)
    lower_best, _ = _best(lambda: lower(parse_mission(text, "long.stride")), repeat)

    def compile_cdc() -> None:
        result = check(load(CDC), strategy=False)
        assert result.realizable

    cdc_best, cdc_med = _best(compile_cdc, repeat)

    def solve_slugs() -> None:
        assert check(load(CDC_SLUGS), strategy=False).realizable

    slugs_best, _ = _best(solve_slugs, repeat)
    game = load(CDC)
    ok_cdc = "met" if cdc_best < 2.0 else "NOT met"
    ok_parse = "met" if parse_best < 0.5 else "NOT met"
    return "\n".join([
        "# Mission language",
        "",
        f"Best of {repeat + 2} (front end) / {repeat} (solving) runs, one process, wall-clock "
        "seconds, on the shared 2-core machine (other jobs running).",
        "",
        "## Targets",
        f"- CDC mission parse → verdict: {cdc_best:.3f} s (median {cdc_med:.3f} s); "
        f"target < 2 s: {ok_cdc}",
        f"- parse + check of a {n_lines}-line mission: {parse_best:.3f} s "
        f"(median {parse_med:.3f} s); target < 0.5 s: {ok_parse}",
        "",
        "## Details",
        "| measurement | seconds |",
        "| --- | --- |",
        f"| parse + check, {n_lines} lines | {parse_best:.3f} |",
        f"| parse + check + lower to Game IR, {n_lines} lines | {lower_best:.3f} |",
        f"| CDC mission: parse, check, lower, encode, solve | {cdc_best:.3f} |",
        f"| hand-written CDC .structuredslugs: import, encode, solve | {slugs_best:.3f} |",
        "",
        f"CDC game: {len(game.env_vars)} inputs, {len(game.sys_vars)} outputs, "
        f"{sum(1 for _ in game.conjuncts())} conjuncts.",
        "",
    ])


if __name__ == "__main__":  # pragma: no cover
    import sys

    print(main("--quick" in sys.argv))
