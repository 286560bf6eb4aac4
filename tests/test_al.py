"""The AL backend and reader: golden files, simplest forms, names, round trips, errors."""
from __future__ import annotations

import difflib
import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pointing.lang.al import MAX_NAME, RESERVED, Namer, compile_al, number_text, pname_of, rot_text
from pointing.lang.al_reader import read_al
from pointing.lang.errors import PtrError, PtrSyntaxError
from pointing.lang.tree import INDEPENDENT, NONRIGID, RIGID, SYSTEM, World, initial_world
from pointing.lang.values import Trans, distance, rot_x, rot_y, rot_z

GOLDEN = Path(__file__).parent / "golden"


# -- helpers ---------------------------------------------------------------------
def check_golden(actual: str, name: str) -> None:
    """Compare ``actual`` with tests/golden/NAME exactly (UPDATE_GOLDEN=1 rewrites it)."""
    path = GOLDEN / name
    if os.environ.get("UPDATE_GOLDEN"):
        path.write_text(actual, encoding="utf-8")
    expected = path.read_text(encoding="utf-8")
    if actual != expected:
        diff = "".join(difflib.unified_diff(expected.splitlines(True), actual.splitlines(True),
                                            f"golden/{name}", "actual"))
        pytest.fail(f"output differs from golden/{name}:\n{diff}")


def shape(world: World, top_level_how: bool = True) -> list:
    """The tree as comparable rows: (depth, PNAME, HOWAFFIXED, XF), pre-order.

    With ``top_level_how=False`` the sons of WORLD are taken as NONRIGID: AL has
    one form for every object (x ← FRAME(…)), and the reader reads it so."""
    rows = []
    for node, depth in world.walk(world.root):
        if node is world.root:
            continue
        how = node.how if top_level_how or depth > 1 else NONRIGID
        rows.append((depth, node.pname, how, node.xf))
    return rows


def assert_same_tree(a: World, b: World, *, top_level_how=True, pos_tol=1e-9, ang_tol=1e-7):
    ra, rb = shape(a, top_level_how), shape(b, top_level_how)
    assert [r[:3] for r in ra] == [r[:3] for r in rb]
    for (d, name, _, xa), (_, _, _, xb) in zip(ra, rb):
        dp, dang = distance(xa, xb)
        scale = 1.0 + float(np.abs(xa.p).max())
        assert dp <= pos_tol * scale and dang <= ang_tol, (name, xa, xb, dp, dang)


def memo_world() -> World:
    """The memo's world, built as its protocol builds it (objects nonrigid to WORLD)."""
    w = initial_world(fiducial=Trans(None, (0, 0, 0)))
    bracket = w.add("BRACKET", w.root, NONRIGID, Trans(None, (20, 40, 0)))
    w.add("BORE", bracket, RIGID, Trans(rot_x(180), (5.1, 2, 0)))
    w.add("HANDLE", bracket, RIGID, Trans(rot_x(180), (0, 0, 0)))
    beam = w.add("BEAM", w.root, NONRIGID, Trans(None, (10, 60, 0)))
    w.add("BORE", beam, RIGID, Trans(rot_y(90), (0, 1.5, 6)))
    w.add("BOLT", w.root, NONRIGID, Trans(rot_y(180), (30, 50, 5)))
    return w


def error_of(text: str) -> PtrSyntaxError:
    with pytest.raises(PtrSyntaxError) as info:
        read_al(text, "bad.al")
    return info.value


# -- golden files ------------------------------------------------------------------
def test_compile_memo_world_golden():
    w = memo_world()
    check_golden(compile_al(w, w.root), "memo_world.expected.al")


@pytest.mark.parametrize("name", ["memo_example", "memo_rearranged", "al_manual_figure"])
def test_golden_read_write_read(name):
    text = (GOLDEN / f"{name}.al").read_text(encoding="utf-8")
    w1 = read_al(text, f"{name}.al")
    out = compile_al(w1, w1.root)
    check_golden(out, f"{name}.expected.al")
    w2 = read_al(out)
    assert_same_tree(w1, w2)
    assert compile_al(w2, w2.root) == out


