"""The arithmetic section: values, stacks, operators, typeout."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pointing.lang.values import Scalar, Trans, Vector, construct, distance


def test_memo_example_25_4(run):
    run("a:←2.54\n←10.0\n*")
    assert run.s.stacks["A"] == [Scalar(25.4)]
    # the operands went to O:
    assert run.s.stacks["O"] == [Scalar(10.0), Scalar(2.54)]


def test_typein_typeout_round_trip(run):
    run("a:←t 0 180 30 1 3 5; print a:; dpart; print a:")
    # canonical angles: at θ = 0 or 180, w = 0 and φ takes the rest (the memo's own typeout)
    assert run.output == ["T 0 180 30 1 3 5", "V 1 3 5"]
    run.output.clear()
    run("a:←t 0 180 30 1 3 5; rpart; print a:")
    t = Trans.from_angles(0, 180, 30, 0, 0, 0)
    assert run.output == [t.typeout()]
    # what print writes reads back to the same value
    run.output.clear()
    run("a:←t 12.5 33.3 -71 1.25 -2 1e-3; print a:")
    text = run.output[0]
    run(f"b:←{text.lower()}")
    dp, da = distance(run.top("A"), run.top("B"))
    assert dp == 0 and da < 1e-9


def test_memo_dpart_rpart_vtrans_examples(run):
    run("a:←t 0 180 30 1 3 5; dpart")
    assert run.top() == Vector(1, 3, 5)
    run("a:←v 1 3 5; vtrans")
    assert run.top() == Trans.from_angles(0, 0, 0, 1, 3, 5)
    run("a:←t 0 180 30 1 3 5; rpart")
    assert np.allclose(run.top().p, 0) and np.allclose(run.top().R, Trans.from_angles(0, 180, 30).R)


@pytest.mark.parametrize("script,expected", [
    ("a:←3; a:←4; +", Scalar(7)), ("a:←3; a:←4; -", Scalar(-1)), ("a:←3; a:←4; /", Scalar(0.75)),
    ("a:←v 1 2 3; a:←2; *", Vector(2, 4, 6)), ("a:←2; a:←v 1 2 3; -", Vector(1, 0, -1)),
    ("a:←v 1 2 3; a:←v 4 5 6; +", Vector(5, 7, 9)), ("a:←v 1 2 3; a:←v 4 5 6; *", Scalar(32)),
    ("a:←v 1 0 0; a:←v 0 1 0; cross", Vector(0, 0, 1)), ("a:←v 1 2 3; --", Vector(-1, -2, -3)),
    ("a:←5; neg", Scalar(-5)), ("a:←v 3 4 0; magn", Scalar(5)), ("a:←v 1 2 3; ypart", Scalar(2)),
    ("a:←t 0 0 0 1 2 3; a:←v 1 1 1; *", Vector(2, 3, 4)),
    ("a:←t 90 0 0 0 0 0; a:←v 1 0 0; *", Vector(0, 1, 0)),
])
def test_operator_table(run, script, expected):
    run(script)
    assert run.top() == expected


@pytest.mark.parametrize("script,words", [
    ("a:←v 1 2 3; a:←v 1 2 3; /", "/ is undefined for vector and vector"),
    ("a:←t 0 0 0 0 0 0; a:←t 0 0 0 0 0 0; +", "+ is undefined for trans and trans"),
    ("a:←v 1 2 3; a:←t 0 0 0 1 2 3; *", "* is undefined for vector and trans"),
    ("a:←3; inverse", "inverse is undefined for scalar"),
    ("a:←3; a:←0; /", "division by zero"),
    ("a:←1; +", "+ needs 2 values on A:, which has 1"),
    ("b:↑", "B: is empty"),
])
def test_type_errors_change_nothing(run, script, words):
    *setup, last = script.split("; ")
    if setup:
        run("; ".join(setup))
    before = {k: list(v) for k, v in run.s.stacks.items()}
    e = run.fails(last)
    assert words in e.message
    assert run.s.stacks == before
    assert e.pos.line == 1 and e.pos.col == 1


def test_error_position_points_at_the_statement(run):
    e = run.fails("a:←1\na:←v 1 2 3\n   cross\n")
    assert (e.pos.line, e.pos.col) == (3, 4)
    assert e.render().startswith("t.ptr:3:4: error: cross is undefined for scalar and vector")


def test_default_stack_and_exchange(run):
    run("b:←1; ←2; ↔")
    assert run.s.stacks["B"] == [Scalar(2), Scalar(1)]
    assert run.s.stacks["A"] == []
    run("↑")
    assert run.s.stacks["B"] == [Scalar(2)]


def test_stack_overflow_drops_the_oldest(run):
    run("\n".join(f"a:←{i}" for i in range(105)))
    assert len(run.s.stacks["A"]) == 100 and run.s.stacks["A"][0] == Scalar(5)
    run("\n".join("a:↑" for _ in range(12)))
    assert len(run.s.stacks["O"]) == 10
    assert run.s.stacks["O"][-1] == Scalar(93)


def test_oops_stack_recovers_operands(run):
    run("a:←3; a:←4; +; a:↑; a:←o:↑; a:←o:↑; a:←o:↑")
    # O: held 4, 3, then 7: popping it back gives 7, 3, 4
    assert run.s.stacks["A"] == [Scalar(7), Scalar(3), Scalar(4)]


def test_construct_memo_definition():
    o, z, x = Vector(1, 2, 3), Vector(1, 2, 8), Vector(4, 2, 5)
    T = construct(o, z, x)
    inv = T.inverse()
    assert np.allclose((inv * o).v, 0)
    zz = (inv * z).v
    assert abs(zz[0]) < 1e-12 and abs(zz[1]) < 1e-12 and zz[2] > 0
    xx = (inv * x).v
    assert abs(xx[1]) < 1e-12 and xx[0] > 0


def test_construct_errors(run):
    run("a:←v 0 0 0; a:←v 0 0 0; a:←v 1 0 0")
    assert "coincide" in run.fails("construct").message
    run("a:↑; a:↑; a:↑; a:←v 0 0 0; a:←v 0 0 1; a:←v 0 0 5")
    assert "collinear" in run.fails("construct").message
    assert len(run.s.stacks["A"]) == 3


def test_construct_from_stack(run):
    run("a:←v 20 40 0; a:←v 20 40 1; a:←v 21 40 0; construct")
    assert run.top() == Trans.from_angles(0, 0, 0, 20, 40, 0)


angles = st.floats(-180, 180, allow_nan=False)
coords = st.floats(-100, 100, allow_nan=False)
transes = st.builds(Trans.from_angles, angles, st.floats(0, 180), angles, coords, coords, coords)


def _drake(t):
    from pydrake.math import RigidTransform, RotationMatrix
    return RigidTransform(RotationMatrix(t.R), t.p)


@settings(max_examples=100, deadline=None)
@given(transes, transes, st.tuples(coords, coords, coords))
def test_trans_algebra_agrees_with_drake(a, b, v):
    ab = a * b
    assert np.allclose(ab.matrix(), (_drake(a) @ _drake(b)).GetAsMatrix4(), atol=1e-9)
    assert np.allclose(a.inverse().matrix(), _drake(a).inverse().GetAsMatrix4(), atol=1e-9)
    assert np.allclose((a * Vector(*v)).v, _drake(a).multiply(np.array(v)), atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(transes)
def test_typeout_reads_back(t):
    text = t.typeout()
    assert text.startswith("T ")
    w, th, ph, x, y, z = map(float, text.split()[1:])
    assert 0 <= th <= 180 and -180 < w <= 180 and -180 < ph <= 180
    if th in (0.0, 180.0):
        assert w == 0.0
    back = Trans.from_angles(w, th, ph, x, y, z)
    dp, da = distance(back, t)
    assert dp < 1e-9 and da < 1e-6


def test_set_speed_is_a_setting_and_rolls_back(run):
    assert run.s.speed == 0.1                      # slow by default
    run("set speed 0.5")
    assert run.s.speed == 0.5
    e = run.fails("set speed 1.5")
    assert "more than 0 and at most 1" in str(e) and run.s.speed == 0.5
    e = run.fails("set speed 0.2; set speed 0")   # one statement each: the first one stays
    assert run.s.speed == 0.2
    e = run.fails("macro sp = set speed 0.9; a:↑\nsp")
    assert run.s.speed == 0.2                     # the failed macro call changed nothing
