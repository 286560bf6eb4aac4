"""The exports (sdf, urdf, directives, tf): golden files, and the real readers reading them back.

Drake's parser loads the SDFormat, the URDF and the directives, and every frame's pose
in the plant must equal the node's absolute location; ``rosbags`` reads the bag back and
the transforms, composed, must equal them too.  Both for the memo's workstation (the
model that programs/quickstart.ptr builds) and for a generated model of 1,000 nodes with
random rotations, gimbal-lock ones among them.
"""
from __future__ import annotations

import difflib
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pointing.lang import exports, model_io
from pointing.lang.al import compile_al, named_walk
from pointing.lang.errors import PtrRuntimeError, PtrSyntaxError
from pointing.lang.exports.frames import pose_rows, quaternion_matrix, quaternions, rpy, rpy_matrix
from pointing.lang.exports.tf import _numbers as tf_numbers
from pointing.lang.exports.tf import read_bag
from pointing.lang.formatter import format_statement
from pointing.lang.parser import parse
from pointing.lang.tree import INDEPENDENT, NONRIGID, RIGID, World, initial_world
from pointing.lang.values import Trans, rot_x, rot_y, rot_z

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = Path(__file__).parent / "golden" / "exports"
INCH = 0.0254
SUFFIX = {"sdf": ".sdf", "urdf": ".urdf", "directives": ".dmd.yaml", "tf": "_bag"}


# -- helpers -----------------------------------------------------------------------
def check_golden(actual: str, name: str) -> None:
    """Compare ``actual`` with tests/golden/exports/NAME exactly (UPDATE_GOLDEN=1 rewrites it)."""
    path = GOLDEN / name
    if os.environ.get("UPDATE_GOLDEN"):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(actual, encoding="utf-8")
    expected = path.read_text(encoding="utf-8")
    if actual != expected:
        diff = "".join(difflib.unified_diff(expected.splitlines(True), actual.splitlines(True),
                                            f"golden/exports/{name}", "actual"))
        pytest.fail(f"output differs from golden/exports/{name}:\n{diff}")


def memo_world() -> World:
    """The memo's world (objects nonrigid to WORLD), with an independent subpart MARK
    of BEAM and a pitch of exactly 90° (gimbal lock) on BEAM's BORE."""
    w = initial_world(fiducial=Trans(None, (0, 0, 0)))
    bracket = w.add("BRACKET", w.root, NONRIGID, Trans(None, (20, 40, 0)))
    w.add("BORE", bracket, RIGID, Trans(rot_x(180), (5.1, 2, 0)))
    w.add("HANDLE", bracket, RIGID, Trans(rot_x(180), (0, 0, 0)))
    beam = w.add("BEAM", w.root, NONRIGID, Trans(rot_z(30), (10, 60, 0)))
    w.add("BORE", beam, RIGID, Trans(rot_y(90) @ rot_x(25), (0, 1.5, 6)))
    w.add("MARK", beam, INDEPENDENT, Trans(rot_z(-45), (12, 61, 0.5)))
    w.add("BOLT", w.root, NONRIGID, Trans(rot_y(180), (30, 50, 5)))
    return w


def _memo():
    w = memo_world()
    return w, w.root


def random_rotation(g) -> np.ndarray:
    q = g.normal(size=4)
    return quaternion_matrix(*(q / np.linalg.norm(q)))


def random_world(n: int, seed: int = 7) -> World:
    """n nodes in a random tree (every affixment, names repeating), random rotations:
    uniform ones, and some at or within 1e-7° of gimbal lock, or near a half turn."""
    g = np.random.default_rng(seed)
    w = initial_world()
    nodes = [w.root]
    for i in range(n):
        kind = i % 10
        if kind == 1:
            R = rot_z(g.uniform(-180, 180)) @ rot_y(90.0) @ rot_x(g.uniform(-180, 180))
        elif kind == 2:
            R = rot_z(g.uniform(-180, 180)) @ rot_y(-90.0 + 1e-7 * g.normal()) @ rot_x(g.uniform(-180, 180))
        elif kind == 3:
            R = rot_x(180.0) @ rot_z(1e-9 * g.normal())
        else:
            R = random_rotation(g)
        dad = w.root if i % 7 == 0 else nodes[int(g.integers(0, len(nodes)))]
        how = (INDEPENDENT, RIGID, NONRIGID)[int(g.integers(0, 3))]
        nodes.append(w.add(f"P{i % 40}", dad, how, Trans(R, g.uniform(-40.0, 40.0, 3))))
    return w


