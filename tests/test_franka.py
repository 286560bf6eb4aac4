"""The live FR3 driver (runtime/arms/franka.py) against franky-sim, which speaks the libfranka
protocol, on a free loopback address (tests/frankysim.py).

Tracking, measured here: the simulated joints settle to about 1e-3 rad of a target about 0.5 s
after a motion, joint 7 about 1.7e-3 rad short; the wire carries float32 (about 1e-7 rad).
"""
from __future__ import annotations

import math
import re
import threading
import time

import numpy as np
import pytest

from pointing.runtime.arms.base import ArmError
from pointing.runtime.arms.franka import FrankaArm, is_loopback, parse_robot_spec

from pointing.runtime.arms.frankysim import START_Q, SimFR3

TRACK = 3e-3      # rad: how close franky-sim's joints come to a target
REACH = 2e-3      # m: what that allows at the flange, about 0.8 m out from the base
STILL = 2e-4      # rad: a robot that did not move (the idle hold sags under gravity by ~3e-5)
SETTLED = 3e-4    # rad: a robot read once it settled, read again (it may still creep ≤ 2e-4 rad/s)


@pytest.fixture(scope="module")
def model():
    """Our FR3 (runtime/models/fr3.urdf, ARM its flange link8) in the default workstation."""
    from pointing.runtime.arms.sim import SimulatedArm
    from pointing.runtime.arms.workcell import ArmSpec
    return SimulatedArm(arm=ArmSpec("fr3"))


@pytest.fixture(scope="module")
def sim():
    s = SimFR3()
    yield s
    s.close()


@pytest.fixture
def arm(sim, model):
    sim.person_moves_to(START_Q, settle=0.5)
    # the model is shared by the module's tests, and a session on a live robot sets its
    # obstacles to the taught shapes: each test starts from the workcell's own scene
    model.set_obstacles("scene", ())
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
    # the simulated arm's hold still sags (about 2e-5 rad/s under load): the joints read lie
    # between the simulator's own just before and just after, to the wire's float32
    before = sim.q
    q = arm.q
    after = sim.q
    assert np.all(q >= np.minimum(before, after) - 1e-6) and np.all(q <= np.maximum(before, after) + 1e-6)
    assert not arm.guiding and not arm.realtime     # loopback: a simulator
    # Reading the state again and again gives the same joints (its cost is a benchmark figure,
    # bench/franka_bench.py, not a timed test: a loaded machine stretches it without bound).
    for _ in range(20):
        assert np.max(np.abs(arm.q - sim.q)) < 1e-6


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
    assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < REACH
    assert np.max(np.abs(sim.q - q)) < SETTLED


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
        else:   # joint 2 forward far enough puts the wrist into the table
            q = np.array(START_Q)
            q[1] = 1.4
            arm.move_to_joints(q, confirm=lambda p: True)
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
    assert np.max(np.abs(q - sim.q)) < SETTLED          # ARM is where the robot is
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


# -- the session with a live FR3 ---------------------------------------------------------------
INCH = 0.0254


def _session(arm, *, confirm=None, person=None):
    from pointing.runtime.session import Session
    out: list[str] = []
    s = Session(arm=arm, out=out.append, note=out.append, warn=lambda e: out.append(e.render()))
    s.confirm = confirm
    if person is not None:
        s.jog_hook = lambda session, stmt: person()
    return s, out


def _run(s, text):
    errors = []
    s.run_text(text, "t.ptr", on_error=errors.append)
    return errors


def _frame(origin, yaw_deg):
    c, sn = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    F = np.eye(4)
    F[:3, :3] = [[c, -sn, 0], [sn, c, 0], [0, 0, 1]]
    F[:3, 3] = origin
    return F


