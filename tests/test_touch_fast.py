"""The Stanford arm's touches (runtime/arms/touch.py) are the former loop's, joint for joint to
the last bit: the former loop is kept here as the reference, and both are run on points about
the scene's parts, from several current joints and every direction the simulated person tries."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pointing.runtime import kinematics as K
from pointing.runtime.arms.sim import SimulatedArm
from pointing.runtime.arms.touch import stanford_touch


def former(arm, point, d, u, offset):
    """touch_q's loop for one direction before runtime/arms/touch.py: (joints or None,
    whether any solution inside the limits was seen, the first collision's pairs or [])."""
    R0 = K.rot_between(u, d)
    best, best_cost, seen, blocked = None, math.inf, False, []
    for k in range(24):
        R6 = K.rot_axis(d, k * math.pi / 12) @ R0
        pose = np.eye(4)
        pose[:3, :3] = R6
        pose[:3, 3] = point - R6 @ offset
        for q in arm._analytic(pose, arm._q):
            seen = True
            cost = float(np.sum((K.STANFORD_WEIGHT * (q - arm._q)) ** 2))
            if cost >= best_cost:
                continue
            pairs = arm.collision_pairs(q)
            if pairs:
                if not blocked:
                    blocked = pairs
                continue
            best, best_cost = q, cost
    return best, seen, blocked


@pytest.fixture(scope="module")
def arm():
    return SimulatedArm()


@pytest.mark.parametrize("bend", [None, (0.3, 0.2, 5.8)])
def test_the_same_touches_as_the_former_loop(arm, bend, monkeypatch):
    """With the pointer as built (its shaft on the line to the tip) and bent; as built, some
    directions are ruled out by their blocked shaft without their turns enumerated."""
    from pointing.runtime.arms import touch

    checked = []
    blocked_along = touch._shaft_blocked_along

    def counted(*args):
        checked.append(blocked_along(*args))
        return checked[-1]
    monkeypatch.setattr(touch, "_shaft_blocked_along", counted)
    rng = np.random.default_rng(30)
    frames = arm.scene_frames()
    nominal = arm.tip_offset
    if bend is not None:
        arm.bend(np.array(bend) * 0.0254)
    offset = arm.tip_offset
    u = offset / np.linalg.norm(offset)
    home = arm.home_q
    found = clear_none = 0
    for name in sorted(frames):
        for _ in range(3):
            point = frames[name][:3, 3] + rng.normal(0.0, 0.03, 3)
            start = np.clip(home + rng.normal(0.0, 0.3, 6), *arm.joint_limits)
            if arm.in_collision(start):
                start = home
            arm.set_q(start)
            for d in list(arm._touch_directions())[:9]:
                old, seen_old, blocked_old = former(arm, point, d, u, offset)
                new, seen_new, first = stanford_touch(arm, point, d, u, offset)
                assert seen_new == seen_old
                if old is None:
                    assert new is None
                    clear_none += 1
                    if seen_old:
                        assert arm.collision_pairs(first) == blocked_old
                else:
                    found += 1
                    assert new is not None and new.tobytes() == old.tobytes(), (name, d)
    arm.set_q(home)
    arm.bend(nominal)
    assert found > 20 and clear_none > 5     # both kinds of outcome were compared
    if bend is None:
        assert sum(checked) > 5 and not all(checked)   # ruled out early, and not
    else:
        assert not checked                               # (a bent shaft: turn by turn)



def test_a_touch_that_every_direction_blocks_says_what_the_former_loop_said(arm):
    """Where no direction is clear, touch_q names the collision of the first direction's
    first solution, as the former loop over the directions did (it computed that solution for
    every direction; now only once all have failed)."""
    from pointing.runtime.arms.base import ArmError

    point = arm.scene_frames()["fiducial"][:3, 3] - np.array([0.0, 0.0, 0.02])  # in the table
    offset = arm.tip_offset
    u = offset / np.linalg.norm(offset)
    arm.set_q(arm.home_q)
    seen, blocked = False, []
    for d in arm._touch_directions():
        best, reach, first = stanford_touch(arm, point, d, u, offset)
        assert best is None
        seen = seen or reach
        if first is not None and not blocked:
            blocked = arm.collision_pairs(first)
    assert seen and blocked
    with pytest.raises(ArmError) as e:
        arm.touch_q(point)
    assert str(e.value).endswith(f"every way of reaching it collides ({arm._pair_text(blocked)})")
