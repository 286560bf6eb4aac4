"""Forward and inverse kinematics of any 6- or 7-joint arm of a Drake plant, on pinocchio.

The arm's chain (root to flange, revolute and prismatic joints, everything between them
welded) is copied once from the plant into a pinocchio model, which then gives the flange's
pose (about 2 µs) and its Jacobian (about 1.5 µs) where the plant takes 10 to 20 µs through
its bindings.

Inverse kinematics is a damped Gauss-Newton iteration on that Jacobian, each step the
smallest (in the joint weights) that takes the linearised pose error to zero while pulling
the joints back to the seed:

    dq = d0 + W⁻¹Jᵀ (J W⁻¹Jᵀ + λI)⁻¹ (e - J d0),   d0 = s - q,

so that it converges to the solution nearest the seed ``s`` on the redundant arm's
self-motion (a fixed point has e = 0 and s - q in the row space of J: no nearer solution
along the self-motion).  Far from the target (a far seed) it is Levenberg-Marquardt (λ grows
with the error, no pull) until the pose is near, then the pull as above.  Joints are clipped
to their limits at every step.  A solve that does not converge (a limit in the way, a
singularity) restarts: first from the few of a thousand stored joint vectors (drawn once
inside the limits by a fixed generator) whose flange poses are nearest the target and whose
joints are nearest the seed, then from random joints inside the limits (a fixed generator, so
that the answer does not depend on history); a restart's answer is where its iteration ends
(not pulled to the seed: its start was chosen near the seed).  Each answer is verified: within 1e-6 inch and 1e-4° of
the target, every joint inside its limits.
"""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv, dposv

from pointing.runtime.arms.base import as_pose
from pointing.runtime.arms.fr3_ik import _into
from pointing.runtime.arms.ik import starts
from pointing.runtime.kinematics import IK_POS_TOL, IK_ROT_TOL

try:    # the compiled iteration (pyproject.toml builds it; optional: without it, numpy's)
    from pointing.runtime.arms import _chainik
except ImportError:   # pragma: no cover - a build without a C compiler
    _chainik = None

if _chainik is not None:   # the FR3's closed form, compiled (fr3_ik.solutions' arithmetic)
    _solutions, _nearest = _chainik.fr3_solutions, _chainik.fr3_nearest
else:   # pragma: no cover
    from pointing.runtime.arms.fr3_ik import solutions as _solutions

    def _nearest(R, p, q7, lo, hi, near, w2):
        return FrankaIK._pick(_solutions(R, p, q7, lo, hi), near, w2)

