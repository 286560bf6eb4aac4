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
    "stanford_dls", "stanford_fk", "dh_forward_fast", "stanford_fk_error",
    "stanford_solutions", "stanford_solve", "stanford_nearest",
]

INCH = 0.0254  # metres, exactly
_cos, _sin, _atan2, _hypot, _sqrt = math.cos, math.sin, math.atan2, math.hypot, math.sqrt

# Accuracy demanded of every IK (1e-6 inch, 1e-4 degree), and what the solvers aim for.
IK_POS_TOL = 1e-6 * INCH
IK_ROT_TOL = math.radians(1e-4)
AIM = 1e-12


# --- rotations ------------------------------------------------------------------------------

def rot_log(R: np.ndarray) -> np.ndarray:
    """The rotation vector (axis * angle) of rotation matrix R."""
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = 0.5 * math.sqrt(w.dot(w))     # (np.linalg.norm(w)'s own arithmetic, without its checks)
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
    u0, u1, u2 = u
    d0, d1, d2 = d
    # (np.cross(u, d)'s products and differences, one by one: the same bits, 20 µs less)
    axis = np.array([u1 * d2 - u2 * d1, u2 * d0 - u0 * d2, u0 * d1 - u1 * d0], float)
    s, c = math.sqrt(axis.dot(axis)), float(u @ d)   # (np.linalg.norm(axis), the same bits)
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
    """DH frame 6 (ARM) in the base frame at joints `q` (:func:`stanford_fk`, the product
    of the DH matrices multiplied out; a test checks it against :func:`dh_transforms`)."""
    if type(q) is np.ndarray:    # (numpy's scalars are slow in arithmetic: plain floats)
        q = q.tolist()
    (r0, r1, r2, r3, r4, r5, r6, r7, r8), (x, y, z) = stanford_fk(q)
    return np.array(((r0, r1, r2, x), (r3, r4, r5, y), (r6, r7, r8, z), (0.0, 0.0, 0.0, 1.0)))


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
                with_limits: bool = True, near: Sequence[float] | None = None
                ) -> list[np.ndarray]:
    """The closed-form solutions for DH frame 6 at `target_B` (base frame), Newton-polished,
    sorted nearest `seed` first; only those inside [lower, upper] unless `with_limits` is
    False.  Up to two shoulder × two wrist branches (more at a wrist singularity).  With
    `near` (joints), only the branches whose closed form is within 1e-6 of it (each one's
    answer the same as without it, to the last bit)."""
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
            if near is not None and not _same_branch((th1, th2, d3, th4, th5, th6), near):
                continue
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


def _same_branch(q, near, tol: float = 1e-6) -> bool:
    """Whether the closed-form joints `q` are within `tol` of `near` (angles modulo a turn)."""
    for i in range(6):
        x = float(q[i]) - float(near[i])
        if i != PRISMATIC:
            x = math.remainder(x, 2.0 * math.pi)
        if abs(x) > tol:
            return False
    return True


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


# --- The same, on plain floats: the fast path of every solve (no numpy in the loops) ----------
_D1, _D2, _A3, _D6 = (float(DH_D[0]), float(DH_D[1]), float(DH_A[2]), float(DH_D[5]))
_E = _D2 - _A3        # sideways offset of the wrist centre from the boom's plane
_WEIGHT = tuple(float(w) for w in STANFORD_WEIGHT)
_ROT_F = 2.0 * math.sqrt(2.0) * math.sin(IK_ROT_TOL / 2.0)   # |ΔR|_F of a turn of IK_ROT_TOL


def stanford_fk(q: Sequence[float]) -> tuple[tuple[float, ...], tuple[float, float, float]]:
    """DH frame 6 in the base frame at joints `q`, as (R row by row, 9 floats; p, 3 floats).

    The product of the six DH matrices of the Stanford table multiplied out by hand (the
    zeros and ±1 of α = ±90° left out): the same frame as :func:`dh_forward`, which a test
    checks to 1e-15, and the Drake plant to 1e-12."""
    q1, q2, d3, q4, q5, q6 = q
    return _fk(_cos(q1), _sin(q1), _cos(q2), _sin(q2), d3, q4, q5, q6)


