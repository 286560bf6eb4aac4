"""Inverse kinematics for any 6- or 7-joint arm in a Drake plant.

Drake's ``InverseKinematics`` with SNOPT (major feasibility and optimality tolerances 1e-8),
in the cost formulation: the pose error as costs (position, per m²; orientation), plus a small
cost on the weighted distance from the seed, so that of the many solutions of a redundant arm
the one nearest the seed is taken.  The optimum is then polished by Newton steps on the
plant's Jacobian (minimum-norm, so it stays where the optimiser put it) until the pose is
exact to about 1e-12, and verified: within 1e-6 inch and 1e-4 degree of the target, every
joint inside its limits.  A far seed may need restarts: random joints inside the limits (a
fixed generator, so the result does not depend on history), still pulled to the seed.

The plant must have no degrees of freedom but the arm's (everything else welded).
"""
from __future__ import annotations

import math

import numpy as np

from pointing.runtime.kinematics import IK_POS_TOL, IK_ROT_TOL, pose_error, rot_between

SNOPT_TOL = 1e-8
#: Weight of the distance from the seed, beside a pose cost of 1 per m² and per rad².
SEED_WEIGHT = 1e-4
AIM = 1e-12


def starts(seed: np.ndarray, lo: np.ndarray, hi: np.ndarray, restarts: int):
    """``seed``, then ``restarts`` random joints between ``lo`` and ``hi`` (a fixed
    generator, so that a solve does not depend on history)."""
    yield seed
    rng = np.random.default_rng(274)
    for _ in range(restarts):
        yield rng.uniform(lo, hi)


