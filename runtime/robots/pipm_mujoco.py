"""The prismatic inverted pendulum (PIPM) simulated in MuJoCo, to check the planner's model.

A point mass ``m`` (slide joints x, y, z) stands on a telescopic leg from the stance foot: a
spatial tendon from a foot site (a mocap body on the ground) to the mass, carrying a linear
spring of *negative* stiffness ``-m omega^2`` and zero rest length. Its force is
``F = m omega^2 (p - p_foot)``: vertically ``m omega^2 h = m g`` holds the mass at the apex
height ``h = g / omega^2``, horizontally it gives the PIPM of the thesis (section 2.1):

    x'' = omega^2 (x - x_f),   y'' = omega^2 (y - y_f)
    x(t) = x_f + (x_0 - x_f) cosh(omega t) + (v_0 / omega) sinh(omega t)

Contact switching moves the foot to the next placement when the CoM crosses the switching
plane (normal to the walking ``heading``, through a switching point: by default the midpoint
of the two feet); an apex is the crossing of the plane through the stance foot. Crossings are
located inside a time step by cubic Hermite interpolation, and the step is re-taken up to the
crossing, so events are exact to the integrator's order (RK4) rather than to one time step.
Velocity perturbations (pushes) can be applied at given times.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from stride.runtime.robots.transforms import Matrix

GRAVITY = 9.81


@dataclass(frozen=True)
class ApexState:
    """The CoM as it passes over stance foot ``step`` (``x, y`` position, ``vx, vy``)."""

    step: int
    time: float
    x: float
    y: float
    vx: float
    vy: float
    foot: tuple[float, float]


@dataclass(frozen=True)
class Switch:
    """A foot switch from step ``step`` to ``step + 1`` and the CoM state at that moment."""

    step: int
    time: float
    x: float
    y: float
    vx: float
    vy: float


@dataclass(frozen=True)
class PipmRun:
    apexes: tuple[ApexState, ...]
    switches: tuple[Switch, ...]
    times: Matrix
    positions: Matrix  # (n, 3): x, y, z
    velocities: Matrix  # (n, 3)
    omega: float


def pipm_spec(omega: float, mass: float = 33.0, timestep: float = 1e-3) -> mujoco.MjSpec:
    """The MuJoCo spec of the point mass on its telescopic leg (see the module docstring)."""
    if omega <= 0 or mass <= 0 or timestep <= 0:
        raise ValueError(
            f"PIPM needs omega, mass and timestep > 0; got omega={omega}, "
            f"mass={mass}, timestep={timestep}"
        )
    spec = mujoco.MjSpec()
    spec.modelname = "pipm"
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.gravity = [0.0, 0.0, -GRAVITY]
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    foot = spec.worldbody.add_body(name="foot", mocap=True)
    foot.add_site(name="foot", size=[0.02, 0, 0])
    foot.add_geom(
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[0.03, 0, 0],
        contype=0,
        conaffinity=0,
        rgba=[0.2, 0.2, 0.8, 1],
    )
    com = spec.worldbody.add_body(name="com")  # joint values are world coordinates
    for axis, name in (([1, 0, 0], "x"), ([0, 1, 0], "y"), ([0, 0, 1], "z")):
        com.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
    com.add_geom(
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[0.08, 0, 0],
        mass=mass,
        contype=0,
        conaffinity=0,
        rgba=[0.8, 0.3, 0.2, 1],
    )
    com.add_site(name="com", size=[0.02, 0, 0])
    leg = spec.add_tendon(name="leg")
    leg.wrap_site("foot")
    leg.wrap_site("com")
    leg.stiffness = [-mass * omega**2, 0.0, 0.0]
    leg.springlength = [0.0, 0.0]
    leg.rgba = [0.3, 0.3, 0.3, 1]
    leg.width = 0.01
    return spec


def _hermite_root(s0: float, d0: float, s1: float, d1: float, dt: float) -> float:
    """The time in ``[0, dt]`` where the cubic Hermite interpolant of ``s`` (values ``s0, s1``,
    slopes ``d0, d1``) crosses zero, assuming ``s0 < 0 <= s1`` (bisection)."""
    lo, hi = 0.0, dt
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        u = mid / dt
        h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
        h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
        value = h00 * s0 + h10 * dt * d0 + h01 * s1 + h11 * dt * d1
        if value < 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def simulate_pipm(
    feet: Sequence[tuple[float, float]],
    apex0: tuple[float, float, float, float],
    *,
    omega: float | None = None,
    h_apex: float | None = None,
    switch_points: Sequence[tuple[float, float]] | None = None,
    heading: tuple[float, float] | None = None,
    perturbations: Sequence[tuple[float, float, float]] = (),
    mass: float = 33.0,
    timestep: float = 1e-3,
    max_time: float = 60.0,
) -> PipmRun:
    """Walk over ``feet`` from the apex state ``apex0 = (x, y, vx, vy)`` above ``feet[0]``.

    Give ``omega`` (rad/s) or ``h_apex`` (m, ``omega = sqrt(g / h_apex)``). The CoM switches
    from foot ``k`` to ``k + 1`` when it crosses ``switch_points[k]`` along ``heading`` (default:
    the feet midpoints and the direction of the initial velocity). ``perturbations`` are
    ``(time, dvx, dvy)`` velocity kicks. Returns the apex state over every foot (the first is
    ``apex0``), the switches and the recorded trajectory; stops after the last apex."""
    if (omega is None) == (h_apex is None):
        raise ValueError("give exactly one of omega and h_apex")
    w = float(omega) if omega is not None else float(np.sqrt(GRAVITY / float(h_apex)))  # type: ignore[arg-type]
    foot_xy = np.asarray(feet, dtype=float)
    if foot_xy.ndim != 2 or foot_xy.shape[1] != 2 or len(foot_xy) < 1:
        raise ValueError(f"feet must be a sequence of (x, y) pairs, got shape {foot_xy.shape}")
    if switch_points is None:
        switch_xy = 0.5 * (foot_xy[:-1] + foot_xy[1:])
    else:
        switch_xy = np.asarray(switch_points, dtype=float).reshape(-1, 2)
        if len(switch_xy) != len(foot_xy) - 1:
            raise ValueError(
                f"{len(foot_xy)} feet need {len(foot_xy) - 1} switch points, got {len(switch_xy)}"
            )
    direction = np.asarray(heading if heading is not None else apex0[2:], dtype=float)
    if np.linalg.norm(direction) < 1e-12:
        raise ValueError("heading is undefined: give heading or a non-zero initial velocity")
    direction = direction / np.linalg.norm(direction)

    model = pipm_spec(w, mass, timestep).compile()
    data = mujoco.MjData(model)
    h = GRAVITY / w**2
    data.qpos[:] = (apex0[0], apex0[1], h)
    data.qvel[:] = (apex0[2], apex0[3], 0.0)
    data.mocap_pos[0] = (*foot_xy[0], 0.0)
    mujoco.mj_forward(model, data)
    kicks = sorted(perturbations)

    step = 0
    apexes = [ApexState(0, 0.0, apex0[0], apex0[1], apex0[2], apex0[3], tuple(foot_xy[0]))]
    switches: list[Switch] = []
    times, positions, velocities = [0.0], [data.qpos.copy()], [data.qvel.copy()]
    state_size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_PHYSICS)
    saved = np.empty(state_size)

    def event_value(p: Matrix, v: Matrix) -> tuple[float, float, str]:
        """Signed distance to the next event plane and its rate, with the event's kind."""
        if step + 1 < len(foot_xy):
            target, kind = switch_xy[step], "switch"
        else:
            target, kind = foot_xy[step], "apex"
        if apexes[-1].step != step:
            target, kind = foot_xy[step], "apex"
        return float((p[:2] - target) @ direction), float(v[:2] @ direction), kind

    while data.time < max_time:
        if kicks and data.time >= kicks[0][0] - 1e-12:
            _, dvx, dvy = kicks.pop(0)
            data.qvel[0] += dvx
            data.qvel[1] += dvy
            mujoco.mj_forward(model, data)
        dt = timestep
        if kicks:
            dt = min(dt, max(kicks[0][0] - data.time, 1e-12))
        s0, d0, kind = event_value(data.qpos, data.qvel)
        mujoco.mj_getState(model, data, saved, mujoco.mjtState.mjSTATE_PHYSICS)
        t_start = data.time
        model.opt.timestep = dt
        mujoco.mj_step(model, data)
        s1, d1, _ = event_value(data.qpos, data.qvel)
        if (
            not np.all(np.isfinite(data.qpos))
            or data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
        ):
            raise RuntimeError(
                f"the PIPM simulation diverged at t = {t_start:.3f} s over foot {step}"
            )
        if d1 <= 0 and s1 < 0:
            raise RuntimeError(
                f"the CoM turned back at t = {data.time:.3f} s over foot {step} before reaching "
                f"its next {kind} point: its orbital energy is too low to pass it"
            )
        if s0 < 0 <= s1:
            tau = _hermite_root(s0, d0, s1, d1, dt)
            mujoco.mj_setState(model, data, saved, mujoco.mjtState.mjSTATE_PHYSICS)
            data.time = t_start
            if tau > 0:
                model.opt.timestep = tau
                mujoco.mj_step(model, data)
            x, y = float(data.qpos[0]), float(data.qpos[1])
            vx, vy = float(data.qvel[0]), float(data.qvel[1])
            if kind == "apex":
                apexes.append(ApexState(step, float(data.time), x, y, vx, vy, tuple(foot_xy[step])))
                if step + 1 >= len(foot_xy):
                    times.append(float(data.time))
                    positions.append(data.qpos.copy())
                    velocities.append(data.qvel.copy())
                    break
            else:
                switches.append(Switch(step, float(data.time), x, y, vx, vy))
                step += 1
                data.mocap_pos[0] = (*foot_xy[step], 0.0)
                mujoco.mj_forward(model, data)
        times.append(float(data.time))
        positions.append(data.qpos.copy())
        velocities.append(data.qvel.copy())
    model.opt.timestep = timestep
    if apexes[-1].step != len(foot_xy) - 1:
        raise RuntimeError(
            f"the PIPM did not reach foot {len(foot_xy) - 1} within {max_time} s "
            f"(stopped over foot {step}); the apex velocity may be too low to "
            f"pass the switching point"
        )
    return PipmRun(
        tuple(apexes),
        tuple(switches),
        np.array(times),
        np.array(positions),
        np.array(velocities),
        w,
    )
