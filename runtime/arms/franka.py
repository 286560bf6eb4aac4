"""A live Franka FR3, driven through franky (``--robot franka:ADDRESS``).

The robot gives us only its joints.  Everything else comes from *our* model of the FR3 in the
workcell (``model``, a simulated arm built with the FR3 and the scene): forward kinematics (ARM
is our FK of the measured joints, never the controller's ``O_T_EE``), inverse kinematics, the
joint limits, the scene frames, the collision checks and the 3-D view.  The model is kept at the
robot's measured joints.

Safety, as the project's rules say:

* every computer-made motion is planned on the model first (IK, a collision-checked joint-space
  path), then announced through the ``confirm`` callback and started only if that returns True;
  a missing or declined confirmation, an unreachable target or a collision never moves the robot;
* motions are slow by default: ``set speed`` (default 0.1) is franky's relative dynamics factor,
  the fraction of the FR3's maximum joint velocity, acceleration and jerk;
* :meth:`FrankaArm.stop` (Ctrl-C) stops a motion in progress and is safe from any thread;
* every wait on the robot is bounded (CONNECT_WAIT, COMMAND_WAIT, MOTION_MARGIN; libfranka's own
  1 s for a state) and looks for Ctrl-C every POLL s: a robot that stops answering is an error,
  never a hang;
* a lost connection, a controller error or a reflex is an :class:`ArmError` (kind
  ``"connection"`` or ``"robot"``); afterwards :attr:`FrankaArm.q` is where the robot really is
  (re-read), or, if it cannot be reached, the last joints it was seen at, and the next command
  tries to reconnect first.

``free`` (:meth:`FrankaArm.hand_guide`) hands the arm to the person, who moves it with the
guiding buttons at the flange; on a real FR3 it first unlocks all six Cartesian directions and
the elbow (``set_guiding_mode``).  franky-sim, the simulator the tests use, has no guiding mode
(the command kills its server), so guiding is set only for a robot that is not at a loopback
address, unless the ``guiding`` option says otherwise (see :func:`parse_robot_spec`).
"""
from __future__ import annotations

import ipaddress
import math
import threading
import time
from typing import Callable, Sequence

import numpy as np

from pointing.runtime.arms.base import LIFT_SPEED, ArmError, Confirm, Manipulator, MotionPlan

__all__ = ["FrankaArm", "parse_robot_spec", "import_franky", "FR3_DOF", "EXTRA_HINT"]

FR3_DOF = 7
EXTRA_HINT = "install the optional extra: pip install 'pointing[franka]' (it brings franky-control)"
#: The joints must be within this of a plan's start when it is made (rad); else it is refused.
START_TOLERANCE = 2e-3
#: After a motion the joints may stop this far short of its target (rad) before it is an error
#: (franky-sim stops joint 7 about 1.7e-3 rad short; a real FR3 tracks to about 1e-4).
REACH_TOLERANCE = 1e-2
#: A motion is over when the joints move less than SETTLE_STEP rad in each of three SETTLE_WINDOW
#: s of the robot's clock in a row (at most SETTLE_MAX s of it, SETTLE_WALL s of ours, after the
#: controller says it has finished).
SETTLE_STEP = 4e-6
SETTLE_WINDOW = 0.02
SETTLE_MAX = 3.0
SETTLE_WALL = 30.0
#: How often a blocking motion looks for Ctrl-C (s).
POLL = 0.02
#: How long connecting may take (s). A robot that stops answering (franky-sim frozen mid-motion)
#: still accepts the TCP connection and then never answers libfranka's handshake, for which
#: libfranka itself would wait for good.
CONNECT_WAIT = 15.0
#: How long a command that libfranka does not bound itself may take (s): error recovery and
#: hand-guiding's mode (TCP requests answered at once by a robot that works).
COMMAND_WAIT = 10.0
#: A motion that has not finished this long (s) after its planned duration is given up: stopped,
#: and an error (libfranka's own bound, 1 s without the robot's state, catches a robot gone quiet).
MOTION_MARGIN = 30.0


class _Stopped(Exception):
    """A stop asked for between two segments of a motion's path."""


