"""Damped-least-squares inverse kinematics with loop closures, joint limits and two priorities.

Each iteration linearises the tasks at ``q`` and takes one prioritised damped-least-squares
step (Chiaverini's singularity-robust inverse, with the null-space projection of Siciliano and
Slotine):

    primary   (loops, feet, CoM, pelvis height):   J1 dq = e1
    secondary (pelvis orientation, posture):       J2 dq = e2, only inside null(J1)

    J#   = J^T (J J^T + lambda^2 I)^-1
    dq1  = J1# e1
    N1   = I - J1# J1
    dq   = dq1 + N1 (J2 N1)# (e2 - J2 dq1)
    q   <- q (+) dq                         (``pinocchio.integrate``: quaternions stay unit)

Loop closures are position constraints ``p_a(q) = p_b(q)`` (ball joints) with Jacobian
``J_a - J_b``, ``J_x = J_lin - [x - o]_x J_ang`` for a point ``x`` of a joint with origin ``o``.
Foot tasks are full poses (position and orientation, so a flat target keeps the foot flat),
with the orientation error ``log3(R_target R^T)`` in the world frame, except for
line-contact feet (Cassie's: a narrow foot with no ankle roll touches the ground along a line):
there only the direction of the contact line (the frame's x axis) is a target, with the error
``x_f x x_t`` in the plane normal to ``x_f``; the roll about that line is left free, since with
5-joint legs two flat-rolled feet could only stand at one fixed lateral separation.

Joint limits are handled by an active set: a joint at a limit that the step would push further
out is taken out of that step (its Jacobian column zeroed) and the step recomputed; a joint that
overshoots is clamped to its range. Locked joints (Cassie's stiff springs)
never move.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from stride.runtime.robots.pinocchio_model import PinocchioRobot
from stride.runtime.robots.transforms import Matrix, transform, yaw_matrix

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_UP = np.array([0.0, 0.0, 1.0])


def flat_pose(position: object, yaw: float = 0.0) -> Matrix:
    """A world pose at ``position`` with z up and heading ``yaw``: a foot flat on the ground."""
    return transform(yaw_matrix(yaw), position)


@dataclass(frozen=True)
class IkTargets:
    """What one frame of motion asks for.

    ``feet`` maps frame names (e.g. ``left-sole``) to world poses; frames not named are free.
    Each foot target's x axis is its heading along the ground. ``com`` is the centre-of-mass
    position (or just its ``x, y``: two numbers); ``root_height`` the height of the root frame;
    ``root_rotation`` a secondary target for the root orientation (defaults to upright, with
    the heading of the mean foot yaw when feet are given)."""

    feet: Mapping[str, Matrix] = field(default_factory=dict)
    com: Matrix | None = None
    root_height: float | None = None
    root_rotation: Matrix | None = None


@dataclass(frozen=True)
class IkResult:
    """The configuration found and its residuals (metres and radians, worst case)."""

    q: Matrix
    iterations: int
    converged: bool
    com_error: float
    foot_position_error: float
    foot_orientation_error: float
    loop_error: float
    root_height_error: float
    limit_violation: float
    clamped: tuple[str, ...]

    def summary(self) -> str:
        return (
            f"{'converged' if self.converged else 'NOT converged'} in {self.iterations} "
            f"iterations: CoM {self.com_error:.2e} m, feet {self.foot_position_error:.2e} m / "
            f"{self.foot_orientation_error:.2e} rad, loops {self.loop_error:.2e} m, "
            f"limits {self.limit_violation:.2e}"
        )


def _skew(v: Matrix) -> Matrix:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class InverseKinematics:
    """Prioritised DLS inverse kinematics for a floating-base robot with loop closures.

    ``root_frame`` is the frame whose height and orientation the tasks refer to;
    ``posture`` the configuration the secondary task pulls toward (default: the start of each
    solve); ``tolerance`` the primary residual norm at which a solve stops."""

    def __init__(
        self,
        robot: PinocchioRobot,
        *,
        root_frame: str | None = None,
        damping: float = 1e-12,
        secondary_damping: float = 1e-2,
        posture_weight: float = 0.05,
        max_iterations: int = 60,
        tolerance: float = 1e-10,
        max_step: float = 0.3,
        line_contact: Iterable[str] = (),
    ) -> None:
        self.robot = robot
        model = robot.model
        self.root_frame = root_frame or robot.tree.bodies[0].name
        if self.root_frame not in robot.frame:
            raise KeyError(f"robot {robot.tree.name!r} has no frame {self.root_frame!r}")
        self.damping = damping
        self.secondary_damping = secondary_damping
        self.posture_weight = posture_weight
        self.max_iterations = max_iterations
        self.tolerance = tolerance
        self.max_step = max_step
        self.line_contact = frozenset(line_contact)
        unknown = sorted(self.line_contact - set(robot.frame))
        if unknown:
            raise KeyError(
                f"line_contact names frames {unknown} that robot {robot.tree.name!r} does not have"
            )
        self.posture: Matrix | None = None
        self.trace: list[float] | None = None  # primary residual per iteration, when a list
        # 1-dof joints with limits: (name, idx_q, idx_v, lower, upper)
        self._limited: list[tuple[str, int, int, float, float]] = []
        self._locked_v: list[int] = []
        for body in robot.tree.bodies:
            joint = body.joint
            if joint.kind in ("revolute", "prismatic"):
                iq, iv = robot.idx_q[joint.name], robot.idx_v[joint.name]
                if joint.locked:
                    self._locked_v.append(iv)
                elif joint.limited:
                    lower, upper = joint.lower, joint.upper
                    assert lower is not None and upper is not None  # limited says so
                    self._limited.append((joint.name, iq, iv, float(lower), float(upper)))
        self._root_free = robot.tree.bodies[0].joint.kind == "free"
        self._nv = int(model.nv)

    # -- task assembly -------------------------------------------------------------------
    def _point_jacobian(self, joint: int, point_world: Matrix) -> Matrix:
        jac = pin.getJointJacobian(self.robot.model, self.robot.data, joint, _WORLD)
        origin = self.robot.data.oMi[joint].translation
        return np.asarray(jac[:3] - _skew(point_world - origin) @ jac[3:], dtype=float)

    def _primary(self, q: Matrix, targets: IkTargets) -> tuple[Matrix, Matrix, dict[str, float]]:
        robot, model, data = self.robot, self.robot.model, self.robot.data
        rows: list[Matrix] = []
        errs: list[Matrix] = []
        res = {"loop": 0.0, "foot_p": 0.0, "foot_r": 0.0, "com": 0.0, "height": 0.0}
        for loop in robot.loops:
            pa = data.oMi[loop.joint_a].act(loop.point_a)
            pb = data.oMi[loop.joint_b].act(loop.point_b)
            rows.append(
                self._point_jacobian(loop.joint_a, pa) - self._point_jacobian(loop.joint_b, pb)
            )
            errs.append(pb - pa)
            res["loop"] = max(res["loop"], float(np.linalg.norm(pb - pa)))
        for name, target in targets.feet.items():
            fid = robot.frame[name]
            placement = data.oMf[fid]
            jac = pin.getFrameJacobian(model, data, fid, _WORLD)
            ep = target[:3, 3] - placement.translation
            rows.append(jac[:3])
            errs.append(ep)
            res["foot_p"] = max(res["foot_p"], float(np.linalg.norm(ep)))
            if name in self.line_contact:
                # only the direction of the contact line (the frame's x axis) is a target
                xf, xt = placement.rotation[:, 0], target[:3, 0]
                b1 = _UP - (_UP @ xf) * xf
                b1 /= np.linalg.norm(b1)
                basis = np.vstack([b1, np.cross(xf, b1)])
                rows.append(basis @ jac[3:])
                er = basis @ np.cross(xf, xt)
            else:
                rows.append(jac[3:])
                er = pin.log3(target[:3, :3] @ placement.rotation.T)
            errs.append(er)
            res["foot_r"] = max(res["foot_r"], float(np.linalg.norm(er)))
        if targets.com is not None:
            jcom = pin.jacobianCenterOfMass(model, data, q, False)
            com = np.asarray(targets.com, dtype=float)
            ec = com - data.com[0][: com.size]
            rows.append(jcom[: com.size])
            errs.append(ec)
            res["com"] = float(np.linalg.norm(ec))
        if targets.root_height is not None:
            fid = robot.frame[self.root_frame]
            jac = pin.getFrameJacobian(model, data, fid, _WORLD)
            eh = float(targets.root_height) - float(data.oMf[fid].translation[2])
            rows.append(jac[2:3])
            errs.append(np.array([eh]))
            res["height"] = abs(eh)
        if not rows:
            return np.zeros((0, self._nv)), np.zeros(0), res
        return np.vstack(rows), np.concatenate(errs), res

    def _secondary(self, q: Matrix, targets: IkTargets, posture: Matrix) -> tuple[Matrix, Matrix]:
        robot, model, data = self.robot, self.robot.model, self.robot.data
        rows: list[Matrix] = []
        errs: list[Matrix] = []
        rotation = targets.root_rotation
        if rotation is None:
            yaws = [np.arctan2(t[1, 0], t[0, 0]) for t in targets.feet.values()]
            heading = (
                float(np.arctan2(np.mean(np.sin(yaws)), np.mean(np.cos(yaws)))) if yaws else 0.0
            )
            rotation = yaw_matrix(heading)
        fid = robot.frame[self.root_frame]
        jac = pin.getFrameJacobian(model, data, fid, _WORLD)
        rows.append(jac[3:])
        errs.append(pin.log3(rotation @ data.oMf[fid].rotation.T))
        start = 6 if self._root_free else 0
        weight = self.posture_weight
        diff = pin.difference(model, q, posture)
        eye = np.eye(self._nv)[start:]
        rows.append(weight * eye)
        errs.append(weight * diff[start:])
        return np.vstack(rows), np.concatenate(errs)

    # -- solving -------------------------------------------------------------------------
    @staticmethod
    def _dls(jac: Matrix, damping: float) -> Matrix:
        """``J^T (J J^T + damping I)^-1``."""
        gram = jac @ jac.T
        gram[np.diag_indices_from(gram)] += damping
        return np.asarray(np.linalg.solve(gram, jac).T, dtype=float)

    def _step(
        self, q: Matrix, targets: IkTargets, posture: Matrix, j1: Matrix, e1: Matrix, mask: Matrix
    ) -> Matrix:
        """One prioritised DLS step; joints at a limit that the step would push further out are
        removed from it (active set) and the step recomputed."""
        j2, e2 = self._secondary(q, targets, posture)
        active = mask.copy()
        dq = np.zeros(self._nv)
        for _ in range(4):
            a1, a2 = j1 * active, j2 * active
            if a1.shape[0]:
                # Sugihara's damping: large far from the solution, vanishing near it
                pinv1 = self._dls(a1, self.damping + float(e1 @ e1))
                dq = pinv1 @ e1
                null = np.eye(self._nv) - pinv1 @ a1
            else:
                dq = np.zeros(self._nv)
                null = np.eye(self._nv)
            dq = dq + null @ (self._dls(a2 @ null, self.secondary_damping) @ (e2 - a2 @ dq))
            dq *= active
            blocked = [
                iv
                for _, iq, iv, lo, hi in self._limited
                if active[iv]
                and ((q[iq] <= lo + 1e-12 and dq[iv] < 0) or (q[iq] >= hi - 1e-12 and dq[iv] > 0))
            ]
            if not blocked:
                break
            active[blocked] = 0.0
        step = float(np.max(np.abs(dq))) if dq.size else 0.0
        if step > self.max_step:
            dq *= self.max_step / step
        return dq

    def solve(self, targets: IkTargets, q0: Matrix) -> IkResult:
        """Solve for one frame starting from ``q0`` (warm-start with the previous frame)."""
        robot, model, data = self.robot, self.robot.model, self.robot.data
        q = np.array(q0, dtype=float)
        if q.shape != (model.nq,):
            raise ValueError(
                f"q0 has shape {q.shape}; robot {robot.tree.name!r} needs ({model.nq},)"
            )
        for name in targets.feet:
            if name not in robot.frame:
                raise KeyError(
                    f"IK target names frame {name!r}; robot {robot.tree.name!r} has "
                    f"{sorted(robot.frame)}"
                )
        posture = self.posture if self.posture is not None else q.copy()
        mask = np.ones(self._nv)
        mask[self._locked_v] = 0.0
        clamped: list[str] = []
        iterations = 0
        res: dict[str, float] = {}
        converged = False
        for iterations in range(1, self.max_iterations + 2):
            pin.forwardKinematics(model, data, q)
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            j1, e1, res = self._primary(q, targets)
            if self.trace is not None:
                self.trace.append(float(np.linalg.norm(e1)))
            if float(np.linalg.norm(e1)) < self.tolerance or iterations > self.max_iterations:
                converged = float(np.linalg.norm(e1)) < max(self.tolerance, 1e-9)
                break
            dq = self._step(q, targets, posture, j1, e1, mask)
            q = pin.integrate(model, q, dq)
            for name, iq, _, lo, hi in self._limited:
                if q[iq] < lo or q[iq] > hi:
                    q[iq] = min(max(q[iq], lo), hi)
                    if name not in clamped:
                        clamped.append(name)
        violation = max(
            (max(lo - q[iq], q[iq] - hi, 0.0) for _, iq, _, lo, hi in self._limited), default=0.0
        )
        return IkResult(
            q,
            iterations,
            converged,
            res["com"],
            res["foot_p"],
            res["foot_r"],
            res["loop"],
            res["height"],
            float(violation),
            tuple(clamped),
        )

    def track(self, frames: Iterable[IkTargets], q0: Matrix) -> list[IkResult]:
        """Solve a sequence of frames, each warm-started from the previous solution, with the
        posture target fixed at ``q0`` (unless :attr:`posture` is set)."""
        results: list[IkResult] = []
        q = np.array(q0, dtype=float)
        saved = self.posture
        if self.posture is None:
            self.posture = q.copy()
        try:
            for targets in frames:
                result = self.solve(targets, q)
                results.append(result)
                q = result.q
        finally:
            self.posture = saved
        return results
