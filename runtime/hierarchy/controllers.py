"""The two synthesised controllers of a mission — navigation planner and action planner —
compiled (solve → extract → minimise → certify → emit) into a directory and reused while the
mission file is unchanged (the JSON's provenance records the mission's SHA-256).

With ``reuse=True`` (``stride simulate --reuse``) a cached controller whose mission or compiler
sources changed is not resynthesised blindly and not trusted blindly either: its table is read
back as a machine and certified against the game the *current* lowering builds (the same
:func:`stride.compiler.certify.certify` every emitted controller passes); only if that fails —
or its variables differ from the game's — is it synthesised again."""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from stride.compiler.abstractions import lower
from stride.compiler.abstractions.action import ORDERING as ACTION_ORDERING
from stride.compiler.abstractions.action import ActionSpec, lower_action_mission
from stride.compiler.certify import CertificationError, certify
from stride.compiler.emit import Provenance, write
from stride.compiler.emit.build import compile_game
from stride.compiler.ir import Game, InitSemantics
from stride.compiler.machine import Machine
from stride.dsl.check import Mission, parse_mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.runtime.controller import Controller, load
from stride.runtime.controller.controller import Outputs
from stride.runtime.controller.meta import ControllerError, ControllerInfo, read_info
from stride.runtime.locomotion import restart

Progress = Callable[[str], None]


@dataclass
class Planners:
    mission: Mission
    spec: ActionSpec
    navigation: Controller
    action: Controller
    nodes: dict[str, int] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)
    """Compile seconds per planner (empty when reused from the directory)."""
    directory: Path | None = None
    """Where the planners live; the walks' restart table is kept there too
    (:mod:`stride.runtime.locomotion.restart`)."""


class ActionController(Controller):
    """The action planner's controller, fed the crossing flags its game reads (``wrap_x``,
    ``wrap_y``: the sides the waypoint wrapped through) from consecutive waypoints, so callers
    pass the waypoint, heading, stance, outcome, request and entry side only."""

    def __init__(self, ctrl: Controller, spec: ActionSpec) -> None:
        super().__init__(ctrl.info, ctrl.backend)
        self.spec = spec
        self._accepted: dict[str, object] | None = None

    def init(self, inputs: Mapping[str, object]) -> Outputs:
        full = self.spec.with_crossings(None, inputs)
        out = super().init(full)
        self._accepted = full
        return out

    def step(self, inputs: Mapping[str, object]) -> Outputs:
        full = self.spec.with_crossings(self._accepted, inputs)
        out = super().step(full)
        self._accepted = full
        return out


def read_mission(path: str | Path) -> tuple[Mission, str]:
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise StrideError(Diagnostic.error(f"cannot read mission file '{path}': {err}",
                                           hint="give the path of a .stride mission")) from None
    return parse_mission(text, str(path)), hashlib.sha256(text.encode()).hexdigest()


def _compiler_mtime() -> float:
    """The newest modification time of the compiler's sources (and the language's)."""
    import stride.compiler
    import stride.dsl

    roots = [Path(stride.compiler.__file__).parent, Path(stride.dsl.__file__).parent]
    return max(f.stat().st_mtime for root in roots for f in root.rglob("*")
               if f.suffix in (".py", ".lark", ".j2"))


def _fresh(json_path: Path, digest: str) -> bool:
    """A cached controller is reused while its mission is unchanged (same SHA-256) and no
    compiler source is newer than it (a changed lowering would give another game)."""
    try:
        meta = json.loads(json_path.read_text(encoding="utf-8"))
        same = bool(meta["stride"]["provenance"]["source_sha256"] == digest)
        return same and json_path.stat().st_mtime >= _compiler_mtime()
    except (OSError, ValueError, KeyError, TypeError):
        return False


def machine_of(info: ControllerInfo, game: Game) -> Machine | None:
    """The emitted table read back as a :class:`Machine` over ``game``'s variables, or None
    when its variables (names, owners) are not the game's; every value is then checked
    against the game's domains when the columns are read."""
    by_name = {v.name: v for v in info.variables}
    if sorted(by_name) != sorted(v.name for v in game.variables):
        return None
    inputs = tuple(v.name for v in info.inputs)
    outputs = tuple(v.name for v in info.outputs)
    env = {v.name for v in game.variables if v.owner == "env"}
    if set(inputs) != env or set(outputs) != {v.name for v in game.variables} - env:
        return None
    order = [v.name for v in game.variables]
    values = []
    for n in range(info.num_nodes):
        full = {**info.inputs_of(n), **info.outputs_of(n)}
        values.append(tuple(full[k] for k in order))
    edges = []
    for n in range(info.num_nodes):
        row = [(tuple(lbl[k] for k in inputs), s)
               for lbl, s in zip(info.edge_inputs(n), info.trans[n], strict=True)]
        edges.append(tuple(sorted(row, key=lambda e: repr(e[0]))))
    return Machine(tuple(game.variables), inputs, outputs, tuple(values), tuple(info.goal),
                   tuple(edges), tuple(info.initial), info.transient)


