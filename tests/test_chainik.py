"""The arms' kinematics in C (runtime/arms/_chainik.c) against the numpy and pinocchio code it
stands for (runtime/arms/ik_fast.py, runtime/arms/fr3_ik.py): the same FK, the same iteration
to rounding, the same closed form; and the common case of a solve in one call, which leaves
every other kind of argument to the general path."""
import math

import numpy as np
import pytest

from pointing.runtime.arms import _chainik, fr3_ik
from pointing.runtime.arms.base import ArmError
from pointing.runtime.arms.ik_fast import FastIK
from pointing.runtime.arms.sim import SimulatedArm
from pointing.runtime.arms.workcell import ArmSpec


@pytest.fixture(scope="module")
def fr3():
    return SimulatedArm(arm=ArmSpec("fr3"))


def test_the_extension_is_built_and_used(fr3):
    # (pip install builds it; CI's machine has a compiler, so its absence is a failure)
    assert fr3._kin._c is not None
    assert fr3._kin._fr3_closed is not None           # the FR3's closed-form solve too


def test_fk_is_pinocchios(fr3):
    kin, out = fr3._kin, np.empty((4, 4))
    lo, hi = fr3.joint_limits
    rng = np.random.default_rng(11)
    for _ in range(50):
        q = rng.uniform(lo, hi)
        kin._c.fk(q, out)
        assert np.abs(out - kin.fk(q)).max() < 1e-14


def test_the_iteration_is_ik_fasts(fr3):
    """The compiled iteration and the numpy one take the same steps: the same answers to
    1e-11, converged or not the same."""
    kin = fr3._kin
    lo, hi = fr3.joint_limits
    rng = np.random.default_rng(12)
    c = kin._c
    try:
        for i in range(60):
            q = rng.uniform(lo, hi)
            T = np.ascontiguousarray(kin.fk(q))
            s = np.clip(q + rng.normal(0, math.radians(5 if i % 2 else 25), 7), lo, hi)
            for seed in (s, None):
                kin._c = c
                a, ea = kin._descend(T, s, seed, True, 10)
                kin._c = None
                b, eb = kin._descend(T, s, seed, True, 10)
                assert (ea < 1e-9) == (eb < 1e-9)
                if ea < 1e-9:
                    assert np.abs(a - b).max() < 1e-11
    finally:
        kin._c = c


def test_the_closed_form_is_fr3_iks(fr3):
    lo, hi = fr3.joint_limits
    L, H = lo.tolist(), hi.tolist()
    X_BW = np.linalg.inv(fr3._X_WB)
    rng = np.random.default_rng(13)
    w2 = [1.0] * 7
    for i in range(300):
        q = rng.uniform(lo, hi)
        TB = X_BW @ fr3.arm_pose(q)
        R, p = TB[:3, :3].tolist(), TB[:3, 3].tolist()
        q7 = float(q[6]) if i % 2 else float(rng.uniform(lo[6], hi[6]))
        a = fr3_ik.solutions(R, p, q7, L, H)
        b = _chainik.fr3_solutions(R, p, q7, L, H)
        assert len(a) == len(b)
        for x, y in zip(a, b):
            assert max(abs(u - v) for u, v in zip(x, y)) < 1e-12
        near = _chainik.fr3_nearest(R, p, q7, L, H, q.tolist(), w2)
        if a:
            best = min(a, key=lambda s: sum((u - v) ** 2 for u, v in zip(s, q)))
            assert max(abs(u - v) for u, v in zip(near, best)) < 1e-12
        else:
            assert near is None


def test_the_common_case_in_one_call_and_the_rest_the_general_way(fr3):
    kin = fr3._kin
    lo, hi = fr3.joint_limits
    q = (lo + hi) / 2 + 0.1
    T = fr3.arm_pose(q)                     # (Drake's: in Fortran order)
    seed = q + 0.05
    got = kin.quick(T, seed)
    assert got is not None and kin.verified(got, T)
    assert np.array_equal(fr3.solve_ik(T, seed), got)
    assert kin.quick(T.tolist(), seed) is None                 # another kind: not here
    assert kin.quick(T, seed[:6]) is None
    assert kin.quick(T.astype(np.float32), seed) is None
    bad = np.ascontiguousarray(T).copy()
    bad[0, 0] += 1e-9                                          # not rigid to 1e-12
    assert kin.quick(bad, seed) is None
    bad[0, 0] = math.nan
    assert kin.quick(bad, seed) is None
    with pytest.raises(ArmError, match="finite"):              # the general path says why
        fr3.solve_ik(bad, seed)
    far = np.eye(4)
    far[:3, 3] = [5.0, 5.0, 5.0]                               # out of reach
    with pytest.raises(ArmError, match="unreachable"):
        fr3.solve_ik(far, seed)