#: The pose error (SE(3)'s log, m and rad) below which a solve is done with the pose.
DONE = 1e-10
#: Below this pose error (m and rad together) steps pull to the seed; above, plain LM.
NEAR = 1e-2
#: The pull's step (rad, weighted) below which the nearest solution is reached.
PULL_TOL2 = 1e-10
#: Steps along the self-motion at most once the pose is reached.
PULL_STEPS = 8
#: The FR3's closed form: the step of q7 along the self-motion below which the solution is
#: the nearest (the distance is then within about 1e-7 of its least).
STEP7 = 1e-4
#: … and the step after which a near start stops (the distance within ~1e-6 of least).
ENOUGH = 1e-2
ITERATIONS = 60
#: Steps from a restart still far from the pose after which it is given up (the next is tried).
RESTART_STEPS = 20
#: The FR3: steps from the seed still far from the pose after which the closed form goes on.
FAR_STEPS = 10
#: Restarts: joints drawn once inside the limits (a fixed generator) with their flange poses,
#: and how many of them, the nearest the target and the seed, are tried before random joints.
TABLE, NEAREST = 1000, 8
#: … "nearest": |Δp|² + (RHO·reach)² (3 - tr(R_tᵀR)) + (BETA·reach)² Σ w²(q - seed)², the reach
#: the chain's length (m): a turn of the flange counts as RHO·reach of its travel, a joint's
#: turn away from the seed as BETA·reach (measured on the FR3 and a 6-joint arm: more BETA
#: ends nearer the seed, in more steps for the slowest tenth of the solves).
RHO, BETA = 0.2, 0.05
_F64 = np.dtype(np.float64)
_LOCAL = pin.ReferenceFrame.LOCAL
_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def chain_model(plant, flange, joints) -> tuple[pin.Model, int, list[int]]:
    """A pinocchio model of ``joints`` (the arm's, in the plant's position order) ending at
    ``flange`` (a Drake frame), in the world; its frame index for the flange; and each
    joint's index in the plant's positions."""
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, np.zeros(plant.num_positions()))
    model = pin.Model()
    parent, X_prev = 0, np.eye(4)
    for j in joints:
        X_WF = j.frame_on_parent().CalcPoseInWorld(ctx).GetAsMatrix4()
        place = np.linalg.solve(X_prev, X_WF)
        if j.type_name() == "revolute":
            jm = pin.JointModelRevoluteUnaligned(*np.asarray(j.revolute_axis(), float))
        else:
            jm = pin.JointModelPrismaticUnaligned(*np.asarray(j.translation_axis(), float))
        parent = model.addJoint(parent, jm, pin.SE3(place[:3, :3], place[:3, 3]), j.name())
        X_prev = X_WF
    X_WA = flange.CalcPoseInWorld(ctx).GetAsMatrix4()
    P = np.linalg.solve(X_prev, X_WA)
    fid = model.addFrame(pin.Frame("ARM", parent, pin.SE3(P[:3, :3], P[:3, 3]),
                                   pin.FrameType.OP_FRAME))
    return model, fid, [j.position_start() for j in joints]


def chain_buffer(model: pin.Model, frame: int, lower, upper, winv) -> np.ndarray | None:
    """The chain as runtime/arms/_chainik.c reads it; None if the model is not a serial chain
    of revolute and prismatic joints ending at ``frame``."""
    n = model.nq
    if model.njoints != n + 1 or model.frames[frame].parentJoint != n:
        return None
    out = [float(n)]
    for i in range(1, model.njoints):
        if model.parents[i] != i - 1:
            return None
        name = model.joints[i].shortname()
        if "Revolute" in name:
            kind = 0.0
        elif "Prismatic" in name:
            kind = 1.0
        else:
            return None
        M = model.jointPlacements[i]
        axis = np.asarray(model.joints[i].extract().axis, float)
        out += M.rotation.ravel().tolist() + M.translation.tolist() + axis.tolist() + [kind]
    F = model.frames[frame].placement
    out += F.rotation.ravel().tolist() + F.translation.tolist()
    out += list(map(float, lower)) + list(map(float, upper)) + list(map(float, winv))
    return np.array(out)


def compiled_chain(model: pin.Model, frame: int, lower, upper, winv):
    """The chain's kinematics in C (runtime/arms/_chainik.c), or None if the extension was not
    built (the numpy and pinocchio code then does the same work) or the chain is not one it
    reads."""
    if _chainik is None:
        return None
    buf = chain_buffer(model, frame, lower, upper, winv)
    return None if buf is None else _chainik.Chain(buf)


def _rot_log(R: np.ndarray) -> np.ndarray:
    """The rotation vector of R (world axes), exact near 0 and π."""
    return pin.log3(R)


