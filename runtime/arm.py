"""The Stanford arm in its simulated workcell (Drake).

`Workcell` owns one Drake diagram (a discrete `MultibodyPlant` and its `SceneGraph`), built once
from a scene file: the arm (``stanford_arm.sdf``, made from the classic DH table) welded into a
world of parts whose frames (``bracket``, ``bracket::bore``, ...) are the scene frames a user
points at.  It models the *physical* truth: the joints, the bendy pointer's real tip offset, and
collisions.  What the pointing system believes (the POINTER node) lives elsewhere.

Everything is SI: metres, radians, 4x4 homogeneous numpy matrices.  Every failure raises
`ArmError` with a message for a person, and leaves the arm as it was.

Drake is imported lazily (inside `Workcell`), so ``from pointing.runtime.arm import ArmError``
costs nothing.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

__all__ = [
    "ArmError",
    "Workcell",
    "INCH",
    "ARM_MODEL",
    "JOINT_LABELS",
    "NOMINAL_TIP_OFFSET",
    "DEFAULT_BASE_POSITION",
    "dh_transforms",
    "dh_forward",
]

INCH = 0.0254  # metres, exactly

#: The model instance name of the arm in every scene.
ARM_MODEL = "stanford_arm"

# --- The classic Stanford arm table (standard / distal DH: A = Rz(θ) Tz(d) Tx(a) Rx(α)) -------
DH_D = np.array([0.412, 0.154, 0.0, 0.0, 0.0, 0.263])  # d3 is the prismatic variable
DH_A = np.array([0.0, 0.0, 0.0203, 0.0, 0.0, 0.0])
DH_ALPHA = np.radians([-90.0, 90.0, 0.0, -90.0, 90.0, 0.0])
DH_THETA3 = math.radians(-90.0)  # joint 3's fixed θ
_CA = np.cos(DH_ALPHA)
_SA = np.sin(DH_ALPHA)
# (Corke's mdl_stanford sets these two exactly; cos(±90°) is taken as exactly 0 here.)
_CA[np.abs(_CA) < 1e-15] = 0.0

PRISMATIC = 2  # index of the prismatic joint (d3)
_REVOLUTE = np.array([True, True, False, True, True, True])

JOINT_NAMES = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")
JOINT_LABELS = ("joint 1 (θ1)", "joint 2 (θ2)", "joint 3 (d3)",
                "joint 4 (θ4)", "joint 5 (θ5)", "joint 6 (θ6)")
LINK_LABELS = {
    "base": "base", "link1": "link1 (column)", "link2": "link2 (shoulder)",
    "link3": "link3 (boom)", "link4": "link4 (wrist ring)", "link5": "link5 (forearm)",
    "link6": "link6 (flange and pointer block)",
}

#: The bendy pointer as built: 6 in of coat-hanger wire straight along z of DH frame 6.
NOMINAL_TIP_OFFSET = np.array([0.0, 0.0, 6 * INCH])
#: Where the default workstation welds the arm base (DH frame 0), world axes.
DEFAULT_BASE_POSITION = np.array([25 * INCH, 22 * INCH, 0.0])

# Accuracy demanded of solve_ik (1e-6 inch, 1e-4 degree), and what the solver aims for.
IK_POS_TOL = 1e-6 * INCH
IK_ROT_TOL = math.radians(1e-4)
_AIM = 1e-12
# Path sampling for move_to_pose: at most this much joint motion between collision checks.
PATH_STEP_REVOLUTE = math.radians(0.5)
PATH_STEP_PRISMATIC = 0.005
PATH_STEP_CARTESIAN = 0.01  # bound on the motion of any point of the arm between samples
# Worst-case lever arms (m) of each joint over the distal links, for the Cartesian bound.
_LEVER = np.array([1.9, 1.8, 1.0, 0.35, 0.35, 0.1])
# Weights of the joint-space distance used to choose among IK solutions (1 rad ~ 0.5 m).
_WEIGHT = np.array([1.0, 1.0, 2.0, 1.0, 1.0, 1.0])


class ArmError(Exception):
    """A failure of the arm or workcell, with a message for a person.

    `kind` says which sort: "input", "limits", "unreachable", "collision", "scene" or
    "unknown frame".
    """

    def __init__(self, message: str, kind: str = "arm"):
        super().__init__(message)
        self.kind = kind


# --- Plain numpy kinematics (used by the IK loops; the plant is the reference) --------------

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


def _jacobian(frames: list[np.ndarray]) -> np.ndarray:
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


def _rot_log(R: np.ndarray) -> np.ndarray:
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


def _pose_error(T: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(orientation error vector, position error vector) taking T to target, world axes."""
    return _rot_log(target[:3, :3] @ T[:3, :3].T), target[:3, 3] - T[:3, 3]