class _Overdue(Exception):
    """A motion that has run MOTION_MARGIN s past its planned duration."""


def import_franky():
    """The franky module, or an ArmError that names the extra to install."""
    try:
        import franky
    except ImportError as e:  # pragma: no cover - the test extra installs franky
        raise ArmError(f"--robot franka: needs franky, which is not installed ({e}); "
                       + EXTRA_HINT, "connection") from None
    return franky


def is_loopback(address: str) -> bool:
    """True for 127.x.y.z, ::1 and localhost (a simulator here, never a real FR3)."""
    if address.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(address).is_loopback
    except ValueError:
        return False


def parse_robot_spec(spec: str) -> dict:
    """``franka:ADDRESS[,OPTION=VALUE…]`` → the keyword arguments of :class:`FrankaArm`.

    Options: ``guiding=on|off`` (unlock hand-guiding with ``set_guiding_mode`` at ``free``;
    default on, except at a loopback address, where only a simulator can be) and
    ``realtime=enforce|ignore`` (libfranka's realtime check; default enforce, except at a loopback
    address).  ArmError("input") for anything else."""
    kind, sep, rest = spec.partition(":")
    if not sep or kind.lower() != "franka":
        raise ArmError(f"--robot {spec}: say which robot and where, as franka:ADDRESS "
                       "(the only live robot so far is the Franka FR3)", "input")
    address, *options = [p.strip() for p in rest.split(",")]
    if not address:
        raise ArmError(f"--robot {spec}: the robot's address is missing (franka:ADDRESS)", "input")
    out: dict = {"address": address}
    choices = {"guiding": {"on": True, "off": False},
               "realtime": {"enforce": True, "ignore": False}}
    for opt in options:
        name, eq, value = opt.partition("=")
        name, value = name.strip().lower(), value.strip().lower()
        if name not in choices or not eq:
            raise ArmError(f"--robot {spec}: unknown option {opt!r} (options: guiding=on|off, "
                           "realtime=enforce|ignore)", "input")
        if value not in choices[name]:
            raise ArmError(f"--robot {spec}: {name} is {' or '.join(choices[name])}, not "
                           f"{value!r}", "input")
        out[name] = choices[name][value]
    return out


