"""The simulated workcell's construction: which arm (`ArmSpec`), the Drake diagram built from a
scene file and that arm, the joints' labels and kinds, and the start configuration.

`Workcell._build` is `SimulatedArm`'s constructor: a discrete `MultibodyPlant` and its
`SceneGraph` with the scene's parts, the arm welded where the scene mounts it (the Stanford arm
from ``stanford_arm.sdf`` by default, or any 6- or 7-joint arm from its URDF or SDFormat
description, its one chain found here), the pointer's shaft (:mod:`.shaft`), then the contexts,
the kinematics, the scene frames (:mod:`.scene_frames`) and a clear start configuration.
A scene or an arm that cannot be used is an `ArmError` of kind ``"scene"`` that says why.
"""
from __future__ import annotations

import math
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pointing.runtime import kinematics as K
from pointing.runtime.arms.base import ArmError, as_pose
from pointing.runtime.arms.shaft import SHAFT_BLOCK
from pointing.runtime.kinematics import INCH, rot_axis

#: The model instance name of the Stanford arm in every scene.
ARM_MODEL = "stanford_arm"

JOINT_NAMES = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")
JOINT_LABELS = ("joint 1 (θ1)", "joint 2 (θ2)", "joint 3 (d3)",
                "joint 4 (θ4)", "joint 5 (θ5)", "joint 6 (θ6)")
LINK_LABELS = {
    "base": "base", "link1": "link1 (column)", "link2": "link2 (shoulder)",
    "link3": "link3 (boom)", "link4": "link4 (wrist ring)", "link5": "link5 (forearm)",
    "link6": "link6 (flange and pointer block)",
}

#: The bendy pointer as built: 6 in of coat-hanger wire straight along z of ARM's frame.
NOMINAL_TIP_OFFSET = np.array([0.0, 0.0, 6 * INCH])

#: Where the default workstation welds the arm base (DH frame 0), world axes.
DEFAULT_BASE_POSITION = np.array([25 * INCH, 22 * INCH, 0.0])

# Worst-case lever arms (m) of each joint over the distal links, for the Cartesian bound.
_LEVER = np.array([1.9, 1.8, 1.0, 0.35, 0.35, 0.1])

#: Arms shipped with pointing, by the name ``--arm`` accepts for them.
BUILTIN_ARMS = {"stanford": None, "fr3": "fr3.urdf"}
#: ``--scene NAME``: the scenes shipped in runtime/models/ (a file of that name wins)
BUILTIN_SCENES = {"workstation": "workstation.sdf", "shapes": "shapes.sdf"}
#: The name of the world frame where a scene mounts the arm (docs/scene.md).
MOUNT_FRAME = "arm_mount"


@dataclass(frozen=True)
class ArmSpec:
    """Which arm the workcell holds, and how it is mounted (docs/scene.md).

    ``file``: a URDF or SDFormat robot description, or a built-in name (``fr3``,
    ``stanford``); None is the Stanford arm.  ``flange``: the link or frame of the arm that is
    ARM (default: the tip link of its one chain).  ``base``: the root link's pose in the world
    (default: the scene's ``arm_mount`` frame, else the default workstation's place).
    ``pointer``: the pointer's mount in ARM's frame (default: the identity, so the pointer
    sticks out along ARM's +z)."""
    file: str | None = None
    flange: str | None = None
    base: np.ndarray | None = None
    pointer: np.ndarray | None = None

    @property
    def is_stanford(self) -> bool:
        return self.file is None or str(self.file).lower() == "stanford"

    @classmethod
    def from_options(cls, file=None, flange=None, base=None, pointer=None) -> "ArmSpec":
        """From the command line's words: ``base`` and ``pointer`` are ``"X Y Z [ROLL PITCH
        YAW]"`` in metres and degrees (SDFormat's ``<pose degrees="true">``)."""
        return cls(file, flange, None if base is None else pose_from_text(base, "--arm-base"),
                   None if pointer is None else pose_from_text(pointer, "--arm-pointer"))

    def options(self) -> list[str]:
        """The command-line words that give this arm (for a journal's header)."""
        words = []
        if self.file is not None:
            words += ["--arm", str(self.file)]
        if self.flange is not None:
            words += ["--arm-flange", self.flange]
        for flag, T in (("--arm-base", self.base), ("--arm-pointer", self.pointer)):
            if T is not None:
                words += [flag, pose_text(T)]
        return words


