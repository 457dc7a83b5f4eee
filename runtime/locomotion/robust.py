"""Robust one-walking-step (OWS) control: controllable regions by reachability on a grid.

Thesis §3.6.3 (after [41], computed there with ROCS). One walking step is two stance phases in
the sagittal phase space (x, ẋ), global x with the current foot at 0 and the next at d. The
control input is ω (the CoM height, ω² = g/h) held for a sampling period τ; the exact flow of
ẍ = ω²(x − x_foot) over τ is the linear map

    [x − x_f]'   [cosh ωτ      sinh ωτ / ω] [x − x_f]     [sinh ωτ / ω   (cosh ωτ − 1)/ω²]
    [   ẋ   ]  = [ω sinh ωτ    cosh ωτ    ] [   ẋ   ]  +  [cosh ωτ − 1   sinh ωτ / ω     ] w

for a disturbance w ∈ [−ε_x, ε_x] × [−ε_v, ε_v] added to the vector field (ẋ = v + w_x,
v̇ = ω²(x − x_f) + w_v) and held over the period, as ROCS models bounded disturbances.

With the phase space gridded into cells, the controllable region of a target T is the least
fixpoint C = μX. T ∪ Pre(X), where a cell is in Pre(X) if for some ω the bounding box of its
image (plus the synthesis noise w) lies inside X. Phase 2 (foot at d) must reach the next apex
target T_OWS = (d, [v_lo, v_hi]) (x ≥ d with ẋ ∈ [v_lo, v_hi]); phase 1 (foot at 0) must reach
the switching target T_switch = C₂ ∩ {0 ≤ x < d}, where the controller places the next foot.
Everything is vectorised: image boxes are tested against a summed-area table of X.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from stride.runtime.locomotion.pipm import G


@dataclass(frozen=True)
class RobustConfig:
    """Grid, input and noise of the synthesis. The defaults are the thesis' ROCS settings:
    granularity (0.002 m, 0.004 m/s), ω ∈ [2.8, 3.5] rad/s in 0.02 steps, synthesis noise
    ±0.01 m and ±0.02 m/s; the sampling period τ and the domain are not given there."""

    dx: float = 0.002
    dv: float = 0.004
    omega_min: float = 2.8
    omega_max: float = 3.5
    omega_step: float = 0.02
    noise_x: float = 0.01
    noise_v: float = 0.02
    tau: float = 0.05
    x_back: float = 0.06
    v_floor: float = 0.05
    v_ceil: float = 1.5
    max_iterations: int = 200
    g: float = G

    def omegas(self) -> np.ndarray:
        n = int(round((self.omega_max - self.omega_min) / self.omega_step)) + 1
        return self.omega_min + self.omega_step * np.arange(n)


@dataclass(frozen=True)
class Grid:
    """Cell (i, j) covers [x0 + i·dx, x0 + (i+1)·dx] × [v0 + j·dv, v0 + (j+1)·dv]."""

    x0: float
    v0: float
    dx: float
    dv: float
    nx: int
    nv: int

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        xs = self.x0 + (np.arange(self.nx) + 0.5) * self.dx
        vs = self.v0 + (np.arange(self.nv) + 0.5) * self.dv
        return np.meshgrid(xs, vs, indexing="ij")

    def locate(self, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cell indices of states and a mask of states inside the grid."""
        i = np.floor((np.asarray(x) - self.x0) / self.dx).astype(np.int64)
        j = np.floor((np.asarray(v) - self.v0) / self.dv).astype(np.int64)
        inside = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.nv)
        return np.clip(i, 0, self.nx - 1), np.clip(j, 0, self.nv - 1), inside


@dataclass(frozen=True)
class PhaseRegion:
    """The controllable region of one stance phase and its controller.

    ``level[i, j]`` is the number of periods after which the cell is guaranteed to reach the
    target (0 inside the target, −1 if not controllable); ``omega_index[i, j]`` the input to apply
    (−1 inside the target or outside the region).
    """

    foot: float
    level: np.ndarray = field(repr=False)
    omega_index: np.ndarray = field(repr=False)

    @property
    def controllable(self) -> np.ndarray:
        return self.level >= 0


@dataclass(frozen=True)
class OWSController:
    """Controllable regions of one walking step T_OWS = (d, [v_lo, v_hi]) and their inputs."""

    d: float
    v_lo: float
    v_hi: float
    config: RobustConfig
    grid: Grid
    omegas: np.ndarray = field(repr=False)
    phase1: PhaseRegion
    phase2: PhaseRegion
    switch_target: np.ndarray = field(repr=False)


def flow_matrices(omegas: np.ndarray, tau: float) -> np.ndarray:
    """Exact one-period flow of ẍ = ω²(x − x_foot) for each ω: shape (n_ω, 2, 2)."""
    c, s = np.cosh(omegas * tau), np.sinh(omegas * tau)
    return np.stack([np.stack([c, s / omegas], -1), np.stack([omegas * s, c], -1)], -2)


def disturbance_matrices(omegas: np.ndarray, tau: float) -> np.ndarray:
    """N(ω) = ∫₀^τ e^{A(τ−s)} ds, the response to a disturbance held over one period: (n_ω, 2, 2).

    All entries are non-negative, so |Δ| ≤ N·ε bounds the deviation componentwise.
    """
    c, s = np.cosh(omegas * tau), np.sinh(omegas * tau)
    return np.stack([np.stack([s / omegas, (c - 1.0) / omegas**2], -1),
                     np.stack([c - 1.0, s / omegas], -1)], -2)