def test_free_record_three_times_and_construct_give_the_true_frame(arm, sim, model):
    """The person touches three points of a frame with the pointer (the simulated joints are set
    to FR3 IK solutions that put the tip there); record ×3 and construct give that frame."""
    F = _frame(model.base_pose[:3, 3] + [0.45, -0.05, 0.10], 25.0)
    d = 4 * INCH
    points = [F[:3, 3], F[:3, 3] + d * F[:3, 2], F[:3, 3] + d * F[:3, 0]]
    touches = [model.touch_q(p) for p in points]      # as the simulated person would hold it
    todo = list(touches)
    s, out = _session(arm, person=lambda: sim.person_moves_to(todo.pop(0), settle=0.3))
    assert _run(s, "record; record; record; a:construct") == []
    got = s.stacks["A"][-1]
    assert np.linalg.norm(got.p * INCH - F[:3, 3]) < 0.3e-3                      # 0.3 mm
    angle = math.degrees(math.acos(min(1.0, (np.trace(got.R.T @ F[:3, :3]) - 1) / 2)))
    assert angle < 0.3
    # ARM is our FK of the joints the robot reports, never the controller's pose.
    assert np.max(np.abs(s.world.abs_loc(s.node_arm).matrix()[:3, 3] * INCH
                         - model.arm_pose(sim.q)[:3, 3])) < 1e-4


def test_amove_reaches_its_target_at_the_session_speed(arm, sim, model):
    asked = []
    s, out = _session(arm, confirm=lambda plan: asked.append(plan) or True)
    T = arm.arm_pose()
    goal = T.copy()
    goal[:3, 3] += [0.04, 0.03, -0.05]
    from pointing.lang.values import Trans
    t = Trans.from_matrix(goal)
    text = "t " + " ".join(repr(float(v)) for v in (*t.angles(), *(t.p / INCH)))
    assert _run(s, f"set speed 0.25; a:←{text}; amove") == []
    assert [round(p.speed, 6) for p in asked] == [0.25]
    reached = s.world.abs_loc(s.node_arm).matrix()
    assert np.linalg.norm(reached[:3, 3] * INCH - goal[:3, 3]) < REACH
    assert np.max(np.abs(sim.q - arm.q)) < SETTLED


def test_a_script_without_allow_motion_is_refused_and_says_how(arm, sim):
    s, out = _session(arm, confirm=None)
    before = sim.q
    errors = _run(s, "a:←v 0 0 -1; dmove")
    assert len(errors) == 1
    text = errors[0].render()
    assert "needs confirmation; nothing moved" in text and "--allow-motion" in text
    assert _still(sim, before)


def test_hand_actions_are_refused_on_a_live_robot(arm, sim):
    s, out = _session(arm)
    for stmt in ("hand touch fiducial", "hand joints 0 10 20 -90 0 90 45", "hand bend v 0 0 6"):
        errors = _run(s, stmt)
        assert errors and "live robot" in errors[0].message, stmt
    assert s.queue == []


def test_a_killed_server_leaves_the_session_consistent_and_the_journal_whole(model, tmp_path):
    from pointing.lang.parser import parse
    from pointing.runtime import journal as J
    from pointing.runtime.repl.core import ReplCore

    sim = SimFR3()
    try:
        arm = FrankaArm(sim.host, model)
        s, out = _session(arm, confirm=lambda p: True)
        core = ReplCore(s, journal=J.Journal.create(tmp_path / "j.ptr", J.Header()))
        statements = ["new part", "a:←v 0 0 -1", "dmove", "print 2", "|part←arm"]
        seen = s.world.abs_loc(s.node_arm).matrix()
        failed = []
        for text in statements:
            if text == "dmove":
                sim.kill()
            try:
                core.run_statement(parse(text).statements[0], text)
            except Exception as e:  # a PtrError: the statement changed nothing
                failed.append((text, str(e)))
        assert [t for t, _ in failed] == ["dmove"]
        assert "lost the connection" in failed[0][1] and "last seen" in failed[0][1]
        # ARM is where the robot was last seen (before the link went); the session carried on.
        last = model.arm_pose(arm.q)
        last[:3, 3] /= INCH
        assert not arm.connected
        assert np.max(np.abs(s.world.abs_loc(s.node_arm).matrix() - last)) < 1e-9
        assert np.max(np.abs(seen - last)) < 1e-3
        part = s.world.find(["PART"], s.world.root)
        assert np.max(np.abs(s.world.abs_loc(part).matrix() - last)) < 1e-9
        core.journal.close()
        journal = (tmp_path / "j.ptr").read_text()
        for text in ("new part", "a:←v 0 0 -1", "print 2", "|part←arm"):
            assert text in journal
    finally:
        sim.close()