def absolute_by_name(world: World, root, units: str = "inches") -> dict[str, Trans]:
    """The AL names of the structure at ``root``, each with its absolute location in metres."""
    f = model_io.UNIT_METRES[units]
    return {name: world.abs_loc(node).scaled(f) for node, name, _ in named_walk(world, root)}


def drake_poses(fmt: str, path: Path, model: str) -> dict:
    """Every frame's pose in the world, as Drake's parser and plant see the file."""
    from pydrake.multibody.parsing import LoadModelDirectives, Parser, ProcessModelDirectives
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    if fmt == "directives":
        ProcessModelDirectives(LoadModelDirectives(str(path)), plant, parser)
        instance = plant.GetModelInstanceByName(model)
    else:
        (instance,) = parser.AddModels(str(path))
        assert plant.GetModelInstanceName(instance) == model
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    assert plant.num_positions() == 0  # everything welded: nothing can move
    return plant, instance, ctx


# The exports write lengths to 1 nm and angles to 1e-10 rad (lang/exports/frames.py), so a
# frame as written is within 9e-10 m and 1.5e-10 rad of the node; composed down a chain of
# frames the errors add up, and the largest measured on the 1,000-node model were 2.5e-9 m and
# 3.5e-10 rad. These bounds leave room for that, and are far below a pointing's accuracy.
TOL_P = 1e-8     # metres, a frame's position composed from the root
TOL_R = 2e-9     # radians, its rotation; also each entry of its rotation matrix
TOL_ONE = 2e-10  # one frame's numbers as written, rebuilt into its rotation (a matrix entry)


def assert_drake_reads(fmt: str, path: Path, expected: dict[str, Trans], model: str) -> None:
    plant, instance, ctx = drake_poses(fmt, path, model)
    worst_p = worst_r = 0.0
    for name, X in expected.items():
        got = plant.GetFrameByName(name, instance).CalcPoseInWorld(ctx)
        dp = float(np.linalg.norm(got.translation() - X.p))
        worst_p, worst_r = max(worst_p, dp), max(worst_r, angle_between(got.rotation().matrix(), X.R))
    assert worst_p <= TOL_P and worst_r <= TOL_R, (fmt, worst_p, worst_r)  # metres, radians
    # and each rotation matrix, entry by entry
    for name, X in expected.items():
        got = plant.GetFrameByName(name, instance).CalcPoseInWorld(ctx).rotation().matrix()
        assert np.abs(got - X.R).max() <= TOL_R, (fmt, name)


def angle_between(A: np.ndarray, B: np.ndarray) -> float:
    """The angle of the rotation that takes B to A, in radians, accurate when it is small:
    |A − B| (Frobenius) = |I − AᵀB| = 2√2·sin(θ/2)."""
    return 2.0 * math.asin(min(1.0, float(np.linalg.norm(A - B)) / (2.0 * math.sqrt(2.0))))


def composed_tf(transforms) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each child frame's location in ``world``, composed down the tf tree."""
    where = {"world": (np.eye(3), np.zeros(3))}
    for parent, child, p, q in transforms:
        assert parent in where, f"{child}'s parent {parent} comes later or is missing"
        assert child not in where, f"{child} twice"
        assert abs(sum(c * c for c in q) - 1.0) < 1e-15
        PR, Pp = where[parent]
        R = quaternion_matrix(*q)
        where[child] = (PR @ R, PR @ np.array(p) + Pp)
    del where["world"]
    return where


def assert_tf_reads(path: Path, expected: dict[str, Trans]) -> None:
    got = composed_tf(read_bag(path))
    assert set(got) == set(expected)
    for name, X in expected.items():
        R, p = got[name]
        assert np.linalg.norm(p - X.p) <= TOL_P and angle_between(R, X.R) <= TOL_R, name
        assert np.abs(R - X.R).max() <= TOL_R, name


