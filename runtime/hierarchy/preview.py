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

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TypeVar

from stride.compiler.abstractions.action import ActionSpec
from stride.compiler.abstractions.action.geometry import OPPOSITE, SIDES
from stride.runtime.controller.meta import BadInput, ControllerInfo

Keyframe = tuple[float, float]
R = TypeVar("R")

_MEMO: dict[tuple[int, int], tuple[ControllerInfo, ActionSpec, dict[object, object]]] = {}
"""Per (planner table, action spec): the previews already walked.  A table's answers never
change, and the same discrete states recur step after step and path after path, so each
preview is walked once per process (the objects are kept, so their ids stay theirs).  At
most :data:`MEMO_TABLES` tables are kept: a new one beyond them empties the memo (a campaign
over many planners keeps bounded memory)."""
MEMO_TABLES = 4


def _memo(info: ControllerInfo, spec: ActionSpec, key: object, walk_: Callable[[], R]) -> R:
    """``walk_()``, or what it returned before for ``key`` on this table and spec."""
    slot = _MEMO.get((id(info), id(spec)))
    if slot is None or slot[0] is not info or slot[1] is not spec:
        if len(_MEMO) >= MEMO_TABLES:
            _MEMO.clear()
        slot = _MEMO[(id(info), id(spec))] = (info, spec, {})
    memo = slot[2]
    if key not in memo:
        memo[key] = walk_()
    return memo[key]  # type: ignore[return-value]


def _copy(pv: Preview) -> Preview:
    """A preview the caller may change without changing the memo's."""
    return Preview(list(pv.keyframes), pv.end, pv.node, dict(pv.inputs), pv.side)


def advance(spec: ActionSpec, x: int, y: int, h: int, stance: str, step: str, turn: str
            ) -> tuple[int, int, int, str, bool]:
    """The fine state after a nominal walking step: (x, y, heading, stance, crossed)."""
    dh = {n: d for n, d, _ in spec.turns}[turn]
    h2 = (h + dh) % 16
    dx, dy = spec.delta(h2, step)
    wx, wy = spec.fine.wrap(x + dx, y + dy)
    crossed = (wx, wy) != (x + dx, y + dy)
    return wx, wy, h2, "right" if stance == "left" else "left", crossed


@dataclass(frozen=True)
class Preview:
    """The keyframes the planner commands after the executing action, nominal outcomes
    assumed, and why the preview ends: ``"limit"`` (as many as asked for), ``"crossing"``
    (the last step — the executing one when ``keyframes`` is empty — wraps into the next
    cell through ``side``), ``"stand"`` (the planner stands next, at ``node``) or
    ``"table"`` (no successor).  ``node`` is the node whose action is the last step and
    ``inputs`` the discrete state that step leads to (crossing flags cleared)."""

    keyframes: list[Keyframe]
    end: str
    node: int
    inputs: dict[str, object]
    side: str | None = None


def walk(info: ControllerInfo, node: int, spec: ActionSpec, inputs: Mapping[str, object],
         limit: int) -> Preview:
    """Up to ``limit`` keyframes (d, Δθ) the planner commands after the action of ``node``,
    which is executed from the discrete state in ``inputs`` (the planner's own input names),
    and where the preview ends (memoised per table: :data:`_MEMO`)."""
    return _copy(_memo(info, spec, ("walk", node, tuple(inputs.items()), limit),
                       lambda: _walk(info, node, spec, inputs, limit)))


def _walk(info: ControllerInfo, node: int, spec: ActionSpec, inputs: Mapping[str, object],
          limit: int) -> Preview:
    steps = dict(spec.steps)
    turns = {n: th for n, _, th in spec.turns}
    cur = dict(inputs)
    out: list[Keyframe] = []
    action = info.outputs_of(node)
    while True:
        step, turn = str(action["step"]), str(action["turn"])
        if step == "stand":
            return Preview(out, "stand", node, cur)
        x0, y0 = int(str(cur["x"])), int(str(cur["y"]))
        x, y, h, stance, crossed = advance(spec, x0, y0, int(str(cur["heading"])),
                                           str(cur["stance"]), step, turn)
        cur.update(x=x, y=y, heading=h, stance=stance, t_nd="nominal", lateral="none")
        for flag in ("wrap_x", "wrap_y"):  # crossing flags, where the game has them
            if flag in cur:
                cur[flag] = "none"
        if crossed:
            return Preview(out, "crossing", node, cur, spec.fine.crossing(x0, y0, x, y))
        if len(out) >= limit:
            return Preview(out, "limit", node, cur)
        try:
            succ = info.successor(node, info.input_code(cur))
        except BadInput:
            return Preview(out, "table", node, cur)
        if succ is None:
            return Preview(out, "table", node, cur)
        action = info.outputs_of(succ)
        if str(action["step"]) == "stand":
            return Preview(out, "stand", succ, cur)
        node = succ
        out.append((steps[str(action["step"])], turns[str(action["turn"])]))


def keyframes(info: ControllerInfo, node: int, spec: ActionSpec,
              inputs: Mapping[str, object], limit: int) -> list[Keyframe]:
    """Up to ``limit`` keyframes (d, Δθ) the planner commands after the action of ``node``,
    which is executed from the discrete state in ``inputs`` (the planner's own input names)."""
    return walk(info, node, spec, inputs, limit).keyframes


