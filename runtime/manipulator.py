"""The session's statements of the arm and the simulated person: ``amove`` and ``dmove``,
``free`` and ``joy`` (the queued hand actions carried out, or the arm handed to the person),
``hand touch|joints|bend``, ``hand`` and ``hand clear``, and ``scene``.  A part of
:class:`~pointing.runtime.session.Session`, talking to the arm only through the
:class:`~pointing.runtime.arms.base.Manipulator` interface.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pointing.lang import ast as A
from pointing.lang.errors import PtrError, PtrRuntimeError, PtrTypeError
from pointing.lang.tree import INDEPENDENT, Node
from pointing.lang.numbers import fmt_number
from pointing.lang.values import Trans, Vector, type_name
from pointing.runtime import shaping as SH
from pointing.runtime.arms.base import ArmError


@dataclass
class HandAction:
    """An operator action queued by ``hand touch`` / ``hand joints``, done at the next free/joy."""
    kind: str                    # 'touch' | 'joints'
    pos: object
    frame: str = ""
    offset_m: np.ndarray | None = None   # touch offset in the frame, metres
    direction: np.ndarray | None = None  # touch: the shaft's direction in the frame (unit)
    q: np.ndarray | None = None          # joints, SI


class ManipulatorStatements:
    """The arm and the simulated person (a part of the session)."""

    def carried(self, node: Node) -> Trans:
        """abs(ARM)⁻¹·abs(node) if the arm carries ``node``; else an error."""
        n = node
        while n is not self.node_arm:
            if n.how == INDEPENDENT or n.dad is None:
                raise PtrRuntimeError(
                    f"M: is {self.world.path(node)}, which the arm does not carry",
                    hint="M: must be ARM, POINTER, or a part affixed (rigidly or nonrigidly) to them")
            n = n.dad
        return self.world.abs_loc(self.node_arm).inverse() * self.world.abs_loc(node)

    def _motion(self, reg: str, op: str) -> None:
        self._need(reg, 1, op)
        s0 = self.stacks[reg][-1]
        m = self.cursor("M")
        r = self.cursor("R")
        rel = self.carried(m)
        abs_r = self.world.abs_loc(r)
        abs_m = self.world.abs_loc(m)
        if op == "amove":
            if not isinstance(s0, Trans):
                raise PtrTypeError(f"amove needs a trans on top of {reg}:, not a {type_name(s0)}")
            target_m = abs_r * s0
        else:
            if isinstance(s0, Vector):
                target_m = Trans(abs_m.R, abs_m.p + abs_r.R @ s0.v)
            elif isinstance(s0, Trans):
                target_m = abs_r * s0 * abs_r.inverse() * abs_m
            else:
                raise PtrTypeError(f"dmove needs a vector or a trans on top of {reg}:, not a scalar")
        target_arm = target_m * rel.inverse()
        SH.sync_obstacles(self)
        try:
            # From a touch, a path that would collide may first lift the tip off (announced
            # in the plan, which a live arm confirms; a refused plan moves nothing).
            plan = self.arm.plan_to_pose(self.to_matrix(target_arm), lift_off=True)
            self.arm.execute(plan, confirm=self.confirm)
        except ArmError as e:
            hint = None
            if e.kind == "refused" and self.confirm is None:
                hint = ("a script moves a live robot only when it is run with ptr run "
                        "--allow-motion (each motion is still announced)")
            raise PtrRuntimeError(str(e), hint=hint) from None
        if plan.lift:
            self.note(f"{op}: lifted {plan.lift_text} first: from the touch, the path would "
                     "collide")
        self.sync_arm()
        if self.after_motion:
            self.after_motion()

    @staticmethod
    def arm_call(fn):
        """Call the arm; its ArmError (a plain message) becomes a PtrRuntimeError."""
        try:
            return fn()
        except ArmError as e:
            raise PtrRuntimeError(str(e)) from None

    def _x_Free(self, st) -> None:
        if not self.queue:
            hook = self.jog_hook
            # The interpreter's jog mode, or (a live arm, in a script too) "Enter when it is there".
            if hook is not None and (self.interactive or not self.arm.simulated_operator):
                self.arm_call(lambda: self.arm.hand_guide(lambda: hook(self, st)))
                self.sync_arm()
                return
            word = type(st).__name__.lower()
            if self.has_arm and not self.arm.simulated_operator:
                raise PtrRuntimeError(f"{word}: nobody is here to say when {self.arm.name} is "
                                      "where it should be", hint="run it from a terminal: Enter "
                                      "there is the memo's 'stop arm'")
            n = len(self.arm.joint_kinds) if self.has_arm else 6
            raise PtrRuntimeError(
                f"{word}: the operator has nothing to do (no hand action is queued)",
                hint="in a script, say what the person does first: hand touch FRAME, or "
                     f"hand joints j1 … j{n}")
        action = self.queue.pop(0)
        try:
            SH.sync_obstacles(self)
            if action.kind == "touch":
                frame = self.arm_call(lambda: self.arm.frame_pose(action.frame))
                point = frame[:3, :3] @ action.offset_m + frame[:3, 3]
                if action.direction is not None:  # the person approaches from a direction
                    d = frame[:3, :3] @ action.direction
                    q = self.arm_call(lambda: self.arm.touch_q(point, self.noise_m, self.rng,
                                                                direction=d))
                else:
                    q = self.arm_call(lambda: self.arm.touch_q(point, self.noise_m, self.rng))
                # (touch_q's joints are clear of everything: not checked for collisions twice)
                moves = getattr(self.arm, "person_moves_to_touched", self.arm.person_moves_to)
            else:
                q, moves = action.q, self.arm.person_moves_to
            self.arm_call(lambda: moves(q))
        except PtrError as e:
            self.dropped.append(action)
            raise PtrRuntimeError(f"{e.message}; {self.action_text(action, 10)} (queued at line "
                                  f"{action.pos.line}) was dropped from the queue", hint=e.hint
                                  or "queue another hand action; hand lists the queue") from None
        self.sync_arm()
        if self.after_motion:
            self.after_motion()

    _x_Joy = _x_Free

    def action_text(self, action: HandAction, digits: int | None = None) -> str:
        """A queued action as the statement that queues it, in the session's units (full
        precision, as the journal needs; ``digits``: rounded, as ``hand`` lists it)."""
        if action.kind == "touch":
            off = np.asarray(action.offset_m if action.offset_m is not None else np.zeros(3))
            tail = "" if not np.any(off) else " v " + " ".join(fmt_number(v, digits)
                                                              for v in off / self.metres)
            d = getattr(action, "direction", None)
            if d is not None:
                tail += " from v " + " ".join(fmt_number(float(v), digits) for v in d)
            return f"hand touch {action.frame}{tail}"
        kinds = self.arm.joint_kinds if self.has_arm else ()
        vals = [float(v) / self.metres if k == "prismatic" else math.degrees(float(v))
                for v, k in zip(action.q, kinds)]
        return "hand joints " + " ".join(fmt_number(v, digits) for v in vals)

    def _x_HandList(self, st: A.HandList) -> None:
        if not self.queue:
            self.out("no hand action is queued")
            return
        lines = [f"{len(self.queue)} hand action{'s' if len(self.queue) != 1 else ''} queued "
                 "(the next free or joy carries out the first):"]
        lines += [f"  {i + 1}. {self.action_text(a, 10)}" for i, a in enumerate(self.queue)]
        self.out("\n".join(lines))

    def _x_HandClear(self, st: A.HandClear) -> None:
        self.queue = []

    def _x_HandTouch(self, st: A.HandTouch) -> None:
        if self.has_arm and not self.arm.simulated_operator:
            raise PtrRuntimeError(f"hand touch: {self.arm.name} is a live robot; no simulated person "
                                  "pushes it", hint="guide it by hand instead: free, then Enter "
                                  "when it is there")
        if isinstance(st.frame, A.Param):
            raise PtrRuntimeError(f"${st.frame.name} is a macro parameter, outside a macro")
        self.arm_call(lambda: self.arm.frame_pose(st.frame))   # unknown frames fail now
        off = np.zeros(3)
        if st.offset is not None:
            off = np.array([self.atom(a) for a in (st.offset.x, st.offset.y, st.offset.z)]) * self.metres
        direction = None
        if st.direction is not None:
            direction = np.array([self.atom(a) for a in (st.direction.x, st.direction.y,
                                                          st.direction.z)], float)
            size = float(np.linalg.norm(direction))
            if not (size > 0 and math.isfinite(size)):
                raise PtrRuntimeError("from takes a direction: a vector that is not zero",
                                      st.direction.pos)
            direction = direction / size
        self.queue.append(HandAction("touch", st.pos, frame=st.frame, offset_m=off,
                                     direction=direction))

    def joints_si(self, values) -> np.ndarray:
        """Joint values in degrees (revolute) and the session's unit (prismatic: the Stanford
        arm's d3) → radians and metres."""
        kinds = self.arm.joint_kinds
        return np.array([v * self.metres if k == "prismatic" else math.radians(v)
                         for v, k in zip(values, kinds)], float)

    def joints_user(self, q) -> list[float]:
        kinds = self.arm.joint_kinds
        return [float(v) / self.metres if k == "prismatic" else math.degrees(v)
                for v, k in zip(q, kinds)]

    def _x_HandJoints(self, st: A.HandJoints) -> None:
        if self.has_arm and not self.arm.simulated_operator:
            raise PtrRuntimeError(f"hand joints: {self.arm.name} is a live robot; no simulated person "
                                  "pushes it", hint="guide it by hand instead: free, then Enter "
                                  "when it is there")
        dof, kinds = self.arm.dof, self.arm.joint_kinds
        if len(st.values) != dof:
            names = " ".join(("d" if k == "prismatic" else "θ") + str(i + 1)
                             for i, k in enumerate(kinds))
            raise PtrRuntimeError(f"hand joints: {self.arm.name} has {dof} joints, so hand "
                                  f"joints takes {dof} numbers ({names}), not {len(st.values)}")
        q = self.joints_si([self.atom(a) for a in st.values])
        lo, hi = self.arm.joint_limits
        lo_u, hi_u = self.joints_user(lo), self.joints_user(hi)
        for i in range(dof):
            if not (lo[i] - 1e-12 <= q[i] <= hi[i] + 1e-12):
                unit = self.units if kinds[i] == "prismatic" else "degrees"
                raise PtrRuntimeError(
                    f"joint {i + 1} value {st.values[i].value:g} is outside its range "
                    f"{lo_u[i]:g} … {hi_u[i]:g} {unit}", st.values[i].pos)
        self.queue.append(HandAction("joints", st.pos, q=q))

    def _x_HandBend(self, st: A.HandBend) -> None:
        off = np.array([self.atom(a) for a in (st.offset.x, st.offset.y, st.offset.z)]) * self.metres
        before = self.arm_call(lambda: self.arm.tip_offset)
        SH.sync_obstacles(self)       # the shaft is checked against what set obstacles says
        self.arm_call(lambda: self.arm.bend(off))
        if self._tip0 is None:
            self._tip0 = np.array(before, dtype=float)

    def _x_Scene(self, st: A.Scene) -> None:
        frames = self.arm_call(lambda: self.arm.scene_frames())
        lines = ["SCENE FRAMES"]
        width = max((len(n) for n in frames), default=0)
        for name in sorted(frames):
            t = self.to_trans(frames[name])
            lines.append(f"  {name.ljust(width)}  at {t.typeout(digits=4)}")
        self.out("\n".join(lines))
