"""Kinematics as plain numpy: rotations, and the Stanford arm's DH table and closed-form IK.

No Drake here (the Drake plant is the reference; these are the fast loops the IK runs on).
Everything is SI: metres, radians, 4x4 homogeneous matrices.  The Stanford functions work in
the arm's base frame (DH frame 0); the workcell turns world poses into base-frame poses.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

__all__ = [
    "INCH", "IK_POS_TOL", "IK_ROT_TOL",
    "rot_log", "rot_axis", "rot_between", "pose_error", "wrap",
    "DH_D", "DH_A", "DH_ALPHA", "DH_THETA3", "PRISMATIC", "REVOLUTE", "STANFORD_WEIGHT",
    "dh_transforms", "dh_forward", "stanford_jacobian", "stanford_ik", "stanford_newton",
    "stanford_dls",
]

INCH = 0.0254  # metres, exactly

# Accuracy demanded of every IK (1e-6 inch, 1e-4 degree), and what the solvers aim for.
IK_POS_TOL = 1e-6 * INCH
IK_ROT_TOL = math.radians(1e-4)
AIM = 1e-12


# --- rotations ------------------------------------------------------------------------------

def rot_log(R: np.ndarray) -> np.ndarray:
    """The rotation vector (axis * angle) of rotation matrix R."""
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = 0.5 * np.linalg.norm(w)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    angle = math.atan2(s, c)
    if s < 1e-12 and c > 0:
        return 0.5 * w
    if math.pi - angle > 1e-6:
        return w * (angle / (2.0 * s))
    B = 0.5 * (R + np.eye(3))
    k = int(np.argmax(np.diag(B)))
    n = B[:, k] / math.sqrt(max(B[k, k], 1e-300))
    if n @ w < 0:
        n = -n
    return angle * n


def pose_error(T: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(orientation error vector, position error vector) taking T to target, in the axes of
    the frame both are given in."""
    return rot_log(target[:3, :3] @ T[:3, :3].T), target[:3, 3] - T[:3, 3]