def after_stand(info: ControllerInfo, pv: Preview, spec: ActionSpec,
                requests: Sequence[str], terrain: str | None, limit: int,
                stands: int = 4) -> list[tuple[Keyframe, ...]]:
    """The keyframes the planner may command after standing where ``pv`` ends: at a crossing,
    one sequence for every navigation request in ``requests`` the planner answers with a
    stand (``terrain``: the next cell's profile, in worlds with stairs); before a stand, the
    walk that follows it.  A request of stop stands until the navigation planner names an
    exit: every exit but the U-turn is tried then.  Futures that walk on without standing
    are not included (the horizon pads those with straight steps).  Memoised per table."""
    key = ("after_stand", pv.node, pv.end, pv.side, tuple(pv.inputs.items()), tuple(requests),
           terrain, limit, stands)
    return list(_memo(info, spec, key,
                      lambda: _after_stand(info, pv, spec, requests, terrain, limit, stands)))


def _after_stand(info: ControllerInfo, pv: Preview, spec: ActionSpec,
                 requests: Sequence[str], terrain: str | None, limit: int,
                 stands: int) -> list[tuple[Keyframe, ...]]:
    base = dict(pv.inputs)
    starts: list[tuple[int, dict[str, object], bool]] = []
    if pv.end == "crossing" and pv.side is not None:
        for req in requests:
            cur = dict(base, req=req, prev=pv.side)
            if "terrain" in cur and terrain is not None:
                cur["terrain"] = terrain
            if "wrap_x" in cur:
                cur["wrap_x"] = pv.side if pv.side in ("east", "west") else "none"
                cur["wrap_y"] = pv.side if pv.side in ("north", "south") else "none"
            try:
                succ = info.successor(pv.node, info.input_code(cur))
            except BadInput:
                continue
            if succ is None or str(info.outputs_of(succ)["step"]) != "stand":
                continue
            for flag in ("wrap_x", "wrap_y"):
                if flag in cur:
                    cur[flag] = "none"
            starts.append((succ, cur, True))
    elif pv.end == "stand":
        starts.append((pv.node, base, True))
    out: list[tuple[Keyframe, ...]] = []
    for node, cur, _ in starts:
        reqs = [str(cur["req"])]
        if reqs[0] == "stop":
            back = OPPOSITE.get(str(cur["prev"]))
            reqs = [r for r in SIDES if r != back]
        for req in reqs:
            inp = dict(cur, req=req)
            n = node
            for _ in range(stands):
                ahead = after(info, n, spec, inp, limit)
                if ahead:
                    out.append(tuple(ahead))
                    break
                try:
                    succ = info.successor(n, info.input_code(inp))
                except BadInput:
                    break
                if succ is None:
                    break
                n = succ
    return sorted(set(out))


def after(info: ControllerInfo, node: int, spec: ActionSpec, inputs: Mapping[str, object],
          limit: int) -> list[Keyframe]:
    """The keyframes the planner commands from the node it moves to on ``inputs`` (the next
    discrete state, e.g. after a standing keyframe once the request changed), that node's
    own action first; empty if it stands."""
    return after_walk(info, node, spec, inputs, limit)[0]


def after_walk(info: ControllerInfo, node: int, spec: ActionSpec,
               inputs: Mapping[str, object], limit: int
               ) -> tuple[list[Keyframe], Preview | None]:
    """:func:`after`'s keyframes and the :class:`Preview` of the walk after its first one
    (where it ends: a crossing, a stand, ...; None when the planner stands on ``inputs``).
    Memoised per table."""
    ahead, pv = _memo(info, spec, ("after_walk", node, tuple(inputs.items()), limit),
                      lambda: _after_walk(info, node, spec, inputs, limit))
    return list(ahead), None if pv is None else _copy(pv)


def _after_walk(info: ControllerInfo, node: int, spec: ActionSpec,
                inputs: Mapping[str, object], limit: int
                ) -> tuple[list[Keyframe], Preview | None]:
    try:
        succ = info.successor(node, info.input_code(inputs))
    except BadInput:
        return [], None
    if succ is None:
        return [], None
    action = info.outputs_of(succ)
    if str(action["step"]) == "stand":
        return [], None
    first = (dict(spec.steps)[str(action["step"])],
             {n: th for n, _, th in spec.turns}[str(action["turn"])])
    pv = walk(info, succ, spec, inputs, limit - 1)
    return [first, *pv.keyframes], pv


def standing_walks(info: ControllerInfo, spec: ActionSpec, limit: int
                   ) -> list[tuple[tuple[Keyframe, ...], str]]:
    """Every walk the planner may command after one of its standing keyframes, with the stance
    foot it stands on: for each standing node, from the discrete state it holds, its answer to
    every request (crossing flags cleared, as :func:`after_stand` asks).  Sorted, each once —
    the futures the keyframe decision maker asks :mod:`stride.runtime.locomotion.restart`
    about (a walk's own states may reach a few more, decided when met)."""
    out: set[tuple[tuple[Keyframe, ...], str]] = set()
    for node in range(info.num_nodes):
        if str(info.outputs_of(node)["step"]) != "stand":
            continue
        base = dict(info.inputs_of(node))
        for flag in ("wrap_x", "wrap_y"):
            if flag in base:
                base[flag] = "none"
        for req in SIDES:
            ahead = after(info, node, spec, dict(base, req=req), limit)
            if ahead:
                out.add((tuple(ahead), str(base["stance"])))
    return sorted(out)
