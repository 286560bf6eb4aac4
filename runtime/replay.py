"""``replay [A [B]]`` (an extension; docs/language.md, "Steps"): carry the steps out on the
arm in use.

The motions are the procedure's (:func:`pointing.lang.procedure.plan`: the AL program and
the replay never disagree).  For each part that moves: to its approach, to its grasp, the
fingers close, back out along the approach, to the approach at its destination, in, the
fingers open, back out.  Every motion is planned and checked through the manipulator interface
as ``amove`` is (the obstacles of ``set obstacles``), and a live robot asks for each one's
confirmation.  The hand is the arm's simple gripper (:attr:`Manipulator.gripper_tcp`); in
the simulated workcell it really carries the scene's model of the part
(runtime/arms/carry.py), whose collision geometry is checked on the way.

The world model starts at step A and is set to each step as its motions are done.  The first
motion that cannot be made stops the replay: the error names the step, the part and why, and
the world is left at the last step completed (the arm cannot be put back, so neither is the
model: the statement keeps what it did, unlike every other failure).
"""
from __future__ import annotations

import numpy as np

from pointing.lang import procedure as P
from pointing.lang import steps as S
from pointing.lang.errors import PtrRuntimeError
from pointing.lang.values import Trans
from pointing.runtime import shaping as SH
from pointing.runtime.arms.base import ArmError
from pointing.runtime.steps_run import steps_of


#: How far a part put down may go into the table it rests on (m): contact, not a collision.
SINK = 0.001


class ReplayStopped(PtrRuntimeError):
    """A replay that stopped part-way: the session keeps the world at the last step done."""
    keep_world = True


def _range(session, a, b) -> list:
    have = steps_of(session)
    if len(have) < 2:
        raise PtrRuntimeError(f"replay needs two steps at least, and there "
                              f"{'is one' if len(have) == 1 else 'are none'}",
                              hint="step NAME records the world as it is; change it and record "
                                   "another")
    sa = S.find_step(have, str(a)) if a is not None else have[0]
    sb = S.find_step(have, str(b)) if b is not None else have[-1]
    ia, ib = have.index(sa), have.index(sb)
    if ib <= ia:
        raise PtrRuntimeError(f"replay goes forward, from a step to a later one: {sb.name} is "
                              f"step {ib + 1}, {sa.name} step {ia + 1}",
                              hint=f"replay {sb.name} {sa.name}" if ib < ia else
                              "name two different steps")
    return list(have[ia:ib + 1])


def apply_step(session, step) -> list[str]:
    """Set the world model to ``step``: each of its parts still in the world affixed and placed
    as the step has it.  Returns the parts that are not in the world (left out)."""
    w = session.world
    step = step.in_units(session.units)
    live = {n.id: n for n, _ in w.walk(w.root)}
    missing = []
    for p in step.parts:
        node = live.get(p.key)
        dad = w.root if p.dad is None else live.get(p.dad)
        if node is None or dad is None:
            missing.append(step.path(p.key))
            continue
        if node.dad is not dad or node.how != p.how:
            w.affix(node, dad, p.how)
        w.force_xf(node, p.xf)
    return missing


def _ancestors(step, key) -> list[str]:
    index = step.index()
    out = []
    while key is not None:
        p = index.get(key)
        if p is None:
            break
        out.append(p.pname)
        key = p.dad
    return out


