"""runtime/hierarchy/analysis.py: the steps of a run log beyond b_safety or with a violation,
classified by heading, turning, steps since a stand / a turn and step-length changes."""

from __future__ import annotations

from stride.runtime.hierarchy.analysis import breakdown, categories, merged
from stride.runtime.hierarchy.run import RunLog, StepRecord


def rec(i: int, kind: str, step: str, turn: str, h: int, reach: float = 0.1,
        violations: list[str] | None = None) -> StepRecord:
    return StepRecord(i, float(i), kind, {"step": step, "turn": turn}, (0, 0),
                      (0, 0, h, "left"), "nominal", "none", "east", violations or [], reach)


def log() -> RunLog:
    lg = RunLog(seed=0)
    lg.records = [rec(0, "stand", "stand", "none", 4, 0.0),
                  rec(1, "walk", "s1", "none", 4),
                  rec(2, "walk", "m2", "none", 4, 0.6),
                  rec(3, "walk", "m2", "left", 3, 0.1, ["Theorem 2.1.2: …"]),
                  rec(4, "walk", "s1", "left", 2, 0.7),
                  rec(5, "walk", "s1", "none", 0)]
    return lg


def test_categories_of_one_step() -> None:
    r = log().records
    assert categories(r, 2) == ["all", "heading cardinal", "straight", "step m2",
                                "after a stand: 2 steps", "after a turn: never",
                                "step length changed"]
    assert categories(r, 4) == ["all", "heading diagonal", "turning", "step s1",
                                "after a stand: 4+ steps", "after a turn: 1 step",
                                "step length changed"]
    assert "step length kept" in categories(r, 5)
    assert "after a stand: 1 step" in categories(r, 1)


def test_breakdown_counts_steps_beyond_b_safety_and_violations() -> None:
    b = breakdown(log(), 0.52)
    assert b.walking["all"] == 5 and b.over["all"] == 2 and b.failed["all"] == 1
    assert b.over["heading cardinal"] == 1 and b.over["heading diagonal"] == 1
    assert b.failed["turning"] == 1 and b.failed["straight"] == 0
    both = merged([b, breakdown(log(), 0.52)])
    assert both.over["all"] == 4 and both.walking["step s1"] == 6
    assert "heading diagonal" in both.table() and both.table().count("\n") == len(both.rows())
