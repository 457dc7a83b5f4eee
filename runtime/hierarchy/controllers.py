"""The two synthesised controllers of a mission — navigation planner and action planner —
compiled (solve → extract → minimise → certify → emit) into a directory and reused while the
mission file is unchanged (the JSON's provenance records the mission's SHA-256)."""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from stride.compiler.abstractions import lower
from stride.compiler.abstractions.action import ActionSpec, lower_action_mission
from stride.compiler.emit import Provenance, write
from stride.compiler.emit.build import compile_game
from stride.dsl.check import Mission, parse_mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.runtime.controller import Controller, load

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


def planners(path: str | Path, directory: str | Path, backend: str = "python",
             progress: Progress | None = None) -> Planners:
    """Compile (or reuse) both controllers of the mission at ``path`` under ``directory``."""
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
        if not _fresh(json_path, digest):
            if progress:
                progress(f"synthesising the {role} planner ({name}) …")
            t0 = time.perf_counter()
            comp = compile_game(game, name, Provenance(source=str(path), source_sha256=digest),
                                progress=progress)
            seconds[role] = time.perf_counter() - t0
            write(comp.files, out / name)
        ctrl = load(json_path, backend)
        result[role] = ctrl
        nodes[role] = ctrl.info.num_nodes
    return Planners(mission, spec, result["navigation"], result["action"], nodes, seconds)