class FastIK:
    """FK and IK of ARM on a pinocchio copy of the arm's chain (see the module's text).

    ``order``: the plant's position index of each chain joint; ``weights`` scale the joint
    distance (1 per rad)."""

    def __init__(self, model: pin.Model, frame: int, lower, upper, weights,
                 restarts: int = 40):
        self.model, self.frame = model, frame
        self.data = model.createData()
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.n = model.nq
        self._lo_l, self._hi_l = self.lower.tolist(), self.upper.tolist()
        self.weights = np.asarray(weights, float)
        self._winv = 1.0 / self.weights ** 2
        self.restarts = restarts
        self._draw_lo = np.where(np.isfinite(self.lower), self.lower, -math.pi)
        self._draw_hi = np.where(np.isfinite(self.upper), self.upper, math.pi)
        self._unweighted = bool(np.all(self._winv == 1.0))
        self._tiny = 1e-14 * np.eye(6)
        self._c = compiled_chain(model, frame, self.lower, self.upper, self._winv)
        self._failed = None

    # --- kinematics -----------------------------------------------------------------------
    def fk(self, q: np.ndarray) -> np.ndarray:
        """ARM in the world at ``q`` (4x4)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.frame].homogeneous

    def pose(self, q) -> np.ndarray | None:
        """ARM in the world at ``q`` (4x4) by the compiled chain if ``q`` is a finite float64
        array of the arm's joints, else None (the caller's general path checks it)."""
        c = self._c
        if c is None or type(q) is not np.ndarray or q.dtype != _F64 or q.shape != (self.n,):
            return None
        out = np.empty((4, 4))
        return out if c.fk(q if q.flags.c_contiguous else q.copy(), out) else None

    def inside(self, q: np.ndarray, slack: float = 1e-10) -> bool:
        return bool(np.all(q >= self.lower - slack) and np.all(q <= self.upper + slack))

    def errors(self, q: np.ndarray, target: np.ndarray) -> tuple[float, float]:
        """(position error m, angle error rad) of ARM at ``q`` from ``target``."""
        M = self.fk(q)
        return (float(np.linalg.norm(target[:3, 3] - M[:3, 3])),
                float(np.linalg.norm(_rot_log(target[:3, :3] @ M[:3, :3].T))))

    def verified(self, q, target: np.ndarray) -> bool:
        """Within 1e-6 inch and 1e-4° of ``target``, every joint inside its limits."""
        if q is None:
            return False
        v = q.tolist()
        if not math.isfinite(sum(v)) or not all(
                a - 1e-12 <= x <= b + 1e-12 for x, a, b in zip(v, self._lo_l, self._hi_l)):
            return False
        if self._c is not None:
            ep, eo = self._c.errors(np.ascontiguousarray(q, float),
                                    np.ascontiguousarray(target, float))
            return ep <= IK_POS_TOL and eo <= IK_ROT_TOL
        pin.framesForwardKinematics(self.model, self.data, q)
        M = self.data.oMf[self.frame]
        d = target[:3, 3] - M.translation
        w = pin.log3(target[:3, :3] @ M.rotation.T)
        return (math.sqrt(float(np.dot(d, d))) <= IK_POS_TOL
                and math.sqrt(float(np.dot(w, w))) <= IK_ROT_TOL)

    # --- solving --------------------------------------------------------------------------
    def _starts(self, n: int) -> np.ndarray:
        """The first ``n`` restarts of :func:`ik.starts` (the same for every solve), as rows."""
        have = getattr(self, "_start_rows", None)
        if have is None or len(have) < n:
            it = starts(np.zeros(self.n), self._draw_lo, self._draw_hi, n)
            next(it)
            have = self._start_rows = np.array(list(it)).reshape(n, self.n)
        return np.ascontiguousarray(have[:n])

    def _table(self) -> tuple[np.ndarray, np.ndarray]:
        """The restarts' stored samples (made once): TABLE joint vectors inside the limits (a
        fixed generator), and each one's flange pose as 12 numbers (R row by row, then p);
        and the weights of "nearest" (see RHO)."""
        have = getattr(self, "_table_rows", None)
        if have is None:
            L = self._reach()
            self._rho2, self._beta2 = (RHO * L) ** 2, (BETA * L) ** 2
            rng = np.random.default_rng(2740)
            tq = rng.uniform(self._draw_lo, self._draw_hi, (TABLE, self.n))
            tp = np.empty((TABLE, 12))
            for i, q in enumerate(tq):
                M = self.fk(q)
                tp[i, :9], tp[i, 9:] = M[:3, :3].ravel(), M[:3, 3]
            have = self._table_rows = (np.ascontiguousarray(tq), tp)
        return have

    def _reach(self) -> float:
        """The chain's length (m): its joints' and flange's offsets along it."""
        model = self.model
        reach = sum(float(np.linalg.norm(model.jointPlacements[i].translation))
                    for i in range(1, model.njoints))
        return reach + float(np.linalg.norm(model.frames[self.frame].placement.translation))

    def _nearest_rows(self, target: np.ndarray, seed: np.ndarray) -> np.ndarray:
        """The NEAREST stored samples nearest ``target`` and ``seed`` (see TABLE), nearest
        first (the compiled restarts choose them so too)."""
        tq, tp = self._table()
        d = (np.sum((tp[:, 9:] - target[:3, 3]) ** 2, axis=1)
             + self._rho2 * (3.0 - tp[:, :9] @ target[:3, :3].ravel())
             + self._beta2 * np.sum(self.weights ** 2 * (tq - seed) ** 2, axis=1))
        return tq[np.argsort(d, kind="stable")[:NEAREST]]

    #: Steps from the seed still far from the target after which :meth:`quick` gives up.
    _far = ITERATIONS
    #: Whether :meth:`quick` goes on with the restarts (FrankaIK: with its closed form).
    _restarts_in_quick = True

    def quick(self, target, seed) -> np.ndarray | None:
        """:meth:`solve`'s common case in one compiled call: a float64 4x4 target that is a
        finite rigid transform to 1e-12 and a finite float64 seed; the iteration from the
        seed (clipped to the limits) pulled to it, and its answer if it is verified.  None
        otherwise (the arguments of another kind, a far seed, a limit in the way): then
        :meth:`solve` does it all, with its checks and fall-backs."""
        c = self._c
        if (c is None or type(target) is not np.ndarray or type(seed) is not np.ndarray
                or target.shape != (4, 4) or seed.shape != (self.n,)
                or target.dtype != _F64 or seed.dtype != _F64):
            return None
        if not target.flags.c_contiguous:   # (Drake's poses are in Fortran order)
            target = np.ascontiguousarray(target)
        if not seed.flags.c_contiguous:
            seed = np.ascontiguousarray(seed)
        q = np.empty(self.n)
        r = c.quick(target, seed, self._far, q, IK_POS_TOL, IK_ROT_TOL)
        if r == 1:
            return q
        if r == 0 and self._restarts_in_quick:   # the restarts, as solve makes them
            q_best = np.empty(self.n)
            tq, tp = self._table()
            k, err = c.restarts_near(target, seed, tq, tp, NEAREST, self._starts(self.restarts),
                                     q_best, q_best, IK_POS_TOL, IK_ROT_TOL, RESTART_STEPS,
                                     self._rho2, self._beta2)
            if k > 0:
                return q_best
            target = as_pose(target)
            best = min(self.errors(q, target), self.errors(q_best, target), key=sum)
            self._failed = (target.tobytes(), np.clip(seed, self.lower, self.upper).tobytes(),
                            best)   # (the general path does not do it all again)
        elif r == 0:   # the rest of the solve (as the general path would make it)
            target, seed = as_pose(target), np.clip(seed, self.lower, self.upper)
            q, best = self.solve(target, seed, _first=False)
            if q is not None:
                return q
            self._failed = (target.tobytes(), seed.tobytes(), best)   # (not again)
        return None

    def _failed_before(self, target: np.ndarray, seed: np.ndarray):
        """The closest attempt if :meth:`quick` has just failed on the same target and seed
        (the general path then does not do it all again), else None."""
        f, self._failed = self._failed, None
        if f is not None and f[0] == target.tobytes() and f[1] == seed.tobytes():
            return f[2]
        return None

    def _descend(self, target: np.ndarray, start: np.ndarray, seed: np.ndarray | None,
                 limits: bool, far: int = ITERATIONS):
        """The iteration from ``start`` (pulled to ``seed`` once near, unless None): (joints,
        error) where it stopped, the error the norm of SE(3)'s log of the pose error (ARM's
        axes) at the joints returned.  It gives up after ``far`` steps still far.  (The
        compiled chain does the same iteration, its error in the world's axes: the position
        error and the rotation vector.)"""
        c = self._c
        if c is not None:
            q = np.empty(self.n)
            err = c.descend(np.ascontiguousarray(target, float), np.ascontiguousarray(start, float),
                            None if seed is None else np.ascontiguousarray(seed, float),
                            1 if limits else 0, far, q)
            return q, err
        model, data, frame = self.model, self.data, self.frame
        lo, hi, winv, ones = self.lower, self.upper, self._winv, self._unweighted
        jac, log6, dot, Mt = pin.computeFrameJacobian, pin.log6, np.dot, pin.SE3(target)
        fk = pin.framesForwardKinematics
        oMf, tiny = data.oMf, self._tiny
        q = start.copy()
        err = math.inf
        lam_far, prev = 1e-3, math.inf
        pull, prev_near, settle = 1.0, math.inf, PULL_STEPS
        for k in range(ITERATIONS):
            fk(model, data, q)   # (the local Jacobian does not update the placements)
            J = jac(model, data, q, frame, _LOCAL)
            e = log6(oMf[frame].actInv(Mt)).vector
            err = math.sqrt(dot(e, e))
            Jw = J if ones else J * winv
            A = dot(J, Jw.T)
            if err > NEAR or seed is None:
                if err < DONE or (k >= far and err > 10 * NEAR):
                    break
                # Levenberg-Marquardt: damping with the error, more while it does not fall
                lam_far = lam_far * 0.5 if err < prev else lam_far * 4.0
                prev = err
                A.flat[::7] += lam_far + 0.5 * err * err
                y, info = dposv(A, e, overwrite_a=1)[1:]
                if info:
                    return q, err
                dq = dot(y, Jw)
            else:
                if err < DONE:
                    settle -= 1       # on the pose: a few steps along the self-motion only
                    if settle < 0:
                        break
                elif err > prev_near:
                    pull *= 0.5       # the pull overshot: pull less
                prev_near = err
                d0 = pull * (seed - q)
                A += tiny
                y, info = dposv(A, e - dot(J, d0), overwrite_a=1)[1:]
                if info:
                    return q, err
                dq = d0 + dot(y, Jw)
                if err < DONE and dot(dq, dq) < PULL_TOL2:
                    break
            q += dq
            if limits and (min(q - lo) < 0.0 or min(hi - q) < 0.0):
                over, under = q > hi, q < lo
                q[over], q[under] = hi[over], lo[under]
                # near the pose, a joint at its limit is held there: the next steps move
                # the others (the pull to the seed may ask it to go on)
                if err <= NEAR and seed is not None:
                    if ones:
                        winv, ones = winv.copy(), False
                    winv[over | under] = 0.0
        return q, err

    def solve(self, target: np.ndarray, seed: np.ndarray, limits: bool = True,
              restarts: int | None = None, _first: bool = True):
        """(joints, None) reaching ``target`` (world 4x4), or (None, (position error, angle
        error) of the closest attempt): from the seed, then from restarts.  (``_first``
        False: not from the seed, which :meth:`quick` has tried.)"""
        if _first and limits and restarts is None:
            failed = self._failed_before(target, seed)
            if failed is not None:
                return None, failed
        best, best_q = math.inf, seed
        n = self.restarts if restarts is None else restarts
        if self._c is not None and limits:   # the same loop, compiled
            if _first:
                q, err = self._descend(target, seed, seed, True)
                if err < 1e-9 and self.verified(q, target):
                    return q, None
                best, best_q = err, q
            if n:
                q, q_best = np.empty(self.n), np.empty(self.n)
                tq, tp = self._table()
                k, err = self._c.restarts_near(
                    np.ascontiguousarray(target, float), np.ascontiguousarray(seed, float),
                    tq, tp, NEAREST, self._starts(n), q, q_best, IK_POS_TOL, IK_ROT_TOL,
                    RESTART_STEPS, self._rho2, self._beta2)
                if k > 0:
                    return q, None
                if err < best:
                    best_q = q_best
            return None, self.errors(best_q, target)
        tries = list(starts(seed, self._draw_lo, self._draw_hi, n))
        if n:   # (the compiled restarts' order: the nearest stored samples first)
            tries[1:1] = list(self._nearest_rows(target, seed))
        for k, start in enumerate(tries):
            if k == 0 and not _first:
                continue
            q, err = self._descend(target, start, seed if k == 0 else None, limits,
                                   ITERATIONS if k == 0 else RESTART_STEPS)
            if err < 1e-9 and (not limits or self.verified(q, target)):
                return q, None
            if err < best:
                best, best_q = err, q
        return None, self.errors(best_q, target)


