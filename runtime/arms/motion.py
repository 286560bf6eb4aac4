"""Collisions, obstacles and computer-made motion on the simulated arm (a part of `SimulatedArm`):
the colliding pairs named for a person, the joint-space path checked at a fine step, the lift of
a touching tip off its surface before a motion, and what the arm is checked against (the scene,
the taught shapes, or both).  Nothing here moves the arm but `execute`.
"""
from __future__ import annotations

import math

import numpy as np

from pointing.runtime.arms.base import ArmError, Confirm, MotionPlan
from pointing.runtime.arms.shaft import SHAFT_LABEL
from pointing.runtime.arms.workcell import LINK_LABELS
from pointing.runtime.kinematics import INCH

#: A computer-made motion that would collide from a pose where the pointer tip touches a part
#: (its tip within TOUCH_GAP of the part's surface, or inside it) first lifts the tip off: a
#: straight move of the first of LIFT_DISTANCES that clears the rest of the way, along the
#: touched surfaces' normal (else back along the pointer), its tip within LIFT_STRAIGHT of the
#: straight line all the way.  A live arm makes it at base.LIFT_SPEED at most.
TOUCH_GAP = 0.005
LIFT_DISTANCES = (INCH, 2 * INCH)
LIFT_STRAIGHT = 0.0005
# Path sampling for a computer-made motion: at most this much joint motion between checks.
PATH_STEP_REVOLUTE = math.radians(0.5)
PATH_STEP_PRISMATIC = 0.005
PATH_STEP_CARTESIAN = 0.01  # bound on the motion of any point of the arm between samples