class FrankaArm(Manipulator):
    """A live FR3 at ``address``, with ``model`` (a 7-joint simulated FR3 in the workcell) for
    kinematics, limits, the scene and collisions.

    ``guiding`` (unlock hand-guiding at ``free``) and ``realtime`` (enforce libfranka's realtime
    check) default to True for a robot and to False at a loopback address (franky-sim).
    """

    live = True
    simulated_operator = False
    default_obstacles = "taught"     # (connect makes it "both" when a scene file was given)

    def __init__(self, address: str, model: Manipulator, *, guiding: bool | None = None,
                 realtime: bool | None = None):
        self._franky = import_franky()
        if model.dof != FR3_DOF:
            raise ArmError(f"the model given for the FR3 at {address} has {model.dof} joints; "
                           "the FR3 has 7 (use its model, runtime/models/fr3.urdf)", "scene")
        self.address = address
        self.model = model
        self.name = f"Franka FR3 at {address}"
        loop = is_loopback(address)
        self.guiding = (not loop) if guiding is None else bool(guiding)
        self.realtime = (not loop) if realtime is None else bool(realtime)
        self.speed = 0.1
        self._robot = None
        # threads that may still hold a connection to the robot (see _wait_held)
        self._holding: list[threading.Thread] = []
        self._lost: str | None = None   # why the link is down, while it is
        self._stop_requested = threading.Event()
        self._moving = False
        self._q = np.asarray(model.home_q, float)
        self._connect()
        self._q = self._read()
        self._show(self._q)

    # --- the link ----------------------------------------------------------------------
    def _connect(self) -> None:
        f = self._franky
        config = f.RealtimeConfig.Enforce if self.realtime else f.RealtimeConfig.Ignore
        try:
            self._wait_held()
            self._robot = self._within(CONNECT_WAIT, "connect",
                                       lambda: f.Robot(self.address, realtime_config=config))
        except KeyboardInterrupt:
            raise ArmError(f"Ctrl-C: stopped connecting to the FR3 at {self.address}; the next "
                           "command tries again", "connection") from None
        except _Held as e:
            raise ArmError(f"cannot connect to the FR3 at {self.address}: {e}",
                           "connection") from None
        except TimeoutError as e:
            raise ArmError(f"cannot connect to the FR3 at {self.address}: {e} (a robot that "
                           "stopped answering: is its controller running, and nothing else "
                           "connected to it?)", "connection") from None
        except f.RealtimeException as e:
            raise ArmError(f"cannot drive the FR3 at {self.address}: {e}; libfranka needs a "
                           "realtime kernel (see docs/robots.md), or add ,realtime=ignore to "
                           "--robot to try without one", "connection") from None
        except Exception as e:  # NetworkException, IncompatibleVersionException, …
            raise ArmError(f"cannot connect to the FR3 at {self.address}: {_text(e)}; is it "
                           "switched on, its joints unlocked and FCI activated in Desk, and is "
                           "the address right?", "connection") from None
        self._lost = None

    def _wait_held(self) -> None:
        """Before a new connection: what may still hold the robot let go of, waited for at most
        CONNECT_WAIT s in all (KeyboardInterrupt on Ctrl-C).  The robot takes one client at a
        time, so a new connection made meanwhile is not answered: a lost motion's connection
        whose stop is still unanswered (:func:`_let_go`; :class:`_Held` if it still is), or a
        connection attempt given up on that may still connect (and then closes at once,
        :meth:`_within`; TimeoutError if it has not ended)."""
        held = [t for t in self._holding if t.is_alive()]
        end = time.monotonic() + CONNECT_WAIT
        for t in held:
            while t.is_alive() and time.monotonic() < end:
                t.join(POLL)
        held = self._holding = [t for t in held if t.is_alive()]
        if not held:
            return
        answer = f"the FR3 at {self.address} did not answer within {CONNECT_WAIT:g} s"
        if any(t.name == LET_GO for t in held):
            raise _Held(f"{answer}, and the connection lost in mid-motion is still held (its "
                        "stop unanswered, or franky not letting go of it), while the robot "
                        "takes one client at a time; the next command tries again; if this "
                        "goes on, save, end the session and start it again")
        raise TimeoutError(answer)

    def _within(self, seconds: float, what: str, call):
        """``call()`` (a franky call that may block for good on a robot that stops answering)
        on a thread of its own, waited for at most ``seconds`` in steps of POLL, so that Ctrl-C
        is seen at once.  TimeoutError("… did not answer within N s") when it takes longer,
        KeyboardInterrupt on Ctrl-C; either way the call is abandoned: if it ends later, what it
        made is dropped (a connection made late is closed, not left holding the robot, which
        takes one client at a time).  Its own exception is raised as it is."""
        box: dict = {}
        done = threading.Event()
        lock = threading.Lock()

        def run() -> None:
            try:
                value = call()
            except BaseException as e:   # given to the waiting thread
                value, box["error"] = None, e
            with lock:
                if box.get("abandoned"):
                    value = None          # a late Robot: its connection closes here
                else:
                    box["value"] = value
                done.set()
            del value
        t = threading.Thread(target=run, name=f"ptr-franka-{what}", daemon=True)
        t.start()
        end = time.monotonic() + seconds
        try:
            while not done.wait(POLL):
                if time.monotonic() >= end:
                    break
        finally:
            with lock:
                if not done.is_set():
                    box["abandoned"] = True
        if not done.is_set():
            if what == "connect":
                self._hold(t)            # it may still connect, and hold the robot till it closes
            raise TimeoutError(f"the FR3 at {self.address} did not answer within {seconds:g} s")
        if "error" in box:
            raise box["error"]
        return box["value"]

    def _hold(self, thread: threading.Thread | None) -> None:
        if thread is not None:
            self._holding.append(thread)

    def _lose(self, e: BaseException) -> ArmError:
        """Mark the link as down; the ArmError to raise."""
        self._lost = _text(e)
        self._hold(_let_go(self._robot, stop=self._moving))
        self._robot = None
        return ArmError(f"lost the connection to the FR3 at {self.address} ({self._lost}); ARM "
                        f"shows where the robot was last seen (flange at "
                        f"{self.point_text(self.arm_pose(self._q)[:3, 3])}), which may no longer "
                        "be true; the next command tries to reconnect", "connection")

    def _usable(self) -> None:
        """Reconnect if the link was lost; ArmError("connection") if that fails."""
        if self._robot is not None:
            return
        lost = self._lost
        try:
            self._connect()
        except ArmError as e:
            self._lost = lost
            raise ArmError(f"lost the connection to the FR3 at {self.address} ({lost}), and it "
                           f"cannot be reached now; ARM shows where the robot was last seen "
                           f"(flange at {self.point_text(self.arm_pose(self._q)[:3, 3])}), which "
                           f"may no longer be true. {e}", "connection") from None
        self._q = self._read()
        self._show(self._q)

    @property
    def connected(self) -> bool:
        """True while the link to the robot is up."""
        return self._robot is not None

    def _state(self):
        """The robot's state (about 1 ms); ArmError("connection") if the link is lost."""
        if self._robot is None:
            raise ArmError(f"the FR3 at {self.address} is not connected ({self._lost})",
                           "connection")
        try:
            return self._robot.state
        except Exception as e:
            raise self._lose(e) from None

    def _read(self) -> np.ndarray:
        """Read the measured joints (float32 on the wire: about 1e-7 rad)."""
        q = np.array(self._state().q, dtype=float)
        self._q = q
        return q.copy()

    def _settled(self) -> np.ndarray:
        """The joints, once they have stopped moving: still (to SETTLE_STEP) over three
        windows of SETTLE_WINDOW s of the robot's own clock in a row (a simulator may run
        slower than real time), or after SETTLE_MAX s of the robot's clock (SETTLE_WALL s of
        ours, whichever comes first)."""
        wall_end = time.monotonic() + SETTLE_WALL
        st = self._state()
        q, t = np.array(st.q, dtype=float), _robot_seconds(st)
        t_end = None if t is None else t + SETTLE_MAX
        if t is None:
            wall_end = min(wall_end, time.monotonic() + SETTLE_MAX)
        still = 0
        while still < 3 and time.monotonic() < wall_end:
            time.sleep(SETTLE_WINDOW / 4)
            st = self._state()
            t2 = _robot_seconds(st)
            if t2 is not None and t is not None:
                if t2 > t_end:
                    break
                if t2 - t < SETTLE_WINDOW:
                    continue
            q2 = np.array(st.q, dtype=float)
            still = still + 1 if np.max(np.abs(q2 - q)) < SETTLE_STEP else 0
            q, t = q2, t2
        q = np.array(self._state().q, dtype=float)
        self._q = q
        return q.copy()

    def refresh(self) -> np.ndarray:
        """Re-read the joints from the robot (reconnecting if needed) and show them."""
        self._usable()
        q = self._read()
        self._show(q)
        return q

    def _show(self, q: np.ndarray) -> None:
        """Keep the model (and its 3-D view) at the measured joints, where it can."""
        lo, hi = self.model.joint_limits
        try:
            self.model.set_q(np.clip(q, lo, hi))  # a measurement may touch a limit (float32)
        except ArmError:
            pass

    # --- the joints and the model --------------------------------------------------------
    @property
    def dof(self) -> int:
        return FR3_DOF

    @property
    def joint_labels(self) -> tuple[str, ...]:
        return self.model.joint_labels

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        return self.model.joint_kinds

    @property
    def q(self) -> np.ndarray:
        """The measured joints: read from the robot while it is connected, else the last joints
        it was seen at."""
        if self._robot is not None and not self._moving:
            try:
                return self._read()
            except ArmError:
                pass
        return self._q.copy()

    @property
    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        return self.model.joint_limits

    @property
    def home_q(self) -> np.ndarray:
        return self.model.home_q

    @property
    def base_pose(self) -> np.ndarray:
        return self.model.base_pose

    def arm_pose(self, q: Sequence[float] | None = None) -> np.ndarray:
        """ARM (the flange, link8) by *our* FK of ``q`` (default: the measured joints)."""
        return self.model.arm_pose(self.q if q is None else q)

    def solve_ik(self, target_pose: np.ndarray, seed: Sequence[float] | None = None) -> np.ndarray:
        return self.model.solve_ik(target_pose, self._q if seed is None else seed)

    def check_limits(self, q: Sequence[float]) -> np.ndarray:
        return self.model.check_limits(q)

    def scene_frames(self) -> dict[str, np.ndarray]:
        return self.model.scene_frames()

    def frame_pose(self, name: str) -> np.ndarray:
        return self.model.frame_pose(name)

    def collision_pairs(self, q: Sequence[float] | None = None) -> list[tuple[str, str]]:
        return self.model.collision_pairs(self._q if q is None else q)

    def path_collision(self, q_from, q_to):
        return self.model.path_collision(q_from, q_to)

    def set_obstacles(self, mode: str, shapes) -> None:
        """The checks are the model's: the taught shapes go into it."""
        self.model.set_obstacles(mode, shapes)

    @property
    def tip_offset(self) -> np.ndarray:
        """The pointer as the model mounts it (the starting belief; calibrate the real one)."""
        return self.model.tip_offset

    # --- computer-made motion -------------------------------------------------------------
    def set_speed(self, fraction: float) -> None:
        """Motions from now on move at this fraction of the FR3's maximum joint velocity,
        acceleration and jerk (franky's relative dynamics factor), 0 < fraction ≤ 1."""
        f = float(fraction)
        if not (0.0 < f <= 1.0):
            raise ArmError(f"the speed is a fraction more than 0 and at most 1, not {fraction!r}",
                           "input")
        self.speed = f

    # replay's gripper (extension: steps): the model's, whose scene parts move with the flange
    # as the real gripper carries the real ones (the collision checks are the model's)
    @property
    def gripper_tcp(self) -> np.ndarray:
        return self.model.gripper_tcp

    def carrier(self):
        return self.model.carrier()

    def plan_to_pose(self, target_pose: np.ndarray, lift_off: bool = False) -> MotionPlan:
        """IK on the model from the measured joints, then the path checked (with ``lift_off``,
        after a lift of the tip off what it touches on the model, if the path would collide
        without it).  Never moves."""
        self._usable()
        q0 = self._read()
        q1 = self.model.solve_ik(target_pose, q0)
        return self._plan(q0, q1, lift_off)

    def plan_to_joints(self, q: Sequence[float]) -> MotionPlan:
        self._usable()
        q0 = self._read()
        return self._plan(q0, self.model.check_limits(q))

    def _plan(self, q0: np.ndarray, q1: np.ndarray, lift_off: bool = False) -> MotionPlan:
        q1 = self.model.check_limits(q1)
        hit = self.model.path_collision(q0, q1)
        lift = None
        if hit is not None:
            lift = self.model.lift_off(q0, q1) if lift_off else None
            if lift is None:
                s, pairs = hit
                raise ArmError("the path would collide: " + "; ".join(f"{a} with {b}" for a, b in pairs)
                               + f" at {100 * s:.0f}% of the way; nothing moved", "collision")
        start = q0 if lift is None else lift[0]
        duration = self._duration(q1 - start)
        p0, p1 = self.model.arm_pose(start), self.model.arm_pose(q1)
        turn = math.degrees(_angle(p0[:3, :3].T @ p1[:3, :3]))
        text = (f"move the FR3's flange from {self.point_text(p0[:3, 3])} to "
                f"{self.point_text(p1[:3, 3])} ({self.length_text(np.linalg.norm(p1[:3, 3] - p0[:3, 3]))}"
                f", turning {turn:.3g}°; joints by up to {math.degrees(np.max(np.abs(q1 - start))):.3g}°)"
                f" at {100 * self.speed:.3g}% speed, about {duration:.1f} s")
        if lift is None:
            return MotionPlan(q0, q1, (q0, q1), self.speed, duration, text)
        q_lift, length = lift[:2]
        words = self.lift_words(*lift[1:])
        slow = min(self.speed, LIFT_SPEED)
        up = self._duration(q_lift - q0, slow)
        text = (f"first lift {words}, straight, at {100 * slow:.3g}% speed, about {up:.1f} s; "
                f"then {text}")
        return MotionPlan(q0, q1, (q0, q_lift, q1), self.speed, up + duration, text,
                          lift=length, lift_text=words)

    def _duration(self, dq: np.ndarray, speed: float | None = None) -> float:
        """A time estimate: each joint accelerates, cruises and brakes at the scaled limits."""
        r = self._robot
        speed = self.speed if speed is None else speed
        try:
            v = np.array(r.joint_velocity_limit.get(), float) * speed
            a = np.array(r.joint_acceleration_limit.get(), float) * speed
        except Exception:
            v = np.array([2.175] * 4 + [2.61] * 3) * speed
            a = np.array([15, 7.5, 10, 12.5, 15, 20, 20], float) * speed
        d = np.abs(dq)
        t = np.where(d > v * v / a, d / v + v / a, 2.0 * np.sqrt(d / a))
        return float(np.max(t))

    def execute(self, plan: MotionPlan, confirm: Confirm | None = None) -> np.ndarray:
        """Announce, confirm, then make the motion; returns the joints reached (measured).

        Refused (kind "refused", nothing moved) without a confirmation, when it is declined, or
        when the robot is no longer where the plan starts.  Ctrl-C or :meth:`stop` stops it
        (kind "stopped"); a reflex or controller error is kind "robot" (franky's automatic
        error recovery is tried); a lost link is kind "connection".  After any of them,
        :attr:`q` is where the robot really is."""
        f = self._franky
        self._usable()
        self._check_start(plan)
        if confirm is None:
            raise ArmError(f"{plan.text}: a computer-made motion of the live FR3 needs "
                           "confirmation; nothing moved", "refused")
        if not confirm(plan):
            raise ArmError("the motion was declined; nothing moved", "refused")
        self._usable()
        self._check_start(plan)   # the person may have moved it while we asked
        self._stop_requested.clear()
        if plan.lift:   # a lift off a touch first, slowly, as its own joint motion; the rest
            ends = list(plan.path[1:])
            speeds = [min(plan.speed, LIFT_SPEED)] + [plan.speed] * (len(ends) - 1)
        else:
            ends, speeds = [plan.q_to], [plan.speed]
        self._moving = True
        error: ArmError | None = None
        give_up = time.monotonic() + plan.duration + MOTION_MARGIN
        try:
            try:
                for end, speed in zip(ends, speeds):
                    if self._stop_requested.is_set():   # stopped between two segments
                        raise _Stopped()
                    motion = f.JointMotion(f.JointState(np.asarray(end, float)),
                                           relative_dynamics_factor=f.RelativeDynamicsFactor(speed))
                    self._robot.move(motion, asynchronous=True)
                    while not self._robot.join_motion(timeout=POLL):
                        if time.monotonic() > give_up:
                            raise _Overdue()
            except _Overdue:
                self.stop()
                if self._join_quietly():
                    error = ArmError(f"the FR3 had not finished the motion {MOTION_MARGIN:g} s "
                                     f"after its planned {plan.duration:.1f} s; it was stopped, "
                                     "and ARM is where it stopped", "robot")
                else:
                    error = self._lose(TimeoutError(
                        f"the motion had not finished {MOTION_MARGIN:g} s after its planned "
                        f"{plan.duration:.1f} s, and the stop was not answered"))
            except _Stopped:
                error = ArmError("the motion was stopped part-way; ARM is where the robot "
                                 "stopped", "stopped")
            except KeyboardInterrupt:
                self.stop()
                if self._join_quietly():
                    error = ArmError("stopped by Ctrl-C part-way; ARM is where the robot stopped",
                                     "stopped")
                else:
                    error = self._lose(TimeoutError("Ctrl-C: the stop was not answered within "
                                                    f"{COMMAND_WAIT:g} s"))
            except f.NetworkException as e:
                error = self._lose(e)
            except Exception as e:  # ControlException (a reflex, a preempted motion), …
                if self._stop_requested.is_set():
                    error = ArmError("the motion was stopped part-way; ARM is where the robot "
                                     "stopped", "stopped")
                else:
                    error = self._robot_error(e)
        finally:
            self._moving = False
        if self._robot is not None:
            try:
                q = self._settled()
            except ArmError as e:
                error = error or e
                q = self._q.copy()
        else:
            q = self._q.copy()
        self._show(q)
        if error is not None:
            raise error
        short = np.abs(q - np.asarray(plan.q_to, float))
        if np.max(short) > REACH_TOLERANCE:
            i = int(np.argmax(short))
            raise ArmError(f"the FR3 stopped {math.degrees(short[i]):.3g}° short of the target at "
                           f"{self.joint_labels[i]}; ARM is where it stopped", "robot")
        return q

    def _check_start(self, plan: MotionPlan) -> None:
        q = self._read()
        off = np.abs(q - np.asarray(plan.q_from, float))
        if np.max(off) > START_TOLERANCE:
            i = int(np.argmax(off))
            raise ArmError(f"the robot is not where the motion was planned from ({self.joint_labels[i]}"
                           f" is {math.degrees(off[i]):.3g}° away); nothing moved", "refused")

    def _join_quietly(self) -> bool:
        """Wait for a stopped motion to end, at most COMMAND_WAIT s, whatever it says; whether
        it ended."""
        end = time.monotonic() + COMMAND_WAIT
        try:
            while time.monotonic() < end:
                if self._robot.join_motion(timeout=POLL):
                    return True
        except Exception:
            return True      # it ended, with an error
        return False

    def _robot_error(self, e: BaseException) -> ArmError:
        """A controller error or a reflex: try franky's automatic error recovery."""
        recovered = False
        try:
            recovered = bool(self._within(COMMAND_WAIT, "recover",
                                          self._robot.recover_from_errors))
        except KeyboardInterrupt:
            pass
        except Exception:
            pass
        after = ("the robot's errors were cleared (automatic error recovery); " if recovered else
                 "automatic error recovery failed: clear the error on the robot (Desk) before the "
                 "next motion; ")
        return ArmError(f"the FR3 stopped with an error: {_text(e)}; {after}ARM is where it "
                        "stopped", "robot")

    def stop(self) -> None:
        """Stop a motion in progress at once (Ctrl-C).  Safe from any thread; does nothing if
        the robot is not moving or not connected."""
        self._stop_requested.set()
        r = self._robot
        if r is None or not self._moving:
            return
        # libfranka's stop waits for the motion's lock, which a motion whose start the robot
        # never answered holds for good: it is asked on a thread of its own, never waited for
        threading.Thread(target=_quietly, args=(r.stop,), name="ptr-franka-stop",
                         daemon=True).start()

    # --- the person ------------------------------------------------------------------------
    def hand_guide(self, wait: Callable[[], None]) -> np.ndarray:
        """``free``: the person guides the arm by hand (the guiding buttons at the flange); when
        ``wait()`` returns (Enter: "stop arm") the joints are read from the robot's state."""
        self._usable()
        if self.guiding:
            try:
                robot = self._robot
                self._within(COMMAND_WAIT, "guiding",
                             lambda: robot.set_guiding_mode([True] * 6, True))
            except KeyboardInterrupt:
                raise ArmError("Ctrl-C: hand-guiding was not unlocked; nothing moved",
                               "stopped") from None
            except (self._franky.NetworkException, TimeoutError) as e:
                raise self._lose(e) from None
            except Exception as e:
                raise ArmError(f"the FR3 refused hand-guiding: {_text(e)}", "robot") from None
        wait()
        self._usable()
        q = self._settled()
        self._show(q)
        return q

    # --- housekeeping ----------------------------------------------------------------------
    def set_units(self, name: str, metres: float) -> None:
        super().set_units(name, metres)
        self.model.set_units(name, metres)

    def publish(self) -> None:
        self.model.publish()

    def close(self) -> None:
        """Disconnect (the robot stays where it is, holding its position)."""
        self._hold(_let_go(self._robot, stop=self._moving))
        self._robot = None
        self._lost = "closed"