# -- the interpreter's screen with a live FR3 ---------------------------------------------------
def test_the_screen_asks_enter_before_a_motion_and_free_is_hand_guiding(arm, sim, model, tmp_path):
    from pointing.runtime import journal as J
    from pointing.runtime.repl.core import ReplCore
    from pointing.runtime.session import Session
    from repl_support import drive

    core = ReplCore(Session(arm=arm), journal=J.Journal.create(tmp_path / "j.ptr", J.Header()))
    out = {}
    q_guided = np.array(START_Q) + [0.1, 0.05, 0.0, 0.05, 0.0, 0.0, 0.0]

    async def script(d):
        try:
            await steps(d)
        except BaseException as e:   # drive() leaves the screen whatever happens: keep it
            out["error"] = e

    async def steps(d):
        before = sim.q
        d.inp.send_text("a:←v 0 0 -1; dmove\r")            # 1 inch down
        await d.until(lambda: d.s.confirm == "motion", timeout=180)
        out["asked"] = "".join(t for _, t in d.s._confirm_fragments())
        out["rows"] = d.s._confirm_rows()
        d.inp.send_text("n")                                 # any key but Enter: no
        await d.until(d.s.idle, timeout=180)
        out["still"] = _still(sim, before)
        out["declined"] = d.s.log_text()
        d.inp.send_text("dmove\r")
        await d.until(lambda: d.s.confirm == "motion", timeout=180)
        d.inp.send_text("\r")                                # Enter: go
        await d.until(d.s.idle, timeout=180)
        out["moved"] = before - sim.q
        d.inp.send_text("free\r")                            # the person guides it …
        await d.until(lambda: d.s.jog is not None, timeout=180)
        d.inp.send_text("Z")                                 # … the jog keys do nothing
        await asyncio.sleep(0.2)
        out["jog message"] = d.s.jog.message
        out["panel"] = "".join(t for _, t in d.s._jog_fragments()).splitlines()
        sim.person_moves_to(q_guided, settle=0.3)
        d.inp.send_text("\r")                                # … and Enter: "stop arm"
        await d.until(d.s.idle, timeout=180)

    import asyncio
    drive(core, script, size=(24, 80))      # issue 25: a terminal of 80 columns
    if "error" in out:
        raise out["error"]
    asked = out["asked"]
    # the plan's own distance, from the joints read as it is made: the simulated hold has crept
    # since ARM was read (the target is 1 inch from there), so "1", "0.9999" or "1.0001"
    assert asked.startswith(" Enter confirms") and "10% speed" in asked
    assert re.search(r"\((1|0\.999\d|1\.000\d) inches, turning", asked), asked
    assert out["rows"] * 80 >= len(asked)          # shown whole, wrapped
    panel = out["panel"]                           # only the keys that work on a live robot
    assert all(len(line) <= 80 for line in panel) and "Enter: stop arm" in panel[1]
    assert "xX" not in "".join(panel)
    assert out["still"] and "declined: nothing moved" in "\n".join(out["declined"])
    assert np.max(np.abs(out["moved"])) > 0.01
    assert "live robot" in out["jog message"]
    assert np.max(np.abs(arm.q - q_guided)) < 1e-4
    # ARM is our FK of the joints the session last read (not of a later read: the simulated
    # hold still creeps, by more than 1e-6 m between the two under load)
    arm_xf = core.session.world.abs_loc(core.session.node_arm).matrix()
    synced = np.frombuffer(core.session._arm_synced[0][0])
    assert np.max(np.abs(synced - arm.q)) < SETTLED
    assert np.max(np.abs(arm_xf[:3, 3] * INCH - model.arm_pose(synced)[:3, 3])) < 1e-9
    core.journal.close()
    journal = (tmp_path / "j.ptr").read_text()
    assert "# the person guided the robot to joints" in journal and "\nfree" in journal
    assert "hand joints" not in journal


