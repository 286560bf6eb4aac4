"""How the simulated person holds the Stanford arm to touch a point: the pointer along a
direction, turned about it in 24 steps of 15°, of every closed-form solution inside the limits
the one nearest the current joints that collides with nothing.

The answer is :meth:`SimulatedArm.touch_q`'s former loop's, found with less work: that loop
Newton-polished every closed-form solution of the 24 turns (``kinematics.stanford_ik``) and
checked for collisions each that was nearer than the best clear one so far.  Here the
solutions come from the closed form on plain floats (``stanford_solutions``, exact to
rounding), all 24 turns' at once, are put in order of their distance from the joints, and
are checked in that order: the first clear one is the answer, so a touch that the pointer
held straight down can make costs one collision check instead of a hundred.  Only that one
is Newton-polished, as before (the same call, so the same joints to the last bit), and its
polished joints checked again; solutions within 1e-9 of its distance are looked at as the
former loop would have (the first of equal distances in the turns' order wins).
"""
from __future__ import annotations

import math

import numpy as np

from pointing.runtime import kinematics as K

#: Turns about the pointer's direction, and the step.
TURNS = 24
#: Distances (weighted, squared) this close to the best are compared exactly, polished.
TIE = 1e-9


def _same_shaft(arm, offset) -> bool:
    """Whether the shaft lies on the line from the flange's origin to the tip (then it is the
    same capsule whatever the turn about the pointer's direction); kept for the pointer's
    last shape."""
    root = arm._shaft_root
    key = (root.tobytes(), offset.tobytes())
    kept = arm.__dict__.get("_same_shaft_kept")
    if kept is not None and kept[0] == key:
        return kept[1]
    same = float(np.linalg.norm(np.cross(root, offset))) <= 1e-12 * (
        float(np.linalg.norm(root)) * float(np.linalg.norm(offset)) + 1e-30)
    arm._same_shaft_kept = (key, same)
    return same


def _shaft_blocked(arm) -> bool:
    """Whether the pointer's shaft, at the joints last set in the arm's query context,
    collides with something that is not on the arm (the scene, a taught shape)."""
    query = arm._query()
    try:
        pairs = query.ComputePointPairPenetration()
    except Exception:   # a shape pair without penetration support: no shortcut
        return False
    inspector = query.inspector()
    plant, shaft = arm._plant, arm._shaft_id
    for p in pairs:
        if shaft not in (p.id_A, p.id_B):
            continue
        other = p.id_B if p.id_A == shaft else p.id_A
        body = plant.GetBodyFromFrameId(inspector.GetFrameId(other))
        if body is None or body.model_instance() != arm._arm:
            return True
    return False