def test_memo_example_reads_the_memo_tree():
    notes: list = []
    w = read_al((GOLDEN / "memo_example.al").read_text(encoding="utf-8"), notes=notes)
    assert [n.message for n in notes] == ["BOLT_GRASP is given no location; it is put at the identity"]
    rows = [(d, n.pname, n.how) for n, d in w.walk(w.root)][1:]
    assert rows == [(1, "BEAM", NONRIGID), (2, "BORE", RIGID),
                    (1, "BRACKET", NONRIGID), (2, "BORE", RIGID), (2, "HANDLE", RIGID),
                    (1, "BOLT", NONRIGID), (1, "BOLT_GRASP", NONRIGID)]
    bore = w.find(["BRACKET", "BORE"], w.root)
    assert bore.xf == Trans(rot_x(180), (5.1, 2, 0))
    assert w.abs_loc(w.find(["BEAM", "BORE"], w.root)).isclose(Trans(rot_y(90), (10, 61.5, 6)))


def test_memo_world_reads_back_to_the_same_tree():
    w = memo_world()
    back = read_al(compile_al(w, w.root))
    # the system's own nodes (FIDUCIAL, ARM, POINTER) are not written
    mine = [r for r in shape(w) if r[1] not in ("FIDUCIAL", "ARM", "POINTER")]
    assert [r[:3] for r in shape(back)] == [r[:3] for r in mine] == [
        (1, "BRACKET", NONRIGID), (2, "BORE", RIGID), (2, "HANDLE", RIGID),
        (1, "BEAM", NONRIGID), (2, "BORE", RIGID), (1, "BOLT", NONRIGID)]
    assert [r[3] for r in shape(back)] == [r[3] for r in mine]  # exactly


# -- the simplest forms -----------------------------------------------------------
@pytest.mark.parametrize("R, text", [
    (np.eye(3), "NILROT"),
    (rot_x(180), "ROT(X,180*DEG)"),
    (rot_y(90), "ROT(Y,90*DEG)"),
    (rot_z(-90), "ROT(Z,-90*DEG)"),
    (rot_x(-90), "ROT(X,-90*DEG)"),
    (rot_z(60), "ROT(Z,60*DEG)"),
    (rot_y(12.5), "ROT(Y,12.5*DEG)"),
    (rot_z(90) @ rot_x(180), "ROT(Z,90*DEG)*ROT(X,180*DEG)"),
    (rot_z(30) @ rot_y(45), "ROT(Z,30*DEG)*ROT(Y,45*DEG)"),
    (Trans.from_angles(10, 20, 30).R, "ROT(Z,10*DEG)*ROT(Y,20*DEG)*ROT(Z,30*DEG)"),
])
def test_rotation_forms(R, text):
    assert rot_text(R) == text
    # off by 1e-10: still the round numbers
    noisy = R + 1e-10 * np.array([[1, -1, 1], [1, 1, -1], [-1, 1, 1]])
    assert rot_text(noisy) == text


def test_axis_angle_when_shorter_and_exact():
    u = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    a = math.radians(45)
    R = np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K
    assert rot_text(R) == "ROT(VECTOR(1,1,0),45*DEG)"
    w = World()
    w.add("PART", w.root, NONRIGID, Trans(R, (0, 0, 0)))
    text = compile_al(w, w.root)
    assert "PART ← FRAME(ROT(VECTOR(1,1,0),45*DEG),NILVEC);" in text
    back = read_al(text)
    assert distance(back.find(["PART"], back.root).xf, Trans(R))[1] < 1e-9


def test_numbers_are_the_shortest_decimals():
    assert number_text(5.0999999999) == "5.1"
    assert number_text(5.1000000001) == "5.1"
    assert number_text(-2.9999999996) == "-3"
    assert number_text(-1e-10) == "0"
    assert number_text(2e-6) == "0.000002"
    assert number_text(1e20) == "100000000000000000000"
    assert number_text(1 / 3) == "0.333333"
    w = World()
    w.add("A", w.root, NONRIGID, Trans(rot_x(180) + 1e-10, (5.0999999999, 2.0000000001, -1e-11)))
    assert "A ← FRAME(ROT(X,180*DEG),VECTOR(5.1,2,0)*INCHES);" in compile_al(w, w.root)