# -- golden files ------------------------------------------------------------------------
@pytest.mark.parametrize("fmt", ["sdf", "urdf", "directives"])
def test_memo_world_golden(fmt):
    w = memo_world()
    check_golden(exports.export_text(w, w.root, fmt, "inches"), f"memo_world{SUFFIX[fmt]}")


def test_memo_world_tf_golden(tmp_path):
    w = memo_world()
    exports.export_file(w, w.root, "tf", tmp_path / "bag", "inches", stamp_ns=1_700_000_000_123_456_789)
    # the bag's quaternions are unit doubles, which may differ in the last bit between CPUs:
    # written here to 10 decimals; the translations are written rounded already
    lines = [f"{parent} -> {child}: xyz {' '.join(map(repr, p))}; "
             f"xyzw {' '.join(repr(round(c, 10) + 0.0) for c in q)}"
             for parent, child, p, q in read_bag(tmp_path / "bag")]
    check_golden("\n".join(lines) + "\n", "memo_world.tf.txt")


def test_the_golden_files_are_read_by_the_real_readers(tmp_path):
    w = memo_world()
    expected = absolute_by_name(w, w.root)
    for fmt in ("sdf", "urdf", "directives"):
        assert_drake_reads(fmt, GOLDEN / f"memo_world{SUFFIX[fmt]}", expected, "pointing")


# -- the real readers --------------------------------------------------------------------
@pytest.fixture(scope="module")
def quickstart(tmp_path_factory):
    """programs/quickstart.ptr run through ptr run, with every export of the final model."""
    d = tmp_path_factory.mktemp("quickstart")
    args = [str(ROOT / "programs" / "quickstart.ptr"), "--save", str(d / "model.json")]
    for fmt in exports.FORMATS:
        args += ["--export", f"{fmt}:{d / ('cell' + SUFFIX[fmt])}"]
    exe = shutil.which("ptr")
    cmd = [exe, "run", *args] if exe else [sys.executable, "-m", "pointing.runtime.cli", "run", *args]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return d, r


def test_ptr_run_exports_the_memos_workstation_as_drake_reads_it(quickstart):
    d, r = quickstart
    world, root, units = model_io.load(d / "model.json")
    expected = absolute_by_name(world, root, units)
    assert set(expected) == {"BRACKET", "BRACKET_BORE", "BRACKET_HANDLE", "BEAM", "BEAM_BORE",
                             "BOLT", "BOLT_GRASP"}
    assert np.allclose(expected["BRACKET_BORE"].p, np.array([25.1, 42, 0]) * INCH, atol=1e-9)
    for fmt in ("sdf", "urdf", "directives"):
        assert_drake_reads(fmt, d / f"cell{SUFFIX[fmt]}", expected, "pointing")
    assert_tf_reads(d / "cell_bag", expected)
    for fmt in exports.FORMATS:
        assert f"to {d / ('cell' + SUFFIX[fmt])}" in r.stderr   # a message (issue 25: messages on stderr)


@pytest.fixture(scope="module")
def thousand():
    w = random_world(1000)
    return w, absolute_by_name(w, w.root)


@pytest.mark.parametrize("fmt", ["sdf", "urdf", "directives"])
def test_a_thousand_random_nodes_read_back_by_drake(fmt, thousand, tmp_path):
    w, expected = thousand
    assert len(expected) == 1000
    path = tmp_path / f"big{SUFFIX[fmt]}"
    assert exports.export_file(w, w.root, fmt, path, "inches") == 1000
    assert_drake_reads(fmt, path, expected, "pointing")


def test_a_thousand_random_nodes_read_back_from_the_bag(thousand, tmp_path):
    w, expected = thousand
    exports.export_file(w, w.root, "tf", tmp_path / "big", "inches")
    assert_tf_reads(tmp_path / "big", expected)