def rot_axis(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix of `angle` about the unit vector `axis` (Rodrigues)."""
    x, y, z = axis
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def rot_between(u: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector u to unit vector d."""
    axis = np.cross(u, d)
    s, c = np.linalg.norm(axis), float(u @ d)
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        perp = np.cross(u, [1.0, 0.0, 0.0])
        if np.linalg.norm(perp) < 1e-6:
            perp = np.cross(u, [0.0, 1.0, 0.0])
        return rot_axis(perp / np.linalg.norm(perp), math.pi)
    return rot_axis(axis / s, math.atan2(s, c))


def wrap(angle: float) -> float:
    """The angle in (-π, π]."""
    a = math.remainder(angle, 2.0 * math.pi)
    return math.pi if a == -math.pi else a


# --- The classic Stanford arm table (standard / distal DH: A = Rz(θ) Tz(d) Tx(a) Rx(α)) -----
DH_D = np.array([0.412, 0.154, 0.0, 0.0, 0.0, 0.263])  # d3 is the prismatic variable
DH_A = np.array([0.0, 0.0, 0.0203, 0.0, 0.0, 0.0])
DH_ALPHA = np.radians([-90.0, 90.0, 0.0, -90.0, 90.0, 0.0])
DH_THETA3 = math.radians(-90.0)  # joint 3's fixed θ
_CA = np.cos(DH_ALPHA)
_SA = np.sin(DH_ALPHA)
# (Corke's mdl_stanford sets these two exactly; cos(±90°) is taken as exactly 0 here.)
_CA[np.abs(_CA) < 1e-15] = 0.0

PRISMATIC = 2  # index of the prismatic joint (d3)
REVOLUTE = np.array([True, True, False, True, True, True])
#: Weights of the joint-space distance used to choose among IK solutions (1 rad ~ 0.5 m).
STANFORD_WEIGHT = np.array([1.0, 1.0, 2.0, 1.0, 1.0, 1.0])


def dh_transforms(q: Sequence[float]) -> list[np.ndarray]:
    """The DH frames 0..6 in the base frame (frame 0) at joints `q`: a list of seven 4x4."""
    frames = [np.eye(4)]
    T = np.eye(4)
    for i in range(6):
        if i == PRISMATIC:
            theta, d = DH_THETA3, q[i]
        else:
            theta, d = q[i], DH_D[i]
        ct, st = math.cos(theta), math.sin(theta)
        ca, sa, a = _CA[i], _SA[i], DH_A[i]
        A = np.array([[ct, -st * ca, st * sa, a * ct],
                      [st, ct * ca, -ct * sa, a * st],
                      [0.0, sa, ca, d],
                      [0.0, 0.0, 0.0, 1.0]])
        T = T @ A
        frames.append(T)
    return frames


def dh_forward(q: Sequence[float]) -> np.ndarray:
    """DH frame 6 (ARM) in the base frame at joints `q`."""
    return dh_transforms(q)[6]


def stanford_jacobian(frames: list[np.ndarray]) -> np.ndarray:
    """Geometric Jacobian of frame 6's origin, rows [ω; v], in the frames' coordinates."""
    x6, y6, z6 = frames[6][:3, 3].tolist()
    cols = []
    for i in range(6):
        F = frames[i]
        zx, zy, zz = F[0, 2], F[1, 2], F[2, 2]
        if i == PRISMATIC:
            cols.append((0.0, 0.0, 0.0, zx, zy, zz))
        else:
            rx, ry, rz = x6 - F[0, 3], y6 - F[1, 3], z6 - F[2, 3]
            cols.append((zx, zy, zz, zy * rz - zz * ry, zz * rx - zx * rz, zx * ry - zy * rx))
    return np.array(cols).T


def stanford_newton(q: np.ndarray, target_B: np.ndarray) -> np.ndarray | None:
    """A few undamped Newton steps on a closed-form solution (base-frame target); the
    polished joints, or None if they do not reach the target to a tenth of the tolerance."""
    for _ in range(8):
        frames = dh_transforms(q)
        eo, ep = pose_error(frames[6], target_B)
        if np.linalg.norm(ep) < AIM and np.linalg.norm(eo) < AIM:
            return q
        J = stanford_jacobian(frames)
        try:
            q = q + np.linalg.solve(J, np.concatenate((eo, ep)))
        except np.linalg.LinAlgError:
            break
    frames = dh_transforms(q)
    eo, ep = pose_error(frames[6], target_B)
    if np.linalg.norm(ep) < IK_POS_TOL / 10 and np.linalg.norm(eo) < IK_ROT_TOL / 10:
        return q
    return None


def stanford_ik(target_B: np.ndarray, seed: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                with_limits: bool = True) -> list[np.ndarray]:
    """The closed-form solutions for DH frame 6 at `target_B` (base frame), Newton-polished,
    sorted nearest `seed` first; only those inside [lower, upper] unless `with_limits` is
    False.  Up to two shoulder × two wrist branches (more at a wrist singularity)."""
    R6, o6 = target_B[:3, :3], target_B[:3, 3]
    pw = o6 - DH_D[5] * R6[:, 2]  # wrist centre = DH frame 3's origin
    e = DH_D[1] - DH_A[2]  # sideways offset of the wrist centre from the boom's plane
    rho = math.hypot(pw[0], pw[1])
    if rho < e:
        return []
    phi = math.atan2(pw[1], pw[0])
    beta = math.asin(min(1.0, e / rho))
    out = []
    for th1 in (wrap(phi - beta), wrap(phi - math.pi + beta)):
        c1, s1 = math.cos(th1), math.sin(th1)
        v = pw - np.array([0.0, 0.0, DH_D[0]]) - e * np.array([-s1, c1, 0.0])
        d3 = float(np.linalg.norm(v))
        if d3 < 1e-9:
            continue
        th2 = math.atan2(v[0] * c1 + v[1] * s1, v[2])
        R3 = dh_transforms([th1, th2, d3, 0.0, 0.0, 0.0])[3][:3, :3]
        W = R3.T @ R6  # = Rz(θ4) Ry(θ5) Rz(θ6)
        s5 = math.hypot(W[0, 2], W[1, 2])
        if s5 < 1e-10:
            if W[2, 2] < 0:
                continue  # θ5 = ±180°: far outside any wrist's range
            total = math.atan2(W[1, 0], W[0, 0])
            wrists = []
            for th4 in (float(np.clip(seed[3], lower[3], upper[3])), wrap(total / 2)):
                wrists.append((th4, 0.0, wrap(total - th4)))
        else:
            th5 = math.atan2(s5, W[2, 2])
            th4 = math.atan2(W[1, 2], W[0, 2])
            th6 = math.atan2(W[2, 1], -W[2, 0])
            wrists = [(th4, th5, th6), (wrap(th4 + math.pi), -th5, wrap(th6 + math.pi))]
        for th4, th5, th6 in wrists:
            q = stanford_newton(np.array([th1, th2, d3, th4, th5, th6]), target_B)
            if q is None:
                continue
            if with_limits:
                if np.any(q < lower - 1e-10) or np.any(q > upper + 1e-10):
                    continue
                q = np.clip(q, lower, upper)
            out.append(q)
    out.sort(key=lambda q: float(np.sum((STANFORD_WEIGHT * (q - seed)) ** 2)))
    return out


def stanford_dls(target_B: np.ndarray, q0: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 iters: int = 40) -> tuple[np.ndarray, bool, tuple[float, float]]:
    """Damped least squares from q0 towards `target_B` (base frame), clamped to the limits.

    Returns (q, converged, (position error, angle error) of the best iterate)."""
    q = q0.astype(float).copy()
    best = (math.inf, math.inf)
    L = 0.5  # metres per radian when weighing orientation against position
    history = []
    for it in range(iters):
        frames = dh_transforms(q)
        eo, ep = pose_error(frames[6], target_B)
        np_, no = float(np.linalg.norm(ep)), float(np.linalg.norm(eo))
        err = np_ + L * no
        if err < best[0] + L * best[1]:
            best = (np_, no)
        if np_ < AIM and no < AIM:
            return q, True, best
        # Give up early when it is not converging (a far seed, a limit in the way).
        history.append(err)
        if it >= 8 and err > 0.5 * history[-5]:
            break
        J = stanford_jacobian(frames)
        J[:3] *= L
        e = np.concatenate((L * eo, ep))
        lam2 = (1e-2 * (np_ + L * no)) ** 2
        dq = np.linalg.solve(J.T @ J + lam2 * np.eye(6), J.T @ e)
        scale = max(np.max(np.abs(dq[REVOLUTE])) / 0.5, abs(dq[PRISMATIC]) / 0.2, 1.0)
        q = np.clip(q + dq / scale, lower, upper)
    frames = dh_transforms(q)
    eo, ep = pose_error(frames[6], target_B)
    np_, no = float(np.linalg.norm(ep)), float(np.linalg.norm(eo))
    if np_ + L * no < best[0] + L * best[1]:
        best = (np_, no)
    ok = np_ < IK_POS_TOL / 10 and no < IK_ROT_TOL / 10
    return q, ok, best
