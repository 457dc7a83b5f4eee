"""Semantic checks: mission AST → :class:`Mission`, the typed model the abstractions lower.

Resolves names (places, keyframe libraries), cells (index, ``(col, row)`` or place; walls and
out-of-range cells are rejected with the map shown around them), units (a length where a speed
is expected is an error naming the valid units), and verifies keyframe libraries with the
locomotion safety theorems (thesis §3.3, Theorems 2.1.1–2.1.2) — each failed bound becomes a
diagnostic at the keyframe line.  All problems of a run are collected, sorted by position.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from stride.dsl import ast
from stride.dsl.diagnostics import Diagnostic, DiagnosticBag, Note, Span, StrideError, warn
from stride.dsl.reader import read
from stride.dsl.syntax import Formula, parse_syntax
from stride.dsl.units import UNITS, units_of
from stride.dsl.world import DEFAULT_LEGEND, KINDS, Cell, Grid

if TYPE_CHECKING:
    from stride.runtime.locomotion.library import LibraryReport

HEADINGS = ("north", "east", "south", "west")
AGENT_KINDS = ("biped", "quadcopter", "wheeled", "ground")
"""``ground`` is the earlier name of ``wheeled`` and stays accepted (read as ``wheeled``)."""
KIND_ALIASES = {"ground": "wheeled"}
CAPABILITIES = ("push", "sense", "fly", "grab")


_KEYFRAME_WORDS = {
    "v_apex_min": "the lowest v_apex", "v_apex_max": "the highest v_apex",
    "v_inc": "the v_apex step", "step_lengths": "a step_length", "headings": "a heading change",
    "step_heights": "a step_height", "delta_y1_d": "lateral dy1", "delta_y2_d": "lateral dy2",
    "delta_y1_d_steering": "lateral steering dy1", "delta_y2_d_steering": "lateral steering dy2",
    "c1_steering": "cost steering c1", "c2_steering": "cost steering c2", "c1": "cost c1",
    "c2": "cost c2", "g": "gravity g",
}
"""How a keyframe field is named in messages: the words of the mission line it comes from."""


def _a(noun: str) -> str:
    return ("an " if noun[0] in "aeiou" else "a ") + noun


@dataclass(frozen=True)
class Place:
    name: str
    cell: Cell
    span: Span


@dataclass(frozen=True)
class Target:
    """A task's cell with how it was written (a place name or a cell)."""

    cell: Cell
    text: str
    span: Span


@dataclass(frozen=True)
class Task:
    kind: str
    targets: tuple[Target, ...]
    span: Span


@dataclass(frozen=True)
class Obstacle:
    name: str
    start: Cell
    span: Span
    moves: int = 1
    moves_span: Span | None = None
    avoids_stopped: Span | None = None
    leaves: tuple[int, Span] | None = None


@dataclass(frozen=True)
class Agent:
    name: str
    kind: str
    start: Cell
    heading: str
    span: Span
    start_span: Span
    tasks: tuple[Task, ...] = ()
    formulas: tuple[Formula, ...] = ()
    no_u_turns: Span | None = None
    sees: tuple[int, bool, Span] | None = None
    capabilities: tuple[str, ...] = ()
    keyframes: str | None = None
    sees_corners: bool = False
    """Sight lines through a wall's corner are blocked (visibility.py's "strict" rule)."""


@dataclass(frozen=True)
class Region:
    name: str
    cells: frozenset[Cell]
    span: Span


@dataclass(frozen=True)
class Resolvable:
    name: str
    cell: Cell
    span: Span
    blocks: tuple[str, ...]
    resolved_by: tuple[str, Cell] | None
    """c_r and the first cell of L_r, as written (None: the map's legend kind decides)."""
    resolved_at: tuple[Cell, ...] = ()
    """Every cell of L_r written after ``resolved by CAP at`` (eq. 4.2)."""
    actually: str = "free"
    """What resolving finds (§4.4): ``free`` (a door opened, a region found traversable) or
    ``wall`` (a region found untraversable: it joins O for the agents it blocks)."""