def test_each_rotation_as_written_reads_back_to_its_rounding(thousand, tmp_path):
    """Each format's own numbers for each node, as written (rounded to 1e-10 rad or 1e-8°),
    rebuilt as its reader rebuilds them."""
    w, _ = thousand
    frames = exports.collect(w, w.root, "inches", relative=True)
    for R, p in ((frames.R, frames.p), (frames.rel_R, frames.rel_p)):
        for M, row in zip(R, pose_rows(p, R)):
            r, pt, y = (float(repr(v)) for v in row[3:])
            assert np.abs(rpy_matrix(r, pt, y) - M).max() <= TOL_ONE
    _, qs = tf_numbers(frames)
    for M, q in zip(frames.rel_R, qs.tolist()):  # tf: unit doubles, unrounded
        assert abs(sum(c * c for c in q) - 1.0) <= 1e-15
        assert np.abs(quaternion_matrix(*q) - M).max() <= 1e-12
    for M, row in zip(frames.R, pose_rows(frames.p, frames.R, deg=True)):  # directives: degrees
        assert np.abs(rpy_matrix(*(math.radians(float(repr(v))) for v in row[3:])) - M).max() <= TOL_ONE


def test_written_numbers_are_short_and_the_same_on_any_cpu():
    """A number one ulp off (as another CPU's numpy may give) is written the same, and
    rounding noise is written as 0."""
    rng = np.random.default_rng(3)
    p = rng.uniform(-2, 2, (200, 3))
    R = np.stack([random_rotation(rng) for _ in range(200)])
    rows = pose_rows(p, R)
    assert rows == pose_rows(np.nextafter(p, np.inf), R) == pose_rows(np.nextafter(p, -np.inf), R)
    assert pose_rows(np.array([[1.1263171728614907e-12, -3e-17, 0.3048]]), np.eye(3)[None]) == \
        [[0.0, 0.0, 0.3048, 0.0, 0.0, 0.0]]
    assert max(len(repr(v)) for row in rows for v in row) <= len("-0.1234567891")
    assert all(math.copysign(1.0, v) > 0 for v in pose_rows(-np.zeros((1, 3)), np.eye(3)[None])[0])


def test_a_structure_below_world_is_placed_at_its_absolute_location(tmp_path):
    """N: = BEAM: BEAM at its absolute location, MARK (independent) at its own."""
    w = memo_world()
    beam = w.find(["BEAM"], w.root)
    expected = absolute_by_name(w, beam)
    assert set(expected) == {"BEAM", "BEAM_BORE", "BEAM_MARK"}
    for fmt in ("sdf", "urdf", "directives"):
        path = tmp_path / f"beam{SUFFIX[fmt]}"
        exports.export_file(w, beam, fmt, path, "inches")
        assert_drake_reads(fmt, path, expected, "BEAM")
    exports.export_file(w, beam, "tf", tmp_path / "beam_bag", "inches")
    assert_tf_reads(tmp_path / "beam_bag", expected)


def test_lengths_are_metres_whatever_the_session_unit():
    w = memo_world()
    mm = memo_world()
    model_io.convert_units(mm, "inches", "mm")
    for fmt in ("sdf", "urdf", "directives"):
        a = exports.export_text(w, w.root, fmt, "inches")
        b = exports.export_text(mm, mm.root, fmt, "mm")
        # the same numbers up to the last digit or two (25.4 mm = 1 inch is not exact in binary)
        na = [float(t) for t in _numbers(a)]
        nb = [float(t) for t in _numbers(b)]
        assert len(na) == len(nb) and np.allclose(na, nb, rtol=1e-14, atol=1e-15)
    assert "0.508 1.016 0" in exports.export_text(w, w.root, "sdf", "inches")


def _numbers(text: str) -> list[str]:
    import re
    body = text[text.index("-->") if "-->" in text else text.index("directives:"):]
    return re.findall(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e-?\d+)?(?![\w.])", body)


# -- what each format says ---------------------------------------------------------------
def test_sdf_frames_attach_as_the_tree_says():
    text = exports.export_text(*_memo(), "sdf", "inches")
    assert '<link name="WORLD"/>' in text and "<static>true</static>" in text
    assert '<frame name="BRACKET_BORE" attached_to="BRACKET"><pose relative_to="BRACKET">' in text
    # independent: attached to the model's root, at its absolute location
    assert '<frame name="BEAM_MARK" attached_to="WORLD"><pose relative_to="__model__">0.3048 1.5494 0.0127 0 0 -0.7853981634</pose>' in text


def test_urdf_keeps_the_subpart_tree_even_for_independent_nodes():
    text = exports.export_text(*_memo(), "urdf", "inches")
    assert '<joint name="BEAM_MARK_joint" type="fixed"><parent link="BEAM"/><child link="BEAM_MARK"/>' in text
    assert '<parent link="world"/><child link="BOLT"/>' in text


