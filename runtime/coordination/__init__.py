"""The coordination layer of thesis ch. 4 (Figure 4.1) on top of per-agent controllers.

* :mod:`.environment` — the two environment instances of §4.4 (assumed by synthesis, actual);
* :mod:`.characterisation` — environment characterisation (EC, §4.3.1);
* :mod:`.replanning` — safe action replanning by backtracking in the automaton (NP, §4.3.2);
* :mod:`.resolution` — violation resolution by capability (VR, §4.3.3);
* :mod:`.tasks` — task replanning (TR, §4.3.4): resynthesis with a stack of objectives
  (Algorithm 2) or runtime-assignable goals without resynthesis (Algorithm 3);
* :mod:`.synthesis` — one agent's controller through the real pipeline, timed;
* :mod:`.coordinator` — the loop and its record (:class:`Run`); :mod:`.render` — pictures.
"""

from stride.runtime.coordination.coordinator import (
    METHODS,
    AgentStep,
    BeliefStep,
    Coordinator,
    Event,
    Run,
    Step,
    coordinate,
)
from stride.runtime.coordination.environment import Environment, successor
from stride.runtime.coordination.tasks import CoordinationError

__all__ = [
    "METHODS", "AgentStep", "BeliefStep", "CoordinationError", "Coordinator", "Environment",
    "Event", "Run", "Step", "coordinate", "successor",
]
