"""Where a run's steps leave the safety criteria (Definition 2.1.3's b_safety, Theorems
2.1.1–2.1.2): every walking step beyond b_safety or with a violation, classified by what the
step was — cardinal or diagonal heading, turning or straight, how many steps after a stand or
a turn, its step length and whether it changes the step length of the step before.  Read off
the run log (:class:`.run.RunLog`), nothing re-simulated; ``stride simulate`` prints it.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from stride.runtime.hierarchy.run import RunLog, StepRecord

CARDINALS = (0, 4, 8, 12)


@dataclass
class Breakdown:
    """Counts of the flagged steps (``over``: beyond b_safety, ``failed``: a violation) by
    category; ``walking`` counts all walking steps per category, for the rates."""

    b_safety: float
    walking: Counter[str] = field(default_factory=Counter)
    over: Counter[str] = field(default_factory=Counter)
    failed: Counter[str] = field(default_factory=Counter)

    def rows(self) -> list[tuple[str, int, int, int]]:
        keys = sorted(set(self.walking) | set(self.over) | set(self.failed))
        return [(k, self.walking[k], self.over[k], self.failed[k]) for k in keys]

    def table(self) -> str:
        lines = [f"{'category':<28} {'walking':>7} {'> b_safety':>10} {'violations':>10}"]
        lines += [f"{k:<28} {w:>7} {o:>10} {f:>10}" for k, w, o, f in self.rows()]
        return "\n".join(lines)


def categories(records: list[StepRecord], i: int) -> list[str]:
    """The categories of walking step ``i`` of ``records``."""
    r = records[i]
    h = r.fine[2]
    out = ["all", "heading cardinal" if h in CARDINALS else "heading diagonal",
           "turning" if r.action.get("turn") not in (None, "none") else "straight",
           f"step {r.action.get('step')}"]
    since_stand = since_turn = None
    for k in range(i - 1, -1, -1):
        p = records[k]
        if since_stand is None and p.kind == "stand":
            since_stand = i - k
        if since_turn is None and p.kind == "walk" and p.action.get("turn") not in (None,
                                                                                     "none"):
            since_turn = i - k
        if since_stand is not None and since_turn is not None:
            break
    out.append("after a stand: " + _bucket(since_stand))
    out.append("after a turn: " + _bucket(since_turn))
    prev = records[i - 1] if i else None
    if prev is not None and prev.kind == "walk":
        out.append("step length changed" if prev.action.get("step") != r.action.get("step")
                   else "step length kept")
    return out


def _bucket(n: int | None) -> str:
    if n is None:
        return "never"
    return f"{n} step" if n == 1 else (f"{n} steps" if n <= 3 else "4+ steps")


def breakdown(log: RunLog, b_safety: float) -> Breakdown:
    out = Breakdown(b_safety)
    for i, r in enumerate(log.records):
        if r.kind != "walk":
            continue
        cats = categories(log.records, i)
        out.walking.update(cats)
        if r.reach > b_safety + 1e-9:
            out.over.update(cats)
        if r.violations:
            out.failed.update(cats)
    return out


def merged(parts: list[Breakdown]) -> Breakdown:
    out = Breakdown(parts[0].b_safety if parts else 0.0)
    for b in parts:
        out.walking.update(b.walking)
        out.over.update(b.over)
        out.failed.update(b.failed)
    return out