def test_directives_base_frames():
    text = exports.export_text(*_memo(), "directives", "inches")
    assert "name: pointing::BEAM_BORE\n    X_PF:\n      base_frame: pointing::BEAM\n" in text
    assert "name: pointing::BEAM_MARK\n    X_PF:\n      base_frame: world\n" in text


def test_names_are_the_al_backends():
    w = random_world(300, seed=3)
    import re
    al_names = set()
    for m in re.finditer(r"ASSERT FORM \((TYPE|SUBPART), (\w+), (\w+)\)", compile_al(w, w.root)):
        al_names.add(m.group(2) if m.group(1) == "TYPE" else m.group(3))
    frames = exports.collect(w, w.root, "inches")
    assert set(frames.names) == al_names and len(frames.names) == len(al_names) == 300
    sdf = exports.export_text(w, w.root, "sdf", "inches")
    for name in frames.names:
        assert f'name="{name}"' in sdf


def test_the_tf_bag_has_the_qos_tf_static_needs(tmp_path):
    from rosbags.interfaces import QosDurability, QosHistory, QosReliability
    from rosbags.rosbag2 import Reader

    w = memo_world()
    exports.export_file(w, w.root, "tf", tmp_path / "cell", "inches", stamp_ns=5_000_000_007)
    with Reader(tmp_path / "cell") as r:
        (conn,) = r.connections
        assert conn.topic == "/tf_static" and conn.msgtype == "tf2_msgs/msg/TFMessage"
        (qos,) = conn.ext.offered_qos_profiles
        assert qos.durability == QosDurability.TRANSIENT_LOCAL
        assert qos.reliability == QosReliability.RELIABLE
        assert qos.history == QosHistory.KEEP_LAST and qos.depth == 1
        assert r.message_count == 1
        ((_, t, _),) = list(r.messages())
        assert t == 5_000_000_007
    meta = (tmp_path / "cell" / "metadata.yaml").read_text()
    assert "durability: transient_local" in meta and "version: 9" in meta
    transforms = read_bag(tmp_path / "cell")
    assert [c for _, c, _, _ in transforms][:3] == ["BRACKET", "BRACKET_BORE", "BRACKET_HANDLE"]
    assert transforms[0][0] == "world" and transforms[1][0] == "BRACKET"


def test_the_message_is_the_bytes_rosbags_serializes():
    """The hand-written CDR of the TFMessage, byte for byte against rosbags' serializer,
    with names of every length modulo 8 (every padding) and a stamp that needs both fields."""
    from rosbags.typesys import Stores, get_typestore

    w = random_world(200, seed=11)
    for i, node in enumerate(list(w.walk(w.root))[4:60]):
        node[0].pname = "Q" * (1 + i % 9)  # the index is not used again: lengths only
    tf = exports.DIALECTS["tf"]
    frames = exports.collect(w, w.root, "mm", relative=True)
    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types
    stamp = T["builtin_interfaces/msg/Time"](sec=1_700_000_000, nanosec=123_456_789)
    msgs = [T["geometry_msgs/msg/TransformStamped"](
                header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=par), child_frame_id=child,
                transform=T["geometry_msgs/msg/Transform"](
                    translation=T["geometry_msgs/msg/Vector3"](x=p[0], y=p[1], z=p[2]),
                    rotation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3])))
            for par, child, p, q in tf.transforms(frames)]
    expected = store.serialize_cdr(T["tf2_msgs/msg/TFMessage"](transforms=msgs),
                                   "tf2_msgs/msg/TFMessage")
    assert tf.message(frames, 1_700_000_000_123_456_789) == bytes(expected)