def _quietly(call) -> None:
    try:
        call()
    except Exception:
        pass


LET_GO = "ptr-franka-let-go"


class _Held(TimeoutError):
    """A lost motion's connection still holds the robot (:meth:`FrankaArm._wait_held`)."""


def _let_go(robot, stop: bool = False) -> threading.Thread | None:
    """Drop a franky Robot without waiting for it.  With ``stop`` (a motion may be running), on
    a thread of its own it is stopped first, which returns once no motion holds it (at once, or
    when a robot that stopped answering answers again), and dropped there: its connection
    closes then, and the session never waits on a robot that may never answer.  That thread,
    if there is one (a reconnect waits for it)."""
    if robot is None or not stop:
        return None
    box = [robot]
    del robot

    def run() -> None:
        r = box.pop()
        _quietly(r.stop)
        del r
    t = threading.Thread(target=run, name=LET_GO, daemon=True)
    t.start()
    return t


def _robot_seconds(state) -> float | None:
    """The robot's clock in a state (s), if franky gives it."""
    try:
        return float(state.time.to_sec())
    except Exception:
        return None


def _text(e: BaseException) -> str:
    s = str(e).strip()
    if s.startswith("libfranka: "):
        s = s[len("libfranka: "):]
    return s or type(e).__name__


def _angle(R: np.ndarray) -> float:
    return math.acos(max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0)))


