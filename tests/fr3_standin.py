"""A stand-in for the FR3 model in the workcell, for the franky driver's tests.

It is the FR3 that franky-sim itself simulates (its ``fr3_clean.urdf``, loaded in Drake, base
welded at ``BASE``), with FK, Drake IK, limits, one scene frame and an optional test obstacle: just
what :class:`~pointing.runtime.arms.franka.FrankaArm` asks of its model.  The project's own FR3
model (``runtime/models/fr3.urdf`` in a SimulatedArm) replaces it where it is available.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pointing.runtime.arms.base import ArmError, Manipulator, MotionPlan

BASE = np.array([0.5, 0.4, 0.0])   # where the FR3's base stands in the world (m)
# The FR3's joint limits (Franka's datasheet; franky-sim's MuJoCo model has the same ranges).
LIMIT_LO = np.array([-2.7437, -1.7837, -2.9007, -3.0421, -2.8065, 0.5445, -3.0159])
LIMIT_HI = np.array([2.7437, 1.7837, 2.9007, -0.1518, 2.8065, 4.5169, 3.0159])


class FR3StandIn(Manipulator):
    name = "FR3 model (stand-in)"
    simulated_operator = True

    def __init__(self):
        import importlib.util

        from pydrake.math import RigidTransform
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import MultibodyPlant

        urdf = Path(importlib.util.find_spec("franky_sim").origin).parent / "assets" / "fr3_clean.urdf"
        plant = MultibodyPlant(0.0)
        (model,) = Parser(plant).AddModels(str(urdf))
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", model),
                         RigidTransform(BASE))
        plant.Finalize()
        self.plant, self.ctx = plant, plant.CreateDefaultContext()
        self.flange = plant.GetFrameByName("link8", model)
        self._lo, self._hi = LIMIT_LO.copy(), LIMIT_HI.copy()
        self._q = np.array([0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785])
        self._tip = np.array([0.0, 0.0, 0.15])     # a 15 cm pointer along link8's z
        self.blocked = None     # a test's obstacle: q -> True where the arm would collide
        fid = np.eye(4)
        fid[:3, 3] = BASE + [0.45, 0.1, 0.05]
        self._frames = {"fiducial": fid}

    dof = 7
    joint_labels = tuple(f"joint {i}" for i in range(1, 8))
    joint_kinds = ("revolute",) * 7

    @property
    def q(self):
        return self._q.copy()

    @property
    def joint_limits(self):
        return self._lo.copy(), self._hi.copy()

    @property
    def home_q(self):
        return np.array([0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785])

    @property
    def base_pose(self):
        T = np.eye(4)
        T[:3, 3] = BASE
        return T

    @property
    def tip_offset(self):
        return self._tip.copy()

    def arm_pose(self, q=None):
        self.plant.SetPositions(self.ctx, self._q if q is None else np.asarray(q, float))
        return self.flange.CalcPoseInWorld(self.ctx).GetAsMatrix4()

    def check_limits(self, q):
        q = np.asarray(q, float)
        for i in range(7):
            if not (self._lo[i] - 1e-12 <= q[i] <= self._hi[i] + 1e-12):
                raise ArmError(f"{self.joint_labels[i]} = {math.degrees(q[i]):.3f}° is outside "
                               "its range", "limits")
        return np.clip(q, self._lo, self._hi)

    def set_q(self, q):
        self._q = self.check_limits(q)

    def solve_ik(self, target_pose, seed=None):
        """Damped least squares on Drake's Jacobian from the seed, then from random restarts."""
        from pydrake.multibody.tree import JacobianWrtVariable

        T = np.asarray(target_pose, float)
        seed = self._q if seed is None else np.asarray(seed, float)
        rng = np.random.default_rng(7)
        W = self.plant.world_frame()
        for start in [seed] + [rng.uniform(self._lo, self._hi) for _ in range(20)]:
            q = start.copy()
            for _ in range(200):
                X = self.arm_pose(q)
                R = T[:3, :3] @ X[:3, :3].T
                w = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
                e = np.concatenate([w, T[:3, 3] - X[:3, 3]])
                if np.linalg.norm(e) < 1e-12:
                    break
                J = self.plant.CalcJacobianSpatialVelocity(
                    self.ctx, JacobianWrtVariable.kQDot, self.flange, np.zeros(3), W, W)
                dq = J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), e)
                q = np.clip(q + dq / max(1.0, np.max(np.abs(dq)) / 0.3), self._lo, self._hi)
            X = self.arm_pose(q)
            if (np.linalg.norm(X[:3, 3] - T[:3, 3]) < 1e-9
                    and np.linalg.norm(X[:3, :3] - T[:3, :3]) < 1e-9):
                return q
        raise ArmError("unreachable: no joints put the FR3's flange there", "unreachable")

    def scene_frames(self):
        return {k: v.copy() for k, v in self._frames.items()}

    def frame_pose(self, name):
        if name not in self._frames:
            raise ArmError(f"there is no scene frame {name!r}", "unknown frame")
        return self._frames[name].copy()

    def collision_pairs(self, q=None):
        q = self._q if q is None else q
        return [("fr3::link7", "obstacle")] if self.blocked and self.blocked(q) else []

    def path_collision(self, q_from, q_to):
        q_from, q_to = np.asarray(q_from, float), np.asarray(q_to, float)
        n = max(int(math.ceil(np.max(np.abs(q_to - q_from)) / math.radians(0.5))), 1)
        for k in range(1, n + 1):
            q = q_from + (k / n) * (q_to - q_from)
            if self.collision_pairs(q):
                return k / n, self.collision_pairs(q)
        return None

    def plan_to_pose(self, target_pose):
        return self.plan_to_joints(self.solve_ik(target_pose))

    def plan_to_joints(self, q):
        return MotionPlan(self._q.copy(), self.check_limits(q))

    def execute(self, plan, confirm=None):
        self._q = plan.q_to.copy()
        return self.q

    def stop(self):
        pass

    def hand_guide(self, wait):
        wait()
        return self.q

    def person_moves_to(self, q):
        self.set_q(q)
        return self.q

    def touch_flange_pose(self, point, down=(0.0, 0.0, -1.0), spin: float = 0.0):
        """The flange pose at which the tip touches ``point`` with the pointer along ``down``."""
        d = np.asarray(down, float) / np.linalg.norm(down)
        x = np.cross([0.0, 1.0, 0.0], d)
        if np.linalg.norm(x) < 1e-6:
            x = np.cross([1.0, 0.0, 0.0], d)
        x /= np.linalg.norm(x)
        y = np.cross(d, x)
        R = np.column_stack([x, y, d])
        c, s = math.cos(spin), math.sin(spin)
        R = R @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = np.asarray(point, float) - R @ self._tip
        return T
