"""Keyframe-library verification for the compiler (thesis §3.3, Theorems 2.1.1–2.1.2).

The action planner cannot reason about CoM velocity, so the low-level constraints are captured as
a library of keyframe actions a_HL = (d, Δθ, Δz_foot) known to be executable, and a table of
permissible (state, action) transitions between them (§3.3). :func:`verify_library` checks a
mission's ``keyframes`` block and builds that table; each failure names the field, the entry
index and the computed bound so the mission checker can put a source span on it.

For Table 3.2's values with ω = 3.15 rad/s, Δy2 = 0.14 m and v_apex ∈ [0.2, 0.7] m/s, Theorem
2.1.2 bounds the heading change by Δθ ≤ atan(v_min/(ω Δy2)) (the thesis rounds it to 24.40°),
so 22.5° passes and 30° is rejected.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
from stride.runtime.locomotion.keyframes import TABLE_3_2, KeyframeParams, UnsafeKeyframeError
from stride.runtime.locomotion.pipm import G, PIPMError, omega_from_h_apex
from stride.runtime.locomotion.safety import max_heading_change, transition_safe
from stride.runtime.locomotion.turning import TurnStarts, turn_starts

NamedValues = Sequence[tuple[str, float]]


@dataclass(frozen=True)
class KeyframeLibrary:
    """A mission's keyframes block, in SI units (m, m/s, rad), entries in source order.

    ``omega`` overrides ω = √(g/h_apex) (§3.3 quotes ω = 3.15 rad/s). ``v_switch_max`` is the
    optional bound v_switch ≤ v_max of §2.1.3.
    """

    name: str = "default"
    h_apex: float = TABLE_3_2.h_apex
    v_apex_min: float = TABLE_3_2.v_apex_min
    v_apex_max: float = TABLE_3_2.v_apex_max
    v_inc: float = TABLE_3_2.v_inc
    step_lengths: NamedValues = tuple((f"d{i}", d) for i, d in enumerate(TABLE_3_2.step_lengths))
    headings: NamedValues = (("none", 0.0), ("left", math.radians(22.5)),
                             ("right", -math.radians(22.5)))
    step_heights: NamedValues = (("flat", 0.0), ("up1", 0.1), ("down1", -0.1), ("up2", 0.2),
                                 ("down2", -0.2))
    delta_y1_d: float = TABLE_3_2.delta_y1_d
    delta_y2_d: float = TABLE_3_2.delta_y2_d
    delta_y1_d_steering: float = TABLE_3_2.delta_y1_d_steering
    c1: float = TABLE_3_2.c1
    c2: float = TABLE_3_2.c2
    c1_steering: float = TABLE_3_2.c1_steering
    c2_steering: float = TABLE_3_2.c2_steering
    b_safety: float = TABLE_3_2.b_safety
    v_switch_max: float | None = None
    omega: float | None = None
    g: float = G
    turn_start: str = "both"
    """``"away"``: the action planner starts every turn at a cardinal heading away from the
    stance foot (eq. 3.1 only); ``"both"``: either start, as eqs. 3.1–3.2."""
    corrections: str = "turns"
    """Where the action planner may shift the waypoint laterally: ``turns`` (the last step of
    a turn) or ``straight`` (also straight cardinal steps after a nominal one)."""
    gait: str = "middle"
    """The step length the action planner's controller prefers among its winning moves:
    ``middle`` (the library's middle one, then by distance from it) or ``shortest``."""
    first_turn: str = "any"
    """``odd``: the action planner starts the first turn after a stand only after an odd
    number of straight steps (opt-in: a stricter, slower to solve game); ``any``: no rule."""

    def resolved_omega(self) -> float:
        return self.omega if self.omega is not None else omega_from_h_apex(self.h_apex, self.g)

    def to_params(self) -> KeyframeParams:
        """The decision-maker parameters of this library (ω taken from h_apex)."""
        return KeyframeParams(
            v_apex_min=self.v_apex_min, v_apex_max=self.v_apex_max, v_inc=self.v_inc,
            h_apex=self.h_apex, delta_y1_d=self.delta_y1_d,
            delta_y1_d_steering=self.delta_y1_d_steering, delta_y2_d=self.delta_y2_d,
            c1=self.c1, c2=self.c2, c1_steering=self.c1_steering, c2_steering=self.c2_steering,
            b_safety=self.b_safety, step_lengths=tuple(v for _, v in self.step_lengths),
            headings=tuple(v for _, v in self.headings),
            step_heights=tuple(v for _, v in self.step_heights),
            v_switch_max=self.v_switch_max, g=self.g)


@dataclass(frozen=True)
class LibraryIssue:
    """One verification failure: ``field`` (e.g. "headings") and ``index`` into it (None for a
    scalar field), the entry's ``name``, the offending ``value``, the computed ``bound`` and a
    message that states both."""

    field: str
    index: int | None
    name: str | None
    message: str
    value: float | None = None
    bound: float | None = None


@dataclass(frozen=True)
class KeyframeAction:
    """One high-level action a_HL = (d, Δθ, Δz_foot) of the library, with its entry names."""

    index: int
    step_length: str
    heading: str
    step_height: str
    d: float
    delta_theta: float
    delta_z_foot: float


@dataclass(frozen=True)
class TransitionTable:
    """Permissible (state, action) transitions for the action-planner abstraction.

    The state is the last executed action (the robot's keyframe), the action the next one.
    ``permitted[i, j]`` holds when every apex velocity in which action i can end lets action j
    start safely (so the transition is safe whatever v_apex Algorithm 1 picked). ``v_apex_n``
    [j] is the interval of next apex velocities action j can reach from the library range.
    """

    actions: tuple[KeyframeAction, ...]
    permitted: np.ndarray = field(repr=False)
    v_apex_n: tuple[tuple[float, float] | None, ...] = field(repr=False)

    def allowed(self, state: int, action: int) -> bool:
        return bool(self.permitted[state, action])

    def rows(self) -> Iterator[tuple[KeyframeAction, KeyframeAction]]:
        """Every permitted (state, action) pair, in index order (deterministic)."""
        for i, j in zip(*np.nonzero(self.permitted), strict=True):
            yield self.actions[int(i)], self.actions[int(j)]

    def successors(self, state: int) -> tuple[int, ...]:
        return tuple(int(j) for j in np.nonzero(self.permitted[state])[0])


@dataclass(frozen=True)
class LibraryReport:
    """Result of :func:`verify_library`: issues (empty when the library is sound), the computed
    bounds (``delta_theta_max`` in rad, ``omega``) and the transition table (None on errors)."""

    library: KeyframeLibrary
    issues: tuple[LibraryIssue, ...]
    omega: float
    delta_theta_max: float
    table: TransitionTable | None
    turns: tuple[TurnStarts, ...] = ()
    """The turning sequences checked (§3.3, :mod:`.turning`): per heading change, whether a
    turn toward / away from the stance foot can be walked within b_safety.  For Table 3.2 a
    turn toward it cannot; the action game should then start every turn away from the stance
    foot (as the authors' spec does) — not done through the transition table, which has no
    stance and, restricted, made small worlds' action games unrealizable."""

    @property
    def ok(self) -> bool:
        return not self.issues


def _range_text(lib: KeyframeLibrary, omega: float) -> str:
    return (f"ω = {omega:.2f} rad/s, Δy = {lib.delta_y2_d:.2f} m, "
            f"v_apex ∈ [{lib.v_apex_min:g}, {lib.v_apex_max:g}] m/s")


def _scalar_issues(lib: KeyframeLibrary) -> list[LibraryIssue]:
    out: list[LibraryIssue] = []
    positive = {"h_apex": lib.h_apex, "v_apex_min": lib.v_apex_min, "v_inc": lib.v_inc,
                "delta_y2_d": lib.delta_y2_d, "b_safety": lib.b_safety}
    for name, value in positive.items():
        if not (math.isfinite(value) and value > 0.0):
            out.append(LibraryIssue(name, None, None, f"{name} must be positive; got {value}",
                                    value, 0.0))
    if lib.v_apex_max < lib.v_apex_min:
        out.append(LibraryIssue("v_apex_max", None, None, (
            f"v_apex range is empty: v_apex,max = {lib.v_apex_max} m/s < v_apex,min = "
            f"{lib.v_apex_min} m/s"), lib.v_apex_max, lib.v_apex_min))
    for fname, dy1 in (("delta_y1_d", lib.delta_y1_d),
                       ("delta_y1_d_steering", lib.delta_y1_d_steering)):
        reach = abs(dy1) + abs(lib.delta_y2_d)
        if reach > lib.b_safety:
            out.append(LibraryIssue(fname, None, None, (
                f"desired foot-to-waypoint distance |Δy1,d| + |Δy2,d| = {reach:.3f} m exceeds "
                f"b_safety = {lib.b_safety:.3f} m (Definition 2.1.3)"), reach, lib.b_safety))
    if lib.omega is not None and not lib.omega > 0.0:
        out.append(LibraryIssue("omega", None, None, f"ω must be positive; got {lib.omega}",
                                lib.omega, 0.0))
    return out


def _entry_issues(lib: KeyframeLibrary, omega: float, dtheta_max: float,
                  v_grid: np.ndarray) -> list[LibraryIssue]:
    out: list[LibraryIssue] = []
    for i, (name, d) in enumerate(lib.step_lengths):
        if not (math.isfinite(d) and d > 0.0):
            out.append(LibraryIssue("step_lengths", i, name,
                                    f"step length {name} = {d} m must be positive", d, 0.0))
            continue
        ok = transition_safe(v_grid[:, None], v_grid[None, :], d, 0.0, lib.delta_y2_d, omega,
                             lib.v_switch_max)
        # executable from only part of the range is a restriction for the transition table;
        # executable from no apex velocity at all makes the entry useless: an error
        if not ok.any():
            out.append(LibraryIssue("step_lengths", i, name, (
                f"step length {name} = {d:.3f} m has no safe transition between any apex "
                f"velocities in [{lib.v_apex_min:g}, {lib.v_apex_max:g}] m/s (Theorem 2.1.1, "
                f"v_switch ≤ {lib.v_switch_max} m/s)"), d, None))
    for i, (name, th) in enumerate(lib.headings):
        if abs(th) > dtheta_max + 1e-12:
            out.append(LibraryIssue("headings", i, name, (
                f"heading change {name} = {math.degrees(th):g}° exceeds the bound "
                f"Δθ ≤ {math.degrees(dtheta_max):.2f}° given {_range_text(lib, omega)} "
                "(Theorem 2.1.2, §3.3)"), th, dtheta_max))
    for i, (name, dz) in enumerate(lib.step_heights):
        if not math.isfinite(dz) or abs(dz) >= lib.h_apex:
            out.append(LibraryIssue("step_heights", i, name, (
                f"step height {name} = {dz} m must be finite and smaller in magnitude than "
                f"h_apex = {lib.h_apex} m"), dz, lib.h_apex))
    return out


def _table(lib: KeyframeLibrary, omega: float, v_grid: np.ndarray) -> TransitionTable:
    actions: list[KeyframeAction] = []
    for dn, d in lib.step_lengths:
        for hn, th in lib.headings:
            for zn, dz in lib.step_heights:
                actions.append(KeyframeAction(len(actions), dn, hn, zn, d, th, dz))
    vc, vn = v_grid[:, None], v_grid[None, :]
    # feasible[a, i, j]: action a can take apex velocity v_grid[i] to v_grid[j] safely. The
    # stance side is not part of the abstract state, so the stricter Corollary 2 is used.
    feasible = np.stack([
        transition_safe(vc, vn, a.d, a.delta_theta, lib.delta_y2_d, omega, lib.v_switch_max,
                        stance_known=False) for a in actions])
    start = np.asarray(np.any(feasible, axis=2))   # E_a: velocities action a can start from
    arrive = np.asarray(np.any(feasible, axis=1))  # R_a: velocities action a can end in
    blocked = np.asarray(arrive.astype(np.int64) @ (~start).T.astype(np.int64)) > 0
    permitted = ~blocked & np.any(arrive, axis=1)[:, None] & np.any(start, axis=1)[None, :]
    v_n: list[tuple[float, float] | None] = []
    for a in range(len(actions)):
        vs = v_grid[arrive[a]]
        v_n.append((float(vs.min()), float(vs.max())) if vs.size else None)
    return TransitionTable(tuple(actions), permitted, tuple(v_n))


def verify_library(lib: KeyframeLibrary) -> LibraryReport:
    """Verify a keyframe library against the safety criteria and build its transition table.

    Checks: positive scalars and a non-empty v_apex range; |Δy1,d| + |Δy2,d| ≤ b_safety
    (Definition 2.1.3); every heading |Δθ| ≤ Δθ_max = min(atan(v_min/(ωΔy2)), atan(ωΔy2/v_max))
    (Theorem 2.1.2 over the whole velocity range); every step length admits at least one safe
    apex-to-apex transition (Theorem 2.1.1 and v_switch ≤ v_max; velocity-dependent limits go
    into the transition table); step heights below h_apex. Never raises for bad values:
    every problem is a :class:`LibraryIssue`.
    """
    issues = _scalar_issues(lib)
    try:
        omega = lib.resolved_omega()
    except PIPMError as exc:
        return LibraryReport(lib, (*issues, LibraryIssue("h_apex", None, None, str(exc),
                                                          lib.h_apex, 0.0)), math.nan, 0.0, None)
    if issues:
        return LibraryReport(lib, tuple(issues), omega, 0.0, None)
    dtheta_max = max_heading_change(omega, lib.delta_y2_d, lib.v_apex_min, lib.v_apex_max)
    try:
        v_grid = lib.to_params().velocity_samples()
    except UnsafeKeyframeError as exc:
        return LibraryReport(lib, (LibraryIssue("v_inc", None, None, str(exc), lib.v_inc),),
                             omega, dtheta_max, None)
    issues += _entry_issues(lib, omega, dtheta_max, v_grid)
    if issues:
        return LibraryReport(lib, tuple(issues), omega, dtheta_max, None)
    params = lib.to_params()
    turns = tuple(turn_starts(params, th) for _, th in lib.headings if abs(th) > 1e-12)
    return LibraryReport(lib, (), omega, dtheta_max, _table(lib, omega, v_grid), turns)
