"""Shared test set-up: hypothesis profiles and paths.

Profiles: ``ci`` (derandomised, more examples) is selected when ``CI=true``, ``dev`` otherwise;
``HYPOTHESIS_PROFILE`` overrides both.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    max_examples=200,
    derandomize=True,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "dev", max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
_default = "ci" if os.environ.get("CI", "").lower() == "true" else "dev"
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", _default))

ROOT = Path(__file__).resolve().parent.parent


def shared_dir() -> Path | None:
    """The team's shared folder (thesis specs, maps), beside the checkout, if present."""
    env = os.environ.get("STRIDE_SHARED")
    for cand in ([Path(env)] if env else []) + [ROOT.parent / "shared", ROOT / ".." / "shared"]:
        if (cand / "benchmarks").is_dir():
            return cand.resolve()
    return None


@pytest.fixture(scope="session")
def thesis_specs() -> Path:
    shared = shared_dir()
    if shared is None:
        pytest.skip("the shared folder with the thesis specifications is not beside this checkout")
    return shared / "benchmarks" / "thesis-specs"