# -- compiling ---------------------------------------------------------------------------
def test_subtree_root_is_written_at_its_absolute_location():
    w = memo_world()
    bracket = w.find(["BRACKET"], w.root)
    text = compile_al(w, bracket)
    assert "FRAME BRACKET, BRACKET_BORE, BRACKET_HANDLE;" in text
    assert "BEAM" not in text
    bore = w.find(["BRACKET", "BORE"], w.root)
    text = compile_al(w, bore)
    assert "ASSERT FORM (TYPE, BORE, OBJECT);" in text
    assert "BORE ← FRAME(ROT(X,180*DEG),VECTOR(25.1,42,0)*INCHES);" in text
    back = read_al(text)
    assert [n.pname for n in back.root.children()] == ["BORE"]


def test_independent_subpart_has_subpart_and_frame_but_no_affix():
    w = World()
    a = w.add("A", w.root, NONRIGID, Trans(None, (1, 2, 3)))
    w.add("LOOSE", a, INDEPENDENT, Trans(rot_z(90), (7, 0, 0)))
    text = compile_al(w, w.root)
    assert "ASSERT FORM (SUBPART, A, A_LOOSE);" in text
    assert "A_LOOSE ← FRAME(ROT(Z,90*DEG),VECTOR(7,0,0)*INCHES);" in text
    assert "AFFIX" not in text
    back = read_al(text)
    loose = back.find(["A", "LOOSE"], back.root)
    assert loose.how == INDEPENDENT and loose.xf == Trans(rot_z(90), (7, 0, 0))


def test_system_nodes_left_out_unless_asked():
    w = memo_world()
    arm = w.find(["ARM"], w.root)
    w.add("WIDGET", w.find(["POINTER"], w.root), RIGID, Trans(None, (0, 0, 1)))
    text = compile_al(w, w.root)
    for word in ("FIDUCIAL", "ARM", "POINTER ", "WIDGET ←"):
        assert f"FRAME {word}" not in text
    assert "not written: WORLD.ARM.POINTER.WIDGET" in text
    full = compile_al(w, w.root, include_system=True)
    assert "FRAME FIDUCIAL;" in full and "FRAME ARM, ARM_POINTER, ARM_POINTER_WIDGET;" in full
    assert "AFFIX ARM_POINTER TO ARM NONRIGIDLY" in full  # Figure 1: +POINTER
    assert arm.flags & SYSTEM


def test_units_and_ascii():
    w = World()
    w.add("A", w.root, NONRIGID, Trans(None, (2.54, 0, 0)))
    text = compile_al(w, w.root, units="cm", ascii=True)
    assert "A <- FRAME(NILROT,VECTOR(2.54,0,0)*CM);" in text
    assert "lengths in cm" in text
    back = read_al(text, units="inches")
    assert back.find(["A"], back.root).xf.isclose(Trans(None, (1, 0, 0)))
    assert "*MM);" in compile_al(w, w.root, units="mm")
    assert "*M);" in compile_al(w, w.root, units="m")
    with pytest.raises(PtrError):
        compile_al(w, w.root, units="furlongs")


def test_names_unique_and_never_reserved():
    w = World()
    beam = w.add("BEAM", w.root, NONRIGID)
    for _ in range(3):
        w.add("HOLE", beam, RIGID)
    w.add("HOLE__2", beam, RIGID)
    w.add("FRAME", w.root, NONRIGID)
    w.add("X", w.root, NONRIGID)
    w.add("BEAM_HOLE", w.root, NONRIGID)
    text = compile_al(w, w.root)
    decl = [ln for ln in text.splitlines() if ln.startswith("FRAME ")]
    assert decl == ["FRAME BEAM, BEAM_HOLE, BEAM_HOLE__2, BEAM_HOLE__3, BEAM_HOLE__2__1;",
                    "FRAME FRAME__1;", "FRAME X__1;", "FRAME BEAM_HOLE__4;"]
    back = read_al(text)
    assert [n.pname for n, _ in back.walk(back.root)] == [
        "WORLD", "BEAM", "HOLE", "HOLE", "HOLE", "HOLE__2", "FRAME", "X", "BEAM_HOLE"]


def test_pname_of():
    assert pname_of("BRACKET_BORE", "BRACKET") == "BORE"
    assert pname_of("BEAM_HOLE__2", "BEAM") == "HOLE"
    assert pname_of("BEAM_HOLE__2__1", "BEAM") == "HOLE__2"
    assert pname_of("FRAME__1") == "FRAME"
    assert pname_of("bolt_grasp") == "BOLT_GRASP"
    assert pname_of("TIP", "BOLT") == "TIP"


