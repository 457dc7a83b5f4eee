"""One benchmark measurement in a child process: a fresh interpreter, so one case's BDD manager,
caches and peak memory never leak into the next, and a wall-clock timeout stops a runaway."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def run_child(module: str, args: list[str], timeout: float) -> dict[str, Any]:
    """Run ``python -m module --child *args``; its last stdout line is a JSON object.

    Returns that object with ``status: ok``, or ``{"status": "timeout"}``, or
    ``{"status": "error", "error": <the child's last line>}``."""
    cmd = [sys.executable, "-m", module, "--child", *args]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    except subprocess.TimeoutExpired:
        return {"status": "timeout"}
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["?"]
        return {"status": "error", "error": tail[0][:300]}
    try:
        return {"status": "ok", **json.loads(proc.stdout.strip().splitlines()[-1])}
    except (IndexError, ValueError, TypeError):
        return {"status": "error", "error": "the child printed no JSON result"}