def _rot_axis(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix of `angle` about the unit vector `axis` (Rodrigues)."""
    x, y, z = axis
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def _rot_between(u: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector u to unit vector d."""
    axis = np.cross(u, d)
    s, c = np.linalg.norm(axis), float(u @ d)
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        perp = np.cross(u, [1.0, 0.0, 0.0])
        if np.linalg.norm(perp) < 1e-6:
            perp = np.cross(u, [0.0, 1.0, 0.0])
        return _rot_axis(perp / np.linalg.norm(perp), math.pi)
    return _rot_axis(axis / s, math.atan2(s, c))


def _wrap(angle: float) -> float:
    """The angle in (-π, π]."""
    a = math.remainder(angle, 2.0 * math.pi)
    return math.pi if a == -math.pi else a


def _fmt_joint(i: int, value: float) -> str:
    if i == PRISMATIC:
        return f"{value:.4f} m"
    return f"{math.degrees(value):.3f}°"


def _fmt_point(p: Iterable[float]) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in p) + ") m"


def _as_vector(value, n: int, what: str) -> np.ndarray:
    try:
        v = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ArmError(f"{what} must be {n} numbers, not {value!r}", "input") from exc
    if v.shape != (n,):
        raise ArmError(f"{what} must be {n} numbers, got {v.size}", "input")
    if not np.all(np.isfinite(v)):
        raise ArmError(f"{what} must be finite numbers, got {v.tolist()}", "input")
    return v


def _as_pose(value, what: str = "the target pose") -> np.ndarray:
    """A checked 4x4 rigid transform (rotation re-orthonormalised if it is off by < 1e-6)."""
    try:
        T = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ArmError(f"{what} must be a 4x4 matrix", "input") from exc
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ArmError(f"{what} must be a finite 4x4 homogeneous matrix", "input")
    if np.max(np.abs(T[3] - [0.0, 0.0, 0.0, 1.0])) > 1e-9:
        raise ArmError(f"{what} must have bottom row 0 0 0 1", "input")
    R = T[:3, :3]
    if np.max(np.abs(R.T @ R - np.eye(3))) > 1e-6 or np.linalg.det(R) < 0:
        raise ArmError(f"{what} is not a rigid transform (its rotation is not orthonormal)",
                       "input")
    U, _, Vt = np.linalg.svd(R)
    T = T.copy()
    T[:3, :3] = U @ Vt
    T[3] = [0.0, 0.0, 0.0, 1.0]
    return T


def _models_dir():
    from importlib.resources import files
    return files("pointing.runtime.models")