def _fk(c1: float, s1: float, c2: float, s2: float, d3: float, q4: float, q5: float,
        q6: float) -> tuple[tuple[float, ...], tuple[float, float, float]]:
    """:func:`stanford_fk` from the cosines and sines of θ1 and θ2 (the closed form has them)."""
    c4, s4, c5, s5 = _cos(q4), _sin(q4), _cos(q5), _sin(q5)
    c6, s6 = _cos(q6), _sin(q6)
    # frame 3: X3 = (s1, -c1, 0), Y3 = (c2c1, c2s1, -s2), Z3 = (s2c1, s2s1, c2), its origin
    # (-e s1, e c1, d1) + d3 Z3
    y3x, y3y = c2 * c1, c2 * s1
    z3x, z3y = s2 * c1, s2 * s1
    # joint 4 (α = -90°): X4 = c4 X3 + s4 Y3, Y4 = -Z3, Z4 = c4 Y3 - s4 X3
    x4x, x4y, x4z = c4 * s1 + s4 * y3x, s4 * y3y - c4 * c1, -s4 * s2
    z4x, z4y, z4z = c4 * y3x - s4 * s1, c4 * y3y + s4 * c1, -c4 * s2
    # joint 5 (α = +90°): X5 = c5 X4 + s5 Y4, Y5 = Z4, Z5 = s5 X4 - c5 Y4
    x5x, x5y, x5z = c5 * x4x - s5 * z3x, c5 * x4y - s5 * z3y, c5 * x4z - s5 * c2
    zx, zy, zz = s5 * x4x + c5 * z3x, s5 * x4y + c5 * z3y, s5 * x4z + c5 * c2
    # joint 6 (α = 0): X6 = c6 X5 + s6 Y5, Y6 = c6 Y5 - s6 X5, Z6 = Z5; the origin + d6 Z6
    return ((c6 * x5x + s6 * z4x, c6 * z4x - s6 * x5x, zx,
             c6 * x5y + s6 * z4y, c6 * z4y - s6 * x5y, zy,
             c6 * x5z + s6 * z4z, c6 * z4z - s6 * x5z, zz),
            (d3 * z3x - _E * s1 + _D6 * zx, d3 * z3y + _E * c1 + _D6 * zy,
             _D1 + d3 * c2 + _D6 * zz))


def _fk_residual(c1: float, s1: float, c2: float, s2: float, d3: float, q4: float, q5: float,
                 q6: float, R6, o6) -> float:
    """The verification of every closed-form answer: |R − R6|²_F of :func:`_fk`'s frame
    (R, p) if |p − o6| is within IK_POS_TOL, else inf; ``_close(_fk(...), R6, o6)`` is
    ``_fk_residual(...) <= _ROT_F2``.  Written out without the tuples, with the arithmetic of
    :func:`_fk` and :func:`_close` in the same order, so the same floats (a test checks
    it)."""
    c4, s4, c5, s5 = _cos(q4), _sin(q4), _cos(q5), _sin(q5)
    c6, s6 = _cos(q6), _sin(q6)
    y3x, y3y = c2 * c1, c2 * s1
    z3x, z3y = s2 * c1, s2 * s1
    x4x, x4y, x4z = c4 * s1 + s4 * y3x, s4 * y3y - c4 * c1, -s4 * s2
    z4x, z4y, z4z = c4 * y3x - s4 * s1, c4 * y3y + s4 * c1, -c4 * s2
    x5x, x5y, x5z = c5 * x4x - s5 * z3x, c5 * x4y - s5 * z3y, c5 * x4z - s5 * c2
    zx, zy, zz = s5 * x4x + c5 * z3x, s5 * x4y + c5 * z3y, s5 * x4z + c5 * c2
    x = d3 * z3x - _E * s1 + _D6 * zx - o6[0]
    y = d3 * z3y + _E * c1 + _D6 * zy - o6[1]
    z = _D1 + d3 * c2 + _D6 * zz - o6[2]
    if x * x + y * y + z * z > _POS_TOL2:
        return math.inf
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = R6
    e = c6 * x5x + s6 * z4x - r00
    f = e * e
    e = c6 * z4x - s6 * x5x - r01
    f += e * e
    e = zx - r02
    f += e * e
    e = c6 * x5y + s6 * z4y - r10
    f += e * e
    e = c6 * z4y - s6 * x5y - r11
    f += e * e
    e = zy - r12
    f += e * e
    e = c6 * x5z + s6 * z4z - r20
    f += e * e
    e = c6 * z4z - s6 * x5z - r21
    f += e * e
    e = zz - r22
    f += e * e
    return f


