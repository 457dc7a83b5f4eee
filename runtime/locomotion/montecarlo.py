"""Monte Carlo evaluation of perturbed one-walking-step transitions (thesis §3.6.3, Table 3.3).

Each run starts at a random ξ_c ∈ Ξ_c near the current apex, is driven by the synthesized OWS
controller of :mod:`stride.runtime.locomotion.robust` (ω from the controllable-region policy; the
nominal ω and the nominal position guard x = x_switch outside the regions), and receives a
disturbance drawn uniformly from the applied bound every sampling period, entering the vector
field as in the synthesis (ẋ = v + w_x, v̇ = ω²(x − x_f) + w_v, w held over the period).
A run succeeds when it
crosses the next apex x = d with ẋ ∈ [v_lo, v_hi] without falling back. All runs advance together
as numpy arrays; the RNG is seeded, so results are reproducible.

The thesis states the applied bound as "[−2, 2] m" and "[−5, 5] m/s", which cannot be meant
literally for a 0.5 m step; ``scale`` reads it in another unit (default 0.01: cm and cm/s).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from stride.runtime.locomotion.pipm import switch_position
from stride.runtime.locomotion.robust import OWSController

APPLIED_X = 2.0
APPLIED_V = 5.0
"""The applied disturbance bounds as printed in §3.6.3 (read with ``scale``)."""


@dataclass(frozen=True)
class MonteCarloResult:
    """Counts of one campaign cell: ``successes`` of ``runs``; ``started_inside`` counts starts
    inside the phase-1 controllable region."""

    d: float
    v_lo: float
    v_hi: float
    runs: int
    successes: int
    started_inside: int
    paths: tuple[tuple[np.ndarray, np.ndarray], ...] = field(default=(), repr=False, compare=False)

    @property
    def success_rate(self) -> float:
        return self.successes / self.runs if self.runs else float("nan")


def run_monte_carlo(ctrl: OWSController, runs: int, seed: int, scale: float = 0.01,
                    xi_x: float = 0.01, nominal_omega: float | None = None,
                    t_max: float = 3.0, record: int = 0) -> MonteCarloResult:
    """Simulate ``runs`` perturbed OWS transitions under the controller (vectorised).

    Ξ_c = [−xi_x, xi_x] × [v_lo, v_hi]; applied disturbance per period uniform in
    ±APPLIED_X·scale (m) and ±APPLIED_V·scale (m/s). ``record`` keeps the sampled (x, ẋ)
    paths of the first ``record`` runs (for plots).
    """
    cfg, grid = ctrl.config, ctrl.grid
    rng = np.random.default_rng(seed)
    w_nom = nominal_omega if nominal_omega is not None else float(np.sqrt(cfg.g / 0.985))
    v_mid = 0.5 * (ctrl.v_lo + ctrl.v_hi)
    x_guard = float(switch_position(0.0, 0.0, v_mid, ctrl.d, ctrl.d, v_mid, w_nom))
    x = rng.uniform(-xi_x, xi_x, runs)
    v = rng.uniform(ctrl.v_lo, ctrl.v_hi, runs)
    i, j, ins = grid.locate(x, v)
    started_inside = int(np.sum(ins & ctrl.phase1.controllable[i, j]))
    phase = np.zeros(runs, dtype=np.int8)
    active = np.ones(runs, dtype=bool)
    success = np.zeros(runs, dtype=bool)
    tau = cfg.tau
    rec_x, rec_v = [x[:record].copy()], [v[:record].copy()]
    for _ in range(int(np.ceil(t_max / tau))):
        if not active.any():
            break
        i, j, ins = grid.locate(x, v)
        # phase 1 → 2: place the next foot inside T_switch (or at the nominal position guard)
        to_switch = active & (phase == 0) & ((ins & ctrl.switch_target[i, j]) | (x >= x_guard))
        phase[to_switch] = 1
        arrived = active & (phase == 1) & (x >= ctrl.d)
        success[arrived] = (v[arrived] >= ctrl.v_lo) & (v[arrived] <= ctrl.v_hi)
        active &= ~arrived
        fell = active & ((v <= 0.0) | (x < grid.x0))
        active &= ~fell
        if not active.any():
            break
        k = np.where(phase == 0, ctrl.phase1.omega_index[i, j], ctrl.phase2.omega_index[i, j])
        k = np.where(ins, k, -1)
        w = np.where(k >= 0, ctrl.omegas[np.maximum(k, 0)], w_nom)
        foot = np.where(phase == 0, 0.0, ctrl.d)
        c, s = np.cosh(w * tau), np.sinh(w * tau)
        rel = x - foot
        xn = foot + c * rel + s / w * v
        vn = w * s * rel + c * v
        wx = rng.uniform(-APPLIED_X * scale, APPLIED_X * scale, runs)
        wv = rng.uniform(-APPLIED_V * scale, APPLIED_V * scale, runs)
        xn += s / w * wx + (c - 1.0) / w**2 * wv
        vn += (c - 1.0) * wx + s / w * wv
        x = np.where(active, xn, x)
        v = np.where(active, vn, v)
        if record:
            rec_x.append(np.where(active[:record], x[:record], np.nan))
            rec_v.append(np.where(active[:record], v[:record], np.nan))
    paths: tuple[tuple[np.ndarray, np.ndarray], ...] = ()
    if record:
        px, pv = np.array(rec_x), np.array(rec_v)
        paths = tuple((px[:, r], pv[:, r]) for r in range(px.shape[1]))
    return MonteCarloResult(d=ctrl.d, v_lo=ctrl.v_lo, v_hi=ctrl.v_hi, runs=runs,
                            successes=int(success.sum()), started_inside=started_inside,
                            paths=paths)
