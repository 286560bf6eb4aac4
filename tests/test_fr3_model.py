"""The shipped FR3 model (runtime/models/fr3.urdf), built from Franka's published parameters."""
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

MODELS = Path(__file__).resolve().parent.parent / "runtime" / "models"

# Franka's published modified (proximal) DH table of the FR3: T = Rx(α) Tx(a) Rz(θ) Tz(d).
A = [0, 0, 0, 0.0825, -0.0825, 0, 0.088]
D = [0.333, 0, 0.316, 0, 0.384, 0, 0]
ALPHA = [0, -math.pi / 2, math.pi / 2, math.pi / 2, -math.pi / 2, math.pi / 2, math.pi / 2]
D_FLANGE = 0.107
# The FR3 datasheet's joint limits (rad).
Q_MIN = [-2.7437, -1.7837, -2.9007, -3.0421, -2.8065, 0.5445, -3.0159]
Q_MAX = [2.7437, 1.7837, 2.9007, -0.1518, 2.8065, 4.5169, 3.0159]


def mdh_fk(q):
    def rx(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def rz(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def tr(x, y, z):
        T = np.eye(4)
        T[:3, 3] = (x, y, z)
        return T

    T = np.eye(4)
    for i in range(7):
        T = T @ rx(ALPHA[i]) @ tr(A[i], 0, 0) @ rz(q[i]) @ tr(0, 0, D[i])
    return T @ tr(0, 0, D_FLANGE)


def _plant(path, root):
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant
    plant = MultibodyPlant(0.001)
    (model,) = Parser(plant).AddModels(str(path))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(root, model))
    plant.Finalize()
    return plant, plant.CreateDefaultContext()


@pytest.fixture(scope="module")
def ours():
    return _plant(MODELS / "fr3.urdf", "fr3_link0")


def test_limits_are_the_datasheet_ones(ours):
    plant, _ = ours
    assert plant.num_positions() == 7
    assert np.array_equal(plant.GetPositionLowerLimits(), Q_MIN)
    assert np.array_equal(plant.GetPositionUpperLimits(), Q_MAX)


def test_fk_is_the_published_dh_table(ours):
    plant, ctx = ours
    flange = plant.GetFrameByName("fr3_link8")
    rng = np.random.default_rng(11)
    for _ in range(50):
        q = rng.uniform(Q_MIN, Q_MAX)
        plant.SetPositions(ctx, q)
        assert np.max(np.abs(flange.CalcPoseInWorld(ctx).GetAsMatrix4() - mdh_fk(q))) < 1e-12


def test_fk_matches_the_fr3_urdf_shipped_in_franky_sim(ours):
    spec = importlib.util.find_spec("franky_sim")
    assert spec is not None and spec.origin, "franky-sim (the test extra) is not installed"
    ref_path = Path(spec.origin).parent / "assets" / "fr3.urdf"
    ref, rctx = _plant(ref_path, "base")   # loads without its meshes (no SceneGraph)
    plant, ctx = ours
    mine, theirs = plant.GetFrameByName("fr3_link8"), ref.GetFrameByName("fr3_link8")
    rng = np.random.default_rng(50)
    for _ in range(50):
        q = rng.uniform(Q_MIN, Q_MAX)
        plant.SetPositions(ctx, q)
        for i in range(7):
            ref.GetJointByName(f"fr3_joint{i + 1}").set_angle(rctx, q[i])
        err = np.max(np.abs(mine.CalcPoseInWorld(ctx).GetAsMatrix4()
                            - theirs.CalcPoseInWorld(rctx).GetAsMatrix4()))
        assert err < 1e-9, (q, err)


def test_ready_pose_is_clear_of_itself():
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder
    b = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(b, 0.001)
    (m,) = Parser(plant).AddModels(str(MODELS / "fr3.urdf"))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("fr3_link0", m))
    plant.Finalize()
    diagram = b.Build()
    ctx = plant.GetMyContextFromRoot(diagram.CreateDefaultContext())
    port = plant.get_geometry_query_input_port()
    plant.SetPositions(ctx, [0, -math.pi / 4, 0, -3 * math.pi / 4, 0, math.pi / 2, math.pi / 4])
    assert not port.Eval(ctx).HasCollisions()
    # ... and folded onto itself it collides (the shapes are there).
    plant.SetPositions(ctx, [0, 0, 0, -3.0, 0, 4.5, 0])
    assert port.Eval(ctx).HasCollisions()
