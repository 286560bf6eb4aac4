"""The fast Stanford kinematics (runtime/kinematics.py, plain floats) against the reference.

``stanford_fk`` must be the DH table's frame 6 (``dh_transforms``), and that frame, placed at
the arm's base, the Drake plant's ARM: so verifying an IK answer with ``stanford_fk`` is
verifying it against the plant.  ``stanford_solutions`` must give the solutions that the
Newton-polished numpy closed form gives, nearest the seed first; ``solve_ik`` must return a
solution the plant verifies, the one nearest the seed."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pointing.runtime import kinematics as K


@pytest.fixture(scope="module")
def cell():
    from pointing.runtime.arms.sim import SimulatedArm
    return SimulatedArm()


def _rand(rng, lo, hi, n):
    return [rng.uniform(lo, hi) for _ in range(n)]


def test_fk_is_the_dh_table(cell):
    lo, hi = cell.joint_limits
    rng = np.random.default_rng(7)
    for q in _rand(rng, lo, hi, 500) + [np.zeros(6), np.array([0, 0, 0.5, 0, 0, 0])]:
        ref = K.dh_transforms(q)[6]
        assert np.abs(K.dh_forward(q) - ref).max() < 2e-15
        R, p = K.stanford_fk(q.tolist())
        assert np.abs(np.array(R).reshape(3, 3) - ref[:3, :3]).max() < 2e-15
        assert np.abs(np.array(p) - ref[:3, 3]).max() < 2e-15


def test_fk_at_the_base_is_the_plant(cell):
    lo, hi = cell.joint_limits
    rng = np.random.default_rng(8)
    X_WB = cell.base_pose
    for q in _rand(rng, lo, hi, 300):
        plant = cell.arm_pose(q)
        ours = X_WB @ K.dh_forward(q)
        assert np.abs(ours[:3, 3] - plant[:3, 3]).max() < 1e-12
        assert np.abs(ours[:3, :3] - plant[:3, :3]).max() < 1e-12


def test_fk_error_is_the_angle():
    rng = np.random.default_rng(9)
    for _ in range(200):
        q = rng.uniform(-3, 3, 6)
        q[2] = rng.uniform(0.3, 1.2)
        T = K.dh_forward(q)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        ang = 10 ** rng.uniform(-9, -1)
        Rt = K.rot_axis(axis, ang) @ T[:3, :3]
        ep, eo = K.stanford_fk_error(q.tolist(), Rt.ravel().tolist(), (T[:3, 3] + 1e-7).tolist())
        assert math.isclose(eo, ang, rel_tol=1e-6, abs_tol=1e-15)
        assert math.isclose(ep, math.sqrt(3) * 1e-7, rel_tol=1e-6)


def test_the_solutions_are_the_newton_polished_ones(cell):
    lo, hi = cell.joint_limits
    rng = np.random.default_rng(10)
    for _ in range(400):
        q = rng.uniform(lo, hi)
        T = K.dh_forward(q)
        seed = rng.uniform(lo, hi)
        for limits in (True, False):
            ref = K.stanford_ik(T, seed, lo, hi, with_limits=limits)
            new = K.stanford_solutions(T[:3, :3].ravel().tolist(), T[:3, 3].tolist(),
                                       seed.tolist(), lo.tolist(), hi.tolist(), limits)
            assert len(new) == len(ref)
            for a, b in zip(new, ref):
                assert np.abs(np.array(a) - b).max() < 1e-9


def test_a_wrist_singular_target(cell):
    lo, hi = cell.joint_limits
    q = np.array([0.3, -0.8, 0.7, 0.4, 0.0, -0.2])
    T = cell.arm_pose(q)
    sol = cell.solve_ik(T, seed=q)
    A = cell.arm_pose(sol)
    assert np.abs(A[:3, 3] - T[:3, 3]).max() < K.IK_POS_TOL
    assert np.abs(sol[4]) < 1e-6 and abs(sol[3] + sol[5] - 0.2) < 1e-6


def test_solve_ik_is_verified_by_the_plant_and_nearest_the_seed(cell):
    lo, hi = cell.joint_limits
    rng = np.random.default_rng(11)
    X_BW = np.linalg.inv(cell.base_pose)
    for i in range(300):
        q = rng.uniform(lo, hi)
        T = cell.arm_pose(q)
        seed = rng.uniform(lo, hi) if i % 2 else np.clip(q + rng.normal(0, 0.1, 6), lo, hi)
        sol = cell.solve_ik(T, seed=seed)
        A = cell.arm_pose(sol)
        eo, ep = K.pose_error(A, T)
        assert np.linalg.norm(ep) <= K.IK_POS_TOL and np.linalg.norm(eo) <= K.IK_ROT_TOL
        assert np.all(sol >= lo) and np.all(sol <= hi)
        every = K.stanford_ik(X_BW @ T, seed, lo, hi)
        assert every and np.abs(sol - every[0]).max() < 1e-9    # the seed's nearest first
