"""Generic inverse kinematics on MuJoCo Jacobians (damped least squares), and pose helpers.

:func:`solve_ik` moves a chosen set of hinge/slide joints so that a site reaches a target
position and, optionally, orientation. It is used for the demonstrating human's arms
(:mod:`baxter_imitate.world.human`) and for Baxter's arms. It works on a scratch
:class:`mujoco.MjData` (pass one to reuse it), so the caller's ``data`` is never modified.

Quaternions are MuJoCo's: ``(w, x, y, z)``, unit norm. The helpers below wrap MuJoCo's own
``mju_*`` routines rather than re-deriving the maths.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import mujoco
import numpy as np

# --------------------------------------------------------------------------------------
# Quaternion and pose helpers (thin wrappers around mujoco.mju_*).
# --------------------------------------------------------------------------------------


def quat_from_mat(mat) -> np.ndarray:
    """Return the unit quaternion ``(w, x, y, z)`` of a 3x3 rotation matrix (row-major)."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(mat, dtype=float).reshape(9))
    return quat


def mat_from_quat(quat) -> np.ndarray:
    """Return the 3x3 rotation matrix of a quaternion ``(w, x, y, z)`` (normalised first)."""
    q = np.asarray(quat, dtype=float).copy()
    mujoco.mju_normalize4(q)
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, q)
    return mat.reshape(3, 3)


