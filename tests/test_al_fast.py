"""The AL backend's column-at-a-time numbers (lang/al_fast.py) write exactly what the
one-at-a-time functions write, and compile_al's output is the reference's, byte for byte."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pointing.lang import al_fast
from pointing.lang.al import compile_al, number_text, rot_text, vector_text
from pointing.lang.tree import INDEPENDENT, NONRIGID, RIGID, initial_world
from pointing.lang.values import Trans

EDGES = [0.0, -0.0, -1e-9, 1e-9, 5e-7, -5e-7, 4.9999999e-7, 5e-5, 1.5e-6, 2.5e-6, 0.0000005,
         -3.0, 10.0, 100.0, 1e8, 123456789.123456, -999999.9999995, 0.1, 0.25, 1 / 3, 2 / 3,
         179.9999995, -179.9999995, 12.3456785, 1e-4, 9.99999e-5]


def random_rotations(n: int, seed: int) -> np.ndarray:
    g = np.random.default_rng(seed)
    q = g.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    w, x, y, z = q.T
    return np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                     2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                     2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
                    axis=1).reshape(n, 3, 3)


@pytest.mark.parametrize("digits", [1, 2, 3, 4, 5, 6])
def test_number_texts_are_number_text(digits):
    g = np.random.default_rng(digits)
    vals = [float(v) for v in g.uniform(-1000, 1000, 3000)]
    vals += [round(float(v), int(k)) for v, k in zip(g.uniform(-100, 100, 3000),
                                                     g.integers(0, 8, 3000))]
    vals += EDGES + [-v for v in EDGES]
    assert al_fast.number_texts(vals, digits) == [number_text(v, digits) for v in vals]


@pytest.mark.parametrize("digits", [1, 3, 6])
def test_vector_texts_are_vector_text(digits):
    g = np.random.default_rng(10 + digits)
    P = np.concatenate([g.uniform(-100, 100, (2000, 3)),
                        np.round(g.uniform(-10, 10, (2000, 3)), 1),
                        g.choice(EDGES + [-v for v in EDGES], (3000, 3))])
    assert al_fast.vector_texts(P, "MM", digits) == [vector_text(v, "MM", digits) for v in P]


def test_beyond_the_fast_path_is_left_to_the_scalar_code():
    assert al_fast.number_texts([1.0, 1e16], 6) is None
    assert al_fast.number_texts([1.0, float("nan")], 6) is None
    assert al_fast.number_texts([1.0], 7) is None and al_fast.number_texts([1.0], 0) is None
    assert al_fast.vector_texts(np.array([[1.0, 2.0, np.inf]]), "M", 6) is None
    assert al_fast.general_rot_texts(random_rotations(5, 1), 7) == [None] * 5


@pytest.mark.parametrize("digits", [3, 6])
def test_general_rotations_are_rot_text(digits):
    R = random_rotations(20_000, digits)
    got = al_fast.general_rot_texts(R, digits)
    decided = [i for i, t in enumerate(got) if t is not None]
    assert len(decided) > 0.99 * len(R)    # only the rare near-ties are left over
    for i in decided:
        assert got[i] == rot_text(R[i], digits), i


def test_simple_and_special_rotations_are_left_or_right():
    angles = (0, 10, 90, -90, 180, 45, -179.9999996, 179.9999996, 0.0000004, 12.3456785)
    R = np.array([Trans.from_angles(a, b, c).R for a in angles
                  for b in (0, 5, 90, 180, 45, 0.0000006) for c in (0, 30, -90, 180, 7.25)])
    noisy = R + 1e-10 * np.array([[1, -1, 1], [1, 1, -1], [-1, 1, 1]])
    for M in (R, noisy):
        for i, t in enumerate(al_fast.general_rot_texts(M, 6)):
            assert t is None or t == rot_text(M[i]), (i, t, rot_text(M[i]))
    # an exact axis-angle form and a principal rotation are never decided here
    u = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    A = np.eye(3) + np.sin(np.radians(45)) * K + (1 - np.cos(np.radians(45))) * K @ K
    assert al_fast.general_rot_texts(np.array([A, Trans.from_angles(0, 30, 0).R]), 6) == [None] * 2


def big_world(n: int, seed: int = 1):
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).parent.parent))
    from bench.trees import build
    w = initial_world()
    build(w, n, seed)
    return w


@pytest.mark.parametrize("kw", [{}, {"units": "mm", "ascii": True}, {"digits": 3},
                                {"include_system": True}])
def test_compile_is_the_reference(kw):
    w = big_world(3000)
    # simple rotations, an independent subpart, a subpart written at its absolute place
    part = w.find(["PART3"], w.root)
    w.add("FLAT", part, RIGID, Trans.from_angles(0, 90, 0, 1, 0, 0))
    w.add("FREE", part, INDEPENDENT, Trans.from_angles(30, 40, 50, -0.0000001, 2, 1e-12))
    w.add("SAME", w.find(["ASM0"], w.root), NONRIGID, Trans(None, (0, 0, 0)))
    assert compile_al(w, w.root, **kw) == compile_al(w, w.root, _batch=False, **kw)
    assert compile_al(w, part, **kw) == compile_al(w, part, _batch=False, **kw)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-180, 180), st.floats(0, 180), st.floats(-180, 180),
                          st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
                min_size=1, max_size=30))
def test_compile_is_the_reference_for_any_locations(locs):
    w = initial_world()
    dad = w.root
    for k, a in enumerate(locs):
        dad = w.add(f"N{k}", dad if k % 3 else w.root, (RIGID, NONRIGID, INDEPENDENT)[k % 3],
                    Trans.from_angles(*a))
    assert compile_al(w, w.root) == compile_al(w, w.root, _batch=False)