def test_the_stop_message_stays_in_view_at_80x24(arm, sim, tmp_path):
    """Ctrl-C stops a live robot's motion part-way; at 80×24 (a terminal region of a few lines)
    the message that says so is on the screen when the robot has stopped, not scrolled away by
    what follows it (issue 25)."""
    import asyncio

    from pointing.runtime.repl.core import ReplCore
    from pointing.runtime.session import Session
    from repl_support import drive

    core = ReplCore(Session(arm=arm))
    out = {}

    async def script(d):
        try:
            await d.lines([f"a:←{i}" for i in range(20)])          # a scrollback to push
            # 4 inches at 1% speed (several seconds), so that Ctrl-C comes part-way at any load
            d.inp.send_text("set speed 0.01; a:←v 0 0 -4; dmove\r")
            await d.until(lambda: d.s.confirm == "motion", timeout=180)
            before = sim.q
            d.inp.send_text("\r")                                   # Enter: go
            await d.until(lambda: np.max(np.abs(sim.q - before)) > 0.01, timeout=60)
            d.inp.send_text("\x03")                                 # Ctrl-C: stop
            await d.until(d.s.idle, timeout=180)
            d.s.app.invalidate()
            await asyncio.sleep(0.2)
            out["shown"] = d.s.log_shown()
            out["log"] = d.s.log_text()
            out["rows"] = len(out["shown"])
        except BaseException as e:       # drive() leaves the screen whatever happens: keep it
            out["error"] = e

    drive(core, script, size=(24, 80))
    if "error" in out:
        raise out["error"]
    log, shown = out["log"], out["shown"]
    stop = [line for line in log if "stopped part-way; ARM is where the robot stopped" in line]
    assert stop, "\n".join(log[-12:])
    assert stop[0] in shown, shown                  # the message itself, not only its caret
    assert out["rows"] < 16                         # the region is a few lines at 80×24
    assert _still(sim, sim.q)


# -- ptr run --robot ----------------------------------------------------------------------------
def _ptr(*args, stdin_text=None, timeout=240):
    import subprocess
    import sys
    code = ("import sys; from pointing.runtime.cli import main; sys.exit(main(sys.argv[1:]))")
    return subprocess.run([sys.executable, "-c", code, *args], input=stdin_text,
                          capture_output=True, text=True, timeout=timeout)


def test_ptr_run_refuses_motion_without_allow_motion_and_moves_with_it(sim, tmp_path):
    sim.person_moves_to(START_Q, settle=0.5)
    script = tmp_path / "down.ptr"
    script.write_text("set speed 0.3\na:←v 0 0 -1\ndmove\nprint 7\n", encoding="utf-8")
    before = sim.q
    r = _ptr("run", str(script), "--robot", f"franka:{sim.host}")
    assert r.returncode == 1, r.stderr
    assert "needs confirmation; nothing moved" in r.stderr and "--allow-motion" in r.stderr
    assert "7" not in r.stdout.split()
    assert _still(sim, before)
    r = _ptr("run", str(script), "--robot", f"franka:{sim.host}", "--allow-motion")
    assert r.returncode == 0, r.stderr
    assert "moving: the robot will move the FR3's flange" in r.stderr and "30% speed" in r.stderr
    assert r.stdout.split() == ["7"]
    assert np.max(np.abs(sim.q - before)) > 0.005


def test_ptr_robot_errors_are_clear(model):
    import socket
    for n in range(2, 255):
        host = f"127.0.2.{n}"
        with socket.socket() as s:
            if s.connect_ex((host, 1337)) != 0:
                break
    r = _ptr("run", "-", "--robot", f"franka:{host}", stdin_text="print 1\n")
    assert r.returncode == 2 and f"cannot connect to the FR3 at {host}" in r.stderr
    assert "Traceback" not in r.stderr
    r = _ptr("run", "-", "--robot", "kuka:1.2.3.4", stdin_text="print 1\n")
    assert r.returncode == 2 and "franka:ADDRESS" in r.stderr and "Traceback" not in r.stderr
    r = _ptr("run", "-", "--robot", "franka:1.2.3.4", "--no-arm", stdin_text="print 1\n")
    assert r.returncode == 2 and "contradict" in r.stderr