class Motion:
    """Collisions, planning, lift-off and obstacles (a part of `SimulatedArm`)."""

    # -- collisions ---------------------------------------------------------------------
    def in_collision(self, q=None) -> bool:
        """Whether the arm at `q` (default: current) collides with the scene or itself."""
        q = self._q if q is None else self._joints(q)
        self._plant.SetPositions(self._work_plant, self._arm, q)
        return self._query().HasCollisions()

    def collision_pairs(self, q=None) -> list[tuple[str, str]]:
        """The colliding pairs at `q` (default: current), as readable names; [] if clear."""
        q = self._q if q is None else self._joints(q)
        self._plant.SetPositions(self._work_plant, self._arm, q)
        query = self._query()
        if not query.HasCollisions():
            return []
        inspector = query.inspector()
        try:
            ids = [(p.id_A, p.id_B) for p in query.ComputePointPairPenetration()]
        except Exception:  # a shape pair without penetration support: use the candidates
            ids = [(p.first(), p.second()) if hasattr(p, "first") else tuple(p)
                   for p in query.FindCollisionCandidates()]
        pairs = []
        for a, b in ids:
            pair = tuple(sorted((self._geometry_name(inspector, a),
                                 self._geometry_name(inspector, b))))
            if pair not in pairs:
                pairs.append(pair)
        return pairs or [("the arm", "something")]

    def _query(self):
        return self._plant.get_geometry_query_input_port().Eval(self._work_plant)

    def _geometry_name(self, inspector, geometry_id) -> str:
        if geometry_id == self._shaft_id:
            return SHAFT_LABEL
        carried = getattr(self, "_carried_names", None)   # a part the replay's gripper moved
        if carried and geometry_id in carried:
            return carried[geometry_id]
        if geometry_id in self._taught:
            return self._taught[geometry_id]
        body = self._plant.GetBodyFromFrameId(inspector.GetFrameId(geometry_id))
        if body is None:
            return inspector.GetName(geometry_id)
        if body.model_instance() == self._arm:
            return LINK_LABELS.get(body.name(), body.name()) if self._stanford else body.name()
        model = self._plant.GetModelInstanceName(body.model_instance())
        return model.lstrip("_") if model.startswith("_") else model

    @staticmethod
    def _pair_text(pairs: list[tuple[str, str]]) -> str:
        return "; ".join(f"{a} with {b}" for a, b in pairs)

    def path_collision(self, q_from, q_to) -> tuple[float, list[tuple[str, str]]] | None:
        """The first collision on the joint-space straight line q_from -> q_to, as
        (fraction of the way, pairs), or None if the whole path is clear."""
        q_from = self._joints(q_from, "the start joints")
        q_to = self._joints(q_to, "the end joints")
        dq = q_to - q_from
        prismatic = np.array([k == "prismatic" for k in self._kinds])
        n = max(np.max(np.abs(dq[~prismatic]), initial=0.0) / PATH_STEP_REVOLUTE,
                np.max(np.abs(dq[prismatic]), initial=0.0) / PATH_STEP_PRISMATIC,
                float(np.abs(dq) @ self._levers) / PATH_STEP_CARTESIAN, 1.0)
        n = int(math.ceil(n))
        plant, ctx, arm = self._plant, self._work_plant, self._arm
        port = plant.get_geometry_query_input_port()
        for k in range(1, n + 1):
            s = k / n
            plant.SetPositions(ctx, arm, q_from + s * dq)
            if port.Eval(ctx).HasCollisions():
                return s, self.collision_pairs(q_from + s * dq)
        return None

    # -- motion under computer control -------------------------------------------------
    def _plan(self, q: np.ndarray, what: str, lift_off: bool = False) -> MotionPlan:
        q0 = self._q.copy()
        hit = self.path_collision(q0, q)
        if hit is None:
            return MotionPlan(q0, q.copy(), (q0, q.copy()), 1.0, 0.0, what)
        lift = self.lift_off(q0, q) if lift_off else None
        if lift is None:
            s, pairs = hit
            raise ArmError(f"the path would collide: {self._pair_text(pairs)} at "
                           f"{100 * s:.0f}% of the way", "collision")
        q_lift, length = lift[:2]
        text = self.lift_words(*lift[1:])
        return MotionPlan(q0, q.copy(), (q0, q_lift, q.copy()), 1.0, 0.0,
                          f"first lift {text}; then {what}", lift=length, lift_text=text)

    def plan_to_pose(self, target_pose, lift_off: bool = False) -> MotionPlan:
        """IK from the current joints, then the joint-space straight path checked for
        collisions (with ``lift_off``, after a lift of the tip off what it touches, if the
        path would collide without it: :meth:`lift_off`).  Never moves the arm."""
        q = self.solve_ik(target_pose, self._q)
        return self._plan(q, f"ARM to {self.point_text(self.arm_pose(q)[:3, 3])}", lift_off)

    def surfaces_near(self, point, skip=()) -> list[tuple[float, object, np.ndarray]] | None:
        """The surfaces within TOUCH_GAP of ``point`` (world, m), other than the arm's own, its
        pointer's shaft and the geometries in ``skip``: (signed distance, geometry id, the
        outward unit normal nearest the point, world) each; None if the scene's shapes cannot
        say (a shape Drake gives no distance to a point for)."""
        query = self._query()
        try:
            near = query.ComputeSignedDistanceToPoint(np.asarray(point, float), TOUCH_GAP)
        except RuntimeError:
            return None
        inspector = query.inspector()
        out = []
        for d in near:
            if d.id_G == self._shaft_id or d.id_G in skip or d.distance > TOUCH_GAP:
                continue
            body = self._plant.GetBodyFromFrameId(inspector.GetFrameId(d.id_G))
            if body is not None and body.model_instance() == self._arm:
                continue
            n = np.asarray(d.grad_W, float).reshape(3)
            size = float(np.linalg.norm(n))
            if not math.isfinite(size) or size < 1e-9:
                continue
            out.append((float(d.distance), d.id_G, n / size))
        return out

    def touched(self, q=None) -> list[tuple[str, np.ndarray]]:
        """What the physical pointer tip touches at ``q`` (default: the current joints): each
        part (or the table) whose surface is within TOUCH_GAP of the tip, or that holds it,
        with the surface's outward normal nearest the tip (world, unit); [] if none, or if
        the scene's shapes cannot say (a shape Drake gives no distance to a point for)."""
        q = self._q if q is None else self._joints(q)
        near = self.surfaces_near(self.tip_position(q)) or ()   # (leaves the work context at q)
        inspector = self._query().inspector()
        out: dict[str, np.ndarray] = {}
        for _, gid, n in near:
            name = self._geometry_name(inspector, gid)
            out[name] = out.get(name, np.zeros(3)) + n
        return [(name, n / np.linalg.norm(n)) for name, n in sorted(out.items())
                if np.linalg.norm(n) > 1e-9]

    def lift_off(self, q0, q1) -> tuple[np.ndarray, float, str, str] | None:
        """A lift of the tip off what it touches at ``q0`` that clears the way to ``q1``:
        (joints after the lift, its length, what it leaves, which way: the words of
        :meth:`Manipulator.lift_words`), or None if the tip touches nothing
        or no lift clears the way.  The lift is a straight move of the tip (within
        LIFT_STRAIGHT of the line), the pointer keeping its orientation, of the first of
        LIFT_DISTANCES after which the joint-space path to ``q1`` is clear; along the mean of
        the touched surfaces' normals, else back along the pointer.  Both paths are checked
        for collisions.  Never moves the arm."""
        q0, q1 = self._joints(q0, "the start joints"), self._joints(q1, "the end joints")
        touched = self.touched(q0)
        if not touched:
            return None
        T0 = self.arm_pose(q0)
        tip0 = T0[:3, :3] @ self._tip_offset + T0[:3, 3]
        ways = []
        n = sum(v for _, v in touched)
        if np.linalg.norm(n) > 0.3:
            ways.append((n / np.linalg.norm(n), "along its surface's normal" if len(touched) == 1
                         else "along the mean of their surfaces' normals"))
        axis = T0[:3, :3] @ self._tip_offset
        if np.linalg.norm(axis) > 1e-6:
            ways.append((-axis / np.linalg.norm(axis), "back along the pointer"))
        names = " and ".join(name for name, _ in touched)
        for way, how in ways:
            for length in LIFT_DISTANCES:
                T = T0.copy()
                T[:3, 3] += way * length
                try:
                    ql = self.solve_ik(T, q0)
                except ArmError:
                    continue
                if not self._straight(q0, ql, tip0, way, length):
                    continue
                if self.path_collision(q0, ql) is not None or \
                        self.path_collision(ql, q1) is not None:
                    continue
                return ql, length, names, how
        return None

    def _straight(self, q0, q1, tip0, way, length, samples: int = 16) -> bool:
        """Whether the tip goes straight along ``way`` from ``tip0`` for ``length`` on the
        joint-space line ``q0`` → ``q1`` (within LIFT_STRAIGHT of the line, never back)."""
        last = -LIFT_STRAIGHT
        for k in range(1, samples + 1):
            p = self.tip_position(q0 + (k / samples) * (q1 - q0)) - tip0
            along = float(p @ way)
            if np.linalg.norm(p - along * way) > LIFT_STRAIGHT or along < last - 1e-9:
                return False
            last = along
        return abs(last - length) <= LIFT_STRAIGHT

    def plan_to_joints(self, q) -> MotionPlan:
        """A joint motion to `q`: limits and the straight path checked.  Never moves."""
        q = self.check_limits(q)
        return self._plan(q, f"a joint motion, ARM to {self.point_text(self.arm_pose(q)[:3, 3])}")

    def execute(self, plan: MotionPlan, confirm: Confirm | None = None) -> np.ndarray:
        """Make a planned motion (at once: a simulated arm needs no confirmation)."""
        if not np.array_equal(plan.q_from, self._q):
            raise ArmError("this motion was planned from another place than where the arm is "
                           "now; plan it again", "refused")
        self._set(plan.q_to)
        return self._q.copy()

    def stop(self) -> None:
        """Nothing to stop: a simulated motion is made at once, never left in progress."""

    @property
    def gripper_tcp(self) -> np.ndarray:
        """The replay's simple gripper closes where the pointer's tip is as built."""
        T = np.eye(4)
        T[:3, :3] = self._pointer_mount[:3, :3]
        T[:3, 3] = self._nominal_tip
        return T

    def carrier(self):
        """The replay's gripper: picks up and puts down the scene's parts (runtime/arms/carry.py)."""
        c = getattr(self, "_carrier", None)
        if c is None:
            from pointing.runtime.arms.carry import SimCarrier
            c = self._carrier = SimCarrier(self)
        return c

    # -- obstacles: the scene, the taught shapes, or both (extension: shapes) -----------
    def set_obstacles(self, mode: str, shapes) -> None:
        """What the arm and the pointer are checked against: ``scene`` (this workcell's own
        geometry), ``taught`` (``shapes``: (name, kind, sizes, pose 4x4), SI, kind ``box``
        X Y Z, ``cylinder`` R L or ``sphere`` R, each an anchored obstacle) or ``both``."""
        from pydrake.geometry import (Box, CollisionFilterDeclaration, Cylinder, GeometryInstance,
                                      GeometrySet, ProximityProperties, Sphere)
        from pydrake.math import RigidTransform
        if mode not in ("scene", "taught", "both"):
            raise ArmError(f"obstacles are scene, taught or both, not {mode!r}", "input")
        key = tuple((name, kind, tuple(sizes), np.asarray(X, float).tobytes())
                    for name, kind, sizes, X in (shapes if mode != "scene" else ()))
        sg, source = self._scene_graph, self._plant.get_source_id()
        if key != self._taught_key:
            self._scene_filter_on(False)    # (persistent filters change only without it)
            for root, gid in self._taught_ids:
                sg.RemoveGeometry(sg.GetMyMutableContextFromRoot(root), source, gid)
            self._taught, self._taught_ids = {}, []
            made = {"box": lambda s: Box(*s), "cylinder": lambda s: Cylinder(s[0], s[1]),
                    "sphere": lambda s: Sphere(s[0])}
            for i, (name, kind, sizes, X) in enumerate(shapes if mode != "scene" else ()):
                for root in (self._context, self._work):   # each context its own copy
                    ctx = sg.GetMyMutableContextFromRoot(root)
                    inst = GeometryInstance(RigidTransform(np.asarray(X, float)),
                                            made[kind](sizes), f"taught_{i}_{name}")
                    gid = sg.RegisterGeometry(ctx, source, sg.world_frame_id(), inst)
                    sg.AssignRole(ctx, source, gid, ProximityProperties())
                    self._taught[gid] = name
                    self._taught_ids.append((root, gid))
            if self._taught:    # things that stand still never collide with each other
                for root in (self._context, self._work):
                    ctx = sg.GetMyMutableContextFromRoot(root)
                    still = GeometrySet(self._scene_geometries(root)
                                        + [g for r, g in self._taught_ids if r is root])
                    sg.collision_filter_manager(ctx).Apply(
                        CollisionFilterDeclaration().ExcludeWithin(still))
            self._taught_key = key
        self._obstacle_mode = mode
        self._scene_filter_on(mode == "taught")

    def _scene_filter_on(self, want: bool) -> None:
        """While the obstacles are the taught shapes alone, the arm and its pointer do not
        collide with the scene's own geometry (a transient filter in both contexts)."""
        from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
        if want == (self._scene_filter is not None):
            return
        sg = self._scene_graph
        if want:
            arm = GeometrySet(self._arm_geometries())
            self._scene_filter = []
            for root in (self._context, self._work):
                scene = GeometrySet(self._scene_geometries(root))
                manager = sg.collision_filter_manager(sg.GetMyMutableContextFromRoot(root))
                fid = manager.ApplyTransient(CollisionFilterDeclaration().ExcludeBetween(arm, scene))
                self._scene_filter.append((root, fid))
        else:
            for root, fid in self._scene_filter:
                manager = sg.collision_filter_manager(sg.GetMyMutableContextFromRoot(root))
                if manager.IsActive(fid):
                    manager.RemoveDeclaration(fid)
            self._scene_filter = None

    def _arm_geometries(self) -> list:
        out = [self._shaft_id]
        plant = self._plant
        for b in plant.GetBodyIndices(self._arm):
            out += list(plant.GetCollisionGeometriesForBody(plant.get_body(b)))
        return out

    def _scene_geometries(self, root) -> list:
        """The proximity geometry of ``root``'s context that is neither the arm's nor taught
        (the context's own: replay's gripper moves a part's geometry in the contexts only)."""
        from pydrake.geometry import Role
        plant = self._plant
        inspector = plant.get_geometry_query_input_port().Eval(
            plant.GetMyContextFromRoot(root)).inspector()
        arm = set(self._arm_geometries())
        return [g for g in inspector.GetAllGeometryIds(Role.kProximity)
                if g not in arm and g not in self._taught]
