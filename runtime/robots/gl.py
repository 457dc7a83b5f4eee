"""Choosing MuJoCo's offscreen OpenGL back end (``MUJOCO_GL``) by what works.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` is first imported, so the choice has to be
made before that and without importing it here. :func:`configure` (called when
``stride.runtime.robots`` is imported) leaves a value the user set alone; otherwise it tries,
each in a child process, to create a small GL context with EGL (GPU or Mesa's EGL), then
OSMesa (software), and sets ``MUJOCO_GL`` to the first that works, or to ``disable`` when none
does. The outcome and the reason are kept in :data:`STATUS`. If ``mujoco`` was imported first
(so it has bound its default back end), the probe still runs and :func:`adopt_late` swaps the
working back end's context class into MuJoCo's renderer before the first frame.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass

CANDIDATES = ("egl", "osmesa")
_PROBE = (
    "from mujoco.rendering.classic import gl_context as g\n"
    "c = g.GLContext(8, 8)\n"
    "c.make_current()\n"
    "print('ok', flush=True)\n"
    "import os; os._exit(0)\n"  # skip OSMesa's noisy teardown
)


@dataclass(frozen=True)
class GlStatus:
    """``backend`` is the ``MUJOCO_GL`` value in force, ``usable`` whether rendering can work,
    ``reason`` how it was decided (or why nothing works)."""

    backend: str
    usable: bool
    reason: str


STATUS = GlStatus(os.environ.get("MUJOCO_GL", ""), True, "not configured yet")


def probe(backend: str, timeout: float = 30.0) -> tuple[bool, str]:
    """Whether a MuJoCo GL context can be created with ``MUJOCO_GL=backend`` (child process)."""
    env = dict(os.environ, MUJOCO_GL=backend)
    if backend == "osmesa":
        env.setdefault("PYOPENGL_PLATFORM", "osmesa")
    elif backend == "egl":
        env.setdefault("PYOPENGL_PLATFORM", "egl")
    try:
        done = subprocess.run(
            [sys.executable, "-c", _PROBE],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return False, f"{backend}: probe failed to run ({exc})"
    if done.returncode == 0 and done.stdout.startswith("ok"):
        return True, f"{backend}: a GL context was created"
    last = (done.stderr.strip().splitlines() or ["no output"])[-1]
    return False, f"{backend}: {last}"


def configure() -> GlStatus:
    """Set ``MUJOCO_GL`` if it is unset and ``mujoco`` is not imported yet (see module doc)."""
    global STATUS
    current = os.environ.get("MUJOCO_GL")
    if current is not None:
        STATUS = GlStatus(
            current,
            current.lower() not in ("disable", "disabled", "off", "0"),
            f"MUJOCO_GL={current!r} was set by the environment",
        )
        return STATUS
    late = "mujoco" in sys.modules  # too late for MUJOCO_GL: see adopt_late()
    failures = []
    for backend in CANDIDATES:
        ok, why = probe(backend)
        if ok:
            if late:
                STATUS = GlStatus(
                    backend,
                    True,
                    why + " (mujoco was imported first: the back end is swapped in when rendering)",
                )
                return STATUS
            os.environ["MUJOCO_GL"] = backend
            if backend == "osmesa":
                os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
            STATUS = GlStatus(backend, True, why)
            return STATUS
        failures.append(why)
    if not late:
        os.environ["MUJOCO_GL"] = "disable"
    STATUS = GlStatus("disable", False, "no offscreen OpenGL works here: " + "; ".join(failures))
    return STATUS


def adopt_late() -> None:
    """When ``mujoco`` was imported before :func:`configure` ran (so it bound its default GL
    back end), install the probed back end's context class in MuJoCo's renderer instead."""
    if os.environ.get("MUJOCO_GL") == STATUS.backend or not STATUS.usable:
        return
    from mujoco.rendering.classic import gl_context

    if STATUS.backend == "egl":
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
        from mujoco.egl import GLContext
    elif STATUS.backend == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
        from mujoco.osmesa import GLContext
    else:
        return
    gl_context.GLContext = GLContext
    os.environ["MUJOCO_GL"] = STATUS.backend