def test_without_franky_the_error_names_the_extra():
    import subprocess
    import sys
    code = ("import sys; sys.modules['franky'] = None\n"
            "from pointing.runtime.cli import main; sys.exit(main(sys.argv[1:]))")
    r = subprocess.run([sys.executable, "-c", code, "run", "-", "--robot", "franka:127.0.0.9"],
                       input="print 1\n", capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert "pip install 'pointing[franka]'" in r.stderr and "Traceback" not in r.stderr


class _Recording:
    """franky, with the joint motions the driver makes recorded (target, speed factor)."""

    def __init__(self, franky, seen):
        self._franky, self._seen = franky, seen

    def __getattr__(self, name):
        return getattr(self._franky, name)

    def JointMotion(self, state, relative_dynamics_factor):
        self._seen.append((np.array(state.position), relative_dynamics_factor))
        return self._franky.JointMotion(state, relative_dynamics_factor=relative_dynamics_factor)


def test_a_motion_from_a_touch_lifts_off_first_announced_and_slowly(arm, sim, model,
                                                                    monkeypatch):
    """The FR3's tip on the table in the bracket's bore; over the bracket from there the straight
    path collides: the plan lifts the tip an inch off the table first, says so in the motion
    that is confirmed (once), refuses without moving when declined, and makes the lift as its
    own joint motion at 10% speed at most, then the rest at `set speed`."""
    from pointing.runtime.kinematics import INCH
    q_touch = model.touch_q(model.frame_pose("bracket::bore")[:3, 3])
    sim.person_moves_to(q_touch, settle=0.5)
    assert [name for name, _ in model.touched(arm.q)] == ["table"]
    arm.set_speed(0.3)
    target = arm.arm_pose()
    target[:3, 3] += np.array([6.0, 0.0, 2.0]) * INCH
    with pytest.raises(ArmError, match="the path would collide"):
        arm.plan_to_pose(target)                     # as before: no lift unless asked for
    plan = arm.plan_to_pose(target, lift_off=True)
    assert plan.lift == pytest.approx(INCH) and len(plan.path) == 3
    assert plan.text.startswith("first lift the tip 0.0254 m off table (along its surface's "
                                "normal), straight, at 10% speed, about ")
    assert "; then move the FR3's flange from " in plan.text and "at 30% speed" in plan.text
    before = sim.q
    with pytest.raises(ArmError, match="declined; nothing moved"):
        arm.execute(plan, confirm=lambda p: False)
    assert _still(sim, before)
    seen, asked = [], []
    monkeypatch.setattr(arm, "_franky", _Recording(arm._franky, seen))
    q = arm.execute(plan, confirm=lambda p: asked.append(p) or True)
    assert asked == [plan]
    assert [(round(f.velocity, 9), round(f.acceleration, 9), round(f.jerk, 9))
            for _, f in seen] == [(0.1, 0.1, 0.1), (0.3, 0.3, 0.3)]
    assert np.allclose(seen[0][0], plan.path[1], atol=1e-6)
    assert np.allclose(seen[1][0], plan.q_to, atol=1e-6)
    assert np.max(np.abs(q - plan.q_to)) < TRACK
    assert np.linalg.norm(arm.arm_pose()[:3, 3] - target[:3, 3]) < REACH


def test_the_check_knows_a_live_robots_free_waits_for_the_person():
    """Issue 25: on a live robot (ptr run --robot) free needs nothing queued, hand is an error;
    for the simulated arm the hint names the FR3's seven joints too."""
    from pointing.lang.checker import check_program
    from pointing.lang.parser import parse
    program = parse("record; record; record; construct; print a:\n", "t.ptr")
    p = check_program(program)[0]
    assert "the operator has nothing to do" in p.message and "j1 … j7" in p.hint
    assert check_program(program, person=True) == []
    (p,) = check_program(parse("hand touch fiducial; record\n", "t.ptr"), person=True)
    assert p.pos.line == 1 and "live robot" in p.message and "each free waits" in p.hint


def test_ptr_run_on_a_live_robot_records_at_free_when_the_person_presses_enter(sim, model,
                                                                              tmp_path):
    """A script with record runs on the robot: the check lets it through, free waits on the
    terminal for Enter while the person guides the arm, and the tip is where they left it."""
    import os
    import subprocess
    import sys
    sim.person_moves_to(START_Q, settle=0.5)
    script = tmp_path / "teach.ptr"
    script.write_text("record\nprint a:\n", encoding="utf-8")
    master, slave = os.openpty()         # free reads Enter from a terminal
    code = "import sys; from pointing.runtime.cli import main; sys.exit(main(sys.argv[1:]))"
    p = subprocess.Popen([sys.executable, "-c", code, "run", str(script), "--robot",
                          f"franka:{sim.host}", "--allow-motion"], stdin=slave,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    os.close(slave)
    err = ""
    try:
        deadline = time.monotonic() + 200
        while "guide the arm by hand" not in err and time.monotonic() < deadline:
            line = p.stderr.readline()
            if not line:
                break
            err += line
        assert "guide the arm by hand" in err, err
        q = np.array(START_Q, dtype=float)
        q[0] += 0.1                          # the person swings the arm a little
        sim.person_moves_to(q, settle=0.5)
        os.write(master, b"\n")              # Enter: stop arm
        out, rest = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
        os.close(master)
    err += rest
    assert p.returncode == 0, err
    assert "nothing to do" not in err
    words = out.split()
    assert words[0] == "V", out
    tip = np.array([float(w) for w in words[1:4]]) * INCH
    want = model.arm_pose(sim.q)[:3, :3] @ model.tip_offset + model.arm_pose(sim.q)[:3, 3]
    assert np.linalg.norm(tip - want) < REACH


def _arm_and_a_target_3_cm_away(sim, model):
    arm = FrankaArm(sim.host, model)
    target = arm.arm_pose(arm.q)
    target[:3, 3] += [0.03, 0.0, 0.0]
    return arm, target


def test_a_frozen_robot_fails_the_statement_and_the_reconnect_within_bounds(model, monkeypatch):
    """franky-sim stopped (SIGSTOP) as the motion starts: its sockets stay open and nothing
    answers. The motion fails as a lost connection, the reconnect the next command tries gives
    up after CONNECT_WAIT (it waited for good before), and Ctrl-C ends that wait at once. Once
    the robot answers again the next command reconnects (unless franky keeps the connection of
    a motion the freeze caught under way): the connection the abandoned attempt made late is
    closed, not left holding the robot (one client at a time)."""
    import _thread

    from pointing.runtime.arms import franka
    monkeypatch.setattr(franka, "CONNECT_WAIT", 3.0)
    sim = SimFR3()
    safety = threading.Timer(0, lambda: None)
    try:
        arm, target = _arm_and_a_target_3_cm_away(sim, model)

        def freeze(plan) -> bool:
            sim.freeze()
            return True
        with pytest.raises(ArmError) as e:
            arm.move_to_pose(target, confirm=freeze)
        lost = str(e.value)
        assert e.value.kind == "connection" and "lost the connection" in lost
        # without a bound the waits below last for good: the robot answers again after 60 s
        safety = threading.Timer(60.0, sim.thaw)
        safety.start()
        t = time.monotonic()
        with pytest.raises(ArmError) as e:        # the next command tries to reconnect
            arm.hand_guide(lambda: None)
        waited = time.monotonic() - t
        assert e.value.kind == "connection" and "cannot be reached" in str(e.value)
        assert "did not answer within 3 s" in str(e.value) and 3.0 <= waited < 60
        timer = threading.Timer(0.5, _thread.interrupt_main)   # Ctrl-C while it waits
        timer.start()
        t = time.monotonic()
        try:
            with pytest.raises(ArmError) as e:
                arm.hand_guide(lambda: None)
        finally:
            timer.cancel()
        assert "Ctrl-C: stopped connecting" in str(e.value) and time.monotonic() - t < 2.5
        assert not arm.connected and safety.is_alive()
        safety.cancel()
        sim.thaw()
        # Once it answers again, the next command reconnects: it waits for the attempts given
        # up on and for the lost motion's connection to be let go (at most CONNECT_WAIT). When
        # the freeze caught the motion under way (it was then given up MOTION_MARGIN past its
        # plan), franky may never let go of that connection, as in the test below: the
        # command then fails as a lost connection, and only a new session reconnects.
        try:
            q = arm.hand_guide(lambda: None)
        except ArmError as e2:
            assert "the motion had not finished" in lost and e2.kind == "connection", str(e2)
        else:
            assert arm.connected and np.max(np.abs(q - sim.q)) < TRACK
    finally:
        safety.cancel()
        sim.thaw()
        sim.close()


class _FreezesOnMove:
    """A franky Robot whose server is frozen right after a motion is sent (mid-motion: the
    robot never answers the motion's start, which libfranka waits for without end)."""

    def __init__(self, robot, sim):
        self._robot, self._sim = robot, sim

    def __getattr__(self, name):
        return getattr(self._robot, name)

    def move(self, *args, **kw):
        self._robot.move(*args, **kw)
        self._sim.freeze()


def test_a_robot_frozen_mid_motion_fails_the_motion_and_the_reconnect_within_bounds(model,
                                                                                monkeypatch):
    """The motion sent, then franky-sim stopped: the motion is given up MOTION_MARGIN past its
    plan, the stop the robot never answers is not waited for (the session waited for good on
    libfranka's lock before), the link is let go, and the reconnect gives up after
    CONNECT_WAIT."""
    from pointing.runtime.arms import franka
    monkeypatch.setattr(franka, "CONNECT_WAIT", 3.0)
    monkeypatch.setattr(franka, "COMMAND_WAIT", 2.0)
    monkeypatch.setattr(franka, "MOTION_MARGIN", 2.0)
    sim = SimFR3()
    safety = threading.Timer(0, lambda: None)
    try:
        arm, target = _arm_and_a_target_3_cm_away(sim, model)
        plan = arm.plan_to_pose(target)
        # (set plainly: monkeypatch would keep the real Robot, and so its connection, alive)
        arm._robot = _FreezesOnMove(arm._robot, sim)
        safety = threading.Timer(90.0, sim.thaw)   # without the bounds this would last for good
        safety.start()
        t = time.monotonic()
        with pytest.raises(ArmError) as e:
            arm.execute(plan, confirm=lambda p: True)
        assert e.value.kind == "connection" and "lost the connection" in str(e.value)
        assert "the next command tries to reconnect" in str(e.value)
        assert time.monotonic() - t < plan.duration + 2.0 + 2.0 + 30 and safety.is_alive()
        assert not arm.connected
        with pytest.raises(ArmError) as e:
            arm.hand_guide(lambda: None)
        # (the wait is for the lost connection to be let go, or, when libfranka gave that up
        # at once, for the new one: either way within CONNECT_WAIT)
        assert "did not answer within 3 s" in str(e.value) and safety.is_alive()
        assert not arm.connected
        # Thawed: no new connection is tried while the lost one is held (the robot would not
        # answer it). franky lets go of it at once in most runs and the next command
        # reconnects; in some it never does (its Robot's destructor waits), which is said.
        safety.cancel()
        sim.thaw()
        try:
            q = arm.hand_guide(lambda: None)
        except ArmError as e2:
            assert "the connection lost in mid-motion is still held" in str(e2), str(e2)
        else:
            assert arm.connected and np.max(np.abs(q - sim.q)) < TRACK
    finally:
        safety.cancel()
        sim.thaw()
        sim.close()