class DrakeIK:
    """IK of ``frame`` (ARM) of ``plant``; ``weights`` scale the joint distance (1 per rad)."""

    def __init__(self, plant, frame, lower: np.ndarray, upper: np.ndarray, weights: np.ndarray,
                 restarts: int = 40):
        from pydrake.math import RotationMatrix
        from pydrake.multibody.inverse_kinematics import InverseKinematics
        from pydrake.multibody.tree import JacobianWrtVariable
        from pydrake.solvers import SnoptSolver, SolverOptions

        self._IK, self._Rot, self._JW = InverseKinematics, RotationMatrix, JacobianWrtVariable
        self.plant = plant
        self.frame = frame
        self.world = plant.world_frame()
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.weights = np.asarray(weights, float)
        self.restarts = restarts
        # Where a limit is infinite (a continuous joint), restarts draw from ±π.
        self._draw_lo = np.where(np.isfinite(self.lower), self.lower, -math.pi)
        self._draw_hi = np.where(np.isfinite(self.upper), self.upper, math.pi)
        self._solver = SnoptSolver()
        if not self._solver.available():  # pragma: no cover - the drake wheel has SNOPT
            from pydrake.solvers import IpoptSolver
            self._solver = IpoptSolver()
        self._options = SolverOptions()
        if isinstance(self._solver, SnoptSolver):
            sid = self._solver.solver_id()
            self._options.SetOption(sid, "Major feasibility tolerance", SNOPT_TOL)
            self._options.SetOption(sid, "Major optimality tolerance", SNOPT_TOL)
        self._ctx = plant.CreateDefaultContext()
        #: The arm's compiled chain (runtime/arms/_chainik.c), if it has one: the person's
        #: touches ask it where the pointer's shaft goes (runtime/arms/touch_any.py).
        self.chain = None
        # Derived once from the weights and limits (which never change): the polish's inverse
        # weights and its regularisation, the pull to the seed, the limits with each slack.
        self._winv, self._tiny = 1.0 / self.weights ** 2, 1e-14 * np.eye(6)
        self._pull_w = 2.0 * SEED_WEIGHT * np.diag(self.weights ** 2)
        self._bounds: dict = {}
        self._touch_prog = None     # made at the first touch: [ik, prog, q, its costs]

    # --- the plant's kinematics -----------------------------------------------------------
    def fk(self, q: np.ndarray) -> np.ndarray:
        self.plant.SetPositions(self._ctx, q)
        return self.frame.CalcPoseInWorld(self._ctx).GetAsMatrix4()

    def _jacobian(self, q: np.ndarray) -> np.ndarray:
        """Rows [ω; v] of ARM's origin, world axes."""
        self.plant.SetPositions(self._ctx, q)
        return self.plant.CalcJacobianSpatialVelocity(
            self._ctx, self._JW.kQDot, self.frame, np.zeros(3), self.world, self.world)

    def inside(self, q: np.ndarray, slack: float = 1e-10) -> bool:
        lu = self._bounds.get(slack)
        if lu is None:      # (the limits with the slack, computed once: the same bits)
            lu = self._bounds[slack] = (self.lower - slack, self.upper + slack)
        return bool((q >= lu[0]).all() and (q <= lu[1]).all())

    def errors(self, q: np.ndarray, target: np.ndarray) -> tuple[float, float]:
        eo, ep = pose_error(self.fk(q), target)
        return math.sqrt(ep.dot(ep)), math.sqrt(eo.dot(eo))   # (np.linalg.norm's arithmetic)

    def verified(self, q: np.ndarray | None, target: np.ndarray) -> bool:
        if q is None or not np.all(np.isfinite(q)) or not self.inside(q, 1e-12):
            return False
        ep, eo = self.errors(q, target)
        return ep <= IK_POS_TOL and eo <= IK_ROT_TOL

    def polish(self, q: np.ndarray, target: np.ndarray, limits: bool = True) -> np.ndarray | None:
        """Newton steps (weighted minimum norm) to the exact pose; None if they do not get
        there inside the limits."""
        winv, tiny = self._winv, self._tiny
        plant, ctx, frame, world, kq = self.plant, self._ctx, self.frame, self.world, self._JW.kQDot
        zero = np.zeros(3)
        for _ in range(12):
            plant.SetPositions(ctx, q)
            eo, ep = pose_error(frame.CalcPoseInWorld(ctx).GetAsMatrix4(), target)
            if math.sqrt(ep.dot(ep)) < AIM and math.sqrt(eo.dot(eo)) < AIM:   # (their norms)
                break
            # (the Jacobian at the joints just set: as self._jacobian(q) computes it)
            J = plant.CalcJacobianSpatialVelocity(ctx, kq, frame, zero, world, world)
            JW = J * winv
            try:
                dq = JW.T @ np.linalg.solve(JW @ J.T + tiny, np.concatenate((eo, ep)))
            except np.linalg.LinAlgError:
                return None
            q = q + dq
            if limits:
                q = np.clip(q, self.lower, self.upper)
        if limits:
            if not self.inside(q):
                return None
            q = np.clip(q, self.lower, self.upper)
        ep, eo = self.errors(q, target)
        if ep > IK_POS_TOL / 10 or eo > IK_ROT_TOL / 10:
            return None
        return q

    # --- solving ------------------------------------------------------------------------
    def _optimise(self, add_task, start: np.ndarray, seed: np.ndarray | None, limits: bool):
        """SNOPT on the task's costs (plus the pull to ``seed``, unless None) from ``start``."""
        ik = self._IK(self.plant, with_joint_limits=limits)
        add_task(ik)
        prog = ik.get_mutable_prog()
        if seed is not None:
            prog.AddQuadraticErrorCost(self._pull_w, seed, ik.q())
        prog.SetInitialGuess(ik.q(), start)
        result = self._solver.Solve(prog, start, self._options)
        q = np.asarray(result.GetSolution(ik.q()), float)
        return q if np.all(np.isfinite(q)) else None

    def _starts(self, seed: np.ndarray, restarts: int | None = None):
        return starts(seed, self._draw_lo, self._draw_hi,
                      self.restarts if restarts is None else restarts)

    def solve(self, target: np.ndarray, seed: np.ndarray, limits: bool = True,
              restarts: int | None = None):
        """(joints, None) reaching ``target`` (world 4x4), or (None, (position error, angle
        error) of the closest attempt)."""
        p, R = target[:3, 3], self._Rot(target[:3, :3])

        def task(ik):
            ik.AddPositionCost(self.world, p, self.frame, np.zeros(3), np.eye(3))
            ik.AddOrientationCost(self.world, R, self.frame, self._Rot(), 1.0)

        best = (math.inf, math.inf)
        for start in self._starts(seed, restarts):
            q = self._optimise(task, start, seed, limits)
            if q is None:
                continue
            polished = self.polish(q, target, limits)
            if polished is None:
                # The pull to the seed can hold the optimum off the target against a joint
                # limit: optimise the pose alone from there.
                q2 = self._optimise(task, q, None, limits)
                if q2 is not None:
                    q, polished = q2, self.polish(q2, target, limits)
            if polished is not None and (not limits or self.verified(polished, target)):
                return polished, None
            err = self.errors(q, target)
            if err[0] + 0.5 * err[1] < best[0] + 0.5 * best[1]:
                best = err
        return None, best

    def solve_touch(self, point: np.ndarray, direction: np.ndarray, offset: np.ndarray,
                    seed: np.ndarray, restarts: int = 2) -> np.ndarray | None:
        """Joints at which the point ``offset`` (ARM's frame) is at ``point`` (world) with the
        pointer (``offset``'s direction) along ``direction`` (world, unit), any turn about it;
        nearest ``seed``.  None if none is found."""
        length = float(np.linalg.norm(offset))
        u = offset / length if length > 1e-9 else np.array([0.0, 0.0, 1.0])

        # One program for every touch: this touch's costs replace the last one's, and the
        # second optimisation takes the pull to the seed out (the next start puts it back):
        # the same programs, cost for cost in the same order, as building each anew.
        made = self._touch_prog
        if made is None:
            ik = self._IK(self.plant, with_joint_limits=True)
            made = self._touch_prog = [ik, ik.get_mutable_prog(), ik.q(), ()]
        ik, prog, qv, old = made
        for binding in old:
            prog.RemoveCost(binding)
        made[3] = ()
        costs = (ik.AddPositionCost(self.world, point, self.frame, offset, np.eye(3)),
                 ik.AddAngleBetweenVectorsCost(self.world, direction, self.frame, u, 1.0))
        pull = prog.AddQuadraticErrorCost(self._pull_w, seed, qv)
        made[3] = costs + (pull,)

        def solve(start):   # (the start given to Solve is its initial guess: prog's is unused)
            q = np.asarray(self._solver.Solve(prog, start, self._options).GetSolution(qv), float)
            return q if np.all(np.isfinite(q)) else None

        for start in self._starts(seed, restarts):
            q = solve(start)
            if q is None:
                continue
            prog.RemoveCost(pull)
            try:
                q = solve(q)  # the task alone, from the pulled optimum
            finally:
                prog.AddCost(pull)
            if q is None:
                continue
            polished = self.polish_touch(q, point, direction, offset, u)
            if polished is not None:
                return polished
        return None

    def polish_touch(self, q, point, direction, offset, u) -> np.ndarray | None:
        """The exact touch nearest ``q`` (the shaft turned onto the direction, the tip at the
        point), polished and verified; None if the polish does not get there."""
        T = self.fk(q)
        Rm = rot_between(T[:3, :3] @ u, direction) @ T[:3, :3]
        target = np.eye(4)
        target[:3, :3] = Rm
        target[:3, 3] = point - Rm @ offset
        # (What polish returns is verified: inside the limits, finite, within a tenth of the
        # tolerances of the target.)
        return self.polish(q, target)