def pose_from_text(text: str, what: str) -> np.ndarray:
    """``"X Y Z [ROLL PITCH YAW]"`` (metres, degrees; R = Rz(yaw) Ry(pitch) Rx(roll)) → 4x4."""
    try:
        v = [float(w) for w in str(text).replace(",", " ").split()]
    except ValueError:
        v = []
    if len(v) not in (3, 6) or not all(math.isfinite(x) for x in v):
        raise ArmError(f"{what} takes 3 or 6 numbers, \"X Y Z [ROLL PITCH YAW]\" (metres, "
                       f"degrees), not {text!r}", "input")
    r, p, y = (math.radians(a) for a in (v[3:] or [0.0, 0.0, 0.0]))
    T = np.eye(4)
    T[:3, :3] = (rot_axis(np.array([0.0, 0.0, 1.0]), y) @ rot_axis(np.array([0.0, 1.0, 0.0]), p)
                 @ rot_axis(np.array([1.0, 0.0, 0.0]), r))
    T[:3, 3] = v[:3]
    return T


def pose_text(T: np.ndarray) -> str:
    """The inverse of `pose_from_text`."""
    R = T[:3, :3]
    p = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    r, y = math.atan2(R[2, 1], R[2, 2]), math.atan2(R[1, 0], R[0, 0])
    return " ".join(f"{x + 0.0:.12g}" for x in (*T[:3, 3], *(math.degrees(a) for a in (r, p, y))))


MAX_LENGTH_M = 1e4     # an arm's origins and poses: metres (and radians) a robot can have


def check_description(path) -> None:
    """Check a URDF or SDFormat robot description before Drake reads it, for what Drake
    would stop on with an assertion of its own: every number of an origin or a pose within
    :data:`MAX_LENGTH_M` (not NaN, not 1e300), a joint's limits not NaN, and a limit's lower
    end not above its upper. ArmError("scene") names the file and the element; a file that is not XML is left
    to Drake's parser, which says why."""
    import xml.etree.ElementTree as ET
    try:
        root = ET.parse(str(path)).getroot()
    except (ET.ParseError, OSError, ValueError):
        return

    def bad(what: str) -> ArmError:
        return ArmError(f"cannot load the arm {path}: {what}", "scene")

    def numbers(text, what: str, bound: float = MAX_LENGTH_M) -> list[float]:
        try:
            xs = [float(t) for t in (text or "").split()]
        except ValueError:
            raise bad(f"{what} {text.strip()[:40]!r} is not numbers") from None
        for x in xs:
            if x != x or abs(x) > bound:
                raise bad(f"{what} {text.strip()[:40]!r}: {x!r} is not a number within "
                          f"±{bound:g}")
        return xs

    for joint in root.iter("joint"):
        name = joint.get("name", "?")
        for origin in joint.iter("origin"):                       # URDF
            for key in ("xyz", "rpy"):
                if origin.get(key) is not None:
                    numbers(origin.get(key), f"joint {name!r}: origin {key}")
        for pose in joint.iter("pose"):                           # SDFormat
            numbers(pose.text, f"joint {name!r}: pose")
        for limit in joint.iter("limit"):
            lo, hi = limit.get("lower"), limit.get("upper")       # URDF: attributes
            if lo is None and hi is None:                         # SDFormat: elements
                lo, hi = limit.findtext("lower"), limit.findtext("upper")
            ends = [numbers(v, f"joint {name!r}: limit {k}", math.inf) if v is not None else None
                    for k, v in (("lower", lo), ("upper", hi))]
            if ends[0] and ends[1] and ends[0][0] > ends[1][0]:
                raise bad(f"joint {name!r}: its lower limit {ends[0][0]:g} is above its upper "
                          f"limit {ends[1][0]:g}")
    for link in root.iter("link"):
        for origin in link.iter("origin"):
            for key in ("xyz", "rpy"):
                if origin.get(key) is not None:
                    numbers(origin.get(key), f"link {link.get('name', '?')!r}: origin {key}")
        for pose in link.iter("pose"):
            numbers(pose.text, f"link {link.get('name', '?')!r}: pose")