dh_forward_fast = dh_forward   # (its former name)


def stanford_fk_error(q, R6: Sequence[float], o6: Sequence[float]) -> tuple[float, float]:
    """(position error in m, rotation error in rad) of :func:`stanford_fk` at `q` from the
    pose (R6 row by row, o6).  The angle is exact: 2·asin(|ΔR|_F / (2√2))."""
    R, p = stanford_fk(q)
    ep = math.dist(p, o6)
    f = math.dist(R, R6)
    return ep, 2.0 * math.asin(min(1.0, f / (2.0 * math.sqrt(2.0))))


def stanford_solutions(R6: Sequence[float], o6: Sequence[float], seed: Sequence[float],
                       lower: Sequence[float], upper: Sequence[float],
                       with_limits: bool = True) -> list[list[float]]:
    """The closed-form solutions for DH frame 6 at (R6 row by row, o6) in the base frame, in
    plain floats, nearest `seed` first (weighted by STANFORD_WEIGHT); only those inside
    [lower, upper] (clipped to them) unless `with_limits` is False.  The geometry of
    :func:`stanford_ik`, without its Newton steps: the closed form is exact to rounding."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = R6
    pwx, pwy, pwz = o6[0] - _D6 * r02, o6[1] - _D6 * r12, o6[2] - _D6 * r22
    rho = math.hypot(pwx, pwy)
    if rho < _E:
        return []
    phi = math.atan2(pwy, pwx)
    beta = math.asin(min(1.0, _E / rho))
    out = []
    for th1 in (wrap(phi - beta), wrap(phi - math.pi + beta)):
        c1, s1 = math.cos(th1), math.sin(th1)
        vx, vy, vz = pwx + _E * s1, pwy - _E * c1, pwz - _D1
        d3 = math.sqrt(vx * vx + vy * vy + vz * vz)
        if d3 < 1e-9:
            continue
        th2 = math.atan2(vx * c1 + vy * s1, vz)
        c2, s2 = math.cos(th2), math.sin(th2)
        # W = R3ᵀ·R6 = Rz(θ4)·Ry(θ5)·Rz(θ6), with R3's columns X3 = (s1, -c1, 0),
        # Y3 = (c2c1, c2s1, -s2), Z3 = (s2c1, s2s1, c2)
        w02 = s1 * r02 - c1 * r12
        w12 = c2 * c1 * r02 + c2 * s1 * r12 - s2 * r22
        w22 = s2 * c1 * r02 + s2 * s1 * r12 + c2 * r22
        s5 = math.hypot(w02, w12)
        if s5 < 1e-10:
            if w22 < 0:
                continue  # θ5 = ±180°: far outside any wrist's range
            w00 = s1 * r00 - c1 * r10
            w10 = c2 * c1 * r00 + c2 * s1 * r10 - s2 * r20
            total = math.atan2(w10, w00)
            wrists = []
            for th4 in (min(max(seed[3], lower[3]), upper[3]), wrap(total / 2)):
                wrists.append((th4, 0.0, wrap(total - th4)))
        else:
            w20 = s2 * c1 * r00 + s2 * s1 * r10 + c2 * r20
            w21 = s2 * c1 * r01 + s2 * s1 * r11 + c2 * r21
            th5 = math.atan2(s5, w22)
            th4 = math.atan2(w12, w02)
            th6 = math.atan2(w21, -w20)
            wrists = [(th4, th5, th6), (wrap(th4 + math.pi), -th5, wrap(th6 + math.pi))]
        for th4, th5, th6 in wrists:
            q = [th1, th2, d3, th4, th5, th6]
            if with_limits:
                if any(v < lo - 1e-10 or v > hi + 1e-10 for v, lo, hi in zip(q, lower, upper)):
                    continue
                q = [min(max(v, lo), hi) for v, lo, hi in zip(q, lower, upper)]
            out.append(q)
    if len(out) > 1:
        out.sort(key=lambda q: sum((w * (a - b)) ** 2 for w, a, b in zip(_WEIGHT, q, seed)))
    return out


_TWO_PI = 2.0 * math.pi
_POS_TOL2 = IK_POS_TOL * IK_POS_TOL
_ROT_F2 = _ROT_F * _ROT_F
# |R − R6|_F of at most 4e-13 from the FK's R (orthonormal to ~1e-15) puts every entry of
# R6ᵀR6 − I within 2·4e-13 + (4e-13)² + 1e-15 < 1e-12 of 0, and det R6 near 1: R6 is then a
# rotation to 1e-12 (see stanford_nearest's `rigid`).
_RIGID_F2 = 4e-13 * 4e-13
_W3 = _WEIGHT[2] * _WEIGHT[2]
_LIM = 1e-10       # how far outside a limit a closed-form joint may be (then clipped to it)
_SING = 1e-10      # sin θ5 below which the wrist is singular


def _verified(q, R6, o6) -> bool:
    """Whether :func:`stanford_fk` at `q` is within IK_POS_TOL and IK_ROT_TOL of (R6, o6)."""
    return _close(stanford_fk(q), R6, o6)


def _close(frame, R6, o6) -> bool:
    """Whether `frame` (R row by row, p) is within IK_POS_TOL and IK_ROT_TOL of (R6, o6)
    (compared squared: |ΔR|_F ≤ 2√2·sin(IK_ROT_TOL/2) is the angle ≤ IK_ROT_TOL)."""
    (a0, a1, a2, a3, a4, a5, a6, a7, a8), (x, y, z) = frame
    x, y, z = x - o6[0], y - o6[1], z - o6[2]
    if x * x + y * y + z * z > _POS_TOL2:
        return False
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = R6
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = (a0 - b0, a1 - b1, a2 - b2, a3 - b3, a4 - b4,
                                          a5 - b5, a6 - b6, a7 - b7, a8 - b8)
    return (a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3 + a4 * a4 + a5 * a5 + a6 * a6 + a7 * a7
            + a8 * a8) <= _ROT_F2


def _clipped(v: float, lo: float, hi: float) -> float | None:
    """`v` clipped to [lo, hi], or None if it is more than _LIM outside."""
    if v < lo:
        return lo if v >= lo - _LIM else None
    if v > hi:
        return hi if v <= hi + _LIM else None
    return v


def stanford_nearest(R6: Sequence[float], o6: Sequence[float], seed: Sequence[float],
                     lower: Sequence[float], upper: Sequence[float],
                     rigid: bool = False) -> list[float] | None:
    """The closed-form solution nearest `seed` clipped to [lower, upper] (weighted by
    STANFORD_WEIGHT) that is inside [lower, upper] (clipped to them) and verified by
    :func:`stanford_fk` within IK_POS_TOL and IK_ROT_TOL of (R6 row by row, o6) in the base
    frame; None if there is none.  Seed, lower and upper are sequences of six floats (lists
    are fastest).

    The first of :func:`stanford_solutions` (given the clipped seed) that verifies (a test
    checks it), on local floats:
    the two shoulder branches first, nearest the seed first, a branch or a joint outside the
    limits dropped as soon as it is known; the wrist of the second branch is solved only if
    that branch can still be nearer (its shoulder and boom alone are not already farther than
    the best of the first); and only the nearest solution is verified.  If it fails (rounding
    near a singularity), every solution is tried in order, with Newton steps.

    With `rigid`, R6 need not have been checked to be a rotation (only to be finite): the
    nearest solution is returned only if its FK matches R6 to 4e-13 (|ΔR|_F), which proves R6
    a rotation to 1e-12 (each entry of R6ᵀR6 − I); else None, and nothing else is tried."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = R6
    pwx, pwy, pwz = o6[0] - _D6 * r02, o6[1] - _D6 * r12, o6[2] - _D6 * r22
    rho = _hypot(pwx, pwy)
    if rho < _E:
        return None
    phi = _atan2(pwy, pwx)
    beta = math.asin(min(1.0, _E / rho))
    l1, l2, l3, l4, l5, l6 = lower
    u1, u2, u3, u4, u5, u6 = upper
    s1_, s2_, s3_, s4_, s5_, s6_ = seed
    # the seed clipped to the limits
    s1_ = l1 if s1_ < l1 else (u1 if s1_ > u1 else s1_)
    s2_ = l2 if s2_ < l2 else (u2 if s2_ > u2 else s2_)
    s3_ = l3 if s3_ < l3 else (u3 if s3_ > u3 else s3_)
    s4_ = l4 if s4_ < l4 else (u4 if s4_ > u4 else s4_)
    s5_ = l5 if s5_ < l5 else (u5 if s5_ > u5 else s5_)
    s6_ = l6 if s6_ < l6 else (u6 if s6_ > u6 else s6_)
    pi = math.pi
    # The two shoulder branches, the one whose θ1 is nearer the seed's first: a branch is
    # dropped as soon as what is known of it is no nearer than the best solution so far (the
    # cost only grows as joints are added), or a joint of it is more than _LIM outside its
    # limits (one less is clipped to them).  θ1 into (-π, π] (phi ∈ [-π, π], beta ∈ [0, π/2]).
    ta, tb = phi - beta, phi - pi + beta
    if ta <= -pi:
        ta += _TWO_PI
    if tb <= -pi:
        tb += _TWO_PI
    best = None
    best_cost = math.inf
    da, db = ta - s1_, tb - s1_
    for th1 in ((tb, ta) if db * db < da * da else (ta, tb)):
        if th1 < l1 or th1 > u1:
            th1 = _clipped(th1, l1, u1)
            if th1 is None:
                continue
        da = th1 - s1_
        base = da * da
        if base >= best_cost:
            continue
        c1, s1 = _cos(th1), _sin(th1)
        vx, vy, vz = pwx + _E * s1, pwy - _E * c1, pwz - _D1
        d3 = _sqrt(vx * vx + vy * vy + vz * vz)
        if d3 < 1e-9:
            continue
        if d3 < l3 or d3 > u3:
            d3 = _clipped(d3, l3, u3)
            if d3 is None:
                continue
        th2 = _atan2(vx * c1 + vy * s1, vz)
        if th2 < l2 or th2 > u2:
            th2 = _clipped(th2, l2, u2)
            if th2 is None:
                continue
        da, db = th2 - s2_, d3 - s3_
        base += da * da + _W3 * db * db
        if base >= best_cost:
            continue
        c2, s2 = _cos(th2), _sin(th2)
        # W = R3ᵀ·R6 = Rz(θ4)·Ry(θ5)·Rz(θ6), with R3's columns X3 = (s1, -c1, 0),
        # Y3 = (c2c1, c2s1, -s2), Z3 = (s2c1, s2s1, c2)
        c2c1, c2s1, s2c1, s2s1 = c2 * c1, c2 * s1, s2 * c1, s2 * s1
        w02 = s1 * r02 - c1 * r12
        w12 = c2c1 * r02 + c2s1 * r12 - s2 * r22
        w22 = s2c1 * r02 + s2s1 * r12 + c2 * r22
        s5 = _hypot(w02, w12)
        if s5 < _SING:
            if w22 < 0:
                continue  # θ5 = ±180°: far outside any wrist's range
            total = _atan2(c2c1 * r00 + c2s1 * r10 - s2 * r20, s1 * r00 - c1 * r10)
            a = s4_
            b = math.remainder(total / 2, _TWO_PI)
            if b == -pi:
                b = pi
            wrists = []
            for th4 in (a, b):
                th6 = math.remainder(total - th4, _TWO_PI)
                wrists.append((th4, 0.0, pi if th6 == -pi else th6))
        else:
            th5 = _atan2(s5, w22)
            th4 = _atan2(w12, w02)
            th6 = _atan2(s2c1 * r01 + s2s1 * r11 + c2 * r21,
                             -(s2c1 * r00 + s2s1 * r10 + c2 * r20))
            # the flipped wrist, its θ4 and θ6 into (-π, π]
            wrists = ((th4, th5, th6), (th4 - pi if th4 > 0.0 else th4 + pi, -th5,
                                         th6 - pi if th6 > 0.0 else th6 + pi))
        for th4, th5, th6 in wrists:
            if th4 < l4 or th4 > u4:
                th4 = _clipped(th4, l4, u4)
                if th4 is None:
                    continue
            da = th4 - s4_
            cost = base + da * da
            if cost >= best_cost:
                continue
            if th5 < l5 or th5 > u5:
                th5 = _clipped(th5, l5, u5)
                if th5 is None:
                    continue
            if th6 < l6 or th6 > u6:
                th6 = _clipped(th6, l6, u6)
                if th6 is None:
                    continue
            db, dc = th5 - s5_, th6 - s6_
            cost += db * db
            cost += dc * dc
            if cost < best_cost:
                best, best_cost = (th1, th2, d3, th4, th5, th6, c1, s1, c2, s2), cost
    if best is None:
        return None
    th1, th2, d3, th4, th5, th6, c1, s1, c2, s2 = best
    f = _fk_residual(c1, s1, c2, s2, d3, th4, th5, th6, R6, o6)   # stanford_fk's, bit for bit
    if f <= (_RIGID_F2 if rigid else _ROT_F2):
        return [th1, th2, d3, th4, th5, th6]
    if rigid:
        return None
    # Rounding near a singularity: every solution in order, each with a few Newton steps on
    # the plant-equal DH frames if it does not verify as it is.
    T = np.array(((r00, r01, r02, o6[0]), (r10, r11, r12, o6[1]), (r20, r21, r22, o6[2]),
                  (0.0, 0.0, 0.0, 1.0)))
    seed = [s1_, s2_, s3_, s4_, s5_, s6_]
    for q in stanford_solutions(R6, o6, seed, lower, upper):
        if _verified(q, R6, o6):
            return q
        polished = stanford_newton(np.array(q), T)
        if polished is not None:
            p = polished.tolist()
            if all(lo <= v <= hi for v, lo, hi in zip(p, lower, upper)) and _verified(p, R6, o6):
                return p
    return None


def stanford_solve(target_B: np.ndarray, seed: Sequence[float], lower: Sequence[float],
                   upper: Sequence[float]) -> np.ndarray | None:
    """The closed-form solution nearest `seed` that is inside the limits and verified, by
    :func:`stanford_fk`, within IK_POS_TOL and IK_ROT_TOL of `target_B` (base frame, 4x4); None
    if there is none (then the caller tries damped least squares).  :func:`stanford_nearest`
    on numpy arguments."""
    M = target_B.tolist()
    R6 = (*M[0][:3], *M[1][:3], *M[2][:3])
    o6 = (M[0][3], M[1][3], M[2][3])
    seed, lower, upper = (v.tolist() if hasattr(v, "tolist") else list(v)
                          for v in (seed, lower, upper))
    q = stanford_nearest(R6, o6, seed, lower, upper)
    return None if q is None else np.array(q)
