"""The runtime belief tracker: the twin of the belief abstraction of thesis §3.4.1.

The obstacle's state l_o is either a **visible** cell or a **belief** b_o — a non-empty set of
belief regions (an element of P(R_b)) that may hold it.  Each step the robot moves to a new cell
and the obstacle makes one move under the motion assumption of §3.1 (b): it stays or moves to a
free 4-neighbour (:meth:`BeliefWorld.moves`); then the robot observes it iff it stands in a
cell visible from the robot's new cell (``vis``, ``compiler/abstractions/visibility.py``).

With r the robot cell of the previous step and r′ the new one, the four transition classes are:

* visible → visible: from cell c the obstacle appears in a visible cell of moves(c);
* visible → belief: it left the view; b′ = the regions of the cells of moves(c) hidden from r′;
* belief → belief: the obstacle was in a cell of a region of b not visible from r (it was not
  seen there); b′ = the regions of every cell it can reach from those cells in one move that is
  hidden from r′ — a region stays possible while it has such a cell, and a neighbouring region
  becomes possible when one of its hidden cells is one move away; visible cells drop out;
* belief → visible: it appears in a visible cell one move from a hidden cell of b.

The belief is an over-approximation: once a cell of a region can be entered, the whole region is
believed possible (§3.4.1).  The thesis' "newly visible" cells (its footnote 2) are the cells of b
that were hidden from r: the previous robot cell is what the authors' specification keeps as
``sOld``.

:func:`allowed_successors` is the abstraction's transition rule written as a pure function over
cell sets; :class:`BeliefTracker` applies the four classes region by region — two formulations
the tests hold against each other.  :class:`NoBeliefTracker` is the "no belief" baseline of
§3.6.4: a hidden obstacle may be in any non-visible free cell.  :class:`JointBeliefTracker` is
the combined belief of several obstacles of §3.5.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from stride.compiler.abstractions.regions import (
    Partition,
    auto_regions,
    free_cells,
    neighbours,
    validate_partition,
)
from stride.compiler.abstractions.visibility import (
    DEFAULT_RANGE,
    BoolGrid,
    Corner,
    Metric,
    visibility_table,
    wall_array,
)


class AssumptionViolation(RuntimeError):
    """An observation no obstacle obeying the motion assumption could have produced."""


@dataclass(frozen=True)
class Visible:
    """The obstacle is seen in ``cell``."""

    cell: int


@dataclass(frozen=True)
class Belief:
    """The obstacle is hidden, in a cell of one of ``regions`` (indices into R_b)."""

    regions: frozenset[int]

    def __post_init__(self) -> None:
        if not self.regions:
            raise ValueError("a belief is a non-empty set of regions")


@dataclass(frozen=True)
class Hidden:
    """The "no belief" baseline's state: hidden, possibly in any non-visible free cell."""


ObstacleState = Visible | Belief | Hidden


@dataclass(frozen=True)
class BeliefWorld:
    """A map with its visibility table and belief regions."""

    walls: BoolGrid
    vis: BoolGrid
    regions: Partition
    region_of: dict[int, int] = field(compare=False)

    @classmethod
    def build(cls, grid: Sequence[str] | BoolGrid,
              regions: Sequence[Iterable[int]] | int = 1, radius: int = DEFAULT_RANGE,
              metric: Metric = "euclidean", corner: Corner = "permissive") -> BeliefWorld:
        """The world of a map: ``regions`` is an explicit partition (validated) or a count N
        for ``auto N``."""
        walls = wall_array(grid)
        vis = visibility_table(walls, radius, metric, corner)
        if isinstance(regions, int):
            part = auto_regions(walls, regions, vis, radius, metric)
        else:
            part = validate_partition(walls, regions)
        region_of = {c: i for i, r in enumerate(part) for c in r}
        return cls(walls, vis, part, region_of)

    @property
    def cols(self) -> int:
        return int(self.walls.shape[1])

    def free(self) -> frozenset[int]:
        return frozenset(free_cells(self.walls))

    def moves(self, cell: int) -> frozenset[int]:
        """One obstacle move (§3.1 b, k = 1): stay, or step to a free 4-neighbour."""
        return frozenset([cell, *neighbours(self.walls, cell)])

    def visible(self, robot_cell: int) -> frozenset[int]:
        return frozenset(int(i) for i in np.flatnonzero(self.vis[robot_cell]))

    def cells(self, regions: Iterable[int]) -> frozenset[int]:
        """The cells of a set of regions."""
        return frozenset().union(*(self.regions[i] for i in regions))

    def observe(self, robot_cell: int, obstacle_cell: int) -> int | None:
        """What the robot's sensor reports: the obstacle's cell if visible, else None."""
        return obstacle_cell if self.vis[robot_cell, obstacle_cell] else None


