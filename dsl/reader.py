"""Syntax tree → mission AST: recognise each construct from its statement's leading words.

Every statement is read by a small cursor over its atoms; a statement of the wrong shape gives
one diagnostic at the offending atom saying what was expected there, and reading goes on with
the next statement, so one run reports every malformed statement.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Literal, NoReturn

from stride.dsl import ast
from stride.dsl.diagnostics import Diagnostic, DiagnosticBag, Note, Span
from stride.dsl.syntax import Atom, Formula, Node, Statement, SyntaxTree

TOP_LEVEL = ("mission", "world", "place", "regions", "belief", "obstacle", "agent",
             "resolvable", "keyframes", "game")


class _Shape(Exception):
    def __init__(self, diagnostic: Diagnostic) -> None:
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic


class Cursor:
    """Reads the atoms of one statement left to right."""

    def __init__(self, atoms: Sequence[Atom], end: Span) -> None:
        self.atoms = list(atoms)
        self.i = 0
        self.end_span = end

    def peek(self) -> Atom | None:
        return self.atoms[self.i] if self.i < len(self.atoms) else None

    def at_end(self) -> bool:
        return self.i >= len(self.atoms)

    def fail(self, expected: str, hint: str | None = None) -> NoReturn:
        atom = self.peek()
        if atom is None:
            span = Span.point(self.end_span.file, self.end_span.end_line,
                              self.end_span.end_column + 1)
            raise _Shape(Diagnostic.error(f"expected {expected} at the end of the statement",
                                          span, hint=hint))
        raise _Shape(Diagnostic.error(f"expected {expected}, found {atom.describe()}",
                                      atom.span, hint=hint))

    def take(self) -> Atom:
        atom = self.peek()
        if atom is None:
            self.fail("more")
        self.i += 1
        return atom

    def word(self, what: str = "a name") -> ast.Name:
        atom = self.peek()
        if atom is None or atom.kind != "WORD":
            self.fail(what)
        self.i += 1
        return ast.Name(atom.text, atom.span)

    def keyword(self, *choices: str) -> ast.Name:
        atom = self.peek()
        if atom is None or not atom.is_word(*choices):
            quoted = [f"'{c}'" for c in choices]
            self.fail(" or ".join(quoted) if len(quoted) <= 2 else
                      "one of " + ", ".join(quoted))
        self.i += 1
        return ast.Name(atom.text, atom.span)

    def optional(self, *choices: str) -> ast.Name | None:
        atom = self.peek()
        if atom is not None and atom.is_word(*choices):
            self.i += 1
            return ast.Name(atom.text, atom.span)
        return None

    def punct(self, kind: str, text: str) -> Atom:
        atom = self.peek()
        if atom is None or atom.kind != kind:
            self.fail(f"'{text}'")
        self.i += 1
        return atom

    def optional_punct(self, kind: str) -> bool:
        atom = self.peek()
        if atom is not None and atom.kind == kind:
            self.i += 1
            return True
        return False

    def integer(self, what: str = "a whole number") -> tuple[int, Span]:
        atom = self.peek()
        if atom is None or atom.kind != "NUMBER" or not _is_int(atom.text):
            self.fail(what)
        self.i += 1
        return int(atom.text), atom.span

    def quantity(self) -> ast.QuantityNode:
        """``<number> [<unit>]``; the unit is checked by dimension later."""
        atom = self.peek()
        if atom is None or atom.kind != "NUMBER":
            self.fail("a number (with its unit, e.g. 0.3 m)")
        self.i += 1
        unit = self.peek()
        if unit is not None and unit.kind == "WORD" and unit.text not in _NOT_UNITS:
            self.i += 1
            return ast.QuantityNode(float(atom.text), unit.text, atom.span.merge(unit.span))
        return ast.QuantityNode(float(atom.text), None, atom.span)

    def cell(self) -> ast.CellRef:
        """``l47``, ``(col, row)`` or a place name."""
        atom = self.peek()
        if atom is None:
            self.fail("a cell: l<index>, (col, row) or a place name")
        if atom.kind == "group":
            items = [a for a in atom.items]
            if (len(items) == 3 and items[0].kind == "NUMBER" and items[1].kind == "COMMA"
                    and items[2].kind == "NUMBER" and _is_int(items[0].text)
                    and _is_int(items[2].text)):
                self.i += 1
                return ast.CellRef("coord", atom.span, col=int(items[0].text),
                                   row=int(items[2].text))
            self.fail("a cell: l<index>, (col, row) or a place name",
                      hint="a coordinate cell is two whole numbers: (col, row)")
        if atom.kind == "WORD":
            self.i += 1
            text = atom.text
            if len(text) > 1 and text[0] == "l" and text[1:].isdigit():
                return ast.CellRef("index", atom.span, index=int(text[1:]))
            return ast.CellRef("name", atom.span, name=text)
        self.fail("a cell: l<index>, (col, row) or a place name")

    def done(self) -> None:
        if not self.at_end():
            atom = self.peek()
            assert atom is not None
            raise _Shape(Diagnostic.error(f"unexpected {atom.describe()} at the end of the "
                                          "statement", atom.span))

    def comma_separated(self, read: Callable[[], ast.CellRef]) -> list[ast.CellRef]:
        out = [read()]
        while self.optional_punct("COMMA"):
            out.append(read())
        return out


def _is_int(text: str) -> bool:
    return text.lstrip("-").isdigit()


_NOT_UNITS = ("step",)
"""Words that may follow a quantity without being its unit (``v_apex … 0.7 m/s step …``);
any other word after a number is read as its unit, so a misspelt unit is reported as such."""


class Reader:
    def __init__(self, tree: SyntaxTree) -> None:
        self.tree = tree
        self.bag = DiagnosticBag()
        self.mission = ast.MissionAst(tree.file)

    # -- helpers ----------------------------------------------------------------------------
    def _cursor(self, stmt: Statement, skip: int = 1) -> Cursor:
        cur = Cursor(stmt.atoms, stmt.span)
        cur.i = skip
        return cur

    def _guard(self, fn: Callable[[], None]) -> None:
        try:
            fn()
        except _Shape as err:
            self.bag.add(err.diagnostic)

    def _no_block(self, stmt: Statement) -> None:
        if stmt.block is not None:
            raise _Shape(Diagnostic.error(f"'{stmt.keyword}' takes no {{ … }} block", stmt.span))

    def _block(self, stmt: Statement, what: str) -> tuple[Node, ...]:
        if stmt.block is None:
            raise _Shape(Diagnostic.error(f"'{stmt.keyword}' needs a {{ … }} block with {what}",
                                          stmt.span))
        return stmt.block

    def _unknown(self, stmt: Statement, where: str, valid: Sequence[str]) -> None:
        self.bag.error(f"unknown statement '{stmt.head.text}' in {where}", stmt.head.span,
                       hint="valid here: " + ", ".join(valid))

    def _formula_not_allowed(self, f: Formula, where: str) -> None:
        self.bag.error(f"'{f.role}' formulas are not allowed in {where}", f.span,
                       hint="write assume/guarantee lines inside an agent or a game block")

    # -- top level --------------------------------------------------------------------------
    def read(self) -> ast.MissionAst:
        handlers: dict[str, Callable[[Statement], None]] = {
            "mission": self._mission, "world": self._world, "place": self._place,
            "regions": self._regions, "obstacle": self._obstacle, "agent": self._agent,
            "belief": self._belief,
            "resolvable": self._resolvable, "keyframes": self._keyframes, "game": self._game,
        }
        for node in self.tree.nodes:
            if isinstance(node, Formula):
                self._formula_not_allowed(node, "the mission's top level")
                continue
            handler = handlers.get(node.keyword)
            self.mission.keywords.add(node.keyword)
            if handler is None:
                self._unknown(node, "a mission", TOP_LEVEL)
                continue
            self._guard(lambda h=handler, n=node: h(n))  # type: ignore[misc]
        return self.mission

    def _mission(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        name = cur.word("the mission's name")
        cur.done()
        self._no_block(stmt)
        if self.mission.mission is not None:
            self.bag.error("a file holds one 'mission' line", stmt.span,
                           notes=[Note("the first is here", self.mission.mission.span)])
            return
        self.mission.mission = ast.MissionDecl(name, stmt.span)

    def _world(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        name = cur.word("the world's name")
        cur.done()
        body = self._block(stmt, "cell, map, legend and fine lines")
        fields: dict[str, object] = {}
        legend: list[ast.LegendEntry] = []
        for node in body:
            if isinstance(node, Formula):
                self._formula_not_allowed(node, "a world")
                continue

            def one(node: Statement = node) -> None:
                c = self._cursor(node)
                match node.keyword:
                    case "cell":
                        fields["cell"] = c.quantity()
                        c.done()
                    case "map":
                        atom = c.take() if not c.at_end() else None
                        if atom is None or atom.kind != "MAPSTR":
                            c.i = 1
                            c.fail('the map as a string """ … """')
                        fields["map_text"] = atom.text[3:-3]
                        fields["map_span"] = atom.span
                        c.done()
                    case "legend":
                        self._no_more(c)
                        legend.extend(self._legend(node))
                    case "fine":
                        cols, span = c.integer("the fine grid's columns")
                        c.keyword("x")
                        rows, span2 = c.integer("the fine grid's rows")
                        c.done()
                        fields["fine"] = (cols, rows, span.merge(span2))
                    case _:
                        self._unknown(node, "a world", ("cell", "map", "legend", "fine"))
                        return
                if node.keyword != "legend":
                    self._no_block(node)

            self._guard(one)
        self.mission.worlds.append(ast.WorldDecl(
            name, stmt.span, legend=tuple(legend), **fields))  # type: ignore[arg-type]

    def _no_more(self, c: Cursor) -> None:
        c.done()

    def _legend(self, stmt: Statement) -> list[ast.LegendEntry]:
        out: list[ast.LegendEntry] = []
        for node in self._block(stmt, "entries such as '#': wall"):
            if isinstance(node, Formula):
                self._formula_not_allowed(node, "a legend")
                continue
            c = self._cursor(node, skip=0)
            while not c.at_end():
                ch = c.peek()
                if ch is None or ch.kind != "CHAR":
                    c.fail("a map character in quotes, such as '#'")
                c.take()
                c.punct("COLON", ":")
                kind = c.word("a cell kind (wall, free, door, uncertain, stairs)")
                args: list[ast.QuantityNode] = []
                nxt = c.peek()
                if nxt is not None and nxt.kind == "group":
                    c.take()
                    inner = Cursor(nxt.items, nxt.span)
                    inner.optional("up", "down", "height")
                    while not inner.at_end():
                        args.append(inner.quantity())
                out.append(ast.LegendEntry(ch.text[1], kind, tuple(args), ch.span.merge(kind.span)))
        return out

    def _place(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        name = cur.word("the place's name")
        cur.punct("EQUALS", "=")
        cell = cur.cell()
        cur.done()
        self._no_block(stmt)
        self.mission.places.append(ast.PlaceDecl(name, cell, stmt.span))

    def _regions(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        if cur.optional("auto"):
            n, _ = cur.integer("the number of belief regions")
            cur.done()
            self._no_block(stmt)
            self.mission.regions.append(ast.RegionsDecl(stmt.span, auto=n))
            return
        cur.done()
        regions: list[ast.RegionDecl] = []
        for node in self._block(stmt, "lines such as r1 = (1, 1)..(3, 5)"):
            if isinstance(node, Formula):
                self._formula_not_allowed(node, "regions")
                continue

            def one(node: Statement = node) -> None:
                c = self._cursor(node, skip=0)
                name = c.word("a region name")
                c.punct("EQUALS", "=")
                a = c.cell()
                b = a
                if c.optional_punct("DOTS"):
                    b = c.cell()
                c.done()
                regions.append(ast.RegionDecl(name, a, b, node.span))

            self._guard(one)
        self.mission.regions.append(ast.RegionsDecl(stmt.span, regions=tuple(regions)))

    def _belief(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        mode = cur.keyword("joint", "individual", "none")
        cur.done()
        self._no_block(stmt)
        self.mission.beliefs.append(ast.BeliefDecl(mode, stmt.span))

    def _obstacle(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        name = cur.word("the obstacle's name")
        cur.done()
        fields: dict[str, object] = {}
        valid = ("start", "moves", "avoids stopped robot", "eventually leaves")
        for node in self._block(stmt, "start, moves, avoids and eventually lines"):
            if isinstance(node, Formula):
                self._formula_not_allowed(node, "an obstacle")
                continue

            def one(node: Statement = node) -> None:
                c = self._cursor(node)
                self._no_block(node)
                match node.keyword:
                    case "start":
                        fields["start"] = c.cell()
                    case "moves":
                        n, _ = c.integer("the most cells it moves per turn")
                        c.optional("cell", "cells")
                        fields["moves"] = (n, node.span)
                    case "avoids":
                        c.keyword("stopped")
                        c.keyword("robot", "robots")
                        fields["avoids_stopped"] = node.span
                    case "eventually":
                        c.keyword("leaves")
                        k = 1
                        if c.optional("beyond"):
                            k, _ = c.integer("a distance in cells")
                            c.optional("cell", "cells")
                        fields["leaves"] = (k, node.span)
                    case _:
                        self._unknown(node, "an obstacle", valid)
                        return
                c.done()

            self._guard(one)
        self.mission.obstacles.append(ast.ObstacleDecl(name, stmt.span,
                                                       **fields))  # type: ignore[arg-type]

    def _agent(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        name = cur.word("the agent's name")
        cur.punct("COLON", ":")
        kind = cur.word("the agent's kind (biped, quadcopter, wheeled)")
        cur.done()
        fields: dict[str, object] = {}
        tasks: list[ast.TaskDecl] = []
        formulas: list[Formula] = []
        caps: list[ast.Name] = []
        valid = ("start", "sees", "capabilities", "keyframes", "task", "no uturns",
                 "assume", "guarantee")
        for node in self._block(stmt, "start, task, … lines"):
            if isinstance(node, Formula):
                formulas.append(node)
                continue

            def one(node: Statement = node) -> None:
                c = self._cursor(node)
                self._no_block(node)
                match node.keyword:
                    case "start":
                        fields["start"] = c.cell()
                        if c.optional("heading"):
                            fields["heading"] = c.word("a heading (north, east, south, west)")
                    case "sees":
                        n, _ = c.integer("the visible range in cells")
                        c.optional("cell", "cells")
                        blocked = False
                        if c.optional_punct("COMMA"):
                            c.keyword("blocked")
                            c.keyword("by")
                            c.keyword("wall", "walls")
                            blocked = True
                            if c.optional("corners"):
                                fields["sees_corners"] = node.span
                        fields["sees"] = (n, blocked, node.span)
                    case "capabilities":
                        caps.append(c.word("a capability (push, sense, fly, grab)"))
                        while c.optional_punct("COMMA"):
                            caps.append(c.word("a capability (push, sense, fly, grab)"))
                    case "keyframes":
                        fields["keyframes"] = c.word("the name of a keyframes block")
                    case "no":
                        c.keyword("uturns", "u_turns")
                        fields["no_u_turns"] = node.span
                    case "task":
                        tasks.append(self._task(c, node))
                    case _:
                        self._unknown(node, "an agent", valid)
                        return
                c.done()

            self._guard(one)
        self.mission.agents.append(ast.AgentDecl(
            name, kind, stmt.span, capabilities=tuple(caps), tasks=tuple(tasks),
            formulas=tuple(formulas), **fields))  # type: ignore[arg-type]

    def _task(self, c: Cursor, node: Statement) -> ast.TaskDecl:
        kind = c.keyword("visit", "patrol", "reach", "avoid")
        places: list[ast.CellRef]
        if kind.text == "visit":
            places = [c.cell()]
            while c.optional("then"):
                places.append(c.cell())
            c.keyword("forever")
        else:
            places = c.comma_separated(c.cell)
            if kind.text == "patrol" and len(places) < 2:
                raise _Shape(Diagnostic.error("'patrol' needs at least two places", node.span,
                                              hint="write: task patrol A, B"))
            if kind.text == "reach" and len(places) != 1:
                raise _Shape(Diagnostic.error("'reach' takes one place", places[1].span))
        k: Literal["visit", "patrol", "reach", "avoid"] = kind.text  # type: ignore[assignment]
        return ast.TaskDecl(k, tuple(places), node.span)

    def _resolvable(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        name = cur.word("the resolvable obstacle's name")
        cur.keyword("at")
        cell = cur.cell()
        cur.done()
        blocks: list[ast.Name] = []
        resolved: tuple[ast.Name, ast.CellRef, Span] | None = None
        more: list[ast.CellRef] = []
        actually: ast.Name | None = None
        for node in self._block(stmt, "blocks and resolved-by lines"):
            if isinstance(node, Formula):
                self._formula_not_allowed(node, "a resolvable obstacle")
                continue

            def one(node: Statement = node) -> None:
                nonlocal resolved, actually
                c = self._cursor(node)
                self._no_block(node)
                match node.keyword:
                    case "blocks":
                        blocks.append(c.word("an agent kind"))
                        while c.optional_punct("COMMA"):
                            blocks.append(c.word("an agent kind"))
                    case "resolved":
                        c.keyword("by")
                        cap = c.word("a capability (push, sense)")
                        c.keyword("at", "from")
                        resolved = (cap, c.cell(), node.span)
                        while c.optional_punct("COMMA"):
                            more.append(c.cell())
                    case "actually":
                        actually = c.keyword("wall", "free")
                    case _:
                        self._unknown(node, "a resolvable obstacle",
                                      ("blocks", "resolved by", "actually"))
                        return
                c.done()

            self._guard(one)
        self.mission.resolvables.append(ast.ResolvableDecl(name, cell, stmt.span, tuple(blocks),
                                                           resolved, tuple(more), actually))

    # -- keyframes --------------------------------------------------------------------------
    _SCALARS = {"h_apex": "h_apex", "b_safety": "b_safety", "omega": "omega",
                "v_switch_max": "v_switch_max", "g": "g"}
    _LISTS = {"step_length": "step_lengths", "heading": "headings",
              "step_height": "step_heights"}

    def _keyframes(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        name = cur.word("the keyframe library's name")
        cur.done()
        entries: list[ast.KeyframeEntry] = []
        turn_start: list[ast.Name] = []
        corrections: list[ast.Name] = []
        gait: list[ast.Name] = []
        first_turn: list[ast.Name] = []
        valid = (*self._SCALARS, "v_apex", *self._LISTS, "lateral", "cost", "turn_start",
                 "corrections", "gait", "first_turn")
        for node in self._block(stmt, "keyframe parameters (thesis Table 3.2)"):
            if isinstance(node, Formula):
                self._formula_not_allowed(node, "a keyframes block")
                continue

            def one(node: Statement = node) -> None:
                c = self._cursor(node)
                self._no_block(node)
                kw = node.keyword
                if kw in self._SCALARS:
                    q = c.quantity()
                    entries.append(ast.KeyframeEntry(self._SCALARS[kw], None, q, q.span))
                elif kw == "v_apex":
                    lo = c.quantity()
                    c.punct("DOTS", "..")
                    hi = c.quantity()
                    entries.extend([ast.KeyframeEntry("v_apex_min", None, lo, lo.span),
                                    ast.KeyframeEntry("v_apex_max", None, hi, hi.span)])
                    if c.optional("step"):
                        inc = c.quantity()
                        entries.append(ast.KeyframeEntry("v_inc", None, inc, inc.span))
                elif kw in self._LISTS:
                    while True:
                        n = c.word("an entry name, e.g. small1")
                        q = c.quantity()
                        entries.append(ast.KeyframeEntry(self._LISTS[kw], n.text, q,
                                                         n.span.merge(q.span)))
                        if not c.optional_punct("COMMA"):
                            break
                elif kw == "turn_start":
                    turn_start.append(c.keyword("away", "both"))
                elif kw == "corrections":
                    corrections.append(c.keyword("turns", "straight"))
                elif kw == "gait":
                    gait.append(c.keyword("middle", "shortest"))
                elif kw == "first_turn":
                    first_turn.append(c.keyword("odd", "any"))
                elif kw in ("lateral", "cost"):
                    steering = False
                    while True:
                        if c.optional("steering"):
                            steering = True
                        allowed = ("dy1", "dy2") if kw == "lateral" else ("c1", "c2")
                        n = c.keyword(*allowed)
                        q = c.quantity()
                        field = (f"delta_y{n.text[-1]}_d" if kw == "lateral" else n.text)
                        if steering:
                            field += "_steering"
                        entries.append(ast.KeyframeEntry(field, n.text, q, n.span.merge(q.span)))
                        if not c.optional_punct("COMMA"):
                            break
                else:
                    self._unknown(node, "a keyframes block", valid)
                    return
                c.done()

            self._guard(one)
        if len(turn_start) > 1:
            self.bag.error("turn_start is given twice", turn_start[1].span,
                           notes=[Note("first given here", turn_start[0].span)])
        if len(corrections) > 1:
            self.bag.error("corrections is given twice", corrections[1].span,
                           notes=[Note("first given here", corrections[0].span)])
        if len(gait) > 1:
            self.bag.error("gait is given twice", gait[1].span,
                           notes=[Note("first given here", gait[0].span)])
        if len(first_turn) > 1:
            self.bag.error("first_turn is given twice", first_turn[1].span,
                           notes=[Note("first given here", first_turn[0].span)])
        self.mission.keyframes.append(ast.KeyframesDecl(
            name, stmt.span, tuple(entries), turn_start[0] if turn_start else None,
            corrections[0] if corrections else None, gait[0] if gait else None,
            first_turn[0] if first_turn else None))

    # -- raw games --------------------------------------------------------------------------
    def _game(self, stmt: Statement) -> None:
        cur = self._cursor(stmt)
        name = cur.word("the game's name")
        cur.done()
        variables: list[ast.VarDecl] = []
        formulas: list[Formula] = []
        for node in self._block(stmt, "input, output, assume and guarantee lines"):
            if isinstance(node, Formula):
                formulas.append(node)
                continue

            def one(node: Statement = node) -> None:
                c = self._cursor(node)
                self._no_block(node)
                if node.keyword not in ("input", "output"):
                    self._unknown(node, "a game", ("input", "output", "assume", "guarantee"))
                    return
                owner: Literal["env", "sys"] = "env" if node.keyword == "input" else "sys"
                vname = c.word("a variable name")
                c.punct("COLON", ":")
                variables.append(ast.VarDecl(vname, owner, self._domain(c), node.span))
                c.done()

            self._guard(one)
        self.mission.games.append(ast.GameDecl(name, stmt.span, tuple(variables),
                                               tuple(formulas)))

    def _domain(self, c: Cursor) -> ast.DomainNode:
        atom = c.peek()
        what = "a domain: bool, lo..hi or enum a, b, c"
        if atom is None:
            c.fail(what)
        if atom.is_word("bool", "boolean"):
            c.take()
            return ast.DomainNode("bool", atom.span)
        if atom.is_word("enum"):
            c.take()
            syms = [c.word("an enumeration literal")]
            while c.optional_punct("COMMA"):
                syms.append(c.word("an enumeration literal"))
            return ast.DomainNode("enum", atom.span.merge(syms[-1].span),
                                  symbols=tuple(s.text for s in syms))
        if atom.kind == "NUMBER":
            lo, s1 = c.integer("the lower bound")
            c.punct("DOTS", "..")
            hi, s2 = c.integer("the upper bound")
            return ast.DomainNode("range", s1.merge(s2), lo=lo, hi=hi)
        c.fail(what)


def read(tree: SyntaxTree) -> tuple[ast.MissionAst, list[Diagnostic]]:
    """The AST of a syntax tree and the diagnostics of malformed statements."""
    reader = Reader(tree)
    mission = reader.read()
    return mission, reader.bag.items