def _candidates(point, d, u, offset, X_BW, seed, lower, upper):
    """[(weighted squared distance from ``seed``, turn, joints)] of every closed-form solution
    inside the limits of the 24 turns, in the turns' order: the closed form of
    ``kinematics.stanford_solutions`` in one numpy pass over the turns and branches (equal to
    it to rounding: they only put the solutions in order); a turn at a wrist singularity by
    ``stanford_solutions`` itself."""
    R0 = K.rot_between(u, d)
    x, y, z = d
    Kd = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    a = np.arange(TURNS) * (math.pi / 12)
    R = (np.eye(3) + np.sin(a)[:, None, None] * Kd
         + (1.0 - np.cos(a))[:, None, None] * (Kd @ Kd)) @ R0
    A, t = X_BW[:3, :3], X_BW[:3, 3]
    RB = (A @ R).reshape(TURNS, 9)
    pB = (point - R @ offset) @ A.T + t
    E, D1, D6 = K._E, K._D1, K._D6
    r = np.concatenate((RB, RB))             # the two shoulder branches, turn by turn
    turn = np.concatenate((np.arange(TURNS), np.arange(TURNS)))
    pwx, pwy, pwz = (np.concatenate((pB[:, i], pB[:, i])) - D6 * r[:, 2 + 3 * i]
                     for i in range(3))
    rho = np.hypot(pwx, pwy)
    ok = rho >= E
    phi = np.arctan2(pwy, pwx)
    beta = np.arcsin(np.minimum(1.0, E / np.maximum(rho, E)))
    th1 = np.where(np.arange(2 * TURNS) < TURNS, phi - beta, phi - math.pi + beta)
    th1 = np.remainder(th1 + math.pi, 2 * math.pi) - math.pi
    c1, s1 = np.cos(th1), np.sin(th1)
    vx, vy, vz = pwx + E * s1, pwy - E * c1, pwz - D1
    d3 = np.sqrt(vx * vx + vy * vy + vz * vz)
    ok &= d3 >= 1e-9
    th2 = np.arctan2(vx * c1 + vy * s1, vz)
    c2, s2 = np.cos(th2), np.sin(th2)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r.T
    w02 = s1 * r02 - c1 * r12
    w12 = c2 * c1 * r02 + c2 * s1 * r12 - s2 * r22
    w22 = s2 * c1 * r02 + s2 * s1 * r12 + c2 * r22
    w20 = s2 * c1 * r00 + s2 * s1 * r10 + c2 * r20
    w21 = s2 * c1 * r01 + s2 * s1 * r11 + c2 * r21
    s5 = np.hypot(w02, w12)
    singular = ok & (s5 < 1e-10)
    ok &= s5 >= 1e-10
    th5 = np.arctan2(s5, w22)
    th4 = np.arctan2(w12, w02)
    th6 = np.arctan2(w21, -w20)
    flip = np.remainder(th4 + 2 * math.pi, 2 * math.pi) - math.pi   # wrap(th4 + π)
    flip6 = np.remainder(th6 + 2 * math.pi, 2 * math.pi) - math.pi
    q = np.empty((4 * TURNS, 6))
    q[:, 0] = np.tile(th1, 2)
    q[:, 1] = np.tile(th2, 2)
    q[:, 2] = np.tile(d3, 2)
    q[:, 3] = np.concatenate((th4, flip))
    q[:, 4] = np.concatenate((th5, -th5))
    q[:, 5] = np.concatenate((th6, flip6))
    lo, hi = np.asarray(lower), np.asarray(upper)
    ok = np.tile(ok, 2) & np.all((q >= lo - 1e-10) & (q <= hi + 1e-10), axis=1)
    q = np.clip(q, lo, hi)
    wt = np.asarray(K._WEIGHT) * (q - seed)
    cost = np.einsum("ij,ij->i", wt, wt)
    turns = np.tile(turn, 2)
    out = [(c, k, row) for c, k, row, keep in
           zip(cost.tolist(), turns.tolist(), q.tolist(), ok.tolist()) if keep]
    if singular.any():    # (rare) such a turn's solutions from the closed form on floats
        s = list(seed)
        for k in sorted(set(turn[singular].tolist())):
            out = [c for c in out if c[1] != k]
            for row in K.stanford_solutions(RB[k].tolist(), pB[k].tolist(), s, lower, upper):
                cost = sum((wi * (a - b)) ** 2 for wi, a, b in zip(K._WEIGHT, row, s))
                out.append((cost, k, row))
    out.sort(key=lambda c: c[1])    # the turns' order (stable: the branches' within a turn)
    return out


def _pose(point, d, u, offset, k: int) -> np.ndarray:
    """Turn ``k``'s flange pose (world), exactly as the former loop made it."""
    R6 = K.rot_axis(d, k * math.pi / 12) @ K.rot_between(u, d)
    pose = np.eye(4)
    pose[:3, :3] = R6
    pose[:3, 3] = point - R6 @ offset
    return pose


def stanford_touch(arm, point: np.ndarray, d: np.ndarray, u: np.ndarray, offset: np.ndarray):
    """(joints or None, whether any solution inside the limits exists, the enumeration-first
    solution's joints or None) for the pointer along ``d`` touching ``point``; ``arm`` is the
    Stanford :class:`SimulatedArm` (its current joints, limits, base, collision checks)."""
    best, reach, first_k = stanford_touch_turn(arm, point, d, u, offset)
    if reach is None:
        reach, first_k = reach_and_first(arm, point, d, u, offset)
    if best is not None or first_k is None:
        return best, reach, None
    return None, True, first_solution(arm, point, d, u, offset, first_k)


def first_solution(arm, point, d, u, offset, k: int):
    """The enumeration-first solution's joints (or None) of turn ``k``, the one whose
    collisions a failed touch names: the former loop's first that collided."""
    sols = arm._analytic(_pose(point, d, u, offset, k), arm._q)
    return sols[0] if sols else None


def reach_and_first(arm, point, d, u, offset):
    """(whether any solution inside the limits exists, the enumeration-first solution's turn
    or None) along ``d``: what :func:`stanford_touch_turn` says of a direction it found
    blocked without enumerating its solutions."""
    cands = _candidates(point, d, u, offset, arm._X_BW, arm._q, arm._lower_f, arm._upper_f)
    return (True, cands[0][1]) if cands else (False, None)


