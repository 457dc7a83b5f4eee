"""Monte Carlo campaigns and parameter sweeps on any executor (thesis Table 3.3).

A campaign is a list of :class:`MonteCarloTask` (one T_OWS = (d, [v_lo, v_hi]) each, with its
synthesis configuration, disturbance scale, run count and seed). :func:`run_campaign` maps
:func:`evaluate_task` over them with any :class:`concurrent.futures.Executor` — a process pool by
default — or a ``dask.distributed.Client`` (through ``client.get_executor()``) to spread the work
across machines. Results come back in task order and are independent of the executor: every task
carries its own seed, spawned deterministically from the campaign seed.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from stride.runtime.locomotion.montecarlo import MonteCarloResult, run_monte_carlo
from stride.runtime.locomotion.robust import RobustConfig, synthesize_ows

TABLE_3_3_STEP_LENGTHS = (0.312, 0.416, 0.52)
TABLE_3_3_MARGINS = ((0.2, 0.45), (0.45, 0.7))


@dataclass(frozen=True)
class MonteCarloTask:
    """One campaign cell: synthesize the OWS controller for (d, [v_lo, v_hi]), then run."""

    d: float
    v_lo: float
    v_hi: float
    runs: int
    seed: int
    scale: float = 0.01
    config: RobustConfig = RobustConfig()


def evaluate_task(task: MonteCarloTask) -> MonteCarloResult:
    """Synthesize the controllable regions of the task's step and run its Monte Carlo."""
    ctrl = synthesize_ows(task.d, task.v_lo, task.v_hi, task.config)
    return run_monte_carlo(ctrl, task.runs, task.seed, scale=task.scale)


def _seeds(seed: int, n: int) -> list[int]:
    return [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(seed).spawn(n)]


def table_3_3_tasks(runs: int = 1000, seed: int = 0, config: RobustConfig | None = None,
                    scale: float = 0.01,
                    step_lengths: Sequence[float] = TABLE_3_3_STEP_LENGTHS,
                    margins: Sequence[tuple[float, float]] = TABLE_3_3_MARGINS,
                    ) -> list[MonteCarloTask]:
    """The cells of Table 3.3: every v_apex,n margin × step length, ``runs`` runs each."""
    cfg = config or RobustConfig()
    cells = [(d, lo, hi) for lo, hi in margins for d in step_lengths]
    return [MonteCarloTask(d, lo, hi, runs, s, scale, cfg)
            for (d, lo, hi), s in zip(cells, _seeds(seed, len(cells)), strict=True)]


def sweep_tasks(base: MonteCarloTask, field: str, values: Sequence[Any],
                seed: int = 0) -> list[MonteCarloTask]:
    """A parameter sweep: ``base`` with ``field`` (a MonteCarloTask field, or ``config.<name>``)
    set to each value, each with its own spawned seed."""
    out = []
    for v, s in zip(values, _seeds(seed, len(values)), strict=True):
        if field.startswith("config."):
            task = replace(base, config=replace(base.config, **{field[7:]: v}), seed=s)
        else:
            task = replace(base, **{field: v, "seed": s})
        out.append(task)
    return out


def run_campaign(tasks: Sequence[MonteCarloTask], executor: Any = None,
                 max_workers: int = 2) -> list[MonteCarloResult]:
    """Evaluate ``tasks`` on ``executor`` (an Executor or a dask Client); results in task order.

    Without an executor a :class:`ProcessPoolExecutor` with ``max_workers`` is created and shut
    down here; a given executor is left running.
    """
    if executor is None:
        with ProcessPoolExecutor(max_workers=max_workers) as pool:
            return list(pool.map(evaluate_task, tasks))
    if hasattr(executor, "get_executor") and not isinstance(executor, Executor):
        executor = executor.get_executor()
    if not isinstance(executor, Executor):
        raise TypeError("run_campaign needs a concurrent.futures.Executor or a "
                        f"dask.distributed.Client; got {type(executor).__name__}")
    futures = [executor.submit(evaluate_task, t) for t in tasks]
    return [f.result() for f in futures]