def _models_dir() -> Path:
    # the package's own folder (importlib.resources and what it imports cost about 20 ms)
    return Path(__file__).resolve().parent.parent / "models"


def _add_models(parser, path: Path) -> list:
    """``parser.AddModels(path)``; the package's own scenes and arm from their text, which
    Drake reads in a seventh of the time (about 6 ms, not 40: reading a file, it looks
    around it on disk), the same models (they name no other file)."""
    path = Path(path)
    if path.suffix == ".sdf" and path.parent == _models_dir() and path.is_file():
        return parser.AddModelsFromString(path.read_text(encoding="utf-8"), "sdf")
    return parser.AddModels(str(path))


class Workcell:
    """`SimulatedArm`'s construction (a part of it: the attributes it sets are the arm's)."""

    def _build(self, scene_path, arm, meshcat, time_step: float) -> None:
        """Build the diagram: the scene, the arm welded where it mounts, the pointer; then
        the joints, the contexts, the kinematics, the scene frames and the start pose."""
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
        from pydrake.math import RigidTransform
        from pydrake.systems.framework import DiagramBuilder

        spec = arm or ArmSpec()
        self.spec = spec
        self._stanford = spec.is_stanford
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=time_step)
        parser = Parser(plant)
        # The model directory on disk (the package's own folder).
        with nullcontext(_models_dir()) as models_path:
            parser.package_map().Add("pointing", str(models_path))
            if scene_path is None:
                scene = models_path / "workstation.sdf"
            else:
                scene = Path(scene_path).expanduser()
                if not scene.is_file() and str(scene_path).lower() in BUILTIN_SCENES:
                    scene = models_path / BUILTIN_SCENES[str(scene_path).lower()]
                if not scene.is_file():
                    raise ArmError(f"cannot load scene {scene}: no such file (give an SDFormat "
                                   f"file, or one of: {', '.join(BUILTIN_SCENES)})", "scene")
            self.scene_path = scene
            arm_file = None
            if not self._stanford:
                builtin = BUILTIN_ARMS.get(str(spec.file).lower())
                arm_file = (models_path / builtin if builtin else
                            Path(str(spec.file)).expanduser())
                if not arm_file.is_file():
                    raise ArmError(f"cannot load the arm {spec.file}: no such file (give a URDF "
                                   f"or SDFormat file, or one of: "
                                   f"{', '.join(sorted(BUILTIN_ARMS))})", "scene")
                self.name = ("Franka FR3 (simulated)" if builtin == "fr3.urdf" else
                             f"{arm_file.stem} (simulated)")
            try:
                _add_models(parser, scene)
            except Exception as exc:  # Drake raises RuntimeError with the parser's diagnostic
                raise ArmError(f"cannot load scene {scene}: {exc}", "scene") from exc
            mount = self._mount(plant, spec, scene)
            try:
                if self._stanford:
                    if spec.flange is not None and spec.flange != "link6":
                        raise ArmError("the Stanford arm's flange is link6; a flange is named "
                                       "only for another arm (--arm FILE)", "scene")
                    if not plant.HasModelInstanceNamed(ARM_MODEL):
                        # A scene without the arm: add it, welded where the scene mounts it.
                        (arm_model,) = _add_models(parser, models_path / "stanford_arm.sdf")
                        plant.WeldFrames(plant.world_frame(),
                                         plant.GetFrameByName("base", arm_model),
                                         RigidTransform(mount))
                    elif spec.base is not None:
                        raise ArmError(f"scene {scene} welds the Stanford arm itself; a base "
                                       "pose cannot be given too", "scene")
                    arm_model = plant.GetModelInstanceByName(ARM_MODEL)
                    for name in ("base", "link6", *JOINT_NAMES):
                        if not (plant.HasFrameNamed(name, arm_model)
                                or plant.HasJointNamed(name, arm_model)):
                            raise ArmError(
                                f"cannot load scene {scene}: its model {ARM_MODEL!r} is not the "
                                f"Stanford arm (it has no {name!r}); include "
                                "package://pointing/stanford_arm.sdf", "scene")
                    root, flange = plant.GetBodyByName("base", arm_model), \
                        plant.GetFrameByName("link6", arm_model)
                else:
                    if plant.HasModelInstanceNamed(ARM_MODEL):
                        raise ArmError(f"scene {scene} includes the Stanford arm; to use another "
                                       f"arm, mark its place with a frame named {MOUNT_FRAME!r} "
                                       "instead (docs/scene.md)", "scene")
                    check_description(arm_file)    # what Drake would assert on
                    try:
                        models = parser.AddModels(str(arm_file))
                    except Exception as exc:
                        raise ArmError(f"cannot load the arm {arm_file}: {exc}", "scene") from exc
                    if len(models) != 1:
                        raise ArmError(f"the arm {arm_file} holds {len(models)} models; it must "
                                       "hold one robot", "scene")
                    arm_model = models[0]
                    root, flange = self._chain(plant, arm_model, arm_file, spec.flange)
                    plant.WeldFrames(plant.world_frame(), root.body_frame(),
                                     RigidTransform(mount))
                self._pointer_mount = np.eye(4) if spec.pointer is None else \
                    as_pose(spec.pointer, "the pointer mount")
                if not self._stanford:
                    self._add_pointer_visual(plant, flange)
                self._shaft_id = self._register_shaft(plant, flange)
                plant.Finalize()
                self._shaft_mount = self._mount_shaft(plant, flange, self._shaft_id)
            except ArmError:
                raise
            except Exception as exc:
                raise ArmError(f"cannot load scene {scene}: {exc}", "scene") from exc
        self._arm = arm_model
        joints = [plant.get_joint(j) for j in plant.GetJointIndices(arm_model)
                  if plant.get_joint(j).num_positions() > 0]
        n_arm = plant.num_positions(arm_model)
        if plant.num_positions() != n_arm:
            free = [plant.get_body(b).scoped_name().to_string()
                    for b in plant.GetFloatingBaseBodies()]
            raise ArmError(
                f"scene {scene}: only the arm may move, but these bodies are free: "
                f"{', '.join(free) or '(unknown)'}; make parts <static>true</static> and weld "
                f"the arm's base to the world", "scene")
        self._joint_info(joints, n_arm, arm_file or scene)
        if not self._stanford:
            self._filter_adjacent(plant, scene_graph, arm_model)
        if meshcat is not None:
            from pydrake.geometry import MeshcatVisualizer
            MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        self._visualized = meshcat is not None
        self._diagram = builder.Build()
        self._plant = plant
        self._scene_graph = scene_graph
        # The diagram context that always holds the current joints, and one for queries.
        self._context = self._diagram.CreateDefaultContext()
        self._plant_context = plant.GetMyContextFromRoot(self._context)
        self._work = self._diagram.CreateDefaultContext()
        self._work_plant = plant.GetMyContextFromRoot(self._work)
        self._arm_frame = flange
        self._X_WB = root.body_frame().CalcPoseInWorld(self._work_plant).GetAsMatrix4()
        self._X_BW = np.linalg.inv(self._X_WB)
        self._lower = np.array(plant.GetPositionLowerLimits(), dtype=float)
        self._upper = np.array(plant.GetPositionUpperLimits(), dtype=float)
        # The same on plain floats, for the closed-form IK's fast path (solve_ik).
        self._lower_f, self._upper_f = self._lower.tolist(), self._upper.tolist()
        self._bw_f = [row[:] for row in self._X_BW[:3].tolist()]
        self._bw_translation = bool(np.array_equal(self._X_BW[:3, :3], np.eye(3)))
        self._bw_t = tuple(self._X_BW[:3, 3].tolist())
        self._nominal_tip = (self._pointer_mount[:3, :3] @ NOMINAL_TIP_OFFSET
                             + self._pointer_mount[:3, 3])
        self._tip_offset = self._nominal_tip.copy()
        self._X_BF = flange.GetFixedPoseInBodyFrame().GetAsMatrix4()
        block = SHAFT_BLOCK if self._stanford else 0.0
        self._shaft_root = self._pointer_mount[:3, :3] @ np.array([0.0, 0.0, block]) \
            + self._pointer_mount[:3, 3]
        self._shape_shaft(self._tip_offset)
        self._frames = self._collect_scene_frames()
        # FK of ARM and (for any arm but the Stanford arm, which has its closed form) IK on
        # pinocchio (runtime/arms/ik_fast.py); Drake's IK where that does not succeed, and
        # for the touches.
        self._kin_joints = sorted(joints, key=lambda j: j.position_start())
        if self._stanford:
            self._check_arm_model()
            self._ik = None
        else:
            from pointing.runtime.arms.ik import DrakeIK
            self._ik = DrakeIK(plant, flange, self._lower, self._upper, self._weight)
            self._ik.chain = self._kin._c   # (any other arm's IK is on it from the start)
        self._levers = self._lever_arms()
        if "fiducial" not in self._frames:
            raise ArmError(f"scene {scene}: there is no frame named 'fiducial' (the fiducial "
                           "mark the pointer is calibrated on)", "scene")
        self._home = self._find_home()
        self._q = self._home.copy()
        plant.SetPositions(self._plant_context, arm_model, self._q)
        self._ball = 0.0                # hand tip: the simulated pointer's ball (radius, m)
        self._obstacle_mode = "scene"   # set obstacles (the session tells it)
        self._taught: dict = {}         # geometry id -> the taught node's name
        self._taught_ids: list = []     # (context, geometry id): each context has its own
        self._taught_key = ()
        self._scene_filter = None       # (context, filter id) pairs while the scene is ignored

    @property
    def _kin(self):
        """FK and IK of ARM on pinocchio (runtime/arms/ik_fast.py), made when first used:
        the Stanford arm has its closed form and never needs it, and pinocchio and scipy take
        about 0.3 s to import."""
        kin = self.__dict__.get("_kin_made")
        if kin is None:
            from pointing.runtime.arms.ik_fast import arm_kinematics
            kin = self._kin_made = arm_kinematics(self._plant, self._arm_frame, self._kin_joints,
                                                  self._lower, self._upper, self._weight,
                                                  self._X_WB)
        return kin

    @staticmethod
    def _mount(plant, spec: ArmSpec, scene: Path) -> np.ndarray:
        """Where the arm's root link goes: the given base pose, else the scene's mount frame,
        else the default workstation's place."""
        if spec.base is not None:
            return as_pose(spec.base, "the arm's base pose")
        from pydrake.multibody.tree import world_model_instance
        if plant.HasFrameNamed(MOUNT_FRAME, world_model_instance()):
            frame = plant.GetFrameByName(MOUNT_FRAME, world_model_instance())
            if frame.body().index() != plant.world_body().index():
                raise ArmError(f"scene {scene}: the frame {MOUNT_FRAME!r} must be fixed to the "
                               "world", "scene")
            return frame.GetFixedPoseInBodyFrame().GetAsMatrix4()
        T = np.eye(4)
        T[:3, 3] = DEFAULT_BASE_POSITION
        return T

    @staticmethod
    def _chain(plant, model, path, flange_name: str | None):
        """(root body, flange frame) of the one kinematic chain of ``model``."""
        bodies = [plant.get_body(b) for b in plant.GetBodyIndices(model)]
        joints = [plant.get_joint(j) for j in plant.GetJointIndices(model)]
        parent_of = {}
        for j in joints:
            if j.parent_body().index() == plant.world_body().index():
                raise ArmError(f"the arm {path} welds itself to the world (joint "
                               f"{j.name()!r}); remove that joint and its 'world' link: the "
                               "workcell mounts the arm (docs/scene.md)", "scene")
            parent_of[j.child_body().index()] = j
        roots = [b for b in bodies if b.index() not in parent_of]
        if len(roots) != 1:
            raise ArmError(f"the arm {path} is not one tree of links (it has "
                           f"{len(roots)} root links: "
                           f"{', '.join(b.name() for b in roots)})", "scene")
        root = roots[0]

        def path_joints(body):
            out = []
            while body.index() in parent_of:
                j = parent_of[body.index()]
                out.append(j)
                body = j.parent_body()
            return out

        moving = {j.index() for j in joints if j.num_positions() > 0}
        if flange_name is not None:
            if not plant.HasFrameNamed(flange_name, model):
                names = sorted({b.name() for b in bodies} | {
                    plant.get_frame(f).name() for f in plant.GetFrameIndices(model)
                    if not plant.get_frame(f).name().startswith("__")})
                raise ArmError(f"the arm {path} has no link or frame {flange_name!r} for the "
                               f"flange; it has: {', '.join(names)}", "scene")
            flange = plant.GetFrameByName(flange_name, model)
        else:
            parents = {j.parent_body().index() for j in joints}
            leaves = [b for b in bodies if b.index() not in parents]
            full = [b for b in leaves
                    if moving <= {j.index() for j in path_joints(b)}]
            if len(full) != 1:
                raise ArmError(
                    f"the arm {path} has no one tip link after all its joints (tip links: "
                    f"{', '.join(b.name() for b in (full or leaves))}); name the flange with "
                    "--arm-flange", "scene")
            flange = full[0].body_frame()
        on_path = {j.index() for j in path_joints(flange.body())}
        off = [plant.get_joint(j).name() for j in sorted(moving - on_path)]
        if off:
            raise ArmError(f"the arm {path}: the joints {', '.join(off)} do not move the flange "
                           f"{flange.name()!r} (a hand's fingers?); give a description of the "
                           "arm alone", "scene")
        return root, flange

    def _joint_info(self, joints, n: int, path) -> None:
        """Labels, kinds and distance weights of the arm's joints (in position order)."""
        if self._stanford:
            self._labels = JOINT_LABELS
            self._kinds = tuple("prismatic" if i == K.PRISMATIC else "revolute"
                                for i in range(6))
            self._weight = K.STANFORD_WEIGHT.copy()
            return
        kinds, labels = [None] * n, [None] * n
        for j in joints:
            kind = j.type_name()
            if kind not in ("revolute", "prismatic") or j.num_positions() != 1:
                raise ArmError(f"the arm {path}: joint {j.name()!r} is a {kind} joint; an arm's "
                               "joints must be revolute or prismatic", "scene")
            i = j.position_start() - min(jj.position_start() for jj in joints)
            kinds[i] = kind
            labels[i] = f"joint {i + 1} ({j.name()})"
        if n not in (6, 7):
            raise ArmError(f"the arm {path} has {n} joints; an arm of 6 or 7 joints is needed",
                           "scene")
        self._labels, self._kinds = tuple(labels), tuple(kinds)
        self._weight = np.array([2.0 if k == "prismatic" else 1.0 for k in kinds])

    def _add_pointer_visual(self, plant, flange) -> None:
        """The bendy pointer's wire, drawn nominal and straight (its collision shape is the
        shaft, see `_shape_shaft`)."""
        from pydrake.geometry import Cylinder
        from pydrake.math import RigidTransform
        X_BF = flange.GetFixedPoseInBodyFrame().GetAsMatrix4()
        length = float(NOMINAL_TIP_OFFSET[2])
        X_FG = self._pointer_mount.copy()
        X_FG[:3, 3] = X_FG[:3, 3] + X_FG[:3, :3] @ np.array([0.0, 0.0, length / 2])
        plant.RegisterVisualGeometry(flange.body(), RigidTransform(X_BF @ X_FG),
                                     Cylinder(0.002, length), "pointer_wire",
                                     np.array([0.75, 0.75, 0.78, 1.0]))

    @staticmethod
    def _filter_adjacent(plant, scene_graph, model) -> None:
        """No collisions between a link and the next one (they touch or overlap by design)."""
        from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
        manager = scene_graph.collision_filter_manager()
        for j in plant.GetJointIndices(model):
            joint = plant.get_joint(j)
            a = plant.GetCollisionGeometriesForBody(joint.parent_body())
            b = plant.GetCollisionGeometriesForBody(joint.child_body())
            if a and b:
                manager.Apply(CollisionFilterDeclaration().ExcludeBetween(
                    GeometrySet(a), GeometrySet(b)))

    def _check_arm_model(self) -> None:
        q = np.array([0.3, 1.1, 0.6, -0.4, 0.9, 0.2])
        err = np.max(np.abs(self.arm_pose(q) - self._fk(q)))
        if err > 1e-9:
            raise ArmError(f"the scene's {ARM_MODEL} does not match the Stanford arm's DH table "
                           f"(off by {self.length_text(err)}); include "
                           "package://pointing/stanford_arm.sdf", "scene")

    def _find_home(self) -> np.ndarray:
        return self._find_stanford_home() if self._stanford else self._find_general_home()

    def _find_general_home(self) -> np.ndarray:
        """The start configuration of any arm: the pointer straight down, its tip 7 in above
        the base's plane and half the arm's reach out, the first of a few headings (+x of the
        base first: the empty front right of the default table) that is clear."""
        base = self._X_WB
        reach = self._reach
        down = np.array([0.0, 0.0, -1.0])
        blocked = False
        for heading in (0.0, 45.0, -45.0, 90.0, -90.0, 135.0, -135.0, 180.0):
            a = math.radians(heading)
            point = base[:3, :3] @ np.array([0.5 * reach * math.cos(a),
                                             0.5 * reach * math.sin(a), 7 * INCH]) + base[:3, 3]
            q = self._ik.solve_touch(point, down, self._nominal_tip,
                                     self._mid_q(), restarts=4)
            if q is None:
                continue
            if not self.collision_pairs(q):
                return np.clip(np.round(q, 12) + 0.0, self._lower, self._upper)
            blocked = True
        raise ArmError(f"scene {self.scene_path}: the arm has no clear start configuration "
                       + ("(something occupies the space around its base)" if blocked else
                          "(it cannot point straight down in front of its base)"), "scene")

    def _mid_q(self) -> np.ndarray:
        lo = np.where(np.isfinite(self._lower), self._lower, -math.pi)
        hi = np.where(np.isfinite(self._upper), self._upper, math.pi)
        return 0.5 * (lo + hi)

    def _lever_arms(self) -> np.ndarray:
        """For each joint, a bound on how far from its axis any point of the arm can be (for
        the path sampling), and the arm's reach (the flange's farthest from the base)."""
        if self._stanford:
            self._reach = 1.9
            return _LEVER
        plant, ctx = self._plant, self._work_plant
        joints = [plant.get_joint(j) for j in plant.GetJointIndices(self._arm)
                  if plant.get_joint(j).num_positions() > 0]
        joints.sort(key=lambda j: j.position_start())
        rng = np.random.default_rng(1)
        lo = np.where(np.isfinite(self._lower), self._lower, -math.pi)
        hi = np.where(np.isfinite(self._upper), self._upper, math.pi)
        lever, reach = np.zeros(len(joints)), 0.0
        prismatic = np.array([k == "prismatic" for k in self._kinds])
        for _ in range(200):
            plant.SetPositions(ctx, self._arm, rng.uniform(lo, hi))
            tip = self._arm_frame.CalcPoseInWorld(ctx).translation()
            reach = max(reach, float(np.linalg.norm(tip - self._X_WB[:3, 3])))
            for i, j in enumerate(joints):
                o = j.frame_on_child().CalcPoseInWorld(ctx).translation()
                lever[i] = max(lever[i], float(np.linalg.norm(tip - o)))
        self._reach = reach
        # the flange's distance, plus the pointer and the links' girth; a prismatic joint
        # moves every point by its own motion
        return np.where(prismatic, 1.0, lever + 0.3)

    def _find_stanford_home(self) -> np.ndarray:
        """The start configuration: boom 20° above horizontal, 0.55 m out, pointer straight
        down, tip about 7 in above the table.  In the default workstation the boom points
        along +x, over the empty front right of the table; a user scene that puts something
        there gets the first clear one of a few other headings."""
        down = np.diag([1.0, -1.0, -1.0])  # ARM's z (the pointer) straight down
        for th1 in (0.0, 45.0, -45.0, 90.0, -90.0, 135.0, -135.0):
            for th2 in (70.0, -70.0):
                seed = np.array([math.radians(th1), math.radians(th2), 0.55, 0.0, 0.0, 0.0])
                wrist = self._X_WB @ K.dh_transforms(seed)[3]
                pose = np.eye(4)
                pose[:3, :3] = down
                pose[:3, 3] = wrist[:3, 3] + K.DH_D[5] * down[:, 2]
                for q in self._analytic(pose, seed):
                    q = np.clip(np.round(q, 12) + 0.0, self._lower, self._upper)
                    if not self.collision_pairs(q):
                        return q
        raise ArmError(f"scene {self.scene_path}: the arm has no clear start configuration "
                       "(something occupies the space around its base)", "scene")