def _shaft_blocked_along(arm, point, d, u, offset) -> bool:
    """With the shaft on the line from the flange's origin to the tip: whether it collides
    with something the arm does not carry when the tip is at ``point`` and the pointer along
    ``d`` (then every turn's every solution collides: the same capsule), checked at one
    solution, the first turn's nearest inside the limits (plain floats).  False if that turn
    has none or the shaft there is clear (the enumeration then decides).  (A shaft that
    penetrates something is a collision: the same filters hold for both queries.)"""
    ux, uy, uz = u.tolist()
    dx, dy, dz = d.tolist()
    ax, ay, az = uy * dz - uz * dy, uz * dx - ux * dz, ux * dy - uy * dx
    s, c = math.sqrt(ax * ax + ay * ay + az * az), ux * dx + uy * dy + uz * dz
    if s >= 1e-12:   # R0 = the least rotation taking u to d (Rodrigues, c = cos, s = sin)
        x, y, z = ax / s, ay / s, az / s
        k = 1.0 - c
        R0 = (c + k * x * x, k * x * y - s * z, k * x * z + s * y,
              k * x * y + s * z, c + k * y * y, k * y * z - s * x,
              k * x * z - s * y, k * y * z + s * x, c + k * z * z)
    elif c > 0:
        R0 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    else:   # u against d: a half turn about an axis across u (rot_between's)
        x, y, z = 0.0, uz, -uy                        # u × x
        if math.sqrt(y * y + z * z) < 1e-6:
            x, y, z = -uz, 0.0, ux                    # u × y
        n = math.sqrt(x * x + y * y + z * z)
        x, y, z = x / n, y / n, z / n
        R0 = (2 * x * x - 1, 2 * x * y, 2 * x * z, 2 * x * y, 2 * y * y - 1, 2 * y * z,
              2 * x * z, 2 * y * z, 2 * z * z - 1)
    (a0, a1, a2, t0), (a3, a4, a5, t1), (a6, a7, a8, t2) = arm._X_BW[:3].tolist()
    ox, oy, oz = offset.tolist()
    px, py, pz = point.tolist()
    wx = px - (R0[0] * ox + R0[1] * oy + R0[2] * oz)   # the flange's origin, world
    wy = py - (R0[3] * ox + R0[4] * oy + R0[5] * oz)
    wz = pz - (R0[6] * ox + R0[7] * oy + R0[8] * oz)
    RB = [a0 * R0[j] + a1 * R0[3 + j] + a2 * R0[6 + j] for j in range(3)] \
        + [a3 * R0[j] + a4 * R0[3 + j] + a5 * R0[6 + j] for j in range(3)] \
        + [a6 * R0[j] + a7 * R0[3 + j] + a8 * R0[6 + j] for j in range(3)]
    pB = [a0 * wx + a1 * wy + a2 * wz + t0, a3 * wx + a4 * wy + a5 * wz + t1,
          a6 * wx + a7 * wy + a8 * wz + t2]
    sols = K.stanford_solutions(RB, pB, arm._q.tolist(), arm._lower_f, arm._upper_f)
    if not sols:
        return False
    arm._plant.SetPositions(arm._work_plant, arm._arm, np.array(sols[0]))
    return _shaft_blocked(arm)


def stanford_touch_turn(arm, point: np.ndarray, d: np.ndarray, u: np.ndarray,
                        offset: np.ndarray):
    """:func:`stanford_touch` with the enumeration-first solution's turn (or None) in place of
    its joints: they only name what a touch that fails collides with, so a caller that tries
    other directions computes them (:func:`first_solution`) only if all fail.  A direction
    whose shaft (on the line to the tip) is blocked is found so at one solution, without the
    enumeration: then (None, None, None), its reach and first turn unknown (see
    :func:`reach_and_first`)."""
    q_now = arm._q
    if _same_shaft(arm, offset) and _shaft_blocked_along(arm, point, d, u, offset):
        return None, None, None
    lo, hi = arm._lower_f, arm._upper_f
    X_BW = arm._X_BW
    cands = _candidates(point, d, u, offset, X_BW, q_now, lo, hi)
    if not cands:
        return None, False, None
    first_k = cands[0][1]
    cands.sort(key=lambda c: (c[0], c[1]))
    best, best_cost, best_k = None, math.inf, TURNS
    # The shaft is the same capsule at every solution of a turn (the same flange pose), and
    # at every turn when it lies on the line from the flange's origin to the tip (then on the
    # line through the point along d): its collision with what the arm does not carry holds
    # for all of them.
    same_shaft = _same_shaft(arm, offset)
    looked, shaft_hit = set(), set()
    for cost, k, q in cands:
        if cost > best_cost + TIE:
            break
        if k in shaft_hit:
            continue
        if arm.in_collision(np.array(q)):
            if k not in looked:
                looked.add(k)
                if _shaft_blocked(arm):
                    if same_shaft:
                        break
                    shaft_hit.add(k)
            continue
        # the former loop's answer for this solution: its branch, Newton-polished
        sols = K.stanford_ik(X_BW @ _pose(point, d, u, offset, k), q_now, arm._lower,
                             arm._upper, True, q)
        if not sols:
            continue
        qp = sols[0]
        exact = float(np.sum((K.STANFORD_WEIGHT * (qp - q_now)) ** 2))
        if exact > best_cost or (exact == best_cost and k >= best_k):
            continue
        if arm.collision_pairs(qp):
            continue
        best, best_cost, best_k = qp, exact, k
    if best is not None:
        return best, True, None
    return None, True, first_k
