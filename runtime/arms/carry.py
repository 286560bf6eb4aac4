"""The simulated workcell's simple gripper, for ``replay`` (an extension; docs/scene.md,
"The gripper").

The Stanford arm had a hand; the simulated arms get a simple one for replay: its fingers
close at the gripper's TCP (:attr:`Manipulator.gripper_tcp`: where the pointer's tip is as
built, 6 in along ARM's z), and the pointer's shaft stands for its body.  Grasping a part of
the scene (the model named after the part: ``bolt`` for BOLT) takes that model's collision
geometry off its place and onto the flange, so that it moves with the arm and is checked for
collisions on the way like the arm's own links; putting it down leaves it, anchored, where the
hand put it.  While a part is fetched and carried the arm does not collide with it (the
fingers close round it), and the part does not collide with the parts it is put into
(:meth:`SimCarrier.allow`: a bore is a hole the scene's boxes, and the taught shapes, do not
cut); a part put down
does not collide with what stands still.

It works on the workcell's Drake contexts, as ``set obstacles`` does: every change is made in
both of the arm's contexts (the one that holds the joints and the one for queries).  The 3-D
view draws a part that has left its place in the scene file itself, where it is now, from the
model's visual geometry (:meth:`SimCarrier.drawn`; runtime/view.py).
"""
from __future__ import annotations

import numpy as np

from pointing.runtime.arms.base import ArmError

__all__ = ["SimCarrier"]


class _Part:
    __slots__ = ("model", "shapes", "visuals", "ids", "where")

    def __init__(self, model: str):
        self.model = model
        self.shapes: list = []     # (shape, X): in the world (standing, placed) or the flange (held)
        self.visuals: list = []    # (shape, X, rgba) of its visual geometry, in the same frame
        self.ids: dict = {}        # context root -> the geometry ids that are the part now
        self.where = "scene"       # "scene" (the file's geometry), "held", "placed"