def connect(spec: str, *, scene: str | None = None, arm_spec=None, view: bool = False):
    """``--robot franka:ADDRESS[,…]``: our model of the FR3 in the workcell (``scene``; the FR3,
    or ``arm_spec`` to mount it elsewhere), then the robot.  Returns (FrankaArm, the 3-D view's
    address or None).  ArmError for a bad spec, a missing franky, or no robot there."""
    options = parse_robot_spec(spec)
    import_franky()   # say so before Drake takes its time
    from pointing.runtime.arms.sim import SimulatedArm
    from pointing.runtime.arms.workcell import ArmSpec
    if arm_spec is None:
        arm_spec = ArmSpec("fr3")
    elif arm_spec.is_stanford:   # --arm-base/--arm-pointer alone: they place our FR3
        import dataclasses
        arm_spec = dataclasses.replace(arm_spec, file="fr3")
    meshcat = url = None
    if view:
        from pointing.runtime.view import open_meshcat   # on 127.0.0.1 only
        meshcat = open_meshcat()
        url = meshcat.web_url()
    model = SimulatedArm(scene, arm=arm_spec, meshcat=meshcat)
    arm = FrankaArm(model=model, **options)
    # a live robot is checked against what was taught of its real cell, and the scene file
    # only when one was given: the default workstation's bracket and beam are not there
    arm.default_obstacles = "both" if scene is not None else "taught"
    if meshcat is not None:
        arm.publish()
    return arm, url


def terminal_wait(prompt: str) -> Callable[[object, object], None]:
    """A ``jog_hook`` for a script driving a live robot: ``free`` waits for Enter on the
    terminal (the memo's "stop arm") while the person guides the arm."""
    import sys

    def wait(session, stmt) -> None:
        from pointing.lang.errors import PtrRuntimeError
        word = type(stmt).__name__.lower()
        try:
            tty = sys.stdin if sys.stdin.isatty() else open("/dev/tty", "r+", encoding="utf-8")
        except OSError:
            raise PtrRuntimeError(f"{word}: nobody can say when the arm is there (there is no "
                                  "terminal)", hint="run the script from a terminal") from None
        try:
            print(f"{word}: {prompt}", file=sys.stderr, flush=True)
            line = tty.readline()
        finally:
            if tty is not sys.stdin:
                tty.close()
        if not line:
            raise PtrRuntimeError(f"{word}: the terminal closed before Enter (stop arm)")
    return wait