def test_namer_is_reversible_for_awkward_names():
    namer = Namer()
    pairs = []
    for pname, parent in [("Q_", "P"), ("7", "P_Q_"), ("Q", "P")] + [("Q", "P")] * 7:
        name = namer.name(pname, parent)
        pairs.append(name)
        assert pname_of(name, parent) == pname, (pname, parent, name)
    assert len(set(pairs)) == len(pairs)


def test_long_chains_stay_linear():
    w = World()
    n = w.root
    for _ in range(3000):
        n = w.add("LINK", n, RIGID, Trans(rot_z(90), (1, 0, 0)))
    text = compile_al(w, w.root)
    names = [ln.strip(" ,;") for ln in text.splitlines()[3:] if ln.startswith(("FRAME", "     "))]
    assert max(len(x) for ln in names for x in ln.replace("FRAME ", "").split(", ")) <= MAX_NAME + 12
    assert len(text) < 3000 * 300  # linear: no name grows with the depth
    back = read_al(text)
    assert [d for _, d in back.walk(back.root)][-1] == 3000
    assert all(node.pname == "LINK" for node, d in back.walk(back.root) if d)
    assert compile_al(back, back.root) == text


def test_reserved_list_covers_the_al_words():
    for word in "FRAME VECTOR ROT TRANS AFFIX TO AT RIGIDLY NONRIGIDLY UNFIX ASSERT FORM BEGIN END "\
                "MOVE WITH VIA IF THEN ELSE FOR STEP UNTIL DO WHILE SCALAR DISTANCE ANGLE TIME "\
                "NILROT NILVEC XHAT DEG INCHES CM MM M STATION X Y Z".split():
        assert word in RESERVED


# -- reading variants ------------------------------------------------------------------
def test_reader_variants():
    text = """
    { lower case, <- and :=, NILVECT, XHAT, ROT(vector, angle), products, units }
    frame a, b, c, d;
    assert form (subpart, a, b);
    affix b to a nonrigidly at trans(rot(xhat, 90*deg) * rot(Z, 90), nilvect);
    affix c to a at TRANS(ROT(VECTOR(0,0,2), 3.14159265358979/2*RADIANS), VECTOR(1,2,3)*CM);
    a <- FRAME(NILROT, VECTOR(10, 0, 0)*MM);
    d := FRAME(ROT(YHAT, 180), VECTOR(1, 1, 1) + VECTOR(1, 0, 0));
    """
    w = read_al(text)
    a = w.find(["A"], w.root)
    assert a.how == NONRIGID and a.xf.isclose(Trans(None, (10 / 25.4, 0, 0)))
    b = w.find(["B"], w.root)
    assert b.dad is a and b.how == NONRIGID
    assert b.xf.isclose(Trans(rot_x(90) @ rot_z(90)))
    c = w.find(["C"], w.root)
    assert c.dad is a and c.how == RIGID  # AFFIX without RIGIDLY/NONRIGIDLY: AL's default, rigid
    assert c.xf.isclose(Trans(rot_z(90), np.array([1, 2, 3]) / 2.54))
    d = w.find(["D"], w.root)
    assert d.xf.isclose(Trans(rot_y(180), (2, 1, 1)))
    w = read_al("FRAME e; e ← INV(FRAME(ROT(Z, 90*DEG), VECTOR(1, 0, 0)));")
    assert w.root.son.xf.isclose(Trans(rot_z(-90), (0, 1, 0)))


def test_reader_units_of_bare_numbers():
    text = "FRAME a; a ← FRAME(NILROT, VECTOR(1, 2, 3));"
    assert read_al(text, units="cm").root.son.xf.isclose(Trans(None, (2.54, 5.08, 7.62)))
    assert read_al(text, units="cm", file_units="cm").root.son.xf.isclose(Trans(None, (1, 2, 3)))


def test_affix_without_at_uses_the_assigned_frames():
    text = """FRAME base, tip;
    AFFIX tip TO base RIGIDLY;
    base ← FRAME(ROT(Z, 90*DEG), VECTOR(1, 0, 0));
    tip ← FRAME(ROT(Z, 90*DEG), VECTOR(1, 2, 0));"""
    w = read_al(text)
    tip = w.find(["TIP"], w.root)
    assert tip.how == RIGID and tip.xf.isclose(Trans(None, (2, 0, 0)))