class SimCarrier:
    """Parts of a :class:`~pointing.runtime.arms.sim.SimulatedArm`'s scene picked up and put
    down."""

    def __init__(self, arm):
        self.arm = arm
        self.parts: dict[str, _Part] = {}
        self.held: _Part | None = None
        self._transient: list = []     # (root, filter id) of the carry under way

    def _roots(self):
        return (self.arm._context, self.arm._work)

    def has(self, model: str) -> bool:
        """Whether the scene has a part model of this name (not scenery, not the arm)."""
        plant = self.arm._plant
        if model in self.parts:
            return True
        return (not model.startswith("_") and plant.HasModelInstanceNamed(model)
                and plant.GetModelInstanceByName(model) != self.arm._arm)

    def _part(self, model: str) -> _Part:
        part = self.parts.get(model)
        if part is not None:
            return part
        if not self.has(model):
            raise ArmError(f"the scene has no part {model!r}", "scene")
        arm = self.arm
        plant, sg = arm._plant, arm._scene_graph
        inspector = sg.model_inspector()
        part = _Part(model)
        ids = []
        for b in plant.GetBodyIndices(plant.GetModelInstanceByName(model)):
            body = plant.get_body(b)
            X_WB = plant.EvalBodyPoseInWorld(arm._work_plant, body).GetAsMatrix4()
            for gid in plant.GetCollisionGeometriesForBody(body):
                X_BG = inspector.GetPoseInFrame(gid).GetAsMatrix4()
                part.shapes.append((inspector.GetShape(gid).Clone(), X_WB @ X_BG))
                ids.append(gid)
            part.visuals += _visuals(inspector, plant.GetBodyFrameIdOrThrow(b), X_WB)
        part.ids = {root: list(ids) for root in self._roots()}
        self.parts[model] = part
        return part

    def _arm_ids(self) -> list:
        arm = self.arm
        plant = arm._plant
        out = [arm._shaft_id]
        for b in plant.GetBodyIndices(arm._arm):
            out.extend(plant.GetCollisionGeometriesForBody(plant.get_body(b)))
        return out

    def _still_ids(self, root, part: _Part) -> list:
        """Every geometry in ``root``'s context but the arm's and ``part``'s."""
        from pydrake.geometry import Role
        plant = self.arm._plant
        inspector = plant.get_geometry_query_input_port().Eval(
            plant.GetMyContextFromRoot(root)).inspector()
        skip = set(self._arm_ids()) | set(part.ids[root])
        return [g for g in inspector.GetAllGeometryIds(Role.kProximity) if g not in skip]

    # -- filters -------------------------------------------------------------------------
    def _exclude(self, a_of, b_of, persistent: bool = False) -> None:
        from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
        sg = self.arm._scene_graph
        for root in self._roots():
            a, b = list(a_of(root)), list(b_of(root))
            if not a or not b:
                continue
            manager = sg.collision_filter_manager(sg.GetMyMutableContextFromRoot(root))
            decl = CollisionFilterDeclaration().ExcludeBetween(GeometrySet(a), GeometrySet(b))
            if persistent:
                manager.Apply(decl)
            else:
                self._transient.append((root, manager.ApplyTransient(decl)))

    def _persistent(self, fn) -> None:
        """Run ``fn`` with no transient filter active (Drake changes persistent filters only
        then): this carry's are taken off and put back, and ``set obstacles``' too."""
        arm = self.arm
        mine = self._transient
        self._drop_transient()
        scene_off = getattr(arm, "_scene_filter_on", None)
        was = getattr(arm, "_scene_filter", None) is not None
        if scene_off is not None and was:
            scene_off(False)
        try:
            fn()
        finally:
            if scene_off is not None and was:
                scene_off(True)
        self._transient = []
        del mine    # the filters of a carry under way name geometry that is gone

    def _drop_transient(self) -> None:
        sg = self.arm._scene_graph
        for root, fid in self._transient:
            manager = sg.collision_filter_manager(sg.GetMyMutableContextFromRoot(root))
            if manager.IsActive(fid):
                manager.RemoveDeclaration(fid)
        self._transient = []

    def fetch(self, model: str) -> None:
        """A carry begins: the arm may touch ``model`` (its fingers are about to close round
        it)."""
        part = self._part(model)
        self._exclude(lambda r: self._arm_ids(), lambda r: part.ids[r])

    def allow(self, model: str) -> None:
        """The part carried may go into ``model`` (the part it is put into): the scene's model
        of it, and the shape taught for the part of that name (``set obstacles``)."""
        held = self.held
        if held is None or model == held.model:
            return
        arm = self.arm
        self._exclude(lambda r: held.ids[r],
                      lambda r: [g for root, g in arm._taught_ids
                                 if root is r and arm._taught[g].lower() == model])
        if self.has(model):
            other = self._part(model)
            self._exclude(lambda r: held.ids[r], lambda r: other.ids[r])

    def rest(self) -> None:
        """The part carried is being put down: it may rest on the scenery (the table), which
        :meth:`sunk` then checks it is not pushed into."""
        held = self.held
        if held is None:
            return
        plant = self.arm._plant
        for i in range(plant.num_model_instances()):
            from pydrake.multibody.tree import ModelInstanceIndex
            inst = ModelInstanceIndex(i)
            name = plant.GetModelInstanceName(inst)
            if name.startswith("_"):
                ids = [g for b in plant.GetBodyIndices(inst)
                       for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))]
                self._exclude(lambda r: held.ids[r], lambda r, ids=ids: ids)
                self._scenery = getattr(self, "_scenery", set()) | set(ids)

    def sunk(self) -> tuple[str, float] | None:
        """How far the part held goes into the scenery where it is now: (what, depth m) of the
        deepest, or None if it only touches it."""
        held = self.held
        scenery = getattr(self, "_scenery", set())
        if held is None or not scenery:
            return None
        arm = self.arm
        arm._plant.SetPositions(arm._work_plant, arm._arm, arm._q)
        from pydrake.geometry import Role  # noqa: F401
        saved, self._transient = self._transient, []
        # the rest filter is off for the measurement: the part against the scenery as it is
        sg = arm._scene_graph
        for root, fid in saved:
            manager = sg.collision_filter_manager(sg.GetMyMutableContextFromRoot(root))
            if manager.IsActive(fid):
                manager.RemoveDeclaration(fid)
        try:
            query = arm._plant.get_geometry_query_input_port().Eval(arm._work_plant)
            mine = set(held.ids[arm._work])
            worst = None
            for p in query.ComputePointPairPenetration():
                a, b = p.id_A, p.id_B
                if (a in mine and b in scenery) or (b in mine and a in scenery):
                    other = b if a in mine else a
                    name = arm._geometry_name(query.inspector(), other)
                    if worst is None or p.depth > worst[1]:
                        worst = (name, float(p.depth))
            return worst
        finally:
            self._transient = []
            held_ids = held
            self._exclude(lambda r: self._arm_ids(), lambda r: held_ids.ids[r])

    def end(self) -> None:
        """The carry is over: its filters go."""
        self._drop_transient()

    # -- moving the geometry -------------------------------------------------------------------
    def _move(self, part: _Part, frame_id, shapes: list) -> None:
        """The part's geometry, in both contexts, removed and registered again on ``frame_id``
        at ``shapes``' poses."""
        from pydrake.geometry import GeometryInstance, ProximityProperties
        from pydrake.math import RigidTransform
        arm = self.arm
        sg, source = arm._scene_graph, arm._plant.get_source_id()
        names = getattr(arm, "_carried_names", None)
        if names is None:
            names = arm._carried_names = {}

        def change():
            for root in self._roots():
                ctx = sg.GetMyMutableContextFromRoot(root)
                for gid in part.ids[root]:
                    sg.RemoveGeometry(ctx, source, gid)
                    names.pop(gid, None)
                new = []
                for i, (shape, X) in enumerate(shapes):
                    inst = GeometryInstance(RigidTransform(X), shape.Clone(),
                                            f"{part.model}_carried_{i}_{len(names)}")
                    gid = sg.RegisterGeometry(ctx, source, frame_id, inst)
                    sg.AssignRole(ctx, source, gid, ProximityProperties())
                    names[gid] = part.model
                    new.append(gid)
                part.ids[root] = new
        self._persistent(change)
        part.shapes = shapes

    def _flange(self):
        arm = self.arm
        body = arm._arm_frame.body()
        X_WF = arm._plant.EvalBodyPoseInWorld(arm._plant_context, body).GetAsMatrix4()
        return arm._plant.GetBodyFrameIdOrThrow(body.index()), X_WF

    def grasp(self, model: str) -> None:
        """The fingers close on ``model``: its geometry moves with the flange from now on."""
        part = self._part(model)
        mine = self._transient
        frame, X_WF = self._flange()
        inv = np.linalg.inv(X_WF)
        self._move(part, frame, [(s, inv @ X) for s, X in part.shapes])
        part.visuals = [(s, inv @ X, c) for s, X, c in part.visuals]
        part.where = "held"
        self.held = part
        self._transient = []
        del mine          # the filters on the old geometry went with it
        self._exclude(lambda r: self._arm_ids(), lambda r: part.ids[r])

    def release(self) -> None:
        """The hand opens: the part stays, anchored, where the flange put it; it never
        collides with what stands still."""
        part = self.held
        if part is None:
            return
        _, X_WF = self._flange()
        world = self.arm._scene_graph.world_frame_id()
        self._move(part, world, [(s, X_WF @ X) for s, X in part.shapes])
        part.visuals = [(s, X_WF @ X, c) for s, X, c in part.visuals]
        part.where = "placed"
        self.held = None
        self._persistent(lambda: self._exclude(lambda r: part.ids[r],
                                               lambda r: self._still_ids(r, part),
                                               persistent=True))
        self._exclude(lambda r: self._arm_ids(), lambda r: part.ids[r])   # the hand lets go

    def names(self) -> dict:
        return getattr(self.arm, "_carried_names", {})

    # -- the 3-D view ----------------------------------------------------------------------
    def drawn(self) -> dict[str, list]:
        """The parts that have left their place in the scene file (held, or put down), each
        model's visual geometry where it is now: model → [(shape, X_WG, rgba)], world poses
        (a part held, at the flange as it is now).  The 3-D view draws these and hides the scene
        file's drawing of them (runtime/view.py)."""
        out: dict[str, list] = {}
        X_WF = None
        for model, part in self.parts.items():
            if part.where == "scene":
                continue
            if part.where == "held":
                if X_WF is None:
                    X_WF = self._flange()[1]
                out[model] = [(s, X_WF @ X, c) for s, X, c in part.visuals]
            else:
                out[model] = list(part.visuals)
        return out


def _visuals(inspector, frame_id, X_WB) -> list:
    """(shape, X_WG, rgba) of the illustration geometry on a body's frame."""
    from pydrake.geometry import Rgba, Role
    out = []
    for gid in inspector.GetGeometries(frame_id, Role.kIllustration):
        props = inspector.GetIllustrationProperties(gid)
        rgba = Rgba(0.8, 0.8, 0.8, 1.0)
        if props is not None and props.HasProperty("phong", "diffuse"):
            rgba = props.GetProperty("phong", "diffuse")
        X_BG = inspector.GetPoseInFrame(gid).GetAsMatrix4()
        out.append((inspector.GetShape(gid).Clone(), X_WB @ X_BG, rgba))
    return out
