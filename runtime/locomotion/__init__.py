"""Locomotion: the prismatic inverted pendulum, safety theorems, keyframe decisions.

A leaf library (numpy and the stdlib only; matplotlib inside :mod:`.plots`). Modules:

- :mod:`.pipm` — analytic PIPM solution (A.1–A.7), switching position/velocity (A.8–A.9, Ψ),
  apex-to-apex timing, sagittal plan, the CoM surface h = a(x − x_foot) + h_apex.
- :mod:`.lateral` — steering frames (Figure 2.2) and the lateral plan with the Newton–Raphson
  foot search (§2.1.4).
- :mod:`.safety` — Theorems 2.1.1–2.1.2, Corollaries 1–2, v_switch ≤ v_max, Definitions
  2.1.3–2.1.4, Proposition 2.1.3.
- :mod:`.keyframes` — Table 3.2 parameters and Algorithm 1 (keyframe decision maker).
- :mod:`.library` — keyframe-library verification for the compiler and the (state, action)
  transition table (§3.3).
- :mod:`.horizon` — Algorithm 1 over a receding horizon of the keyframes the action planner
  will command (apex velocities planned ahead, every transition screened).
- :mod:`.turning` — the library of permissible turning sequences (§3.3): which turn starts
  (toward / away from the stance foot) can be walked within b_safety.
- :mod:`.restart` — which standing states a walk can restart from: the stance foot's offsets
  from the waypoint line after which the walks the action planner may command can be walked
  (decided by :mod:`.horizon`'s search, kept as ``restart_table.json`` beside the planners).
- :mod:`.recovery` — foot re-placement after large perturbations (eq. 3.3) and t_nd.
- :mod:`.robust`, :mod:`.montecarlo`, :mod:`.campaign` — OWS controllable regions, Table 3.3
  Monte Carlo, campaigns on any executor (process pool or dask).
- :mod:`.simulate` — RK4 integration of the dynamics (the reference for the property tests).
"""

from stride.runtime.locomotion.keyframes import (
    TABLE_3_2,
    KeyframeDecision,
    KeyframeParams,
    UnsafeKeyframeError,
    decide_next_apex_velocity,
)
from stride.runtime.locomotion.library import (
    KeyframeAction,
    KeyframeLibrary,
    LibraryIssue,
    LibraryReport,
    TransitionTable,
    verify_library,
)
from stride.runtime.locomotion.recovery import RecoveryPlan, TransitionFlag, recover

__all__ = [
    "TABLE_3_2", "KeyframeAction", "KeyframeDecision", "KeyframeLibrary", "KeyframeParams",
    "LibraryIssue", "LibraryReport", "RecoveryPlan", "TransitionFlag", "TransitionTable",
    "UnsafeKeyframeError", "decide_next_apex_velocity", "recover", "verify_library",
]