def test_a_bag_replaces_an_older_bag_but_nothing_else(tmp_path):
    w = memo_world()
    target = tmp_path / "cell"
    exports.export_file(w, w.root, "tf", target, "inches")
    w.add("EXTRA", w.root, NONRIGID, Trans(None, (1, 2, 3)))
    exports.export_file(w, w.root, "tf", target, "inches")
    assert "EXTRA" in [c for _, c, _, _ in read_bag(target)]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cell"]  # no temporary folders left
    other = tmp_path / "photos"
    other.mkdir()
    (other / "a.jpg").write_text("x")
    with pytest.raises(PtrRuntimeError, match="not a ROS 2 bag"):
        exports.export_file(w, w.root, "tf", other, "inches")
    assert [p.name for p in other.iterdir()] == ["a.jpg"]
    afile = tmp_path / "notes.txt"
    afile.write_text("keep")
    with pytest.raises(PtrRuntimeError, match="is a file"):
        exports.export_file(w, w.root, "tf", afile, "inches")
    assert afile.read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cell", "notes.txt", "photos"]


# -- rotation forms ------------------------------------------------------------------------
angles = st.floats(-180.0, 180.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(angles, st.one_of(st.just(90.0), st.just(-90.0), st.floats(-90.0, 90.0),
                         st.floats(89.9999999, 90.0), st.floats(-90.0, -89.9999999)), angles)
def test_rpy_rebuilds_the_rotation_even_at_gimbal_lock(r, p, y):
    R = rot_z(y) @ rot_y(p) @ rot_x(r)
    (a,) = rpy(R[None]).tolist()
    assert -math.pi <= a[1] <= math.pi / 2 + 1e-15 and -math.pi / 2 - 1e-15 <= a[1]
    assert np.abs(rpy_matrix(*a) - R).max() <= 2e-15


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=4, max_size=4)
       .filter(lambda q: sum(c * c for c in q) > 1e-3))
def test_quaternions_rebuild_the_rotation(q):
    q = np.array(q) / np.linalg.norm(q)
    R = quaternion_matrix(*q)
    (back,) = quaternions(R[None]).tolist()
    assert back[3] >= 0.0
    assert abs(sum(c * c for c in back) - 1.0) <= 1e-15
    assert np.abs(quaternion_matrix(*back) - R).max() <= 2e-15


# -- bad input ---------------------------------------------------------------------------
def test_an_unknown_format_is_a_clear_error():
    with pytest.raises(PtrRuntimeError, match="no export format 'step'") as e:
        exports.export_text(*_memo(), "step", "inches")
    assert "sdf, urdf, directives, tf" in e.value.hint
    with pytest.raises(PtrSyntaxError) as e:
        parse("export step cell.step\n", "x.ptr")
    assert (e.value.pos.line, e.value.pos.col) == (1, 8) and "formats are" in e.value.hint


def test_an_empty_structure_and_a_system_node_are_errors():
    w = initial_world()
    with pytest.raises(PtrRuntimeError, match="nothing to sdf export: WORLD holds no parts"):
        exports.export_text(w, w.root, "sdf", "inches")
    arm = w.find(["ARM"], w.root)
    w.add("TOOL", arm.son, RIGID, Trans())
    with pytest.raises(PtrRuntimeError, match="nothing to .* WORLD.ARM.POINTER.TOOL hang under the arm"):
        exports.export_text(w, w.root, "urdf", "inches")
    for name in ("ARM", "POINTER", "FIDUCIAL"):
        with pytest.raises(PtrRuntimeError, match=f"N: is {name}, one of the system's own nodes"):
            exports.export_text(w, w.find([name], w.root), "directives", "inches")


def test_a_tf_export_is_not_text():
    with pytest.raises(PtrRuntimeError, match="folder and not text"):
        exports.export_text(*_memo(), "tf", "inches")


# -- the language ------------------------------------------------------------------------
def test_export_parses_formats_and_round_trips_through_fmt():
    prog = parse('export sdf cell.sdf\nexport URDF\nexport tf "my bag"\n'
                 "macro m $f $p = export $f $p\n", "x.ptr")
    texts = [format_statement(s) for s in prog.statements]
    assert texts == ["export sdf cell.sdf", "export urdf", 'export tf "my bag"',
                     "macro m $f $p = export $f $p"]
    for t in texts:
        assert parse(t + "\n").statements == parse(t + "\n").statements


def test_checker_knows_export():
    from pointing.lang.checker import check_text
    assert check_text("export sdf a.sdf\nexport urdf\n") == []
    (p,) = check_text("export tf\n")
    assert "ROS 2 bag" in p.message and p.pos.line == 1
    # a format through a parameter is refused at the call's argument, as a literal is at
    # itself (it was at the export in the body, with no hint: see test_hints.py)
    (p,) = check_text("macro m $f = export $f out\nm stl\n")
    assert "no export format 'stl'" in p.message and (p.pos.line, p.pos.col) == (2, 3)