def possible_cells(world: BeliefWorld, state: ObstacleState, robot_cell: int) -> frozenset[int]:
    """The cells the obstacle may occupy in ``state`` observed from ``robot_cell``: the visible
    cell; the hidden cells of the belief's regions; for ``Hidden``, every hidden free cell."""
    if isinstance(state, Visible):
        return frozenset([state.cell])
    pool = world.cells(state.regions) if isinstance(state, Belief) else world.free()
    return pool - world.visible(robot_cell)


def reach(world: BeliefWorld, cells: Iterable[int]) -> frozenset[int]:
    """The cells one obstacle move (or none) from ``cells``."""
    return frozenset().union(*(world.moves(c) for c in cells))


_reach = reach


def allowed_successors(world: BeliefWorld, state: ObstacleState, robot_cell: int,
                       next_robot_cell: int) -> frozenset[ObstacleState]:
    """The abstraction's transition rule succ_b_o (§3.4.1): the obstacle states allowed after
    one step in which the robot moves from ``robot_cell`` to ``next_robot_cell``.

    With P = :func:`possible_cells` (state, robot_cell) and R = the cells one move from P:
    ``Visible(o)`` for every o ∈ R visible from the new cell, and ``Belief`` of the regions of
    R's hidden cells when there are any (the belief successor is unique).
    """
    if isinstance(state, Hidden):
        raise ValueError("Hidden is the no-belief baseline's state; use no_belief_successors")
    reach = _reach(world, possible_cells(world, state, robot_cell))
    seen = world.visible(next_robot_cell)
    out: set[ObstacleState] = {Visible(o) for o in reach & seen}
    hidden = reach - seen
    if hidden:
        out.add(Belief(frozenset(world.region_of[c] for c in hidden)))
    return frozenset(out)


def no_belief_successors(world: BeliefWorld, state: ObstacleState, robot_cell: int,
                         next_robot_cell: int) -> frozenset[ObstacleState]:
    """The baseline's rule (§3.6.4): as :func:`allowed_successors`, but a hidden obstacle may be
    in any hidden free cell, so it may reappear next to any of them, and it stays ``Hidden``."""
    if isinstance(state, Belief):
        raise ValueError("the no-belief baseline has no belief regions")
    reach = _reach(world, possible_cells(world, state, robot_cell))
    seen = world.visible(next_robot_cell)
    out: set[ObstacleState] = {Visible(o) for o in reach & seen}
    if reach - seen:
        out.add(Hidden())
    return frozenset(out)


class BeliefTracker:
    """Tracks the obstacle state step by step from the robot's observations.

    The initial obstacle cell is known a priori (s_belief^init, §3.5): it starts ``Visible`` if
    the robot sees it, else as the belief holding just its region.
    """

    def __init__(self, world: BeliefWorld, robot_cell: int, obstacle_cell: int) -> None:
        if obstacle_cell not in world.region_of:
            raise ValueError(f"the obstacle starts in l{obstacle_cell}, which is not a free cell")
        self.world = world
        self.robot_cell = robot_cell
        self.state: ObstacleState = (
            Visible(obstacle_cell) if world.vis[robot_cell, obstacle_cell]
            else Belief(frozenset([world.region_of[obstacle_cell]])))
        self.history: list[tuple[int, ObstacleState]] = [(robot_cell, self.state)]

    def possible_cells(self) -> frozenset[int]:
        return possible_cells(self.world, self.state, self.robot_cell)

    def step(self, robot_cell: int, observed: int | None) -> ObstacleState:
        """Advance one step: the robot is now in ``robot_cell`` and its sensor reports
        ``observed`` (the obstacle's cell, or None when it sees no obstacle)."""
        w = self.world
        seen = w.visible(robot_cell)
        if observed is not None and observed not in seen:
            raise ValueError(f"the sensor reports l{observed}, which l{robot_cell} cannot see")
        if isinstance(self.state, Visible):
            reach = w.moves(self.state.cell)
            if observed is not None:  # visible → visible
                new: ObstacleState = self._appear(observed, reach)
            else:  # visible → belief
                new = self._belief({w.region_of[c] for c in reach if c not in seen})
        elif isinstance(self.state, Belief):
            was_seen = w.visible(self.robot_cell)
            reach_by_region = [_reach(w, w.regions[b] - was_seen)
                               for b in sorted(self.state.regions)]
            if observed is not None:  # belief → visible
                new = self._appear(observed, frozenset().union(*reach_by_region))
            else:  # belief → belief
                new = self._belief({w.region_of[c] for reach in reach_by_region
                                    for c in reach if c not in seen})
        else:
            raise TypeError(f"a belief tracker has no state {self.state!r}")
        self.robot_cell, self.state = robot_cell, new
        self.history.append((robot_cell, new))
        return new

    def _appear(self, observed: int, reach: frozenset[int]) -> Visible:
        if observed not in reach:
            raise AssumptionViolation(
                f"the obstacle appeared in l{observed}, more than one move from where it "
                f"could be ({self.state})")
        return Visible(observed)

    def _belief(self, regions: set[int]) -> Belief:
        if not regions:
            raise AssumptionViolation(
                f"the obstacle vanished: no hidden cell is one move from where it could be "
                f"({self.state})")
        return Belief(frozenset(regions))


