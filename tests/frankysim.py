"""franky-sim, the FR3 simulator that speaks the libfranka protocol, as the robot in the tests.

:class:`SimFR3` runs franky-sim's MuJoCo simulation server in this process (its control loop in
a thread, ``SimulationServer.run_async()``) on a free loopback address: the candidates are
127.0.0.N in a random order and the server takes the first whose ports 1337 and 1338 bind, so
several test runs (by other people on this machine) can run at once.  Running in-process lets a
test play the person who guides the arm: :meth:`SimFR3.person_moves_to` puts the simulated
joints where a hand would (and makes the idle controller hold them there).
"""
from __future__ import annotations

import random
import threading
import time

import numpy as np

try:
    import pinocchio  # noqa: F401  (franky-sim's kinematics)
except ImportError:
    # pinocchio is a cmeel wheel, found through cmeel.pth: a venv that reaches a shared
    # site-packages by a plain path entry (as the worktrees here do) never runs that .pth.
    import cmeel_pth  # noqa: F401

#: Where the simulated FR3 starts (franky-sim's default: the arm bent up, flange down).
START_Q = (0.0, 0.0, 0.0, -1.57, 0.0, 1.57, 0.785)


class SimFR3:
    """franky-sim in this process; ``host`` is its loopback address."""

    def __init__(self, initial_q=START_Q):
        from franky_sim import SimulationServer
        from franky_sim.mujoco_simulator import MujocoSimulator

        self.sim = MujocoSimulator()
        self.sim.init()
        self.robot = self.sim.add_robot(initial_q=tuple(initial_q))
        candidates = [f"127.0.0.{n}" for n in range(2, 255)]
        random.shuffle(candidates)
        self.server = SimulationServer(self.sim, hostname_candidates=candidates)
        self.server.init()                      # binds TCP 1337 (robot) and 1338 (gripper)
        self.host: str = self.robot.hostname
        self._lock = threading.Lock()
        self._pending: np.ndarray | None = None
        self._applied = threading.Event()
        self.sim.register_post_step_callback(self._apply)
        self.server.run_async()
        self.alive = True

    # -- the person ------------------------------------------------------------------------
    def _apply(self, _sim) -> None:
        """In the control loop, between steps: move the joints where the person put them."""
        with self._lock:
            q, self._pending = self._pending, None
        if q is None:
            return
        rs = self.server.robot_servers[0]
        # The idle controller holds this configuration from now on (as a real FR3 holds where
        # it was guided to); franky-sim keeps it in a private field.
        rs._FrankaRobotServer__holding_q = tuple(float(x) for x in q)
        data = self.robot.data
        for a, v in zip(self.robot._qpos_addrs, q):
            data.qpos[a] = v
        for a in self.robot._dof_addrs:
            data.qvel[a] = 0.0
        self._applied.set()

    def person_moves_to(self, q, settle: float = 0.05) -> None:
        """The person guides the arm to joints ``q`` (done within a tick of the loop)."""
        self._applied.clear()
        with self._lock:
            self._pending = np.asarray(q, float).copy()
        if not self._applied.wait(5.0):
            raise RuntimeError("franky-sim's control loop did not run")
        time.sleep(settle)

    @property
    def q(self) -> np.ndarray:
        """The simulated joints, as MuJoCo has them (the truth, not the wire's float32)."""
        return np.array(self.robot.inner_state.q, float)

    # -- life ------------------------------------------------------------------------------
    def kill(self) -> None:
        """Stop the server at once (its sockets close; a client's next read times out)."""
        if self.alive:
            self.alive = False
            self.server.cleanup()

    def close(self) -> None:
        self.kill()
        try:
            self.sim.cleanup()
        except RuntimeError:
            pass