def quat_mul(a, b) -> np.ndarray:
    """Return the quaternion product ``a * b`` (apply ``b`` first, then ``a``)."""
    res = np.empty(4)
    mujoco.mju_mulQuat(res, np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    return res


def quat_conj(quat) -> np.ndarray:
    """Return the conjugate (the inverse, for a unit quaternion)."""
    res = np.empty(4)
    mujoco.mju_negQuat(res, np.asarray(quat, dtype=float))
    return res


def quat_from_axis_angle(axis, angle: float) -> np.ndarray:
    """Return the quaternion of a rotation by ``angle`` radians about ``axis`` (normalised)."""
    ax = np.asarray(axis, dtype=float).copy()
    norm = np.linalg.norm(ax)
    if norm == 0.0:
        raise ValueError("rotation axis must be non-zero")
    res = np.empty(4)
    mujoco.mju_axisAngle2Quat(res, ax / norm, float(angle))
    return res


def quat_to_axis_angle(quat) -> tuple[np.ndarray, float]:
    """Return ``(axis, angle)`` of a quaternion, angle in ``[0, pi]`` (axis x for no rotation)."""
    rotvec = quat_to_rotvec(quat)
    angle = float(np.linalg.norm(rotvec))
    if angle < 1e-12:
        return np.array([1.0, 0.0, 0.0]), 0.0
    return rotvec / angle, angle


def quat_to_rotvec(quat) -> np.ndarray:
    """Return the rotation vector (axis times angle, angle in ``[0, pi]``) of a quaternion."""
    q = np.asarray(quat, dtype=float).copy()
    mujoco.mju_normalize4(q)
    res = np.empty(3)
    # subQuat(q, identity) = log map of q, taking the short way round.
    mujoco.mju_subQuat(res, q, np.array([1.0, 0.0, 0.0, 0.0]))
    return res


def rotate_vector(quat, vec) -> np.ndarray:
    """Rotate a 3-vector by a quaternion."""
    res = np.empty(3)
    mujoco.mju_rotVecQuat(res, np.asarray(vec, dtype=float), np.asarray(quat, dtype=float))
    return res


def quat_angle_between(a, b) -> float:
    """Return the angle (radians, in ``[0, pi]``) of the rotation taking ``b`` to ``a``."""
    res = np.empty(3)
    qa = np.asarray(a, dtype=float).copy()
    qb = np.asarray(b, dtype=float).copy()
    mujoco.mju_normalize4(qa)
    mujoco.mju_normalize4(qb)
    mujoco.mju_subQuat(res, qa, qb)
    return float(np.linalg.norm(res))


def quat_from_yaw(yaw: float) -> np.ndarray:
    """Rotation about the world z axis by ``yaw`` radians."""
    return np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


def look_at_quat(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Orientation of a MuJoCo camera at ``eye`` looking at ``target`` (cameras look along -z)."""
    forward = np.asarray(target, float) - np.asarray(eye, float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    cam_up = np.cross(right, forward)
    return quat_from_mat(np.column_stack([right, cam_up, -forward]))


def project_points(model, data, camera: str, points, width: int, height: int) -> np.ndarray:
    """Pixel coordinates (column, row; origin top-left) of world points in a camera image.

    Points behind the camera get NaN coordinates.
    """
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam < 0:
        raise ValueError(f"camera {camera!r} not in the model")
    pos = data.cam_xpos[cam]
    rot = data.cam_xmat[cam].reshape(3, 3)
    fovy = np.deg2rad(model.cam_fovy[cam])
    focal = 0.5 * height / np.tan(fovy / 2)
    local = (np.atleast_2d(points) - pos) @ rot  # coordinates in the camera frame
    depth = -local[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        col = width / 2 + focal * local[:, 0] / depth
        row = height / 2 - focal * local[:, 1] / depth
    out = np.column_stack([col, row])
    out[depth <= 0] = np.nan
    return out


def site_pose(model: mujoco.MjModel, data: mujoco.MjData, site: str | int):
    """Return the world pose ``(pos (3,), quat (4,) wxyz)`` of a site, as copies.

    Reads ``data.site_xpos``/``site_xmat``, so the kinematics in ``data`` must be current
    (after ``mj_forward``, ``mj_kinematics`` or a step).

    Args:
        model: the model.
        data: data with up-to-date kinematics.
        site: site name or id.

    """
    sid = _site_id(model, site)
    return data.site_xpos[sid].copy(), quat_from_mat(data.site_xmat[sid])


# --------------------------------------------------------------------------------------
# Damped least-squares IK.
# --------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class IKResult:
    """The outcome of :func:`solve_ik`.

    Attributes:
        qpos: the solved values of the requested joints, in the order they were given.
        pos_error: distance (m) from the site to the target position at ``qpos`` (0 when
            no position target was given).
        rot_error: angle (rad) between the site's and the target orientation at ``qpos``
            (0 when no orientation target was given).
        success: whether both errors are within tolerance.
        iterations: iterations run.
        joint_ids: the joint ids ``qpos`` refers to.

    """

    qpos: np.ndarray
    pos_error: float
    rot_error: float
    success: bool
    iterations: int
    joint_ids: tuple[int, ...]

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Write the solved joint values into ``data.qpos`` (nothing else is changed)."""
        data.qpos[model.jnt_qposadr[list(self.joint_ids)]] = self.qpos

    def as_dict(self, model: mujoco.MjModel) -> dict[str, float]:
        """Return ``{joint name: value}`` for the solved joints."""
        pairs = zip(self.joint_ids, self.qpos, strict=True)
        return {model.joint(j).name: float(v) for j, v in pairs}


def _site_id(model: mujoco.MjModel, site: str | int) -> int:
    if isinstance(site, (int, np.integer)):
        sid = int(site)
        if not 0 <= sid < model.nsite:
            raise ValueError(f"site id {sid} out of range (model has {model.nsite} sites)")
        return sid
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
    if sid < 0:
        raise ValueError(f"no site named {site!r}")
    return sid


# Compare as plain ints: in MuJoCo 4.0.1 `mjtJoint.mjJNT_HINGE == np.int32(3)` is False.
_ONE_DOF_JOINT_TYPES = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


def joint_ids(model: mujoco.MjModel, joints: Sequence[str | int]) -> tuple[int, ...]:
    """Resolve joint names/ids to ids, checking each is a hinge or slide joint.

    Raises:
        ValueError: for an unknown name, a repeated joint, or a ball/free joint.

    """
    ids = []
    for j in joints:
        if isinstance(j, (int, np.integer)):
            jid = int(j)
            if not 0 <= jid < model.njnt:
                raise ValueError(f"joint id {jid} out of range (model has {model.njnt} joints)")
        else:
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)
            if jid < 0:
                raise ValueError(f"no joint named {j!r}")
        jtype = int(model.jnt_type[jid])
        if jtype not in _ONE_DOF_JOINT_TYPES:
            raise ValueError(
                f"joint {model.joint(jid).name!r} is not a hinge or slide joint; "
                "solve_ik only moves 1-DoF joints"
            )
        ids.append(jid)
    if len(set(ids)) != len(ids):
        raise ValueError("a joint is listed twice")
    if not ids:
        raise ValueError("no joints to move")
    return tuple(ids)


def joint_limits(model: mujoco.MjModel, ids: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(lower, upper)`` limits of the joints; unlimited joints get +-inf."""
    lo = np.full(len(ids), -np.inf)
    hi = np.full(len(ids), np.inf)
    for k, jid in enumerate(ids):
        if model.jnt_limited[jid]:
            lo[k], hi[k] = model.jnt_range[jid]
    return lo, hi


def _errors(data, sid, target_pos, target_quat, cur_quat, res3):
    pos_err = None if target_pos is None else target_pos - data.site_xpos[sid]
    if target_quat is None:
        return pos_err, None
    mujoco.mju_mat2Quat(cur_quat, data.site_xmat[sid])
    # subQuat: cur * quat(res) = target, res in the site frame; rotate it into the world.
    mujoco.mju_subQuat(res3, target_quat, cur_quat)
    rot_err = data.site_xmat[sid].reshape(3, 3) @ res3
    return pos_err, rot_err


def solve_ik(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    site: str | int,
    target_pos,
    target_quat=None,
    joints: Sequence[str | int] = (),
    q_init=None,
    *,
    damping: float = 1e-2,
    max_iters: int = 200,
    tol_pos: float = 1e-3,
    tol_rot: float = 1e-2,
    rot_weight: float = 0.5,
    step_limit: float = 0.2,
    nullspace_target=None,
    nullspace_gain=0.1,
    joint_weights=None,
    refine_iters: int = 0,
    scratch: mujoco.MjData | None = None,
) -> IKResult:
    """Move ``joints`` so that ``site`` reaches a target pose, by damped least squares.

    Each iteration computes the site Jacobian (``mj_kinematics`` + ``mj_comPos`` +
    ``mj_jacSite``) restricted to the given joints' DoFs, the 6-D error (position, and the
    orientation error as the rotation vector of ``mju_subQuat``, weighted by
    ``rot_weight`` metres per radian), and the step
    ``dq = W J^T (J W J^T + damping^2 I)^-1 e`` plus, if ``nullspace_target`` is given, a
    pull toward it projected into the task's (damped) null space. The step is scaled so
    no joint moves more than ``step_limit`` per iteration, and the result is clipped to
    the joint ranges; joints held at a limit by the step are dropped from that
    iteration's solve so the others can compensate. The best iterate seen is returned,
    so an unreachable target gives the closest clipped configuration with
    ``success=False``. Once within tolerance the solve stops, or, with a
    ``nullspace_target``, runs up to ``refine_iters`` more iterations to move toward the
    preferred posture and returns the last iterate that is still within tolerance.

    The solve runs on a scratch ``MjData`` (``scratch`` if given, else a new one) whose
    ``qpos``/``mocap_pos``/``mocap_quat`` start as copies of ``data``'s: ``data`` itself
    is left untouched (``scratch`` must not be ``data``), and joints not listed keep their
    values from ``data``. Write the result back with :meth:`IKResult.apply`. After the
    call ``scratch`` holds the last iterate's kinematics, not necessarily the result's.
    The computation is deterministic.

    Args:
        model: the model.
        data: supplies the configuration of every joint (and mocap body) not solved for.
        site: the site to move, by name or id.
        target_pos: world position (3,) for the site, or ``None`` to solve for
            orientation only.
        target_quat: world orientation ``(w, x, y, z)`` for the site, or ``None`` to
            solve for position only.
        joints: the hinge/slide joints to move, by name or id.
        q_init: starting values of ``joints`` (defaults to their values in ``data``);
            pass the previous frame's solution to track a path smoothly.
        damping: the damping ``lambda`` (in metres of error); larger is steadier near
            singularities but slower to converge.
        max_iters: iteration budget.
        tol_pos: position tolerance (m) for success.
        tol_rot: orientation tolerance (rad) for success.
        rot_weight: metres of position error one radian of orientation error counts as.
        step_limit: largest change of any joint in one iteration (rad or m).
        nullspace_target: preferred values of ``joints`` (a natural posture), pursued
            only in the null space of the task; ``None`` for no secondary objective.
        nullspace_gain: fraction of the distance to ``nullspace_target`` pursued per
            iteration: one number, or one per joint.
        joint_weights: per-joint weights (>0, default 1) of the weighted pseudo-inverse:
            a joint with a small weight moves less.
        refine_iters: extra iterations after convergence spent on the null-space
            objective (only with ``nullspace_target``).
        scratch: an ``MjData`` of ``model`` to compute in (overwritten), to avoid an
            allocation per call.

    Returns:
        An :class:`IKResult`.

    Raises:
        ValueError: for unknown or unsupported joints or sites, or badly shaped inputs.

    """
    sid = _site_id(model, site)
    ids = joint_ids(model, joints)
    n = len(ids)
    qadr = model.jnt_qposadr[list(ids)]
    dadr = model.jnt_dofadr[list(ids)]
    lo, hi = joint_limits(model, ids)

    if target_pos is None and target_quat is None:
        raise ValueError("solve_ik needs a target: give target_pos, target_quat or both")
    if target_pos is not None:
        target_pos = np.asarray(target_pos, dtype=float).reshape(3)
    if target_quat is not None:
        target_quat = np.asarray(target_quat, dtype=float).reshape(4).copy()
        if np.linalg.norm(target_quat) < 1e-9:
            raise ValueError("target_quat must be non-zero")
        mujoco.mju_normalize4(target_quat)

    q = data.qpos[qadr].copy() if q_init is None else np.asarray(q_init, dtype=float).copy()
    if q.shape != (n,):
        raise ValueError(f"q_init must have {n} values, got shape {q.shape}")
    q = np.clip(q, lo, hi)
    q_null = None
    if nullspace_target is not None:
        q_null = np.asarray(nullspace_target, dtype=float).reshape(n)
        gain = np.broadcast_to(np.asarray(nullspace_gain, dtype=float), (n,))
    w = np.ones(n) if joint_weights is None else np.asarray(joint_weights, dtype=float)
    if w.shape != (n,) or np.any(w <= 0):
        raise ValueError(f"joint_weights must be {n} positive values")

    if scratch is data:
        raise ValueError("scratch must be a separate MjData, not data itself")
    d = scratch if scratch is not None else mujoco.MjData(model)
    d.qpos[:] = data.qpos
    d.mocap_pos[:] = data.mocap_pos
    d.mocap_quat[:] = data.mocap_quat

    jacp = np.zeros((3, model.nv))
    jacr = np.zeros((3, model.nv))
    cur_quat = np.empty(4)
    res3 = np.empty(3)
    rows = 6 if target_pos is not None and target_quat is not None else 3

    best = None  # (cost, q, pos_err, rot_err); cost -1 marks an iterate within tolerance
    iters = 0
    refined = 0
    for it in range(max_iters + 1):
        d.qpos[qadr] = q
        mujoco.mj_kinematics(model, d)
        pos_err, rot_err = _errors(d, sid, target_pos, target_quat, cur_quat, res3)
        perr = 0.0 if pos_err is None else float(np.linalg.norm(pos_err))
        rerr = 0.0 if rot_err is None else float(np.linalg.norm(rot_err))
        cost = perr + rot_weight * rerr
        ok = perr <= tol_pos and rerr <= tol_rot
        if ok:
            # Within tolerance: keep the latest such iterate (the posture keeps improving).
            best = (-1.0, q.copy(), perr, rerr)
            refined += 1
        elif best is None or (best[0] >= 0.0 and cost < best[0]):
            best = (cost, q.copy(), perr, rerr)
        iters = it
        if (ok and (q_null is None or refined > refine_iters)) or it == max_iters:
            break

        mujoco.mj_comPos(model, d)
        mujoco.mj_jacSite(model, d, jacp, jacr, sid)
        if rot_err is None:
            J = jacp[:, dadr]
            e = pos_err
        elif pos_err is None:
            J = jacr[:, dadr]
            e = rot_err
        else:
            J = np.vstack([jacp[:, dadr], rot_weight * jacr[:, dadr]])
            e = np.concatenate([pos_err, rot_weight * rot_err])

        # Active set: joints at a limit whose step would push further out are frozen.
        active = np.ones(n, dtype=bool)
        for _ in range(n):
            Wa = w * active
            JW = J * Wa
            A = JW @ J.T + (damping**2) * np.eye(rows)
            Jpinv = JW.T @ np.linalg.solve(A, np.eye(rows))
            dq = Jpinv @ e
            if q_null is not None:
                proj = np.diag(active.astype(float)) - Jpinv @ (J * active)
                dq = dq + proj @ (gain * (q_null - q) * active)
            blocked = active & (((q <= lo) & (dq < 0)) | ((q >= hi) & (dq > 0)))
            if not blocked.any():
                break
            active &= ~blocked
        else:
            dq = np.zeros(n)

        big = np.max(np.abs(dq)) if n else 0.0
        if big > step_limit:
            dq *= step_limit / big
        q_new = np.clip(q + dq, lo, hi)
        if np.max(np.abs(q_new - q)) < 1e-10:  # stalled (e.g. pinned at the limits)
            break
        q = q_new

    _, q_best, perr, rerr = best
    return IKResult(
        qpos=q_best,
        pos_error=perr,
        rot_error=rerr,
        success=bool(perr <= tol_pos and rerr <= tol_rot),
        iterations=iters,
        joint_ids=ids,
    )
