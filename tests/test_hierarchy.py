"""The online hierarchy (runtime/hierarchy) on a small world: both controllers synthesised,
certified and emitted, then walked for hypothesis-drawn obstacle paths.  The guarantees of the
synthesised layers must hold on every path: no coarse collision (robot and obstacle never share
a cell), every crossing is the one the navigation planner asked for and lands where it says,
the action planner's assumptions are never broken (every outcome the middle level reports is
one the game models).  The continuous layer's own checks (CoM clearance, Definition 2.1.3,
Theorems 2.1.1-2.1.2 per step) are reported by the run and by `stride simulate`; on this world
they hold for every unpushed run (asserted below); with pushes a recovery step can still end
beyond b_safety, so those runs assert the synthesised layers' guarantees only."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from stride.runtime.hierarchy import RunConfig, planners, run

MISSION = """mission hier
world w {
  cell 1.2 m
  fine 12 x 12
  map \"\"\"
    .....
    .#.#.
    .....
  \"\"\"
}
obstacle bot {
  start (3, 2)
  moves 1
  avoids stopped robot
  eventually leaves beyond 2 cells
}
keyframes kf {
  step_length s1 0.1 m, s2 0.12 m, m1 0.15 m, m2 0.18 m
  heading left 22.5 deg, none 0 deg, right -22.5 deg
  step_height flat 0 m
  lateral dy1 0.05 m, dy2 0.14 m
  b_safety 0.2 m
}
agent cassie : biped {
  start (0, 0) heading east
  no uturns
  keyframes kf
  task visit (3, 0) then (0, 2) forever
}
"""


@pytest.fixture(scope="module")
def mission_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("hier")
    (d / "hier.stride").write_text(MISSION)
    return d


@pytest.fixture(scope="module")
def compiled(mission_dir: Path):
    return planners(mission_dir / "hier.stride", mission_dir / "controllers")


STRUCTURAL = ("crossed", "navigation planner puts", "assumptions were broken", "models ±1")


@pytest.mark.slow
@settings(max_examples=3, deadline=None)
@given(seed=st.integers(0, 10_000), push=st.sampled_from([0.0, 0.2]))
def test_hierarchy_runs_are_collision_free(compiled, seed: int, push: float) -> None:
    log = run(compiled, RunConfig(steps=80, seed=seed, push_rate=push))
    assert log.steps == 80
    assert log.coarse_collisions == []
    structural = [v for v in log.violations if any(s in v for s in STRUCTURAL)]
    assert structural == []
    assert log.navigation_steps > 5  # (not every obstacle path makes the robot turn: the
    # seeded runs below check that turning runs are exercised)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_every_step_of_an_unpushed_run_is_inside_the_safety_criteria(compiled, seed: int
                                                                      ) -> None:
    """Without pushes every walking step of the small world keeps its foot within b_safety
    of the waypoint (Definition 2.1.3) and passes Theorems 2.1.1-2.1.2; no CoM collision."""
    log = run(compiled, RunConfig(steps=80, seed=seed, push_rate=0.0))
    assert log.steps == 80 and log.turns > 0
    assert log.over_b_safety == 0
    assert log.max_reach <= compiled.mission.keyframes["kf"].library.b_safety
    assert log.violations == [] and log.collisions == [] and log.coarse_collisions == []
    assert log.ok


@pytest.mark.slow
def test_controllers_are_certified_and_reused(compiled, tmp_path: Path) -> None:
    assert compiled.nodes["action"] > 100 and compiled.nodes["navigation"] > 10
    # both JSON files carry the certified controller; a second call reuses them
    again = planners(Path(compiled.mission.file), Path(compiled.mission.file).parent /
                     "controllers")
    assert again.seconds == {}
    assert again.nodes == compiled.nodes


def test_simulate_renders_the_run_in_mujoco(compiled, mission_dir: Path, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """`stride simulate --render DIR`: the first run played in MuJoCo with a collision check
    every frame, PNG frames and a video written (skipped only where no offscreen GL works)."""
    from stride.runtime.robots.render import rendering_available

    from stride.cli import main

    ok, why = rendering_available()
    if not ok:
        pytest.skip(f"no offscreen OpenGL here: {why}")
    render = tmp_path / "render"
    main(["simulate", str(mission_dir / "hier.stride"), "--paths", "1", "--steps", "4",
          "--controllers", str(mission_dir / "controllers"), "-o", str(tmp_path / "sim"),
          "--render", str(render), "-q"])
    out = capsys.readouterr().out
    assert "(0 MuJoCo contacts between robots and walls/obstacles)" in out
    frames = sorted(render.glob("frame_*.png"))
    assert len(frames) > 10 and all(f.stat().st_size > 1000 for f in frames)
    assert any(v.stat().st_size > 1000 for v in [*render.glob("*.mp4"), *render.glob("*.gif")])


def _start_inputs(spec, info) -> dict[str, object]:
    """The action controller's inputs at the robot's start: standing on the left foot, nominal
    outcomes, no request yet (no crossing flags: ``spec.with_crossings`` adds them)."""
    x, y, h = spec.start
    cur: dict[str, object] = {"x": x, "y": y, "heading": h, "stance": "left",
                              "t_nd": "nominal", "lateral": "none", "req": "stop",
                              "prev": spec.start_side}
    if "terrain" in {v.name for v in info.inputs}:
        cur["terrain"] = spec.start_terrain
    return cur


def test_preview_is_what_the_action_planner_then_commands(compiled) -> None:
    """preview.keyframes reads the next actions off the table without stepping it: a nominal
    rollout of the same controller commands exactly the previewed actions, in order."""
    from stride.runtime.controller import load
    from stride.runtime.hierarchy import preview

    spec = compiled.spec
    info = compiled.action.info
    steps, turns = dict(spec.steps), {n: th for n, _, th in spec.turns}
    checked = 0
    for req in ("east", "south"):
        ctrl = load(info.path, "python")
        cur = spec.with_crossings(None, _start_inputs(spec, info))
        out = ctrl.init(cur)
        cur["req"] = req
        actions: list[tuple[float, float] | None] = []  # None: standing
        previews: list[list[tuple[float, float]]] = []
        for _ in range(60):
            if str(out["step"]) == "stand":
                actions.append(None)
                previews.append([])
            else:
                actions.append((steps[str(out["step"])], turns[str(out["turn"])]))
                previews.append(preview.keyframes(info, ctrl.node, spec, cur, 4))
                x2, y2, h2, st, crossed = preview.advance(
                    spec, int(str(cur["x"])), int(str(cur["y"])), int(str(cur["heading"])),
                    str(cur["stance"]), str(out["step"]), str(out["turn"]))
                if crossed:
                    break
                cur.update(x=x2, y=y2, heading=h2, stance=st)
            for flag in ("wrap_x", "wrap_y"):
                if flag in cur:
                    cur[flag] = "none"
            out = ctrl.step(cur)
        for k, pv in enumerate(previews):
            if pv:
                assert actions[k + 1:k + 1 + len(pv)] == pv
                checked += 1
    assert checked > 0


def test_a_cached_planner_is_recertified_against_the_current_game(compiled) -> None:
    """--reuse: the emitted table read back as a machine certifies against the game the
    lowering builds now; a game with other variables is refused (None), not trusted."""
    import dataclasses

    from stride.compiler.abstractions.action import lower_action_mission
    from stride.compiler.certify import certify
    from stride.runtime.hierarchy.controllers import machine_of

    game, _ = lower_action_mission(compiled.mission)
    machine = machine_of(compiled.action.info, game)
    assert machine is not None and machine.num_nodes == compiled.nodes["action"]
    certify(game, machine)
    renamed = dataclasses.replace(game.variables[0], name="renamed")
    other = dataclasses.replace(game, variables=(renamed, *game.variables[1:]), _index={})
    assert machine_of(compiled.action.info, other) is None


def test_the_walks_after_a_stand_are_what_the_action_planner_commands(compiled) -> None:
    """preview.walk says where a preview ends; after a crossing that the planner answers with a
    stand, preview.after_stand gives the walk it then commands (stepped here: same request,
    nominal outcomes) — what the keyframe decision maker plans the stand for."""
    from stride.runtime.controller import load
    from stride.runtime.hierarchy import preview

    spec = compiled.spec
    info = compiled.action.info
    steps, turns = dict(spec.steps), {n: th for n, _, th in spec.turns}
    staired = "terrain" in {v.name for v in info.inputs}
    checked = 0
    for req in ("east", "south"):
        ctrl = load(info.path, "python")
        cur = _start_inputs(spec, info)
        out = ctrl.init(spec.with_crossings(None, cur))
        cur["req"] = req
        last = spec.with_crossings(None, cur)
        for _ in range(60):
            if str(out["step"]) == "stand":
                out = ctrl.step(spec.with_crossings(last, cur))
                continue
            pv = preview.walk(info, ctrl.node, spec, last, 4)
            assert pv.end in ("limit", "crossing", "stand", "table")
            if pv.end != "crossing":
                x2, y2, h2, st, _ = preview.advance(
                    spec, int(str(cur["x"])), int(str(cur["y"])), int(str(cur["heading"])),
                    str(cur["stance"]), str(out["step"]), str(out["turn"]))
                cur.update(x=x2, y=y2, heading=h2, stance=st)
                last = spec.with_crossings(last, cur)
                out = ctrl.step(last)
                continue
            # walk the previewed steps up to the crossing, then cross with the same request
            for i in range(len(pv.keyframes) + 1):
                x2, y2, h2, st, _ = preview.advance(
                    spec, int(str(cur["x"])), int(str(cur["y"])), int(str(cur["heading"])),
                    str(cur["stance"]), str(out["step"]), str(out["turn"]))
                cur.update(x=x2, y=y2, heading=h2, stance=st)
                if i < len(pv.keyframes):
                    last = spec.with_crossings(last, cur)
                    out = ctrl.step(last)
            assert pv.side is not None
            cur.update(prev=pv.side)
            futures = preview.after_stand(info, pv, spec, [req], spec.start_terrain
                                          if staired else None, 8)
            out = ctrl.step(spec.with_crossings(last, cur))
            last = spec.with_crossings(last, cur)
            if str(out["step"]) != "stand":
                assert futures == []  # walked on: no stand to plan for
                break
            while str(out["step"]) == "stand":
                last = dict(last, wrap_x="none", wrap_y="none")
                out = ctrl.step(last)
            walked = []
            while len(walked) < len(futures[0]) and str(out["step"]) != "stand":
                walked.append((steps[str(out["step"])], turns[str(out["turn"])]))
                x2, y2, h2, st, crossed = preview.advance(
                    spec, int(str(last["x"])), int(str(last["y"])), int(str(last["heading"])),
                    str(last["stance"]), str(out["step"]), str(out["turn"]))
                if crossed:
                    break
                last = dict(last, x=x2, y=y2, heading=h2, stance=st, wrap_x="none",
                            wrap_y="none")
                out = ctrl.step(last)
            assert futures == [tuple(walked)]
            checked += 1
            break
    assert checked > 0


def test_the_restart_table_is_built_with_the_planners(compiled, monkeypatch) -> None:
    """planners() decides every standing state of every walk the action planner may command
    after a stand (preview.standing_walks, padded as the walker plans them) and keeps them
    beside the planners: each is then answered without searching, and the table names the
    action controller it was built for (a second planners() call builds nothing)."""
    import hashlib

    from stride.runtime.hierarchy.preview import standing_walks
    from stride.runtime.hierarchy.walker import HORIZON, padded
    from stride.runtime.locomotion import restart

    p = compiled.mission.keyframes["kf"].library.to_params()
    walks = standing_walks(compiled.action.info, compiled.spec, HORIZON)
    assert walks and all(stance in ("left", "right") and 0 < len(kfs) <= HORIZON
                         for kfs, stance in walks)
    act = compiled.directory / "hier_action" / "hier_action.json"
    assert restart.built(hashlib.sha256(act.read_bytes()).hexdigest())
    assert (compiled.directory / restart.TABLE).exists()
    monkeypatch.setattr(restart, "walkable_from", lambda *a, **k: pytest.fail("searched"))
    ks = list(range(len(restart.reach_grid(p))))
    for kfs, stance in walks:
        fut = tuple(padded(kfs, HORIZON, p.middle_step_length))
        restart.restarts_from(p, fut, -1 if stance == "left" else 1, ks)
