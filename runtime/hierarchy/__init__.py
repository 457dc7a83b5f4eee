"""The online hierarchy of thesis §3.6 (Figure 3.5): navigation planner → action planner →
phase-space planner, with waypoint corrections fed back as t_nd.

- :mod:`.controllers` — compile (or reuse) a mission's two certified controllers.
- :mod:`.walker` — one action as a keyframe: Algorithm 1, CoM samples, foot placement,
  safety criteria, the recovery of eq. 3.3.
- :mod:`.run` — the loop, obstacle moves, collision checks and the Table 3.1 counts.
- :mod:`.plot` — Figure 3.4(a): CoM trajectory, foot placements, the coarse abstraction.
"""

from stride.runtime.hierarchy.controllers import Planners, planners
from stride.runtime.hierarchy.run import RunConfig, RunLog, run

__all__ = ["Planners", "RunConfig", "RunLog", "planners", "run"]
