"""Any arm's touches (the FR3's): runtime/arms/touch_any.py passes over a direction whose
straight shaft goes into a part before Drake's optimiser, ``DrakeIK.solve_touch`` keeps one
program per direction and polishes on the compiled chain; the touches are the former ones.

The former loop (``touch_q`` and ``solve_touch`` before, a new program for each optimisation,
the polish in numpy on the plant) is kept in bench/touch_bench.py as the reference.  The only difference allowed
is the compiled polish's rounding (the chain's FK is the plant's to about 1e-15): a bound of
1e-9 rad, far below how far SNOPT's own answer moves when its start moves by 1e-9 (about 6e-7
rad, measured: docs/benchmarks.md)."""
from __future__ import annotations

import numpy as np
import pytest

from bench.touch_bench import former_solve_touch, former_touch, same_touches, touch_points
from pointing.runtime.arms.base import ArmError
from pointing.runtime.arms.ik import SEED_WEIGHT
from pointing.runtime.arms.sim import SimulatedArm
from pointing.runtime.arms.touch_any import shaft_blocked
from pointing.runtime.arms.workcell import ArmSpec

BOUND = 1e-9


@pytest.fixture(scope="module")
def fr3():
    return SimulatedArm(arm=ArmSpec("fr3"))


def test_the_same_touches_as_the_former_loop(fr3):
    arm = fr3
    rng = np.random.default_rng(30)
    home = arm.home_q
    lo, hi = arm.joint_limits
    dirs = list(arm._touch_directions())
    made = failed = passed_over = 0
    worst = 0.0
    for point in touch_points(arm, rng, 12):
        start = np.clip(home + rng.normal(0.0, 0.2, len(home)), lo, hi)
        if arm.in_collision(start):
            start = home
        arm.set_q(start)
        passed_over += sum(shaft_blocked(arm, point, d, arm._tip_offset) for d in dirs[:9])
        old = former_touch(arm, point, dirs)
        try:
            new = arm.touch_q(point)
        except ArmError as exc:
            assert isinstance(old, str), (point, str(exc))
            assert str(exc) == old
            failed += 1
            continue
        assert not isinstance(old, str), (point, old)
        worst = max(worst, float(np.abs(new - old[0]).max()))
        made += 1
    arm.set_q(home)
    assert worst <= BOUND
    assert made >= 10 and failed >= 1 and passed_over >= 5   # every kind of outcome was seen


def test_the_benchmarks_measure_of_the_same_touch(fr3):
    """bench's measure (a few random touches): touch_q within BOUND of the former loop, which
    is far inside how far SNOPT's own answer moves."""
    r = same_touches(fr3, 4, lambda text: None)
    assert r["made"] >= 8 and r["own_n"] >= 8
    assert r["new_joints"] <= BOUND and r["new_turn"] <= BOUND
    assert r["new_joints"] < r["own_joints"]


def test_a_direction_passed_over_collides_at_the_optimisers_answer(fr3):
    """Where touch_any says the shaft goes into a part, the optimiser's joints collide, the
    shaft with that part."""
    arm = fr3
    arm.set_q(arm.home_q)
    frames = arm.scene_frames()
    seen = 0
    for name in sorted(frames):
        point = frames[name][:3, 3]
        for d in list(arm._touch_directions())[:9]:
            if not shaft_blocked(arm, point, d, arm._tip_offset):
                continue
            q = former_solve_touch(arm._ik, point, d, arm._tip_offset, arm._q)
            if q is None:
                continue
            pairs = arm.collision_pairs(q)
            assert any("the pointer's shaft" in p for p in pairs), (name, d, pairs)
            seen += 1
    assert seen >= 3


def test_touch_min_is_the_first_programs_minimum(fr3):
    """The compiled cost is Drake's (PositionCost, AngleBetweenVectorsCost, the pull): from
    SNOPT's optimum of the first program, its Newton steps stay within SNOPT's tolerance of it
    and end where the gradient is zero to rounding."""
    arm, ik = fr3, fr3._ik
    c = ik.chain
    rng = np.random.default_rng(7)
    lo, hi = arm.joint_limits
    tip = arm._tip_offset
    u = tip / np.linalg.norm(tip)
    pull = 2.0 * SEED_WEIGHT * ik.weights ** 2
    checked = 0
    for _ in range(8):
        T = arm.arm_pose(rng.uniform(lo, hi))
        point, d = T[:3, 3] + T[:3, :3] @ tip, T[:3, :3] @ u
        seed = np.clip(arm.home_q + rng.normal(0, 0.3, 7), lo, hi)

        def task(k):
            k.AddPositionCost(ik.world, point, ik.frame, tip, np.eye(3))
            k.AddAngleBetweenVectorsCost(ik.world, d, ik.frame, u, 1.0)

        q_snopt = ik._optimise(task, seed, seed, True)
        q = np.empty(7)
        steps, cost = c.touch_min(point, d, tip, pull, seed, q_snopt, q)
        assert steps >= 0 and cost >= 0.0
        assert np.abs(q - q_snopt).max() < 1e-5
        checked += 1
        # and it holds the tip there: touch_near from it is an exact touch
        q2 = np.empty(7)
        assert c.touch_near(point, d, tip, q, q2) < 1e-10
        T2 = arm.arm_pose(q2)
        assert np.linalg.norm(T2[:3, 3] + T2[:3, :3] @ tip - point) < 1e-9
        assert abs(float((T2[:3, :3] @ u) @ d) - 1.0) < 1e-12
    assert checked == 8


def test_touch_mins_steps_in_two_goes_are_its_steps_in_one(fr3):
    """shaft_blocked looks at the shaft after FIRST of touch_min's STEPS steps, then takes the
    rest from there: the Newton steps depend on the joints alone, so the two goes end where the
    STEPS steps in one go end, to the bit, unsettled or settled, and the verdicts are the
    one-go verdicts."""
    import pointing.runtime.arms.touch_any as ta

    arm, c = fr3, fr3._ik.chain
    rng = np.random.default_rng(11)
    pull = 2.0 * SEED_WEIGHT * arm._ik.weights ** 2
    dirs = list(arm._touch_directions())[:9]
    points = touch_points(arm, rng, 6)
    unsettled = 0
    for point in points:
        seed = arm.home_q + rng.normal(0.0, 0.2, 7)
        for d in dirs:
            one, first, rest = np.empty(7), np.empty(7), np.empty(7)
            steps, _ = c.touch_min(point, d, arm._tip_offset, pull, seed, seed, one, ta.STEPS)
            unsettled += steps < 0
            c.touch_min(point, d, arm._tip_offset, pull, seed, seed, first, ta.FIRST)
            c.touch_min(point, d, arm._tip_offset, pull, seed, first, rest, ta.STEPS - ta.FIRST)
            assert one.tobytes() == rest.tobytes(), (point, d)
    assert unsettled >= 1          # (some go all the way: the second go is not empty)
    arm.set_q(arm.home_q)
    saved = ta.FIRST
    try:
        verdicts = []
        for first in (saved, ta.STEPS):      # STEPS: the shaft looked at after all of them
            ta.FIRST = first
            verdicts.append([shaft_blocked(arm, p, d, arm._tip_offset)
                             for p in points[:12] for d in dirs])
    finally:
        ta.FIRST = saved
    assert verdicts[0] == verdicts[1] and sum(verdicts[0]) >= 3
