"""Runtime belief tracking of dynamic obstacles (thesis §3.4.1, §3.5, §3.6.4) and its pictures."""

from stride.runtime.belief.tracker import (
    AssumptionViolation,
    Belief,
    BeliefTracker,
    BeliefWorld,
    Hidden,
    JointBeliefTracker,
    NoBeliefTracker,
    ObstacleState,
    Visible,
    allowed_successors,
    no_belief_successors,
)

__all__ = [
    "AssumptionViolation",
    "Belief",
    "BeliefTracker",
    "BeliefWorld",
    "Hidden",
    "JointBeliefTracker",
    "NoBeliefTracker",
    "ObstacleState",
    "Visible",
    "allowed_successors",
    "no_belief_successors",
]