class NoBeliefTracker:
    """The "no belief" baseline of §3.6.4: once hidden, the obstacle may be in any non-visible
    free cell; it is ``Visible`` again as soon as the sensor reports it."""

    def __init__(self, world: BeliefWorld, robot_cell: int, obstacle_cell: int) -> None:
        self.world = world
        self.robot_cell = robot_cell
        self.state: ObstacleState = (
            Visible(obstacle_cell) if world.vis[robot_cell, obstacle_cell] else Hidden())

    def possible_cells(self) -> frozenset[int]:
        return possible_cells(self.world, self.state, self.robot_cell)

    def step(self, robot_cell: int, observed: int | None) -> ObstacleState:
        """Advance one step (as :meth:`BeliefTracker.step`)."""
        if observed is not None and not self.world.vis[robot_cell, observed]:
            raise ValueError(f"the sensor reports l{observed}, which l{robot_cell} cannot see")
        self.robot_cell = robot_cell
        self.state = Visible(observed) if observed is not None else Hidden()
        return self.state


class JointBeliefTracker:
    """The combined belief of several obstacles (thesis §3.5).

    Each obstacle's state is a visible cell or "not visible" (None here, the thesis' I_nv); one
    joint belief — a set of regions, empty exactly when every obstacle is visible — holds all
    hidden obstacles together.  With r, r′ the robot's previous and new cells, per step:

        P  = the cells of the joint belief hidden from r (where hidden obstacles may be)
        R  = the cells one move from P, and from the cell of every obstacle that was visible
             and is now hidden
        b′ = the regions of R's cells hidden from r′ if some obstacle is hidden now, else ∅.

    An obstacle that reappears must be one move from its last visible cell, or, if it was
    hidden, one move from P; one that is hidden now must have a hidden cell among those moves.
    When one of two hidden obstacles reappears the belief cannot tell which cells were "its",
    so b′ keeps them: an over-approximation, like the single belief's.
    With one obstacle this is :class:`BeliefTracker`'s rule.
    """

    def __init__(self, world: BeliefWorld, robot_cell: int,
                 obstacle_cells: Sequence[int]) -> None:
        for c in obstacle_cells:
            if c not in world.region_of:
                raise ValueError(f"an obstacle starts in l{c}, which is not a free cell")
        self.world = world
        self.robot_cell = robot_cell
        self.cells: list[int | None] = [
            c if world.vis[robot_cell, c] else None for c in obstacle_cells]
        self.belief: frozenset[int] = frozenset(
            world.region_of[c] for c, seen in zip(obstacle_cells, self.cells, strict=True)
            if seen is None)

    def possible_cells(self) -> frozenset[int]:
        """Where hidden obstacles may be: the joint belief's cells hidden from the robot."""
        return self.world.cells(self.belief) - self.world.visible(self.robot_cell)

    def step(self, robot_cell: int, observed: Sequence[int | None]) -> frozenset[int]:
        """Advance one step; ``observed[i]`` is obstacle i's cell, or None when not seen.
        Returns the new joint belief."""
        w = self.world
        if len(observed) != len(self.cells):
            raise ValueError(f"expected {len(self.cells)} observations, got {len(observed)}")
        seen = w.visible(robot_cell)
        from_hidden = _reach(w, self.possible_cells())
        reach = set(from_hidden)
        for i, (before, now) in enumerate(zip(self.cells, observed, strict=True)):
            if now is not None and now not in seen:
                raise ValueError(f"the sensor reports l{now}, which l{robot_cell} cannot see")
            came_from = w.moves(before) if before is not None else from_hidden
            if now is not None and now not in came_from:
                raise AssumptionViolation(
                    f"obstacle {i} appeared in l{now}, more than one move from where it could be")
            if now is None and not came_from - seen:
                raise AssumptionViolation(
                    f"obstacle {i} vanished: no hidden cell is one move from where it could be")
            if now is None and before is not None:
                reach |= w.moves(before)
        hidden = {c for c in reach if c not in seen}
        anyone_hidden = any(c is None for c in observed)
        self.robot_cell = robot_cell
        self.cells = list(observed)
        self.belief = frozenset(w.region_of[c] for c in hidden) if anyone_hidden else frozenset()
        return self.belief
