"""The keyframes the action planner will command next (thesis Figure 3.5: the action planner
passes the phase-space planner the action set of each keyframe).

The action planner is a table (its emitted strategy): from its current node and the robot's
next discrete state it has exactly one answer.  Assuming every outcome is nominal (t_nd =
nominal, no lateral correction) and the navigation request stays as it is, the next actions
follow by walking the table — no controller state is changed.  The preview ends where that
assumption can no longer be made: at a crossing into the next coarse cell (the navigation
planner answers then), at a standing keyframe, or where the table has no successor.  The
keyframe decision maker plans its apex velocities over this preview
(:mod:`stride.runtime.locomotion.horizon`); when an outcome turns out otherwise it simply
plans again from the next step.
"""

from __future__ import annotations

from collections.abc import Mapping

from stride.compiler.abstractions.action import ActionSpec
from stride.runtime.controller.meta import BadInput, ControllerInfo

Keyframe = tuple[float, float]


def advance(spec: ActionSpec, x: int, y: int, h: int, stance: str, step: str, turn: str
            ) -> tuple[int, int, int, str, bool]:
    """The fine state after a nominal walking step: (x, y, heading, stance, crossed)."""
    dh = {n: d for n, d, _ in spec.turns}[turn]
    h2 = (h + dh) % 16
    dx, dy = spec.delta(h2, step)
    wx, wy = spec.fine.wrap(x + dx, y + dy)
    crossed = (wx, wy) != (x + dx, y + dy)
    return wx, wy, h2, "right" if stance == "left" else "left", crossed


def keyframes(info: ControllerInfo, node: int, spec: ActionSpec,
              inputs: Mapping[str, object], limit: int) -> list[Keyframe]:
    """Up to ``limit`` keyframes (d, Δθ) the planner commands after the action of ``node``,
    which is executed from the discrete state in ``inputs`` (the planner's own input names)."""
    steps = dict(spec.steps)
    turns = {n: th for n, _, th in spec.turns}
    cur = dict(inputs)
    out: list[Keyframe] = []
    action = info.outputs_of(node)
    while len(out) < limit:
        step, turn = str(action["step"]), str(action["turn"])
        if step == "stand":
            break
        x, y, h, stance, crossed = advance(spec, int(str(cur["x"])), int(str(cur["y"])),
                                           int(str(cur["heading"])), str(cur["stance"]),
                                           step, turn)
        if crossed:
            break
        cur.update(x=x, y=y, heading=h, stance=stance, t_nd="nominal", lateral="none")
        for flag in ("wrap_x", "wrap_y"):  # crossing flags, where the game has them
            if flag in cur:
                cur[flag] = "none"
        try:
            succ = info.successor(node, info.input_code(cur))
        except BadInput:
            break
        if succ is None:
            break
        node, action = succ, info.outputs_of(succ)
        if str(action["step"]) == "stand":
            break
        out.append((steps[str(action["step"])], turns[str(action["turn"])]))
    return out


def after(info: ControllerInfo, node: int, spec: ActionSpec, inputs: Mapping[str, object],
          limit: int) -> list[Keyframe]:
    """The keyframes the planner commands from the node it moves to on ``inputs`` (the next
    discrete state, e.g. after a standing keyframe once the request changed), that node's
    own action first; empty if it stands."""
    try:
        succ = info.successor(node, info.input_code(inputs))
    except BadInput:
        return []
    if succ is None:
        return []
    action = info.outputs_of(succ)
    if str(action["step"]) == "stand":
        return []
    first = (dict(spec.steps)[str(action["step"])],
             {n: th for n, _, th in spec.turns}[str(action["turn"])])
    return [first, *keyframes(info, succ, spec, inputs, limit - 1)]
