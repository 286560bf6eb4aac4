"""The live FR3 driver (runtime/arms/franka.py) against franky-sim, which speaks the libfranka
protocol, on a free loopback address (tests/frankysim.py).

Tracking, measured here: the simulated joints settle to about 1e-3 rad of a target about 0.5 s
after a motion, joint 7 about 1.7e-3 rad short; the wire carries float32 (about 1e-7 rad).
"""
from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

from pointing.runtime.arms.base import ArmError
from pointing.runtime.arms.franka import FrankaArm, is_loopback, parse_robot_spec

from frankysim import START_Q, SimFR3
from fr3_standin import FR3StandIn

TRACK = 3e-3      # rad: how close franky-sim's joints come to a target
STILL = 2e-4      # rad: a robot that did not move (the idle hold sags under gravity by ~3e-5)


@pytest.fixture(scope="module")
def model():
    return FR3StandIn()


@pytest.fixture(scope="module")
def sim():
    s = SimFR3()
    yield s
    s.close()


@pytest.fixture
def arm(sim, model):
    sim.person_moves_to(START_Q, settle=0.5)
    model.blocked = None
    a = FrankaArm(sim.host, model)
    yield a
    a.close()


def _still(sim, q_before):
    time.sleep(0.3)
    return float(np.max(np.abs(sim.q - q_before))) < STILL


def test_spec_and_loopback():
    assert parse_robot_spec("franka:172.16.0.2") == {"address": "172.16.0.2"}
    assert parse_robot_spec("FRANKA:10.0.0.5,guiding=off,realtime=ignore") == {
        "address": "10.0.0.5", "guiding": False, "realtime": False}
    for bad, words in (("ur:1.2.3.4", "franka:ADDRESS"), ("franka:", "missing"),
                       ("franka:1.2.3.4,speed=1", "unknown option"),
                       ("franka:1.2.3.4,guiding=maybe", "guiding is on or off")):
        with pytest.raises(ArmError) as e:
            parse_robot_spec(bad)
        assert words in str(e.value) and e.value.kind == "input"
    assert is_loopback("127.0.0.9") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("172.16.0.2") and not is_loopback("fr3.lab")


def test_connect_reads_the_joints(arm, sim):
    assert arm.live and not arm.simulated_operator and arm.dof == 7
    assert np.max(np.abs(arm.q - sim.q)) < 1e-6
    assert not arm.guiding and not arm.realtime     # loopback: a simulator
    t = time.perf_counter()
    for _ in range(20):
        arm.q
    assert (time.perf_counter() - t) / 20 < 0.05    # a state read is about 1 ms here


def test_no_robot_there_is_a_connection_error(model, sim):
    # A loopback address with nothing listening (the sim's own port plus one octet is free
    # only by chance, so take one whose port 1337 refuses).
    import socket
    for n in range(2, 255):
        host = f"127.0.1.{n}"
        with socket.socket() as s:
            if s.connect_ex((host, 1337)) != 0:
                break
    with pytest.raises(ArmError) as e:
        FrankaArm(host, model)
    assert e.value.kind == "connection" and host in str(e.value) and "FCI" in str(e.value)


def test_fk_is_our_model_and_matches_libfranka(arm, model):
    """ARM is our FK; libfranka's own model of the FR3 (robot.model.pose, through franky) agrees
    at several joint vectors."""
    import franky
    rng = np.random.default_rng(11)
    lo, hi = model.joint_limits
    robot = arm._robot
    st = robot.state
    for q in [np.array(START_Q)] + [rng.uniform(lo, hi) for _ in range(5)]:
        ours = arm.arm_pose(q)
        theirs = model.base_pose @ robot.model.pose(
            franky.Frame.Flange, q, franky.Affine(np.eye(4)), franky.Affine(np.eye(4))).matrix
        assert np.max(np.abs(ours - theirs)) < 1e-9
    assert st is not None


def test_free_reads_the_joints_the_person_left(arm, sim, model):
    q1 = np.array([0.4, -0.3, 0.2, -2.0, 0.1, 1.9, 0.3])
    q = arm.hand_guide(lambda: sim.person_moves_to(q1, settle=0.2))
    assert np.max(np.abs(q - q1)) < 1e-4
    assert np.max(np.abs(arm.arm_pose() - model.arm_pose(q))) < 1e-4
    assert np.max(np.abs(model.q - q)) < 1e-12          # the model follows the robot