@dataclass
class Mission:
    name: str
    file: str
    span: Span | None
    grid: Grid | None = None
    world_span: Span | None = None
    places: dict[str, Place] = field(default_factory=dict)
    obstacles: list[Obstacle] = field(default_factory=list)
    agents: list[Agent] = field(default_factory=list)
    regions: list[Region] = field(default_factory=list)
    regions_span: Span | None = None
    regions_auto: int | None = None
    """N of ``regions auto N`` (the partition is built when the belief game is lowered)."""
    belief: tuple[str, Span] | None = None
    """``belief joint|individual|none`` and where it is written (None: the default, joint)."""
    resolvables: list[Resolvable] = field(default_factory=list)
    keyframes: dict[str, object] = field(default_factory=dict)
    """name → stride.runtime.locomotion.library.LibraryReport"""
    games: list[ast.GameDecl] = field(default_factory=list)
    lines: int = 0


class Checker:
    def __init__(self, tree: ast.MissionAst) -> None:
        self.ast = tree
        self.bag = DiagnosticBag()
        self.keyframe_sites: dict[str, Span] = {}
        """Every declared keyframe library (also those that failed their checks)."""

    # -- helpers ----------------------------------------------------------------------------
    def quantity(self, q: ast.QuantityNode, dimension: str, what: str) -> float | None:
        """The SI value of ``q`` if its unit has ``dimension``; else a diagnostic."""
        valid = ", ".join(units_of(dimension))
        if q.unit is None:
            self.bag.error(f"{what} needs a unit", q.span, hint=f"write e.g. {q.value:g} "
                           f"{units_of(dimension)[0]} (valid units: {valid})")
            return None
        unit = UNITS.get(q.unit)
        if unit is None:
            self.bag.error(f"unknown unit '{q.unit}'", q.span,
                           hint=f"{what} is {_a(dimension)}: use one of {valid}")
            return None
        if unit[0] != dimension:
            self.bag.error(f"{what} is {_a(dimension)}, but '{q.unit}' is a unit of {unit[0]}",
                           q.span, hint=f"use one of {valid}")
            return None
        return q.value * unit[1]

    def number(self, q: ast.QuantityNode, what: str) -> float | None:
        if q.unit is not None:
            self.bag.error(f"{what} is a plain number; '{q.unit}' does not belong here", q.span)
            return None
        return q.value

    def cell(self, ref: ast.CellRef, places: dict[str, Place], what: str,
             *, allow_wall: bool = False) -> Cell | None:
        grid = self.grid
        if ref.kind == "name":
            place = places.get(ref.name)
            if place is None:
                known = ", ".join(sorted(places)) or "none declared"
                self.bag.error(f"unknown place '{ref.name}'", ref.span,
                               hint=f"declare it with 'place {ref.name} = (col, row)'; "
                                    f"places: {known}")
                return None
            return place.cell
        if grid is None:
            if self.ast.worlds:  # the world is broken and has its own diagnostics
                return None
            self.bag.error(f"{what} refers to a cell, but the mission has no world map",
                           ref.span, hint="add a world block with a map")
            return None
        if ref.kind == "index":
            if not 0 <= ref.index < grid.cols * grid.rows:
                self.bag.error(
                    f"cell l{ref.index} is outside the {grid.cols}×{grid.rows} map", ref.span,
                    hint=f"cells are l0 … l{grid.cols * grid.rows - 1} (row × {grid.cols} + col)")
                return None
            c = grid.cell_of(ref.index)
        else:
            c = (ref.col, ref.row)
            if not grid.contains(c):
                self.bag.error(
                    f"cell {ref.text()} is outside the {grid.cols}×{grid.rows} map", ref.span,
                    hint=f"columns are 0 … {grid.cols - 1}, rows 0 … {grid.rows - 1}")
                return None
        if grid.kind(c) == "wall" and not allow_wall:
            self.bag.error(f"{what} {grid.describe(c)} is a wall", ref.span,
                           notes=[Note(grid.excerpt(c), grid.row_spans[c[1]])],
                           hint="choose a free cell ('.' in the map)")
            return None
        return c

    # -- the world --------------------------------------------------------------------------
    def world(self, decl: ast.WorldDecl) -> Grid | None:
        cell_size = None
        if decl.cell is not None:
            cell_size = self.quantity(decl.cell, "length", "the cell size")
        if decl.fine is not None and (decl.fine[0] <= 0 or decl.fine[1] <= 0):
            self.bag.error(f"the fine grid needs a positive size, not {decl.fine[0]} x "
                           f"{decl.fine[1]}", decl.fine[2])
        legend = dict(DEFAULT_LEGEND)
        levels: dict[str, float] = {}
        for entry in decl.legend:
            if entry.kind.text not in KINDS:
                self.bag.error(f"unknown cell kind '{entry.kind.text}'", entry.kind.span,
                               hint="valid kinds: " + ", ".join(KINDS))
                continue
            for arg in entry.args:
                value = self.quantity(arg, "length", "a stairs height")
                if value is not None:  # height of the floor, or rise of a stairs tread
                    levels[entry.char] = value
            legend[entry.char] = entry.kind.text
        if decl.map_text is None or decl.map_span is None:
            self.bag.error(f"world '{decl.name.text}' has no map", decl.span,
                           hint='add: map """ … """ with one character per cell')
            return None
        raw = decl.map_text.split("\n")
        first_line = decl.map_span.line
        rows: list[tuple[str, Span]] = []
        indent = min((len(r) - len(r.lstrip()) for r in raw if r.strip()), default=0)
        for k, text in enumerate(raw):
            if not text.strip():
                continue
            line = first_line + k
            col = (decl.map_span.column + 3 if k == 0 else 1) + indent
            body = text[indent:].rstrip()
            rows.append((body, Span(decl.map_span.file, line, col, line, col + len(body) - 1)))
        if not rows:
            self.bag.error("the map is empty", decl.map_span)
            return None
        cols = len(rows[0][0])
        ok = True
        kinds: list[tuple[str, ...]] = []
        for r, (text, span) in enumerate(rows):
            if len(text) != cols:
                self.bag.error(f"map row {r} has {len(text)} cells, row 0 has {cols}", span,
                               hint="every map row must have the same length")
                ok = False
                continue
            row_kinds = []
            for c, ch in enumerate(text):
                kind = legend.get(ch)
                if kind is None:
                    col = span.column + c
                    self.bag.error(f"map character {ch!r} is not in the legend",
                                   Span(span.file, span.line, col, span.line, col),
                                   hint="legend characters: " + " ".join(
                                       f"'{k}' {v}" for k, v in legend.items()))
                    ok = False
                    kind = "wall"
                row_kinds.append(kind)
            kinds.append(tuple(row_kinds))
        if not ok:
            return None
        fine = (decl.fine[0], decl.fine[1]) if decl.fine is not None else None
        return Grid(decl.name.text, cols, len(rows), tuple(kinds), tuple(t for t, _ in rows),
                    tuple(s for _, s in rows), cell_size,
                    tuple(tuple(levels.get(ch, 0.0) for ch in text)
                          for text, _ in rows), fine)

    # -- the mission ------------------------------------------------------------------------
    def check(self) -> Mission:
        tree = self.ast
        name = tree.mission.name.text if tree.mission else "mission"
        m = Mission(name, tree.file, tree.mission.span if tree.mission else None,
                    lines=tree.lines)
        self.grid: Grid | None = None
        for extra in tree.worlds[1:]:
            self.bag.error("a mission has one world", extra.span,
                           notes=[Note("the first world is here", tree.worlds[0].span)])
        if tree.worlds:
            self.grid = self.world(tree.worlds[0])
            m.grid, m.world_span = self.grid, tree.worlds[0].span
        self._places(m)
        self._keyframes(m)
        for od in tree.obstacles:
            self._obstacle(m, od)
        for ad in tree.agents:
            self._agent(m, ad)
        self._unique([(d.name, "obstacle") for d in tree.obstacles]
                     + [(d.name, "agent") for d in tree.agents]
                     + [(d.name, "resolvable obstacle") for d in tree.resolvables])
        self._regions(m)
        self._belief(m)
        for rd in tree.resolvables:
            self._resolvable(m, rd)
        self._games(m)
        if not (tree.agents or tree.games or {"agent", "game"} & tree.keywords):
            self.bag.error("the mission has no agent and no game", tree.mission.span
                           if tree.mission else Span.point(tree.file, 1, 1),
                           hint="add an 'agent NAME : biped { … }' block or a 'game' block")
        return m

    def _unique(self, names: list[tuple[ast.Name, str]]) -> None:
        seen: dict[str, tuple[ast.Name, str]] = {}
        for n, what in names:
            if n.text in seen:
                first = seen[n.text]
                self.bag.error(f"'{n.text}' is declared twice", n.span,
                               notes=[Note(f"first declared here as {first[1]}", first[0].span)])
            else:
                seen[n.text] = (n, what)

    def _places(self, m: Mission) -> None:
        for pd in self.ast.places:
            if pd.name.text in m.places:
                self.bag.error(f"place '{pd.name.text}' is declared twice", pd.name.span,
                               notes=[Note("first declared here", m.places[pd.name.text].span)])
                continue
            if pd.cell.kind == "name":
                self.bag.error("a place is a cell: l<index> or (col, row)", pd.cell.span)
                continue
            c = self.cell(pd.cell, m.places, f"place '{pd.name.text}'")
            if c is not None:
                m.places[pd.name.text] = Place(pd.name.text, c, pd.span)

    def _keyframes(self, m: Mission) -> None:
        if not self.ast.keyframes:
            return
        from stride.runtime.locomotion.library import KeyframeLibrary, verify_library

        dims = {"h_apex": "length", "b_safety": "length", "omega": "angular speed",
                "v_switch_max": "speed", "g": "acceleration", "v_apex_min": "speed",
                "v_apex_max": "speed", "v_inc": "speed", "step_lengths": "length",
                "headings": "angle", "step_heights": "length", "delta_y1_d": "length",
                "delta_y2_d": "length", "delta_y1_d_steering": "length",
                "delta_y2_d_steering": "length"}
        first = self.keyframe_sites
        for kd in self.ast.keyframes:
            if kd.name.text in first:
                self.bag.error(f"keyframes '{kd.name.text}' is declared twice", kd.name.span,
                               notes=[Note("first declared here", first[kd.name.text])])
                continue
            first[kd.name.text] = kd.name.span
            scalars: dict[str, float] = {}
            lists: dict[str, list[tuple[str, float]]] = {}
            spans: dict[tuple[str, int | None], Span] = {}
            ok = True
            for e in kd.entries:
                dim = dims.get(e.field)
                what = _KEYFRAME_WORDS.get(e.field, e.field)
                value: float | None
                if e.field == "g" and e.value.unit is None:
                    value = e.value.value  # gravity may be written as a plain number (m/s2)
                elif dim is None:
                    value = self.number(e.value, what)
                else:
                    value = self.quantity(e.value, dim, what)
                if value is None:
                    ok = False
                    continue
                if e.field in ("step_lengths", "headings", "step_heights"):
                    entries = lists.setdefault(e.field, [])
                    spans[(e.field, len(entries))] = e.span
                    entries.append((e.name or "", value))
                else:
                    if e.field in scalars:
                        self.bag.error(f"{what} is given twice", e.span,
                                       notes=[Note("first given here", spans[(e.field, None)])])
                    scalars[e.field] = value
                    spans[(e.field, None)] = e.span
            if not ok:
                continue
            kwargs: dict[str, object] = dict(scalars)
            kwargs.update({k: tuple(v) for k, v in lists.items()})
            if kd.turn_start is not None:
                kwargs["turn_start"] = kd.turn_start.text
            if kd.corrections is not None:
                kwargs["corrections"] = kd.corrections.text
            if kd.gait is not None:
                kwargs["gait"] = kd.gait.text
            if kd.first_turn is not None:
                kwargs["first_turn"] = kd.first_turn.text
            lib = KeyframeLibrary(name=kd.name.text, **kwargs)  # type: ignore[arg-type]
            report = verify_library(lib)
            self._turn_starts(kd, report)
            reported: set[tuple[str, int | None]] = set()
            for issue in report.issues:
                if (issue.field, issue.index) in reported:  # one error per keyframe value
                    continue
                reported.add((issue.field, issue.index))
                span = spans.get((issue.field, issue.index)) or spans.get((issue.field, None))
                if span is None and issue.field.startswith("delta_y"):
                    span = spans.get(("b_safety", None))  # default Δy, the written bound
                hint = (f"keyframes '{kd.name.text}' fail the locomotion safety check "
                        "(thesis §3.3)")
                message = issue.message
                if (issue.field == "headings" and issue.bound is not None
                        and issue.value is not None):
                    message = (f"heading change {issue.name} = {math.degrees(issue.value):g}° "
                               f"exceeds the bound Δθ ≤ {math.degrees(issue.bound):.2f}° of "
                               "Theorem 2.1.2")
                    given = issue.message.partition(" given ")[2].partition(" (Theorem")[0]
                    hint = f"the bound holds for {given}; {hint}" if given else hint
                self.bag.error(message, span or kd.name.span, hint=hint)
            m.keyframes[kd.name.text] = report

    @staticmethod
    def _turn_starts(kd: ast.KeyframesDecl, report: LibraryReport) -> None:
        """Warn when the library's turning sequences (§3.3, ``LibraryReport.turns``) cannot be
        walked from a start the action planner may take."""
        toward = [t for t in report.turns if not t.toward]
        away = [t for t in report.turns if not t.away]
        where = kd.turn_start.span if kd.turn_start is not None else kd.name.span
        if toward and (kd.turn_start is None or kd.turn_start.text != "away"):
            degs = ", ".join(f"{math.degrees(t.delta_theta):g}°" for t in toward)
            warn(f"keyframes '{kd.name.text}': a turn toward the stance foot (eq. 3.2, heading "
                 f"change {degs}) cannot be walked within b_safety from any standing start "
                 "(thesis §3.3)", where,
                 hint="add 'turn_start away' to the keyframes block so the action planner "
                      "starts every turn away from the stance foot (eq. 3.1)")
        if away:
            degs = ", ".join(f"{math.degrees(t.delta_theta):g}°" for t in away)
            warn(f"keyframes '{kd.name.text}': a turn away from the stance foot (eq. 3.1, "
                 f"heading change {degs}) cannot be walked within b_safety from any standing "
                 "start (thesis §3.3)", where,
                 hint="use shorter step lengths or a smaller heading change")

    def _obstacle(self, m: Mission, od: ast.ObstacleDecl) -> None:
        if od.start is None:
            self.bag.error(f"obstacle '{od.name.text}' has no start cell", od.span,
                           hint="add 'start (col, row)'")
            return
        start = self.cell(od.start, m.places, f"the start of obstacle '{od.name.text}'")
        moves = 1
        if od.moves is not None:
            moves = od.moves[0]
            if moves < 0:
                self.bag.error(f"an obstacle moves 0 or more cells per turn, not {moves}",
                               od.moves[1])
        if od.leaves is not None and od.leaves[0] < 0:
            self.bag.error(f"the distance is 0 or more cells, not {od.leaves[0]}", od.leaves[1])
        if start is not None:
            m.obstacles.append(Obstacle(od.name.text, start, od.span, moves,
                                        od.moves[1] if od.moves else None, od.avoids_stopped,
                                        od.leaves))

    def _agent(self, m: Mission, ad: ast.AgentDecl) -> None:
        if ad.kind.text not in AGENT_KINDS:
            self.bag.error(f"unknown agent kind '{ad.kind.text}'", ad.kind.span,
                           hint="valid kinds: " + ", ".join(AGENT_KINDS))
        if ad.start is None:
            self.bag.error(f"agent '{ad.name.text}' has no start cell", ad.span,
                           hint="add 'start (col, row) heading east'")
            return
        start = self.cell(ad.start, m.places, f"the start of agent '{ad.name.text}'")
        heading = "north"
        if ad.heading is not None:
            if ad.heading.text not in HEADINGS:
                self.bag.error(f"unknown heading '{ad.heading.text}'", ad.heading.span,
                               hint="valid headings: " + ", ".join(HEADINGS))
            else:
                heading = ad.heading.text
        for cap in ad.capabilities:
            if cap.text not in CAPABILITIES:
                self.bag.error(f"unknown capability '{cap.text}'", cap.span,
                               hint="valid capabilities: " + ", ".join(CAPABILITIES))
        if ad.keyframes is not None and ad.keyframes.text not in self.keyframe_sites:
            known = ", ".join(sorted(self.keyframe_sites)) or "none declared"
            self.bag.error(f"unknown keyframes '{ad.keyframes.text}'", ad.keyframes.span,
                           hint=f"declare 'keyframes {ad.keyframes.text} {{ … }}'; "
                                f"libraries: {known}")
        if ad.sees is not None and ad.sees[0] < 1:
            self.bag.error(f"the visible range is at least 1 cell, not {ad.sees[0]}",
                           ad.sees[2])
        tasks: list[Task] = []
        for td in ad.tasks:
            targets = []
            for ref in td.places:
                c = self.cell(ref, m.places, f"the {td.kind} target",
                              allow_wall=td.kind == "avoid")
                if c is not None:
                    targets.append(Target(c, ref.text(), ref.span))
            if len(targets) == len(td.places):
                if td.kind == "avoid" and start is not None and start in [t.cell for t in
                                                                          targets]:
                    self.bag.error(f"agent '{ad.name.text}' starts in a cell it must avoid",
                                   td.span, notes=[Note("the start is here", ad.start.span)])
                tasks.append(Task(td.kind, tuple(targets), td.span))
        if start is None:
            return
        for ob in m.obstacles:
            if ob.start == start:
                self.bag.error(f"agent '{ad.name.text}' starts on obstacle '{ob.name}'",
                               ad.start.span, notes=[Note("the obstacle starts here", ob.span)])
        kind = KIND_ALIASES.get(ad.kind.text, ad.kind.text)
        m.agents.append(Agent(ad.name.text, kind, start, heading, ad.span,
                              ad.start.span, tuple(tasks), ad.formulas, ad.no_u_turns, ad.sees,
                              tuple(c.text for c in ad.capabilities),
                              ad.keyframes.text if ad.keyframes else None,
                              sees_corners=ad.sees_corners is not None))

    def _regions(self, m: Mission) -> None:
        decls = self.ast.regions
        for extra in decls[1:]:
            self.bag.error("a mission has one regions declaration", extra.span,
                           notes=[Note("the first is here", decls[0].span)])
        if not decls:
            return
        rd = decls[0]
        m.regions_span = rd.span
        if rd.auto is not None:
            m.regions_auto = rd.auto
            if rd.auto < 1:
                self.bag.error(f"'regions auto' needs at least one region, not {rd.auto}",
                               rd.span)
            return
        covered: dict[Cell, str] = {}
        overlap = False
        for reg in rd.regions:
            a = self.cell(reg.corner1, m.places, "a region corner", allow_wall=True)
            b = self.cell(reg.corner2, m.places, "a region corner", allow_wall=True)
            if a is None or b is None or self.grid is None:
                continue
            cells = frozenset(
                (c, r) for c in range(min(a[0], b[0]), max(a[0], b[0]) + 1)
                for r in range(min(a[1], b[1]), max(a[1], b[1]) + 1)
                if self.grid.kind((c, r)) != "wall")
            for c in cells:
                if c in covered:
                    self.bag.error(f"region '{reg.name.text}' overlaps region '{covered[c]}' "
                                   f"at {self.grid.describe(c)}", reg.span,
                                   hint="belief regions partition the free cells")
                    overlap = True
                    break
            covered.update({c: reg.name.text for c in cells})
            m.regions.append(Region(reg.name.text, cells, reg.span))
        if self.grid is not None and len(m.regions) == len(rd.regions) and not overlap:
            missing = [c for c in self.grid.cells() if self.grid.kind(c) != "wall"
                       and c not in covered]
            if missing:
                shown = ", ".join(self.grid.describe(c) for c in missing[:6])
                more = f" and {len(missing) - 6} more" if len(missing) > 6 else ""
                self.bag.error(f"the belief regions miss {len(missing)} free "
                               f"cell{'s' if len(missing) != 1 else ''}: {shown}{more}",
                               rd.span, hint="belief regions partition the free cells: add a "
                                             "region holding them, or write 'regions auto N'")

    def _belief(self, m: Mission) -> None:
        decls = self.ast.beliefs
        for extra in decls[1:]:
            self.bag.error("a mission has one belief statement", extra.span,
                           notes=[Note("the first is here", decls[0].span)],
                           hint="keep one of 'belief joint', 'belief individual', 'belief none'")
        if decls:
            m.belief = (decls[0].mode.text, decls[0].span)

    def _resolvable(self, m: Mission, rd: ast.ResolvableDecl) -> None:
        c = self.cell(rd.cell, m.places, f"resolvable '{rd.name.text}'", allow_wall=True)
        for b in rd.blocks:
            if b.text not in AGENT_KINDS:
                self.bag.error(f"unknown agent kind '{b.text}'", b.span,
                               hint="valid kinds: " + ", ".join(AGENT_KINDS))
        resolved = None
        if rd.resolved_by is not None:
            cap, ref, _ = rd.resolved_by
            if cap.text not in CAPABILITIES:
                self.bag.error(f"unknown capability '{cap.text}'", cap.span,
                               hint="valid capabilities: " + ", ".join(CAPABILITIES))
            at = self.cell(ref, m.places, "the resolving cell", allow_wall=True)
            if at is not None:
                resolved = (cap.text, at)
        cells = [] if resolved is None else [resolved[1]]
        for ref in rd.resolved_more:
            more = self.cell(ref, m.places, "the resolving cell")
            if more is not None and more not in cells:
                cells.append(more)
        if c is not None:
            m.resolvables.append(Resolvable(rd.name.text, c, rd.span,
                                            tuple(KIND_ALIASES.get(b.text, b.text)
                                                  for b in rd.blocks), resolved,
                                            tuple(cells),
                                            rd.actually.text if rd.actually else "free"))

    def _games(self, m: Mission) -> None:
        for gd in self.ast.games:
            seen: dict[str, ast.VarDecl] = {}
            for v in gd.variables:
                if v.name.text in seen:
                    self.bag.error(f"variable '{v.name.text}' is declared twice", v.name.span,
                                   notes=[Note("first declared here", seen[v.name.text].span)])
                seen[v.name.text] = v
                if v.domain.kind == "range" and v.domain.lo > v.domain.hi:
                    self.bag.error(f"empty range {v.domain.lo}..{v.domain.hi}", v.domain.span,
                                   hint="write lo..hi with lo ≤ hi")
                if v.domain.kind == "enum" and len(set(v.domain.symbols)) != len(
                        v.domain.symbols):
                    twice = sorted({s for s in v.domain.symbols
                                    if v.domain.symbols.count(s) > 1})
                    self.bag.error(f"enumeration literal '{twice[0]}' is repeated",
                                   v.domain.span)
            m.games.append(gd)


def check(tree: ast.MissionAst) -> Mission:
    checker = Checker(tree)
    mission = checker.check()
    checker.bag.raise_if_errors()
    return mission


def parse_mission(text: str, file: str = "<mission>") -> Mission:
    """Parse and check a mission text: syntax → AST → checked :class:`Mission`.

    Raises :class:`StrideError` with every problem found (sorted by position)."""
    tree = parse_syntax(text, file)
    mission_ast, problems = read(tree)
    mission_ast.lines = text.count("\n") + 1
    checker = Checker(mission_ast)
    mission = checker.check()
    diagnostics: list[Diagnostic] = problems + checker.bag.items
    if any(d.severity.value == "error" for d in diagnostics):
        raise StrideError(diagnostics)
    return mission