def test_a_generic_chain_solves_as_the_python_loop(fr3):
    """A 7-joint chain without the closed form (FastIK, any URDF arm): the compiled restarts
    give a verified answer, nearest the seed from where they started."""
    k0 = fr3._kin
    g = FastIK(k0.model, k0.frame, k0.lower, k0.upper, k0.weights)
    assert g._c is not None
    lo, hi = fr3.joint_limits
    rng = np.random.default_rng(14)
    solved = 0
    for _ in range(20):
        q = rng.uniform(lo, hi)
        T = np.ascontiguousarray(g.fk(q))
        got, best = g.solve(T, rng.uniform(lo, hi))
        if got is not None:
            solved += 1
            assert g.verified(got, T)
        else:
            assert best[0] > 0
    assert solved >= 17


def test_a_far_seed_restarts_from_the_stored_samples_nearest_the_target_and_the_seed(fr3):
    """Where the iteration from the seed fails, the compiled restarts (restarts_near) and the
    numpy ones try the same stored samples in the same order (the nearest the target pose and
    the seed first) and end at the same verified joints; the first attempt's answer, where it
    succeeds, is the iteration's from the seed, to the bit."""
    k0 = fr3._kin
    g = FastIK(k0.model, k0.frame, k0.lower, k0.upper, k0.weights)
    c = g._c
    lo, hi = fr3.joint_limits
    rng = np.random.default_rng(31)
    restarted = first = 0
    try:
        for _ in range(40):
            T = np.ascontiguousarray(g.fk(rng.uniform(lo, hi)))
            seed = rng.uniform(lo, hi)
            g._c = c
            q0 = np.empty(7)
            err = c.descend(T, seed, seed, 1, 60, q0)
            got = g.quick(T, seed)
            assert got is not None and g.verified(got, T)
            if err < 1e-9 and g.verified(q0, T):
                first += 1
                assert got.tobytes() == q0.tobytes()
                continue
            restarted += 1
            g._c = None
            q, best = g.solve(T, seed)
            assert q is not None and np.abs(q - got).max() < 1e-9
    finally:
        g._c = c
    assert restarted >= 10 and first >= 5


def test_the_restarts_samples_are_inside_the_limits_and_their_poses_the_chains(fr3):
    k0 = fr3._kin
    g = FastIK(k0.model, k0.frame, k0.lower, k0.upper, k0.weights)
    tq, tp = g._table()
    assert tq.shape == (1000, 7) and tp.shape == (1000, 12)
    assert np.all(tq >= g.lower) and np.all(tq <= g.upper)
    for i in (0, 517, 999):
        M = g.fk(tq[i])
        assert np.allclose(tp[i, :9], M[:3, :3].ravel(), atol=1e-15)
        assert np.allclose(tp[i, 9:], M[:3, 3], atol=1e-15)
    T = np.ascontiguousarray(g.fk(tq[517]))
    assert np.array_equal(g._nearest_rows(T, tq[517])[0], tq[517])   # itself the nearest


def _targets(fr3, seed: int, n: int):
    """``n`` far and ``n`` near (target, seed) pairs, the targets the plant's FK (Drake's
    poses: Fortran order), the far seeds anywhere inside the limits, the near ones within
    about 0.1 rad of the target's joints."""
    lo, hi = fr3.joint_limits
    rng = np.random.default_rng(seed)
    out = []
    for i in range(2 * n):
        q = rng.uniform(lo, hi)
        s = rng.uniform(lo, hi) if i % 2 else np.clip(q + rng.normal(0, 0.1, 7), lo, hi)
        out.append((fr3.arm_pose(q), s))
    return out


def test_the_compiled_closed_form_solve_gives_the_pythons_bits(fr3):
    """FrankaIK._closed in C (fr3_closed) and in Python (_closed_py, the reference): the very
    same joints (np.array_equal, not to rounding) for 2,000 far and 2,000 near seeds, and so
    the same answers of whole solves."""
    kin = fr3._kin
    cases = _targets(fr3, 30, 2000)
    found = 0
    for T, s in cases:
        a, b = kin._closed(T, s), kin._closed_py(T, s)
        assert (a is None) == (b is None)
        if a is not None:
            found += 1
            assert np.array_equal(a, b), (T.tolist(), s.tolist())
    assert found >= 0.99 * len(cases)
    got = [fr3.solve_ik(T, s) for T, s in cases]
    kin._closed = kin._closed_py          # the whole solve on the Python closed form
    try:
        for q, (T, s) in zip(got, cases):
            assert np.array_equal(q, fr3.solve_ik(T, s))
    finally:
        del kin._closed
    assert all(kin.verified(q, T) for q, (T, _) in zip(got, cases))


def test_without_the_extension_the_closed_form_is_the_python(fr3):
    """A build without the extension: _closed is _closed_py on numpy and pinocchio (its
    Jacobians, not the compiled ones), which answers far seeds inside the limits."""
    kin = fr3._kin
    c = kin._c
    try:
        kin._c = kin._fr3_closed = None
        for T, s in _targets(fr3, 31, 25):
            q = kin._closed(T, s)
            assert q is not None and kin.verified(q, T)
    finally:
        kin._c, kin._fr3_closed = c, c.fr3_closed