def _dist2(q, s, w2) -> float:
    d = 0.0
    for i in range(len(q)):
        x = q[i] - s[i]
        d += w2[i] * x * x
    return d


class FrankaIK(FastIK):
    """The FR3's (and the Panda's) IK: the closed form for a given q7 (runtime/arms/fr3_ik.py)
    with q7 chosen so that the answer is the solution nearest the seed: first q7 of the
    smallest (weighted) step from the seed that the Jacobian says reaches the target, then
    Newton steps along the self-motion (the Jacobian's null space) to the nearest point, each
    step a new closed form on the same branch.  A q7 whose solutions are all outside the
    limits is replaced by the nearest one on a grid over joint 7's range that has one inside.
    Where the closed form finds nothing (a singular pose), the numerical solver of
    :class:`FastIK` does the work."""

    def __init__(self, model, frame, lower, upper, weights, X_WB: np.ndarray, restarts: int = 40):
        super().__init__(model, frame, lower, upper, weights, restarts)
        self._X_BW = np.linalg.inv(X_WB)
        self._lo_f, self._hi_f = self.lower.tolist(), self.upper.tolist()
        self._w2 = (self.weights ** 2).tolist()
        self._far = FAR_STEPS
        self._restarts_in_quick = False
        lo7, hi7 = self._lo_f[6], self._hi_f[6]
        self._grid = np.linspace(lo7, hi7, 25).tolist()
        self._w2_a, self._grid_a = np.array(self._w2), np.array(self._grid)
        # (an extension built from an older _chainik.c has no fr3_closed: the Python then)
        self._fr3_closed = getattr(self._c, "fr3_closed", None)

    @staticmethod
    def _pick(sols, near, w2):
        """Of ``sols``, the one nearest ``near`` (weighted); None if there is none."""
        best, best_d = None, math.inf
        for s in sols:
            d = 0.0
            for i in range(7):
                x = s[i] - near[i]
                d += w2[i] * x * x
            if d < best_d:
                best, best_d = s, d
        return best

    def _along(self, R, p, q, s, lo, hi, w2, enough: float = 0.0):
        """From the solution ``q``, along the self-motion (joint 7 within ``lo[6]`` …
        ``hi[6]``, the other joints kept inside ``lo``, ``hi``) to the one nearest ``s``,
        where the distance's derivative Σ w² (q - s) n is 0 (n: J n = 0, n7 = 1): a
        Gauss-Newton step, then secant steps."""
        nearest = _nearest
        model, data, frame = self.model, self.data, self.frame
        last = None
        c, nq = self._c, np.empty(7)
        for _ in range(8):
            if c is not None:
                if c.null(np.array(q), nq):
                    break
                n = nq.tolist()
            else:
                J = pin.computeFrameJacobian(model, data, np.array(q), frame, _WORLD)
                x, info = dgesv(J[:, :6], -J[:, 6])[2:]
                if info:
                    break
                n = x.tolist()
                n.append(1.0)
            num = den = 0.0
            for i in range(7):
                num += w2[i] * (q[i] - s[i]) * n[i]
                den += w2[i] * n[i] * n[i]
            step = -num / den
            if last is not None and num != last[1]:
                secant = -num * (q[6] - last[0]) / (num - last[1])
                if 0.0 < secant / step < 4.0:
                    step = secant
            last = (q[6], num)
            if abs(step) < STEP7:
                break
            for _ in range(3):
                q7 = min(max(q[6] + step, lo[6]), hi[6])
                q2 = nearest(R, p, q7, lo, hi, q, w2)
                if q2 is not None:
                    break
                step *= 0.5
            else:
                break
            if abs(q2[6] - q[6]) < 1e-12:
                break
            q = q2
            if abs(step) < enough:
                break   # a small step from a near start: the distance is within ~step² of least
        return q

    def _predict(self, target: np.ndarray, seed: np.ndarray):
        """(q7, weighted length) of the least step from ``seed`` that the Jacobian there says
        reaches ``target``; None if it cannot say."""
        if self._c is not None:
            dq = np.empty(self.n)
            if self._c.step(np.ascontiguousarray(target, float), seed, dq):
                return None
            w2, d = self._w2, dq.tolist()
            length = 0.0
            for i in range(7):   # (in order, as runtime/arms/_chainik.c sums it)
                length += d[i] * d[i] * w2[i]
            return (min(max(float(seed[6]) + float(dq[6]), self._lo_f[6]), self._hi_f[6]),
                    math.sqrt(length))
        model, data, frame = self.model, self.data, self.frame
        pin.framesForwardKinematics(model, data, seed)
        J = pin.computeFrameJacobian(model, data, seed, frame, _LOCAL)
        e = pin.log6(data.oMf[frame].actInv(pin.SE3(target))).vector
        Jw = J * self._winv
        A = np.dot(J, Jw.T)
        A += self._tiny
        y, info = dposv(A, e, overwrite_a=1)[1:]
        if info:
            return None
        dq = np.dot(y, Jw)
        return (min(max(float(seed[6]) + float(dq[6]), self._lo_f[6]), self._hi_f[6]),
                math.sqrt(float(np.dot(dq * dq, self.weights ** 2))))

    def _closed(self, target: np.ndarray, seed: np.ndarray):
        """The solution nearest ``seed`` inside the limits by the closed form, or None: in
        one compiled call (runtime/arms/_chainik.c's fr3_closed, :meth:`_closed_py`'s
        floating-point operations in its order: the same bits) if the chain is compiled."""
        closed = self._fr3_closed
        if closed is None:
            return self._closed_py(target, seed)
        TB = np.ascontiguousarray(self._X_BW @ target)
        q = np.empty(7)
        if closed(np.ascontiguousarray(target, float), TB, np.ascontiguousarray(seed, float),
                  self._w2_a, self._grid_a, q):
            return q
        return None

    def _closed_py(self, target: np.ndarray, seed: np.ndarray):
        """:meth:`_closed` in Python (on the compiled closed form if there is one)."""
        solutions, nearest = _solutions, _nearest
        TB = self._X_BW @ target
        R, p = TB[:3, :3].tolist(), TB[:3, 3].tolist()
        lo, hi, w2 = self._lo_f, self._hi_f, self._w2
        s = seed.tolist()
        # The common case: q7 of the weighted least step from the seed that the Jacobian
        # says reaches the target, the nearest solution there inside the limits, one step
        # along the self-motion (more if that one is long).
        guess = self._predict(target, seed)
        if guess is not None:
            q7, length = guess
            q = nearest(R, p, q7, lo, hi, s, w2)
            # (a solution much farther than the step is on another branch: the slow way)
            if q is not None and _dist2(q, s, w2) <= (2.0 * length + 0.05) ** 2:
                q = self._along(R, p, q, s, lo, hi, w2, ENOUGH)
                return np.array(q)
        # First without the limits (each angle within half a turn of the seed's): the
        # branch the seed is on, to its nearest point; most often inside the limits.
        pi = math.pi
        lo_s = [v - pi for v in s]
        hi_s = [v + pi for v in s]
        lo_s[6], hi_s[6] = lo[6], hi[6]
        sols = solutions(R, p, s[6], lo_s, hi_s)
        # (a branch may end short of the seed's q7: also at the predicted q7)
        if guess is not None:
            sols += solutions(R, p, guess[0], lo_s, hi_s)
        q = self._pick(sols, s, w2)
        if q is not None:
            q = self._along(R, p, q, s, lo_s, hi_s, w2)
            q = [_into(v, a, b) for v, a, b in zip(q, lo, hi)]
            if None not in q:
                return np.array(q)
        # Inside the limits: the nearest of the solutions at the seed's q7 and on a grid
        # over joint 7's range, then along the self-motion inside the limits.
        sols = [nearest(R, p, s[6], lo, hi, s, w2)]
        for q7 in self._grid:
            sols.append(nearest(R, p, q7, lo, hi, s, w2))
        q = self._pick([v for v in sols if v is not None], s, w2)
        if q is None:
            return None
        return np.array(self._along(R, p, q, s, lo, hi, w2))

    def solve(self, target: np.ndarray, seed: np.ndarray, limits: bool = True,
              restarts: int | None = None, _first: bool = True):
        if _first and limits and restarts is None:
            failed = self._failed_before(target, seed)
            if failed is not None:
                return None, failed
        if limits:
            # From the seed (most often enough: a near seed); else from the closed form's
            # solution nearest the seed, pulled to the seed.
            if _first:
                q, err = self._descend(target, seed, seed, True, FAR_STEPS)
                if err < 1e-9 and self.verified(q, target):
                    return q, None
            q = self._closed(target, seed)   # inside the limits by its construction
            if q is not None:
                q2, err = self._descend(target, q, seed, True)
                for q in (q2, q) if err < 1e-9 else (q,):
                    if self.verified(q, target):
                        return q, None
        return super().solve(target, seed, limits, restarts, _first)