def _image_boxes(grid: Grid, foot: float, mats: np.ndarray, omegas: np.ndarray,
                 cfg: RobustConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Cell-index ranges [i_lo, i_hi] × [j_lo, j_hi] covering each cell's inflated image.

    Shapes (n_ω, nx, nv); indices outside the grid mark images leaving the domain.
    """
    xc, vc = grid.centres()
    rel = xc - foot
    hx, hv = 0.5 * grid.dx, 0.5 * grid.dv
    m = mats[:, :, :, None, None]
    cx = m[:, 0, 0] * rel + m[:, 0, 1] * vc + foot
    cv = m[:, 1, 0] * rel + m[:, 1, 1] * vc
    nm = disturbance_matrices(omegas, cfg.tau)[:, :, :, None, None]
    rx = (np.abs(m[:, 0, 0]) * hx + np.abs(m[:, 0, 1]) * hv
          + nm[:, 0, 0] * cfg.noise_x + nm[:, 0, 1] * cfg.noise_v)
    rv = (np.abs(m[:, 1, 0]) * hx + np.abs(m[:, 1, 1]) * hv
          + nm[:, 1, 0] * cfg.noise_x + nm[:, 1, 1] * cfg.noise_v)
    eps = 1e-9
    i_lo = np.floor((cx - rx - grid.x0) / grid.dx + eps).astype(np.int32)
    i_hi = np.ceil((cx + rx - grid.x0) / grid.dx - eps).astype(np.int32) - 1
    j_lo = np.floor((cv - rv - grid.v0) / grid.dv + eps).astype(np.int32)
    j_hi = np.ceil((cv + rv - grid.v0) / grid.dv - eps).astype(np.int32) - 1
    return i_lo, i_hi, j_lo, j_hi


def _reach(grid: Grid, foot: float, target: np.ndarray, mats: np.ndarray, omegas: np.ndarray,
           cfg: RobustConfig, nominal_omega: float) -> PhaseRegion:
    """C = μX. T ∪ Pre(X) with the summed-area-table containment test (module docstring)."""
    i_lo, i_hi, j_lo, j_hi = _image_boxes(grid, foot, mats, omegas, cfg)
    inside = (i_lo >= 0) & (j_lo >= 0) & (i_hi < grid.nx) & (j_hi < grid.nv)
    i_lo, j_lo = np.clip(i_lo, 0, grid.nx - 1), np.clip(j_lo, 0, grid.nv - 1)
    i_hi, j_hi = np.clip(i_hi, 0, grid.nx - 1), np.clip(j_hi, 0, grid.nv - 1)
    area = (i_hi - i_lo + 1).astype(np.int64) * (j_hi - j_lo + 1)
    # prefer inputs close to the nominal ω (ties resolved deterministically by that order)
    order = np.argsort(np.abs(omegas - nominal_omega), kind="stable")
    level = np.where(target, 0, -1).astype(np.int32)
    omega_index = np.full(target.shape, -1, dtype=np.int32)
    x_set = target.copy()
    for k in range(1, cfg.max_iterations + 1):
        sat = np.zeros((grid.nx + 1, grid.nv + 1), dtype=np.int64)
        sat[1:, 1:] = x_set.astype(np.int64).cumsum(0).cumsum(1)
        count = (sat[i_hi + 1, j_hi + 1] - sat[i_lo, j_hi + 1] - sat[i_hi + 1, j_lo]
                 + sat[i_lo, j_lo])
        ok = inside & (count == area)
        new = ok.any(axis=0) & ~x_set
        if not new.any():
            break
        first = np.argmax(ok[order], axis=0)
        omega_index[new] = order[first][new]
        level[new] = k
        x_set |= new
    return PhaseRegion(foot=foot, level=level, omega_index=omega_index)


def synthesize_ows(d: float, v_lo: float, v_hi: float, config: RobustConfig | None = None,
                   nominal_omega: float | None = None) -> OWSController:
    """Controllable regions and controller for one walking step T_OWS = (d, [v_lo, v_hi])."""
    cfg = config or RobustConfig()
    if not (d > 0.0 and 0.0 < v_lo < v_hi):
        raise ValueError(f"T_OWS needs d > 0 and 0 < v_lo < v_hi; got d = {d} m, "
                         f"[{v_lo}, {v_hi}] m/s")
    omegas = cfg.omegas()
    w_nom = nominal_omega if nominal_omega is not None else float(np.sqrt(cfg.g / 0.985))
    band = v_hi * cfg.tau + 2.0 * cfg.noise_x + 2.0 * cfg.dx
    x0 = -cfg.x_back
    nx = int(np.ceil((d + band - x0) / cfg.dx))
    nv = int(np.ceil((cfg.v_ceil - cfg.v_floor) / cfg.dv))
    grid = Grid(x0, cfg.v_floor, cfg.dx, cfg.dv, nx, nv)
    xl = x0 + np.arange(nx) * cfg.dx
    vl = cfg.v_floor + np.arange(nv) * cfg.dv
    t_apex = ((xl >= d - 1e-12)[:, None] & (vl >= v_lo - 1e-12)[None, :]
              & (vl + cfg.dv <= v_hi + 1e-12)[None, :])
    mats = flow_matrices(omegas, cfg.tau)
    phase2 = _reach(grid, d, t_apex, mats, omegas, cfg, w_nom)
    window = ((xl >= 0.0) & (xl + cfg.dx <= d))[:, None]
    t_switch = phase2.controllable & window
    phase1 = _reach(grid, 0.0, t_switch, mats, omegas, cfg, w_nom)
    return OWSController(d=d, v_lo=v_lo, v_hi=v_hi, config=cfg, grid=grid, omegas=omegas,
                         phase1=phase1, phase2=phase2, switch_target=t_switch)