def test_export_in_a_session(run, tmp_path):
    run("new plate; @plate←t 0 90 0 1 2 3; d:←plate; new hole; rigid; @hole←t 0 0 0 1 0 0; "
        "n:←world")
    run("export urdf")
    assert '<child link="PLATE_HOLE"/><origin xyz="0.0254 0 0" rpy="0 0 0"/>' in run.output[-1]
    run(f"export sdf {tmp_path / 'p.sdf'}")
    assert run.output[-1] == (f"wrote SDFormat model of frames for WORLD (2 frames, metres) "
                              f"to {tmp_path / 'p.sdf'}")
    assert (tmp_path / "p.sdf").read_text().startswith('<?xml version="1.0"?>')
    run("set units mm; n:←plate")
    run(f"export tf {tmp_path / 'bag'}")
    (t1, t2) = read_bag(tmp_path / "bag")
    assert t1[:2] == ("world", "PLATE") and np.allclose(t1[2], [0.0254, 0.0508, 0.0762])
    run(f"macro ex $f $p = export $f $p\nex directives \"{tmp_path / 'd.yaml'}\"")
    assert "base_frame: PLATE::PLATE" in (tmp_path / "d.yaml").read_text()


def test_bad_exports_in_a_session_change_nothing(run, tmp_path):
    run("new plate")
    before = (run.shape(), [n.pname for n in run.s.cursors["N"]], len(run.output))
    e = run.fails("export tf")
    assert "ROS 2 bag" in e.message and "folder" in e.message
    e = run.fails(f"export sdf {tmp_path / 'missing' / 'x.sdf'}")
    assert e.message.startswith("cannot write") and "no such folder" in e.message  # lang/fileio words it
    e = run.fails(f"export tf {tmp_path / 'missing' / 'bag'}")
    assert e.message.startswith("cannot write")
    run("n:←arm")
    e = run.fails("export urdf")
    assert "N: is ARM, one of the system's own nodes" in e.message
    run("n:↑")
    e = run.fails("export step x")
    assert "no export format" in e.message
    assert (run.shape(), [n.pname for n in run.s.cursors["N"]]) == before[:2]
    assert not (tmp_path / "missing").exists() and list(tmp_path.iterdir()) == []
    fresh = type(run)()
    e = fresh.fails("export sdf")
    assert "nothing to sdf export" in e.message


# -- the command line ------------------------------------------------------------------
def ptr(*args, cwd=None):
    exe = shutil.which("ptr")
    cmd = [exe, *args] if exe else [sys.executable, "-m", "pointing.runtime.cli", *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120)


def test_ptr_export_from_a_saved_model_and_an_al_file(tmp_path):
    w = memo_world()
    model_io.save(w, w.root, tmp_path / "m.json", "inches")
    (tmp_path / "m.al").write_text(compile_al(w, w.root))
    r = ptr("export", str(tmp_path / "m.json"), "--to", "sdf")
    assert r.returncode == 0, r.stderr
    assert r.stdout == (GOLDEN / "memo_world.sdf").read_text()
    r = ptr("export", str(tmp_path / "m.al"), "--to", "urdf", "-o", str(tmp_path / "m.urdf"))
    assert r.returncode == 0, r.stderr
    assert "7 frames" in r.stderr
    # AL keeps 6 decimals of inches and degrees: the file holds the tree the AL reader reads
    from pointing.lang.al_reader import read_al
    read = read_al((tmp_path / "m.al").read_text(), "m.al", units="inches")
    assert_drake_reads("urdf", tmp_path / "m.urdf", absolute_by_name(read, read.root), "pointing")
    r = ptr("export", str(tmp_path / "m.json"), "--to", "tf", "-o", str(tmp_path / "bag"))
    assert r.returncode == 0, r.stderr
    assert len(read_bag(tmp_path / "bag")) == 7