class Workcell:
    """The simulated Stanford arm and its workcell.

    ``Workcell()`` loads the default workstation (``workstation.sdf``); ``Workcell(path)`` loads
    a user scene (an SDFormat world or model, see docs/scene.md).  `meshcat`, if given (a
    ``pydrake.geometry.Meshcat``), gets a visualizer, redrawn whenever the arm moves.
    """

    def __init__(self, scene_path: str | Path | None = None, *, meshcat=None,
                 time_step: float = 1e-3):
        from importlib.resources import as_file

        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
        from pydrake.math import RigidTransform
        from pydrake.systems.framework import DiagramBuilder

        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=time_step)
        parser = Parser(plant)
        # The model directory on disk (a plain path for any ordinary install).
        with as_file(_models_dir()) as models_path:
            models_path = Path(models_path)
            parser.package_map().Add("pointing", str(models_path))
            if scene_path is None:
                scene = models_path / "workstation.sdf"
            else:
                scene = Path(scene_path).expanduser()
                if not scene.is_file():
                    raise ArmError(f"cannot load scene {scene}: no such file", "scene")
            self.scene_path = scene
            try:
                parser.AddModels(str(scene))
                if not plant.HasModelInstanceNamed(ARM_MODEL):
                    # A scene without the arm: add it, welded where the default scene has it.
                    (arm,) = parser.AddModels(str(models_path / "stanford_arm.sdf"))
                    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", arm),
                                     RigidTransform(DEFAULT_BASE_POSITION))
                arm = plant.GetModelInstanceByName(ARM_MODEL)
                for name in ("base", "link6", *JOINT_NAMES):
                    if not (plant.HasFrameNamed(name, arm) or plant.HasJointNamed(name, arm)):
                        raise ArmError(f"cannot load scene {scene}: its model {ARM_MODEL!r} is "
                                       f"not the Stanford arm (it has no {name!r}); include "
                                       "package://pointing/stanford_arm.sdf", "scene")
                plant.Finalize()
            except ArmError:
                raise
            except Exception as exc:  # Drake raises RuntimeError with the parser's diagnostic
                raise ArmError(f"cannot load scene {scene}: {exc}", "scene") from exc
        if plant.num_positions() != 6 or plant.num_positions(arm) != 6:
            free = [plant.get_body(b).scoped_name().to_string()
                    for b in plant.GetFloatingBaseBodies()]
            raise ArmError(
                f"scene {scene}: only the arm may move, but these bodies are free: "
                f"{', '.join(free) or '(unknown)'}; make parts <static>true</static> and weld "
                f"{ARM_MODEL}::base to the world", "scene")
        if meshcat is not None:
            from pydrake.geometry import MeshcatVisualizer
            MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        self._visualized = meshcat is not None
        self._diagram = builder.Build()
        self._plant = plant
        self._scene_graph = scene_graph
        self._arm = arm
        # The diagram context that always holds the current joints, and one for queries.
        self._context = self._diagram.CreateDefaultContext()
        self._plant_context = plant.GetMyContextFromRoot(self._context)
        self._work = self._diagram.CreateDefaultContext()
        self._work_plant = plant.GetMyContextFromRoot(self._work)
        self._arm_frame = plant.GetFrameByName("link6", arm)
        self._X_WB = plant.GetFrameByName("base", arm).CalcPoseInWorld(
            self._work_plant).GetAsMatrix4()
        self._X_BW = np.linalg.inv(self._X_WB)
        self._lower = np.array(plant.GetPositionLowerLimits(), dtype=float)
        self._upper = np.array(plant.GetPositionUpperLimits(), dtype=float)
        self._tip_offset = NOMINAL_TIP_OFFSET.copy()
        self._rng = np.random.default_rng(0)
        self._frames = self._collect_scene_frames()
        self._check_arm_model()
        if "fiducial" not in self._frames:
            raise ArmError(f"scene {scene}: there is no frame named 'fiducial' (the fiducial "
                           "mark the pointer is calibrated on)", "scene")
        self._home = self._find_home()
        self._q = self._home.copy()
        plant.SetPositions(self._plant_context, arm, self._q)

    # --- Drake objects (for the 3-D view) --------------------------------------------------
    @property
    def plant(self):
        return self._plant

    @property
    def scene_graph(self):
        return self._scene_graph

    @property
    def diagram(self):
        return self._diagram

    @property
    def context(self):
        """The diagram context holding the current joints."""
        return self._context

    def publish(self) -> None:
        """Redraw the visualizer (if one was attached) at the current joints."""
        self._diagram.ForcedPublish(self._context)

    # --- Joints -------------------------------------------------------------------------
    @property
    def q(self) -> np.ndarray:
        """The current joints (θ1, θ2, d3, θ4, θ5, θ6) in rad and m."""
        return self._q.copy()

    @property
    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) joint limits, rad and m."""
        return self._lower.copy(), self._upper.copy()

    @property
    def home_q(self) -> np.ndarray:
        """The start configuration: boom over the empty front of the table, pointer down."""
        return self._home.copy()

    @property
    def base_pose(self) -> np.ndarray:
        """DH frame 0 (the arm base) in the world."""
        return self._X_WB.copy()

    def check_limits(self, q) -> np.ndarray:
        """`q` as a checked (6,) array; ArmError naming the first joint out of its range."""
        q = _as_vector(q, 6, "the joint values")
        for i in range(6):
            if not (self._lower[i] - 1e-12 <= q[i] <= self._upper[i] + 1e-12):
                raise ArmError(
                    f"{JOINT_LABELS[i]} = {_fmt_joint(i, q[i])} is outside its range "
                    f"{_fmt_joint(i, self._lower[i])} … {_fmt_joint(i, self._upper[i])}",
                    "limits")
        return np.clip(q, self._lower, self._upper)

    def set_q(self, q) -> None:
        """Set the joints (limits checked, collisions not: see `move_to_q`)."""
        self._set(self.check_limits(q))

    def move_to_q(self, q) -> np.ndarray:
        """The operator moves the arm by hand to joints `q`.

        Limits are checked, the path is not (a person steers round things), but the arm
        cannot be pushed into a part or the table: a colliding final configuration is an
        ArmError.  Returns the new joints.
        """
        q = self.check_limits(q)
        pairs = self.collision_pairs(q)
        if pairs:
            raise ArmError(f"the arm cannot be put there: {self._pair_text(pairs)} "
                           f"would collide", "collision")
        self._set(q)
        return q.copy()

    def _set(self, q: np.ndarray) -> None:
        self._q = np.array(q, dtype=float)
        self._plant.SetPositions(self._plant_context, self._arm, self._q)
        if self._visualized:
            self.publish()

    # --- Pointer ------------------------------------------------------------------------
    @property
    def tip_offset(self) -> np.ndarray:
        """The physical pointer tip in DH frame 6 (ARM) coordinates."""
        return self._tip_offset.copy()

    def bend(self, offset) -> None:
        """The person bends the pointer: its physical tip is now at `offset` in ARM's frame."""
        offset = _as_vector(offset, 3, "the pointer tip offset")
        if np.linalg.norm(offset) > 1.0:
            raise ArmError(f"a pointer {np.linalg.norm(offset):.3f} m long is not a bendy "
                           "pointer (at most 1 m)", "input")
        self._tip_offset = offset

    # --- Kinematics ---------------------------------------------------------------------
    def arm_pose(self, q=None) -> np.ndarray:
        """ARM (DH frame 6) in the world at `q` (default: the current joints), from the plant."""
        q = self._q if q is None else _as_vector(q, 6, "the joint values")
        self._plant.SetPositions(self._work_plant, self._arm, q)
        return self._arm_frame.CalcPoseInWorld(self._work_plant).GetAsMatrix4()

    def tip_position(self, q=None) -> np.ndarray:
        """The physical pointer tip in the world at `q` (default: the current joints)."""
        T = self.arm_pose(q)
        return T[:3, :3] @ self._tip_offset + T[:3, 3]

    def _fk(self, q) -> np.ndarray:
        return self._X_WB @ dh_forward(q)

    # --- Scene --------------------------------------------------------------------------
    def scene_frames(self) -> dict[str, np.ndarray]:
        """Every scene frame: name -> 4x4 pose in the world."""
        return {name: T.copy() for name, T in self._frames.items()}

    def frame_pose(self, name: str) -> np.ndarray:
        """The world pose of scene frame `name` (exact name, else a unique case-insensitive
        match)."""
        T = self._frames.get(name)
        if T is None:
            matches = [n for n in self._frames if n.lower() == str(name).lower()]
            if len(matches) == 1:
                T = self._frames[matches[0]]
        if T is None:
            raise ArmError(f"there is no scene frame {name!r}; the scene frames are: "
                           f"{', '.join(sorted(self._frames))}", "unknown frame")
        return T.copy()

    def _collect_scene_frames(self) -> dict[str, np.ndarray]:
        from pydrake.multibody.tree import BodyIndex, ModelInstanceIndex

        plant = self._plant
        hidden = set()
        for j in plant.GetJointIndices():
            joint = plant.get_joint(j)
            hidden.add(int(joint.frame_on_parent().index()))
            hidden.add(int(joint.frame_on_child().index()))
        for b in range(plant.num_bodies()):
            hidden.add(int(plant.get_body(BodyIndex(b)).body_frame().index()))
        frames = {}
        for i in range(plant.num_model_instances()):
            mi = ModelInstanceIndex(i)
            model = plant.GetModelInstanceName(mi)
            # Skip the world and default instances, the arm, and scenery ("_table").
            if i < 2 or mi == self._arm or model.split("::")[-1].startswith("_"):
                continue
            for fi in plant.GetFrameIndices(mi):
                frame = plant.get_frame(fi)
                if frame.name() == "__model__":
                    name = model
                elif (int(fi) in hidden or frame.name().startswith(("_", "sdformat_"))
                      or frame.body().model_instance() != mi):
                    continue  # body, joint and parser-made frames
                else:
                    name = f"{model}::{frame.name()}"
                frames[name] = frame.CalcPoseInWorld(self._work_plant).GetAsMatrix4()
        return frames

    def _check_arm_model(self) -> None:
        q = np.array([0.3, 1.1, 0.6, -0.4, 0.9, 0.2])
        err = np.max(np.abs(self.arm_pose(q) - self._fk(q)))
        if err > 1e-9:
            raise ArmError(f"the scene's {ARM_MODEL} does not match the Stanford arm's DH table "
                           f"(off by {err:.3g} m); include package://pointing/stanford_arm.sdf",
                           "scene")

    def _find_home(self) -> np.ndarray:
        """The start configuration: boom 20° above horizontal, 0.55 m out, pointer straight
        down, tip about 7 in above the table.  In the default workstation the boom points
        along +x, over the empty front right of the table; a user scene that puts something
        there gets the first clear one of a few other headings."""
        down = np.diag([1.0, -1.0, -1.0])  # ARM's z (the pointer) straight down
        for th1 in (0.0, 45.0, -45.0, 90.0, -90.0, 135.0, -135.0):
            for th2 in (70.0, -70.0):
                seed = np.array([math.radians(th1), math.radians(th2), 0.55, 0.0, 0.0, 0.0])
                wrist = self._X_WB @ dh_transforms(seed)[3]
                pose = np.eye(4)
                pose[:3, :3] = down
                pose[:3, 3] = wrist[:3, 3] + DH_D[5] * down[:, 2]
                for q in self._analytic(pose, seed):
                    q = np.clip(np.round(q, 12) + 0.0, self._lower, self._upper)
                    if not self.collision_pairs(q):
                        return q
        raise ArmError(f"scene {self.scene_path}: the arm has no clear start configuration "
                       "(something occupies the space around its base)", "scene")

    # --- Collisions ---------------------------------------------------------------------
    def in_collision(self, q=None) -> bool:
        """Whether the arm at `q` (default: current) collides with the scene or itself."""
        q = self._q if q is None else _as_vector(q, 6, "the joint values")
        self._plant.SetPositions(self._work_plant, self._arm, q)
        return self._query().HasCollisions()

    def collision_pairs(self, q=None) -> list[tuple[str, str]]:
        """The colliding pairs at `q` (default: current), as readable names; [] if clear."""
        q = self._q if q is None else _as_vector(q, 6, "the joint values")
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
        body = self._plant.GetBodyFromFrameId(inspector.GetFrameId(geometry_id))
        if body is None:
            return inspector.GetName(geometry_id)
        if body.model_instance() == self._arm:
            return LINK_LABELS.get(body.name(), body.name())
        model = self._plant.GetModelInstanceName(body.model_instance())
        return model.lstrip("_") if model.startswith("_") else model

    @staticmethod
    def _pair_text(pairs: list[tuple[str, str]]) -> str:
        return "; ".join(f"{a} with {b}" for a, b in pairs)

    def path_collision(self, q_from, q_to) -> tuple[float, list[tuple[str, str]]] | None:
        """The first collision on the joint-space straight line q_from -> q_to, as
        (fraction of the way, pairs), or None if the whole path is clear."""
        q_from = _as_vector(q_from, 6, "the start joints")
        q_to = _as_vector(q_to, 6, "the end joints")
        dq = q_to - q_from
        n = max(np.max(np.abs(dq[_REVOLUTE])) / PATH_STEP_REVOLUTE,
                abs(dq[PRISMATIC]) / PATH_STEP_PRISMATIC,
                float(np.abs(dq) @ _LEVER) / PATH_STEP_CARTESIAN, 1.0)
        n = int(math.ceil(n))
        plant, ctx, arm = self._plant, self._work_plant, self._arm
        port = plant.get_geometry_query_input_port()
        for k in range(1, n + 1):
            s = k / n
            plant.SetPositions(ctx, arm, q_from + s * dq)
            if port.Eval(ctx).HasCollisions():
                return s, self.collision_pairs(q_from + s * dq)
        return None

    # --- Inverse kinematics -------------------------------------------------------------
    def solve_ik(self, target_pose, seed=None) -> np.ndarray:
        """Joints that put ARM (DH frame 6) at `target_pose` (4x4, world), inside the limits.

        The closed-form solution nearest `seed` (default: the current joints), Newton-polished;
        if there is none, damped least squares on the Jacobian from the seed, then seeded
        random restarts.
        Accurate to 1e-6 inch and 1e-4 degree.  ArmError("unreachable: ...") otherwise.
        """
        target = _as_pose(target_pose)
        seed = self._q if seed is None else _as_vector(seed, 6, "the IK seed")
        seed = np.clip(seed, self._lower, self._upper)
        # The closed-form solutions first (about 0.35 ms, nearest the seed first); damped
        # least squares and restarts only if there are none (singular or odd targets).
        sols = self._analytic(target, seed)
        if sols:
            q, ok, best = sols[0], True, (0.0, 0.0)
        else:
            q, ok, best = self._dls(target, seed, 40)
            if not ok:
                rng = np.random.default_rng(274)
                for _ in range(12):
                    start = rng.uniform(self._lower, self._upper)
                    q2, ok, err = self._dls(target, start, 40)
                    if ok:
                        q = q2
                        break
                    best = min(best, err)
        if not ok:
            raise ArmError(self._unreachable_text(target, best), "unreachable")
        # Verify against the plant itself.
        eo, ep = _pose_error(self.arm_pose(q), target)
        if np.linalg.norm(ep) > IK_POS_TOL or np.linalg.norm(eo) > IK_ROT_TOL:
            raise ArmError("unreachable: the solver did not converge (off by "
                           f"{np.linalg.norm(ep) * 1000:.3g} mm, "
                           f"{math.degrees(np.linalg.norm(eo)):.3g}°)", "unreachable")
        return q

    def _dls(self, target: np.ndarray, q0: np.ndarray, iters: int):
        """Damped least squares from q0, clamped to the limits.

        Returns (q, converged, (position error, angle error) of the best iterate)."""
        q = q0.astype(float).copy()
        lo, hi = self._lower, self._upper
        X_BW = self._X_BW
        target_B = X_BW @ target  # solve in the base frame
        best = (math.inf, math.inf)
        L = 0.5  # metres per radian when weighing orientation against position
        history = []
        for it in range(iters):
            frames = dh_transforms(q)
            eo, ep = _pose_error(frames[6], target_B)
            np_, no = float(np.linalg.norm(ep)), float(np.linalg.norm(eo))
            err = np_ + L * no
            if err < best[0] + L * best[1]:
                best = (np_, no)
            if np_ < _AIM and no < _AIM:
                return q, True, best
            # Give up early when it is not converging (a far seed, a limit in the way).
            history.append(err)
            if it >= 8 and err > 0.5 * history[-5]:
                break
            J = _jacobian(frames)
            J[:3] *= L
            e = np.concatenate((L * eo, ep))
            lam2 = (1e-2 * (np_ + L * no)) ** 2
            dq = np.linalg.solve(J.T @ J + lam2 * np.eye(6), J.T @ e)
            scale = max(np.max(np.abs(dq[_REVOLUTE])) / 0.5, abs(dq[PRISMATIC]) / 0.2, 1.0)
            q = np.clip(q + dq / scale, lo, hi)
        frames = dh_transforms(q)
        eo, ep = _pose_error(frames[6], target_B)
        np_, no = float(np.linalg.norm(ep)), float(np.linalg.norm(eo))
        if np_ + L * no < best[0] + L * best[1]:
            best = (np_, no)
        ok = np_ < IK_POS_TOL / 10 and no < IK_ROT_TOL / 10
        return q, ok, best

    def _analytic(self, target: np.ndarray, seed: np.ndarray,
                  with_limits: bool = True) -> list[np.ndarray]:
        """The closed-form solutions for ARM at `target` (world), Newton-polished, sorted
        nearest `seed` first; only those inside the limits unless `with_limits` is False."""
        T = self._X_BW @ target
        R6, o6 = T[:3, :3], T[:3, 3]
        pw = o6 - DH_D[5] * R6[:, 2]  # wrist centre = DH frame 3's origin
        e = DH_D[1] - DH_A[2]  # sideways offset of the wrist centre from the boom's plane
        rho = math.hypot(pw[0], pw[1])
        if rho < e:
            return []
        phi = math.atan2(pw[1], pw[0])
        beta = math.asin(min(1.0, e / rho))
        out = []
        for th1 in (_wrap(phi - beta), _wrap(phi - math.pi + beta)):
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
                for th4 in (float(np.clip(seed[3], self._lower[3], self._upper[3])),
                            _wrap(total / 2)):
                    wrists.append((th4, 0.0, _wrap(total - th4)))
            else:
                th5 = math.atan2(s5, W[2, 2])
                th4 = math.atan2(W[1, 2], W[0, 2])
                th6 = math.atan2(W[2, 1], -W[2, 0])
                wrists = [(th4, th5, th6), (_wrap(th4 + math.pi), -th5, _wrap(th6 + math.pi))]
            for th4, th5, th6 in wrists:
                q = self._newton(np.array([th1, th2, d3, th4, th5, th6]), T)
                if q is None:
                    continue
                if with_limits:
                    if np.any(q < self._lower - 1e-10) or np.any(q > self._upper + 1e-10):
                        continue
                    q = np.clip(q, self._lower, self._upper)
                out.append(q)
        out.sort(key=lambda q: float(np.sum((_WEIGHT * (q - seed)) ** 2)))
        return out

    def _newton(self, q: np.ndarray, target_B: np.ndarray) -> np.ndarray | None:
        """A few undamped Newton steps on a closed-form solution (base-frame target)."""
        for _ in range(8):
            frames = dh_transforms(q)
            eo, ep = _pose_error(frames[6], target_B)
            if np.linalg.norm(ep) < _AIM and np.linalg.norm(eo) < _AIM:
                return q
            J = _jacobian(frames)
            try:
                q = q + np.linalg.solve(J, np.concatenate((eo, ep)))
            except np.linalg.LinAlgError:
                break
        frames = dh_transforms(q)
        eo, ep = _pose_error(frames[6], target_B)
        if np.linalg.norm(ep) < IK_POS_TOL / 10 and np.linalg.norm(eo) < IK_ROT_TOL / 10:
            return q
        return None

    def _unreachable_text(self, target: np.ndarray, best: tuple[float, float]) -> str:
        """Why `target` cannot be reached: how close the solver got, and which joint limit is
        in the way when the pose is reachable geometrically."""
        closest = (f"the closest the solver got was {best[0] * 1000:.1f} mm and "
                   f"{math.degrees(best[1]):.2f}° from the target pose (ARM at "
                   f"{_fmt_point(target[:3, 3])})")
        sols = self._analytic(target, self._q, with_limits=False)
        if not sols:
            return f"unreachable: {closest}"

        def excess(q):
            return np.maximum(self._lower - q, 0) + np.maximum(q - self._upper, 0)

        q = min(sols, key=lambda q: float(np.sum(excess(q))))
        i = int(np.argmax(excess(q)))
        return (f"unreachable: {closest}; the pose needs {JOINT_LABELS[i]} = "
                f"{_fmt_joint(i, q[i])}, outside its range {_fmt_joint(i, self._lower[i])} … "
                f"{_fmt_joint(i, self._upper[i])}")

    # --- Moving -------------------------------------------------------------------------
    def move_to_pose(self, target_pose) -> np.ndarray:
        """Move ARM to `target_pose` under computer control: IK from the current joints, then
        the joint-space straight path is checked for collisions.  Returns the new joints."""
        q = self.solve_ik(target_pose, self._q)
        hit = self.path_collision(self._q, q)
        if hit is not None:
            s, pairs = hit
            raise ArmError(f"the path would collide: {self._pair_text(pairs)} at "
                           f"{100 * s:.0f}% of the way", "collision")
        self._set(q)
        return q.copy()

    # --- The simulated person touching a point ------------------------------------------
    def touch_q(self, point_world, noise_sigma: float = 0.0, rng=None) -> np.ndarray:
        """Joints at which the *physical* tip touches `point_world` (plus isotropic Gaussian
        noise of `noise_sigma` m), as a person pushing the arm would hold it: the pointer
        straight down if that can be done clear of everything, else tilted 20°, 40°, 60° in
        eight directions; of the ways to hold it so, the one nearest the current joints.
        Does not move the arm (see `move_to_q`)."""
        point = _as_vector(point_world, 3, "the point to touch")
        try:
            sigma = float(noise_sigma)
        except (TypeError, ValueError) as exc:
            raise ArmError(f"the pointing noise must be a number, not {noise_sigma!r}",
                           "input") from exc
        if not (sigma >= 0 and math.isfinite(sigma)):
            raise ArmError(f"the pointing noise must be >= 0, not {noise_sigma!r}", "input")
        if sigma > 0:
            gen = self._rng if rng is None else rng
            point = point + gen.normal(0.0, sigma, 3)
        offset = self._tip_offset
        length = float(np.linalg.norm(offset))
        u = offset / length if length > 1e-9 else np.array([0.0, 0.0, 1.0])
        seen_reach = False
        blocked: list[tuple[str, str]] = []
        for d in self._touch_directions():
            R0 = _rot_between(u, d)
            best, best_cost = None, math.inf
            for k in range(24):
                R6 = _rot_axis(d, k * math.pi / 12) @ R0
                pose = np.eye(4)
                pose[:3, :3] = R6
                pose[:3, 3] = point - R6 @ offset
                for q in self._analytic(pose, self._q):
                    seen_reach = True
                    cost = float(np.sum((_WEIGHT * (q - self._q)) ** 2))
                    if cost >= best_cost:
                        continue
                    pairs = self.collision_pairs(q)
                    if pairs:
                        if not blocked:
                            blocked = pairs
                        continue
                    best, best_cost = q, cost
            if best is not None:
                return best
        if not seen_reach:
            raise ArmError(f"cannot touch {_fmt_point(point)}: the pointer tip cannot reach it "
                           "within the joint limits", "unreachable")
        raise ArmError(f"cannot touch {_fmt_point(point)}: every way of reaching it collides "
                       f"({self._pair_text(blocked)})", "collision")

    @staticmethod
    def _touch_directions():
        yield np.array([0.0, 0.0, -1.0])
        for tilt in (20.0, 40.0, 60.0):
            t = math.radians(tilt)
            for k in range(8):
                a = k * math.pi / 4
                yield np.array([math.sin(t) * math.cos(a), math.sin(t) * math.sin(a),
                                -math.cos(t)])


