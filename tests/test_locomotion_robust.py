"""Controllable regions of one walking step and the Monte Carlo evaluation (thesis §3.6.3)."""

from __future__ import annotations

import numpy as np
import pytest
from stride.runtime.locomotion.campaign import (
    MonteCarloTask,
    evaluate_task,
    run_campaign,
    sweep_tasks,
    table_3_3_tasks,
)
from stride.runtime.locomotion.montecarlo import run_monte_carlo
from stride.runtime.locomotion.pipm import state_at
from stride.runtime.locomotion.robust import (
    RobustConfig,
    disturbance_matrices,
    flow_matrices,
    synthesize_ows,
)

COARSE = RobustConfig(dx=0.01, dv=0.02, omega_step=0.1)
MEDIUM = RobustConfig(dx=0.004, dv=0.008, omega_step=0.05)


@pytest.fixture(scope="module")
def ctrl():  # type: ignore[no-untyped-def]
    return synthesize_ows(0.416, 0.45, 0.7, MEDIUM)


def test_flow_matrix_is_exact() -> None:
    m = flow_matrices(np.array([3.0]), 0.05)[0]
    x, v = state_at(0.1, 0.5, 0.0, 3.0, 0.05)
    assert m @ np.array([0.1, 0.5]) == pytest.approx([float(x), float(v)])
    n = disturbance_matrices(np.array([3.0]), 0.05)[0]
    assert (n >= 0).all() and n[0, 0] == pytest.approx(0.05, rel=0.01)


def test_regions_are_sound_under_synthesis_noise(ctrl) -> None:  # type: ignore[no-untyped-def]
    """Every controllable cell's policy keeps sampled noisy successors inside the region at a
    lower level, until the target (the fixpoint's invariant)."""
    rng = np.random.default_rng(3)
    g, cfg = ctrl.grid, ctrl.config
    for region in (ctrl.phase2, ctrl.phase1):
        ii, jj = np.nonzero(region.level > 0)
        assert ii.size > 0
        xs = g.x0 + (ii + rng.uniform(0, 1, ii.size)) * g.dx
        vs = g.v0 + (jj + rng.uniform(0, 1, jj.size)) * g.dv
        w = ctrl.omegas[region.omega_index[ii, jj]]
        c, s = np.cosh(w * cfg.tau), np.sinh(w * cfg.tau)
        rel = xs - region.foot
        wx = rng.uniform(-cfg.noise_x, cfg.noise_x, ii.size)
        wv = rng.uniform(-cfg.noise_v, cfg.noise_v, ii.size)
        xn = region.foot + c * rel + s / w * vs + s / w * wx + (c - 1) / w**2 * wv
        vn = w * s * rel + c * vs + (c - 1) * wx + s / w * wv
        i2, j2, inside = g.locate(xn, vn)
        assert inside.all()
        assert (region.level[i2, j2] >= 0).all()
        assert (region.level[i2, j2] < region.level[ii, jj]).all()


def test_apex_start_is_controllable_and_mc_succeeds(ctrl) -> None:  # type: ignore[no-untyped-def]
    i, j, ins = ctrl.grid.locate(np.zeros(3), np.array([0.5, 0.55, 0.6]))
    assert ins.all() and ctrl.phase1.controllable[i, j].all()
    calm = run_monte_carlo(ctrl, 200, seed=1, scale=0.001)
    assert calm.success_rate > 0.95
    rough = run_monte_carlo(ctrl, 200, seed=1, scale=0.2)
    assert rough.success_rate < calm.success_rate
    again = run_monte_carlo(ctrl, 200, seed=1, scale=0.001)
    assert again == calm


def test_mc_records_paths(ctrl) -> None:  # type: ignore[no-untyped-def]
    res = run_monte_carlo(ctrl, 20, seed=2, record=5)
    assert len(res.paths) == 5 and res.paths[0][0][0] == pytest.approx(res.paths[0][0][0])


def test_campaign_tasks_and_thread_executor() -> None:
    from concurrent.futures import ThreadPoolExecutor

    tasks = table_3_3_tasks(runs=50, seed=7, config=COARSE, step_lengths=(0.416,),
                            margins=((0.45, 0.7),))
    assert len(table_3_3_tasks(runs=5)) == 6
    with ThreadPoolExecutor(2) as pool:
        res = run_campaign(tasks, pool)
    assert res == [evaluate_task(t) for t in tasks]
    sw = sweep_tasks(tasks[0], "scale", [0.001, 0.3])
    assert [t.scale for t in sw] == [0.001, 0.3] and sw[0].seed != sw[1].seed
    sw2 = sweep_tasks(tasks[0], "config.tau", [0.05, 0.1])
    assert sw2[1].config.tau == 0.1
    with pytest.raises(TypeError, match="Executor"):
        run_campaign(tasks, object())


def test_bad_target_is_rejected() -> None:
    with pytest.raises(ValueError, match="0 < v_lo < v_hi"):
        synthesize_ows(0.4, 0.7, 0.45, COARSE)


@pytest.mark.slow
def test_campaign_on_dask_local_cluster() -> None:
    distributed = pytest.importorskip("dask.distributed")
    task = MonteCarloTask(0.416, 0.45, 0.7, runs=40, seed=0, config=COARSE)
    tasks = sweep_tasks(task, "scale", [0.001, 0.01])
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        res = run_campaign(tasks, client)
    assert res == [evaluate_task(t) for t in tasks]