def _is_franka(ik: FastIK, X_WB: np.ndarray) -> bool:
    """Whether the chain has the FR3's kinematics from its root (the closed form finds the
    joints of a few random configurations back from their FK)."""
    solutions = _solutions
    if ik.n != 7:
        return False
    X_BW = np.linalg.inv(X_WB)
    rng = np.random.default_rng(7)
    wide_lo, wide_hi = [-10.0] * 7, [10.0] * 7
    for _ in range(4):
        q = rng.uniform(-2.5, 2.5, 7)
        T = X_BW @ ik.fk(q)
        sols = solutions(T[:3, :3].tolist(), T[:3, 3].tolist(), float(q[6]), wide_lo, wide_hi)
        if not any(np.abs((np.array(s) - q + math.pi) % (2 * math.pi) - math.pi).max() < 1e-9
                   for s in sols):
            return False
    return True


def arm_kinematics(plant, flange, joints, lower, upper, weights, X_WB: np.ndarray) -> FastIK:
    """FK and IK of ARM for the arm whose ``joints`` (in the plant's position order, every
    degree of freedom of the plant) move ``flange``: :class:`FrankaIK` for an arm with the
    FR3's kinematics (its root at ``X_WB``), else :class:`FastIK`."""
    model, frame, order = chain_model(plant, flange, joints)
    if order != list(range(len(order))):   # pragma: no cover - _chain's checks rule it out
        raise ValueError("the arm's joints are not the plant's positions in chain order")
    ik = FastIK(model, frame, lower, upper, weights)
    if _is_franka(ik, X_WB):
        ik = FrankaIK(model, frame, lower, upper, weights, X_WB)
    return ik