def test_station_is_the_root_and_procedural_statements_end_the_model():
    notes: list = []
    text = """BEGIN "assembly"
    FRAME fixture, grasp;
    AFFIX fixture TO STATION RIGIDLY AT TRANS(NILROT, VECTOR(0, 0, 1));
    MOVE barm TO fixture WITH DURATION = 3*SEC;
    IF x < 3 THEN BEGIN OPEN bhand TO 2; CLOSE bhand; END ELSE STOP;
    grasp ← FRAME(NILROT, NILVEC);
    END"""
    w = read_al(text, notes=notes)
    fixture = w.find(["FIXTURE"], w.root)
    assert fixture.dad is w.root and fixture.how == RIGID
    grasp = w.find(["GRASP"], w.root)
    assert grasp.xf == Trans()
    msgs = [n.message for n in notes]
    assert any("MOVE ends the declarations" in m for m in msgs)
    assert any("GRASP is given no location" in m for m in msgs)
    assert all(n.severity == "warning" for n in notes)


def test_other_declarations_and_assertions_are_skipped():
    text = """FRAME a; DISTANCE SCALAR d; VECTOR v; ROT r;
    d ← 3*INCHES; v ← VECTOR(1,2,3);
    ASSERT FORM (GEOMED, a, "a.B3D");
    ASSERT FORM (DIAMETER, a, 0.5*CM);
    ASSERT FORM (TYPE, a, SHAFT);
    a ← FRAME(NILROT, NILVEC);"""
    w = read_al(text)
    assert [n.pname for n in w.root.children()] == ["A"]


# -- errors ----------------------------------------------------------------------------
@pytest.mark.parametrize("text, line, col, words", [
    ("FRAME a, b\nAFFIX b TO a;\n", 1, 11, "expected ';'"),
    ("FRAME a;\nAFFIX a TO b RIGIDLY AT TRANS(NILROT,NILVEC);\n", 2, 12, "B is not declared"),
    ("FRAME a;\na ← FRAME(NILROT,VECTOR(1,2,3);\n", 2, 31, "expected"),
    ("FRAME a, b, a;\n", 1, 13, "declared twice"),
    ("FRAME a, b;\nASSERT FORM (SUBPART, a, b);\nASSERT FORM (SUBPART, b, a);\n", 3, 26, "cycle"),
    ("FRAME a;\n{ an open comment\n a ← FRAME(NILROT,NILVEC);\n", 2, 1, "never closed"),
    ("FRAME frame;\n", 1, 7, "expected a name, found the word FRAME"),
    ("FRAME x;\n", 1, 7, "reserved word"),
    ("FRAME a;\n  a ← VECTOR(1,2,3);\n", 2, 7, "needs FRAME(rot, vector), got a vector"),
    ("FRAME a;\na ← FRAME(ROT(X,90*INCHES),NILVEC);\n", 2, 17, "ROT needs an angle"),
    ("FRAME a;\na ← FRAME(NILROT, NILVEC) @ 3;\n", 2, 27, "found '@'"),
    ("FRAME a;\n5;\n", 2, 1, "expected a statement"),
    ("FRAME a;\nAFFIX a TO a RIGIDLY;\n", 2, 12, "to itself"),
    ("FRAME a, b;\nAFFIX b TO a AT TRANS(NILROT,NILVEC);\nb ← FRAME(NILROT,NILVEC);\n", 3, 1,
     "cannot also be assigned"),
    ("FRAME a;\na ← FRAME(NILROT, NILVEC);\na ← FRAME(NILROT, NILVEC);\n", 3, 1, "twice"),
    ("FRAME a, b;\nAFFIX b TO a;\n", 2, 1, "has no AT"),
    ("FRAME a;\nAFFIX a TO b", 2, 13, "expected ';'"),
    ("FRAME a;\na ← FRAME(NILROT, VECTOR(1,2,3))", 2, 33, "expected ';'"),
    ("FRAME a;\na ← FRAME(NILROT, bogus);\n", 2, 19, "BOGUS is not a value"),
    ('FRAME a;\nASSERT FORM (GEOMED, a, "a.B3D);\n', 2, 25, "string is never closed"),
    ("FRAME a;\nASSERT FORM (TYPE, b, OBJECT);\n", 2, 20, "B is not declared"),
    ("FRAME a;\na ← FRAME(NILROT, VECTOR(1e999,0,0));\n", 2, 26, "too large"),
    ("FRAME a, b;\nAFFIX b TO a;\nASSERT FORM (SUBPART, STATION, b);\n", 2, 1,
     "is affixed to A but is a SUBPART of STATION"),
    ("FRAME a, b;\nAFFIX b TO a AT NILTRANS;\nAFFIX b TO a AT NILTRANS;\n", 3, 7, "already affixed"),
    ("SCALAR s;\nFRAME a;\nAFFIX a TO s;\n", 3, 12, "declared SCALAR, not FRAME"),
])
def test_bad_al(text, line, col, words):
    err = error_of(text)
    assert (err.pos.line, err.pos.col) == (line, col), err.render()
    assert words in err.message, err.render()
    shown = err.render()
    assert shown.startswith(f"bad.al:{line}:{col}: error: ")
    assert "^" in shown and "Traceback" not in shown and "lark" not in shown.lower()