def x_replay(session, st) -> None:
    seq = _range(session, st.a, st.b)
    if not session.has_arm:
        raise PtrRuntimeError("replay carries the steps out on the arm, and this session has none",
                              hint="run without --no-arm")
    arm = session.arm
    plans = P.plan(seq, session.units)
    missing = apply_step(session, seq[0])
    tcp_inv = np.linalg.inv(np.asarray(arm.gripper_tcp, float))
    carrier = arm.carrier()
    m = session.metres
    done = [seq[0].name]
    lines = [f"replay {seq[0].name} → {seq[-1].name} on {arm.name}:"]
    motions = 0
    for sp in plans:
        count = 0
        moved: dict[int, Trans] = {}     # what this step's carries have moved so far
        for c in sp.carries:
            if not c.moves:
                continue
            carried = (c.key, *c.riders)
            try:
                # the taught shapes as they stand now: the part and its riders in the hand
                SH.sync_obstacles(session, skip=carried, moved=moved)
                motions += _carry(session, arm, carrier, sp, c, tcp_inv, m)
            except ArmError as e:
                if carrier is not None:
                    carrier.release()
                    carrier.end()
                session.sync_arm()
                session.dirty = True
                where = ("; the world is left at step " + done[-1] +
                         (" (the last one completed)" if len(done) > 1 else " (where it started)"))
                raise ReplayStopped(
                    f"replay stopped in step {sp.after.name}, moving {c.path}: {e}{where}",
                    hint=_hint(e)) from None
            count += 1
            move = c.part_to * c.part_from.inverse()
            for k in carried:
                moved[k] = move * moved.get(k, Trans.identity())
        missing += apply_step(session, sp.after)
        session.sync_arm()
        done.append(sp.after.name)
        lines.append(f"  {sp.after.name}: {count} part{'s' if count != 1 else ''} moved")
    session.dirty = True
    lines[0] += f" {len(plans)} step{'s' if len(plans) != 1 else ''}, {motions} motions"
    if missing:
        shown = ", ".join(sorted(set(missing))[:6])
        lines.append(f"  not in the world, so not moved: {shown}")
    session.out("\n".join(lines))


def _hint(e: ArmError) -> str:
    if e.kind == "refused":
        return ("a script moves a live robot only when it is run with ptr run --allow-motion "
                "(each motion is still announced)")
    if e.kind == "collision":
        return ("teach a GRASP and an APPROACH under the part (the hand comes from the "
                "approach), or a step in between that goes round the obstacle")
    if e.kind == "unreachable":
        return "the arm cannot get there: a step in between, or the part within its reach"
    return ""


def _carry(session, arm, carrier, sp, c, tcp_inv, m) -> int:
    """The motions of one carry; returns how many were made.  Raises ArmError (its message
    saying which motion) at the first that cannot be made."""
    model = c.pname.lower() if carrier is not None and carrier.has(c.pname.lower()) else None

    def go(hand: Trans, what: str) -> None:
        M = hand.scaled(m).matrix() @ tcp_inv
        try:
            plan = arm.plan_to_pose(M)
            arm.execute(plan, confirm=session.confirm)
        except ArmError as e:
            raise ArmError(f"{what}: {e}", e.kind) from None
        session.sync_arm()
        session.redraw_view()          # the part carried, where the hand has it now
        if session.after_motion:
            session.after_motion()

    name = c.pname
    if model is not None:
        carrier.fetch(model)
    try:
        go(c.approach_from, f"the hand to {name}'s approach")
        go(c.hand_from, f"the hand to {name}'s grasp")
        if model is not None:
            carrier.grasp(model)
            for other in _ancestors(sp.before, c.old_dad) + _ancestors(sp.after, c.new_dad):
                carrier.allow(other.lower())
        go(c.approach_from, f"{name} out along its approach")
        go(c.approach_to, f"{name} to its approach at {c.path}")
        if model is not None:
            carrier.rest()                 # it may come to rest on the table …
        go(c.hand_to, f"{name} into place at {c.path}")
        if model is not None:
            sunk = carrier.sunk()          # … but not be pushed into it
            if sunk is not None and sunk[1] > SINK:
                raise ArmError(f"{name} into place at {c.path}: it would be "
                               f"{arm.length_text(sunk[1], 3)} into {sunk[0]}", "collision")
            carrier.release()
        go(c.approach_to, "the hand away from " + name)
    finally:
        if model is not None:
            carrier.end()
    return 6