def _benchmark(n: int = 200, seed: int = 0) -> None:
    """Time solve_ik on `n` random reachable targets (FK of random joints) from a near seed
    (5° and 2 cm off) and from a far one (random joints).  `python -m pointing.runtime.arm`."""
    import time

    t0 = time.perf_counter()
    cell = Workcell()
    print(f"Workcell() built in {time.perf_counter() - t0:.2f} s")
    rng = np.random.default_rng(seed)
    lo, hi = cell.joint_limits
    for mode in ("near", "far"):
        times, fails, worst = [], 0, (0.0, 0.0)
        for _ in range(n):
            q_true = rng.uniform(lo, hi)
            target = cell.arm_pose(q_true)
            if mode == "near":
                noise = np.r_[rng.normal(0, math.radians(5), 2), rng.normal(0, 0.02),
                              rng.normal(0, math.radians(5), 3)]
                start = np.clip(q_true + noise, lo, hi)
            else:
                start = rng.uniform(lo, hi)
            t = time.perf_counter()
            try:
                q = cell.solve_ik(target, start)
            except ArmError:
                fails += 1
                continue
            times.append(time.perf_counter() - t)
            eo, ep = _pose_error(cell.arm_pose(q), target)
            worst = (max(worst[0], float(np.linalg.norm(ep))),
                     max(worst[1], math.degrees(float(np.linalg.norm(eo)))))
        ms = np.array(times) * 1e3
        print(f"IK {mode:4s} seed: median {np.median(ms):.2f} ms, 90th percentile "
              f"{np.percentile(ms, 90):.2f} ms, max {ms.max():.2f} ms; success "
              f"{n - fails}/{n}; worst error {worst[0]:.1e} m, {worst[1]:.1e}°")
    names = sorted(cell.scene_frames())
    t = time.perf_counter()
    for name in names:
        cell.touch_q(cell.frame_pose(name)[:3, 3])
    print(f"touch_q: {(time.perf_counter() - t) / len(names) * 1e3:.1f} ms per scene frame")
    t = time.perf_counter()
    for _ in range(200):
        cell.in_collision(cell.home_q)
    print(f"in_collision: {(time.perf_counter() - t) / 200 * 1e6:.0f} µs")


if __name__ == "__main__":
    _benchmark()
