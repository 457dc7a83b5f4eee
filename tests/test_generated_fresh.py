"""generated/ holds exactly what `make generated` would write for the examples."""

from __future__ import annotations

import pytest

from stride.generate import ROOT, examples, stale


@pytest.mark.slow
def test_generated_is_fresh() -> None:
    if not list(examples()):
        pytest.skip("no examples yet")
    problems = stale(ROOT)
    assert problems == [], "run `make generated`; stale: " + ", ".join(problems)