def test_a_motion_reaches_its_target(arm, sim, model):
    arm.set_speed(0.3)
    start = arm.arm_pose()
    target = start.copy()
    target[:3, 3] += [0.05, -0.04, 0.03]
    plan = arm.plan_to_pose(target)
    asked = []
    assert "flange" in plan.text and "30% speed" in plan.text and plan.duration > 0
    q = arm.execute(plan, confirm=lambda p: asked.append(p) or True)
    assert asked == [plan]
    assert np.max(np.abs(q - plan.q_to)) < TRACK
    reached = arm.arm_pose()
    assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 1e-3
    assert np.max(np.abs(sim.q - q)) < 1e-4


@pytest.mark.parametrize("how", ["no confirmation", "declined", "unreachable", "collision"])
def test_a_refused_motion_never_moves_the_robot(arm, sim, model, how):
    before = sim.q
    target = arm.arm_pose()
    target[:3, 3] += [0.0, 0.0, -0.08]
    with pytest.raises(ArmError) as e:
        if how == "no confirmation":
            arm.execute(arm.plan_to_pose(target), confirm=None)
        elif how == "declined":
            arm.execute(arm.plan_to_pose(target), confirm=lambda p: False)
        elif how == "unreachable":
            target[:3, 3] += [3.0, 0.0, 0.0]
            arm.move_to_pose(target, confirm=lambda p: True)
        else:
            model.blocked = lambda q: q[1] > before[1] + 0.01 or q[1] < before[1] - 0.01
            arm.move_to_pose(target, confirm=lambda p: True)
    assert e.value.kind == {"no confirmation": "refused", "declined": "refused",
                            "unreachable": "unreachable", "collision": "collision"}[how]
    assert _still(sim, before)


def test_a_plan_from_elsewhere_is_refused(arm, sim):
    target = arm.arm_pose()
    target[:3, 3] += [0.03, 0.0, 0.0]
    plan = arm.plan_to_pose(target)
    moved = np.array(START_Q) + [0.05, 0, 0, 0, 0, 0, 0]
    sim.person_moves_to(moved, settle=0.2)
    with pytest.raises(ArmError) as e:
        arm.execute(plan, confirm=lambda p: True)
    assert e.value.kind == "refused" and "not where the motion was planned" in str(e.value)
    assert _still(sim, moved) or np.max(np.abs(sim.q - moved)) < 1e-4


def test_stop_from_another_thread(arm, sim):
    arm.set_speed(0.1)
    q_to = np.array(START_Q) + [0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    plan = arm.plan_to_joints(q_to)
    assert plan.duration > 2.0

    def press_stop():       # once the robot is on its way (the sim's pace varies with load)
        t_end = time.monotonic() + 30
        while sim.q[0] - START_Q[0] < 0.05 and time.monotonic() < t_end:
            time.sleep(0.005)
        arm.stop()

    presser = threading.Thread(target=press_stop)
    presser.start()
    with pytest.raises(ArmError) as e:
        arm.execute(plan, confirm=lambda p: True)
    presser.join()
    assert e.value.kind == "stopped"
    q = arm.q
    assert 0.05 < q[0] - START_Q[0] < 0.5                # part of the way
    assert np.max(np.abs(q - sim.q)) < 1e-4             # ARM is where the robot is
    assert _still(sim, sim.q)


def test_speed_is_a_fraction(arm):
    for bad in (0, -0.1, 1.5, float("nan")):
        with pytest.raises(ArmError):
            arm.set_speed(bad)
    arm.set_speed(1)
    fast = arm.plan_to_joints(np.array(START_Q) + 0.3).duration
    arm.set_speed(0.1)
    slow = arm.plan_to_joints(np.array(START_Q) + 0.3).duration
    assert slow > 3 * fast     # acceleration-bound: the time goes as 1/sqrt(speed)


def test_a_killed_server_is_a_connection_error(model):
    sim = SimFR3()
    try:
        arm = FrankaArm(sim.host, model)
        seen = arm.q
        sim.kill()
        target = arm.arm_pose(seen)
        target[:3, 3] += [0.02, 0.0, 0.0]
        with pytest.raises(ArmError) as e:
            arm.move_to_pose(target, confirm=lambda p: True)
        assert e.value.kind == "connection" and "lost the connection" in str(e.value)
        assert not arm.connected
        assert np.max(np.abs(arm.q - seen)) < 1e-6     # the last joints it was seen at
        with pytest.raises(ArmError) as e:              # the next command tries to reconnect
            arm.hand_guide(lambda: None)
        assert e.value.kind == "connection" and "cannot be reached" in str(e.value)
    finally:
        sim.close()