def test_error_render():
    err = error_of("FRAME beam, bracket\nAFFIX bracket TO beam;\n")
    assert err.render() == (
        "bad.al:1:20: error: expected ';' at the end of this statement, found the word AFFIX\n"
        "    FRAME beam, bracket\n"
        "                       ^\n"
        "  hint: every AL statement ends with ;")


def test_syntax_errors_never_leak_lark():
    for text in ["AFFIX", "FRAME", "ASSERT FORM (", "a ← ", "BEGIN FRAME a;", "FRAME a; a ← FRAME(,);",
                 "FRAME a; a ← ((((", ")", "←", "FRAME a; a ← FRAME(NILROT NILVEC);"]:
        err = error_of(text)
        assert err.pos.line >= 1 and err.pos.col >= 1
        assert "Token" not in err.message and "Unexpected" not in err.message


# -- round trips ---------------------------------------------------------------------
NAMES = st.one_of(
    st.sampled_from(["BORE", "HOLE", "HANDLE", "A", "B", "A_B", "HOLE__2", "Q_", "FRAME", "ROT",
                     "X", "Z", "DEG", "M", "STATION", "WORLD", "BEGIN", "END", "TO", "NILROT",
                     "BRACKET", "BRACKET_BORE", "OBJECT", "TYPE", "SUBPART"]),
    st.from_regex(r"[A-Z][A-Z0-9_]{0,8}", fullmatch=True),
)
ANGLES = st.one_of(st.sampled_from([0, 90, -90, 180, 45, 30, 60, 120, -135]),
                   st.floats(-180, 180, allow_nan=False, allow_subnormal=False))
LENGTHS = st.one_of(st.integers(-100, 100).map(float),
                    st.floats(-1000, 1000, allow_nan=False, allow_subnormal=False))
TRANSES = st.builds(Trans.from_angles, ANGLES, st.one_of(st.sampled_from([0, 90, 180]), ANGLES),
                    ANGLES, LENGTHS, LENGTHS, LENGTHS)


@st.composite
def worlds(draw):
    w = World()
    nodes = [w.root]
    for _ in range(draw(st.integers(0, 14))):
        dad = draw(st.sampled_from(nodes))
        how = draw(st.sampled_from([INDEPENDENT, RIGID, NONRIGID]))
        nodes.append(w.add(draw(NAMES), dad, how, draw(TRANSES)))
    return w


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(worlds())
def test_round_trip(w):
    text = compile_al(w, w.root)
    back = read_al(text)
    back.check()
    assert_same_tree(w, back, top_level_how=False, pos_tol=1e-6, ang_tol=1e-5)
    again = compile_al(back, back.root)
    assert again == text
    assert shape(read_al(again)) == shape(back)  # and reading it again changes nothing


@settings(max_examples=60, deadline=None)
@given(worlds(), st.data())
def test_round_trip_of_a_subtree(w, data):
    nodes = [n for n, _ in w.walk(w.root) if n is not w.root]
    if not nodes:
        return
    root = data.draw(st.sampled_from(nodes))
    text = compile_al(w, root, units="mm")
    back = read_al(text, units="mm")
    top = back.root.son
    assert top.ebro is None and top.pname == root.pname
    assert top.xf.isclose(w.abs_loc(root), pos_tol=1e-6 * (1 + float(np.abs(top.xf.p).max())),
                          ang_tol_deg=1e-5)
    assert compile_al(back, top, units="mm").split("\n", 2)[2] == text.split("\n", 2)[2]