def _recertified(json_path: Path, game: Game, progress: Progress | None) -> bool:
    """True when the cached controller at ``json_path`` is a certified strategy for ``game``."""
    try:
        info = read_info(json_path)
    except ControllerError:
        return False
    machine = machine_of(info, game)
    if machine is None:
        if progress:
            progress(f"{json_path.name}: its variables are not the current game's")
        return False
    sem = str(info.metadata.get("provenance", {}).get("init_semantics", "forall-exists"))
    t0 = time.perf_counter()
    try:
        certify(game, machine, InitSemantics(sem))
    except (CertificationError, ValueError) as err:
        if progress:
            progress(f"{json_path.name} does not certify against the current game: "
                     f"{str(err).splitlines()[0]}")
        return False
    if progress:
        progress(f"reusing {json_path.name}: re-certified against the current game in "
                 f"{time.perf_counter() - t0:.1f} s")
    return True


def planners(path: str | Path, directory: str | Path, backend: str = "python",
             progress: Progress | None = None, reuse: bool = False,
             restart_table: bool = True) -> Planners:
    """Compile (or reuse) both controllers of the mission at ``path`` under ``directory``
    (``reuse``: keep a stale cached controller if it certifies against the current game;
    ``restart_table``: build the walks' restart table with them, :func:`build_restart_table`
    — False leaves it to the walks, as before issue #8's session 5)."""
    mission, digest = read_mission(path)
    nav_game = lower(mission)
    act_game, spec = lower_action_mission(mission)
    out = Path(directory)
    result: dict[str, Controller] = {}
    nodes: dict[str, int] = {}
    seconds: dict[str, float] = {}
    for role, game in (("navigation", nav_game), ("action", act_game)):
        name = f"{mission.name}_{role}"
        json_path = out / name / f"{name}.json"
        if not _fresh(json_path, digest) and not (
                reuse and json_path.exists() and _recertified(json_path, game, progress)):
            if progress:
                progress(f"synthesising the {role} planner ({name}) …")
            t0 = time.perf_counter()
            comp = compile_game(game, name, Provenance(source=str(path), source_sha256=digest),
                                ordering=ACTION_ORDERING if role == "action" else "auto",
                                progress=progress)
            seconds[role] = time.perf_counter() - t0
            write(comp.files, out / name)
        ctrl = load(json_path, backend)
        if role == "action":
            ctrl = ActionController(ctrl, spec)
        result[role] = ctrl
        nodes[role] = ctrl.info.num_nodes
    restart.load(out)
    act_json = out / f"{mission.name}_action" / f"{mission.name}_action.json"
    t0 = time.perf_counter()
    if restart_table and build_restart_table(mission, spec, result["action"].info, act_json,
                                             out, progress):
        seconds["restart_table"] = time.perf_counter() - t0
    return Planners(mission, spec, result["navigation"], result["action"], nodes, seconds, out)


def build_restart_table(mission: Mission, spec: ActionSpec, info: ControllerInfo,
                        json_path: Path, directory: Path, progress: Progress | None = None
                        ) -> bool:
    """Decide, with the planners, every standing state of every walk the action planner may
    command after a stand (:func:`.preview.standing_walks`, padded as the walker plans them)
    and keep the table beside the planners, so that the first walk of a fresh directory does
    not decide them as it goes; skipped when the table already holds them for this very
    controller (its JSON's SHA-256).  Returns whether it built."""
    from stride.runtime.hierarchy.preview import standing_walks
    from stride.runtime.hierarchy.walker import HORIZON, padded

    agent = mission.agents[0] if mission.agents else None
    if agent is None or agent.keyframes is None or agent.keyframes not in mission.keyframes:
        return False
    try:
        tag = hashlib.sha256(json_path.read_bytes()).hexdigest()
    except OSError:
        return False
    if restart.built(tag):
        return False
    params = mission.keyframes[agent.keyframes].library.to_params()  # type: ignore[attr-defined]
    walks = [(tuple(padded(kfs, HORIZON, params.middle_step_length)),
              -1 if stance == "left" else 1)
             for kfs, stance in standing_walks(info, spec, HORIZON)]
    walks = sorted(set(walks))
    if progress:
        progress(f"deciding the restart table: {len(walks)} walks after a stand …")
    restart.build(params, walks, tag)
    try:
        restart.save(directory)
    except OSError:  # a read-only directory: the table is only a cache
        pass
    return True