def test_ptr_export_bad_input(tmp_path):
    w = memo_world()
    model_io.save(w, w.root, tmp_path / "m.json", "inches")
    r = ptr("export", str(tmp_path / "m.json"), "--to", "step")
    assert r.returncode == 2 and "no export format 'step'" in r.stderr
    r = ptr("export", str(tmp_path / "m.json"), "--to", "tf")
    assert r.returncode == 2 and "-o" in r.stderr and "folder" in r.stderr
    # ptr export and ptr al read a model through one reader: a file that cannot be read is
    # exit status 2 for both, worded alike; a malformed one is 1 for both
    r = ptr("export", str(tmp_path / "nope.json"), "--to", "sdf")
    a = ptr("al", str(tmp_path / "nope.json"))
    assert r.returncode == 2 and a.returncode == 2 and "no such file" in r.stderr
    assert r.stderr.replace("ptr export", "ptr al") == a.stderr
    bad = tmp_path.parent / (tmp_path.name + "-bad.json")
    bad.write_text('{"format": "pointing-model", "version": 2, "units": []}')
    r = ptr("export", str(bad), "--to", "sdf")
    a = ptr("al", str(bad))
    assert r.returncode == 1 and a.returncode == 1 and "error:" in r.stderr
    assert r.stderr.replace("ptr export", "ptr al") == a.stderr
    r = ptr("export", str(tmp_path), "--to", "sdf")  # a folder: refused before reading
    assert r.returncode == 2 and "ptr export:" in r.stderr
    r = ptr("export", str(tmp_path / "m.json"), "--to", "sdf", "-o", str(tmp_path / "no" / "x.sdf"))
    assert r.returncode == 2 and "cannot write" in r.stderr
    r = ptr("run", "-", "--no-arm", "--export", "sdf")
    assert r.returncode == 2 and "FORMAT:FILE" in r.stderr
    for r in (ptr("export", str(tmp_path / "m.json"), "--to", "step"),):
        assert "Traceback" not in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json"]


def test_ptr_export_does_not_load_drake(tmp_path):
    w = memo_world()
    model_io.save(w, w.root, tmp_path / "m.json", "inches")
    (tmp_path / "m.al").write_text(compile_al(w, w.root))
    code = ("import sys\n"
            "from pointing.runtime.cli import main\n"
            f"for fmt in ('sdf', 'urdf', 'directives'):\n"
            f"    assert main(['export', {str(tmp_path / 'm.json')!r}, '--to', fmt, '-o', "
            f"{str(tmp_path)!r} + '/x.' + fmt]) == 0\n"
            f"assert main(['export', {str(tmp_path / 'm.json')!r}, '--to', 'tf', '-o', "
            f"{str(tmp_path / 'bag')!r}]) == 0\n"
            f"assert main(['export', {str(tmp_path / 'm.al')!r}, '--to', 'urdf', '-o', "
            f"{str(tmp_path / 'al.urdf')!r}]) == 0\n"
            "bad = [m for m in sys.modules if m.startswith(('pydrake', 'pointing.runtime.session'))]\n"
            "assert not bad, bad\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_ptr_export_and_al_leave_after_writing_everything(tmp_path):
    """As the program, ptr export and ptr al leave without the interpreter's teardown of the
    model (runtime/cli.py: _leave); whatever they wrote, a text far larger than a pipe's
    buffer, reaches standard output whole; in a process that goes on, main() returns."""
    from pointing.runtime import cli
    w = initial_world()
    for i in range(1500):
        w.add(f"P{i}", w.root, RIGID, Trans(rot_z(i * 0.9), np.array([i * 0.5, -i * 0.25, i % 7])))
    model_io.save(w, w.root, tmp_path / "m.json", "inches")
    r = ptr("export", str(tmp_path / "m.json"), "--to", "urdf")
    assert r.returncode == 0, r.stderr
    world, root, units = model_io.load(tmp_path / "m.json")
    want = exports.export_text(world, root, "urdf", units)
    assert len(want) > 200_000 and r.stdout == want
    r = ptr("al", str(tmp_path / "m.json"))
    assert r.returncode == 0 and r.stdout == compile_al(world, root, units=units)
    assert cli.main(["al", str(tmp_path / "m.json"), "-o", str(tmp_path / "m.al")]) == 0
    assert (tmp_path / "m.al").read_text() == r.stdout
