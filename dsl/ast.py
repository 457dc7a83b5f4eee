"""The mission AST: one node per construct of the language, every node with its source span.

Built from the syntax tree by :mod:`stride.dsl.reader` (shapes checked, names not yet resolved);
:mod:`stride.dsl.check` resolves names and cells against the world and checks units.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from stride.dsl.diagnostics import Span
from stride.dsl.syntax import Formula


@dataclass(frozen=True)
class CellRef:
    """A cell as written: ``l47`` (``index``), ``(c, r)`` (``coord``) or a place name."""

    kind: Literal["index", "coord", "name"]
    span: Span
    index: int = 0
    col: int = 0
    row: int = 0
    name: str = ""

    def text(self) -> str:
        if self.kind == "index":
            return f"l{self.index}"
        if self.kind == "coord":
            return f"({self.col}, {self.row})"
        return self.name


@dataclass(frozen=True)
class QuantityNode:
    value: float
    unit: str | None
    span: Span


@dataclass(frozen=True)
class Name:
    text: str
    span: Span


@dataclass(frozen=True)
class MissionDecl:
    name: Name
    span: Span


@dataclass(frozen=True)
class LegendEntry:
    char: str
    kind: Name
    args: tuple[QuantityNode, ...]
    span: Span


@dataclass(frozen=True)
class WorldDecl:
    name: Name
    span: Span
    cell: QuantityNode | None = None
    map_text: str | None = None
    map_span: Span | None = None
    legend: tuple[LegendEntry, ...] = ()
    fine: tuple[int, int, Span] | None = None


@dataclass(frozen=True)
class PlaceDecl:
    name: Name
    cell: CellRef
    span: Span


@dataclass(frozen=True)
class RegionDecl:
    name: Name
    corner1: CellRef
    corner2: CellRef
    span: Span


@dataclass(frozen=True)
class BeliefDecl:
    """``belief joint|individual|none``: how hidden obstacles are tracked (§3.4.1, §3.5, §3.6.4)."""

    mode: Name
    span: Span


@dataclass(frozen=True)
class RegionsDecl:
    span: Span
    auto: int | None = None
    regions: tuple[RegionDecl, ...] = ()


@dataclass(frozen=True)
class ObstacleDecl:
    name: Name
    span: Span
    start: CellRef | None = None
    moves: tuple[int, Span] | None = None
    avoids_stopped: Span | None = None
    leaves: tuple[int, Span] | None = None
    """``eventually leaves [beyond K cells]``: K (default 1) and the statement's span."""


TaskKind = Literal["visit", "patrol", "reach", "avoid"]


@dataclass(frozen=True)
class TaskDecl:
    kind: TaskKind
    places: tuple[CellRef, ...]
    span: Span


@dataclass(frozen=True)
class AgentDecl:
    name: Name
    kind: Name
    span: Span
    start: CellRef | None = None
    heading: Name | None = None
    sees: tuple[int, bool, Span] | None = None
    sees_corners: Span | None = None
    """``sees … blocked by wall corners``: no sight line past a wall's corner (strict rule)."""
    capabilities: tuple[Name, ...] = ()
    keyframes: Name | None = None
    tasks: tuple[TaskDecl, ...] = ()
    no_u_turns: Span | None = None
    formulas: tuple[Formula, ...] = ()


@dataclass(frozen=True)
class ResolvableDecl:
    name: Name
    cell: CellRef
    span: Span
    blocks: tuple[Name, ...] = ()
    resolved_by: tuple[Name, CellRef, Span] | None = None
    resolved_more: tuple[CellRef, ...] = ()
    """Further cells of ``resolved by CAP at C1, C2, …`` (L_r, eq. 4.2)."""
    actually: Name | None = None
    """``actually wall|free``: what the obstacle turns out to be once resolved (§4.4)."""


@dataclass(frozen=True)
class KeyframeEntry:
    """One value of a keyframes block: ``field`` is a KeyframeLibrary field name."""

    field: str
    name: str | None
    value: QuantityNode
    span: Span


@dataclass(frozen=True)
class KeyframesDecl:
    name: Name
    span: Span
    entries: tuple[KeyframeEntry, ...] = ()
    turn_start: Name | None = None
    """``turn_start away|both``: which first steps of a turn the action planner may take
    (eqs. 3.1–3.2; ``away`` forbids a turn toward the stance foot at a cardinal heading)."""
    corrections: Name | None = None
    """``corrections turns|straight``: where the action planner's environment may shift the
    waypoint laterally (§3.6.2): on the last step of a turn only (``turns``), or also on a
    straight step at a cardinal heading that follows a nominal step (``straight``)."""
    gait: Name | None = None
    """``gait middle|shortest``: which step length the action planner's controller prefers
    among its winning moves — the library's middle one and those nearest it (``middle``) or
    the shortest (``shortest``)."""
    first_turn: Name | None = None
    """``first_turn odd|any``: ``odd`` makes the action planner start the first turn after a
    stand only after an odd number of straight steps (a stricter game, opt-in)."""


@dataclass(frozen=True)
class DomainNode:
    kind: Literal["bool", "range", "enum"]
    span: Span
    lo: int = 0
    hi: int = 0
    symbols: tuple[str, ...] = ()


@dataclass(frozen=True)
class VarDecl:
    name: Name
    owner: Literal["env", "sys"]
    domain: DomainNode
    span: Span


@dataclass(frozen=True)
class GameDecl:
    name: Name
    span: Span
    variables: tuple[VarDecl, ...] = ()
    formulas: tuple[Formula, ...] = ()


@dataclass
class MissionAst:
    file: str
    mission: MissionDecl | None = None
    worlds: list[WorldDecl] = field(default_factory=list)
    places: list[PlaceDecl] = field(default_factory=list)
    regions: list[RegionsDecl] = field(default_factory=list)
    beliefs: list[BeliefDecl] = field(default_factory=list)
    obstacles: list[ObstacleDecl] = field(default_factory=list)
    agents: list[AgentDecl] = field(default_factory=list)
    resolvables: list[ResolvableDecl] = field(default_factory=list)
    keyframes: list[KeyframesDecl] = field(default_factory=list)
    games: list[GameDecl] = field(default_factory=list)
    lines: int = 0
    keywords: set[str] = field(default_factory=set)
    """The top-level statements written, also those too malformed to become a declaration."""
