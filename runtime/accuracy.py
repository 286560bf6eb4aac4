"""The session's side of fits, ``construct AB``, ``calibrate``, evidence and ``refit``.

Extensions (docs/language.md, "Fits", "The pointer, from several poses", "Evidence").  The
math is :mod:`pointing.lang.fits`; the evidence records :mod:`pointing.lang.evidence`.  These
functions are the interpreter's methods for the new statements (``Session._x_Fit`` …) and
the hooks the interpreter calls where values gain evidence (a fetch of ``|pointer``,
``dpart``, ``vtrans``, ``construct``) and where nodes keep it (a store).  Everything runs
inside the session's transaction: a failure raises before anything is changed, or is rolled
back with the statement.
"""
from __future__ import annotations

import math
import time

import numpy as np

from pointing.lang import ast as A
from pointing.lang import fits
from pointing.lang.errors import PtrRuntimeError, PtrTypeError
from pointing.lang.evidence import (Calibration, Evidence, NodeEvidence, Pointing, Stats,
                                    pointings, recompute)
from pointing.lang.tree import INDEPENDENT, SYSTEM
from pointing.lang.values import Trans, Vector, construct as memo_construct, distance, type_name


def now() -> str:
    t = time.time()
    return time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(t)) + f".{int(t % 1 * 1000):03d}Z"


def _g(x: float) -> str:
    return f"{x:.4g}"


# -- values gain evidence -----------------------------------------------------------------
def _pointer_m(session) -> np.ndarray:
    return session._to_matrix(session.node_pointer.xf)


def pointing_now(session) -> Pointing:
    """The arm's joints now, POINTER's XF now (metres), the time."""
    q = np.asarray(session.arm.q, float)
    P = _pointer_m(session)
    return Pointing(tuple(float(x) for x in q),
                    tuple(float(x) for x in P[:3, :3].ravel()) + tuple(float(x) for x in P[:3, 3]),
                    now())


def with_pointing(session, t: Trans) -> Trans:
    """``|pointer`` as a value carries the pointing it came from (when POINTER is where the
    system put it: affixed to ARM)."""
    p = session.node_pointer
    if p.dad is not session.node_arm or p.how == INDEPENDENT:
        return t
    return t.with_ev(Evidence("pointer", pointing=pointing_now(session)))


def keep_evidence(op: str, arg, result):
    """``dpart`` and ``vtrans`` keep their operand's evidence."""
    ev = getattr(arg, "ev", None)
    if ev is not None and op in ("dpart", "vtrans"):
        return result.with_ev(Evidence(op, (ev,)))
    return result


def _input_ev(session, v) -> Evidence:
    if v.ev is not None:
        return v.ev
    return Evidence("literal", literal=tuple(float(x) for x in v.v * session.metres))


def _stats(session, f: fits.FitResult, n: int) -> Stats:
    m = session.metres
    return Stats(n, f.rms * m, f.max * m, f.dof,
                 None if f.origin_err is None else f.origin_err * m, f.axes_err_deg,
                 None if f.radius is None else f.radius * m)


def report(session, what: str, st: Stats, n: int) -> str:
    """The typeout of a fit's own error, in the session's units."""
    u, m = session.units, session.metres
    if st.dof == 0:
        return (f"{what}: {n} point{'s' if n > 1 else ''}, the minimum: no redundancy "
                f"(no residuals, no predicted error)")
    text = f"{what}: {n} points, residuals rms {_g(st.rms / m)}, max {_g(st.max / m)} {u}"
    if st.origin_err is not None:
        text += f"; predicted error (1σ): origin {_g(st.origin_err / m)} {u}"
        if what.split()[1:2] != ["point"]:
            text += f", axes {_g(st.axes_err_deg)}°"
    if st.radius is not None:
        text += f"; radius {_g(st.radius / m)} {u}"
    return text


def construct(session, s2, s1, s0, axes: str | None):
    """``construct`` / ``construct AB``: the memo's construct (exactly) for ``zx``, with its
    evidence and the statement that three points give no redundancy."""
    for v in (s2, s1, s0):
        if v.kind != "vector":
            raise PtrTypeError("construct needs three vectors, got "
                               + ", ".join(type_name(x) for x in (s2, s1, s0)))
    if axes in (None, "zx"):
        t = memo_construct(s2, s1, s0)
    else:
        try:
            f = fits.construct(np.array([s2.v, s1.v, s0.v]), axes)
        except fits.FitError as e:
            raise PtrRuntimeError(f"construct {axes}: {e}") from None
        t = Trans(f.R, f.p)
    name = "construct" + (f" {axes}" if axes else "")
    ev = Evidence("construct", tuple(_input_ev(session, v) for v in (s2, s1, s0)),
                  (axes or "zx",), stats=Stats(3, 0.0, 0.0, 0))
    session.out(f"{name}: three points give no redundancy (no residuals, no predicted error)")
    return t.with_ev(ev)


# -- fit --------------------------------------------------------------------------------------
def x_fit(self, st: A.Fit) -> None:
    reg = self._target(st)
    counts = []
    for a in st.counts:
        c = self._atom(a)
        if c != int(c) or c < 1:
            raise PtrRuntimeError("a count of points is a whole number ≥ 1", a.pos)
        counts.append(int(c))
    n = sum(counts)
    what = f"fit {st.kind}"
    have = len(self.stacks[reg])
    if have < n:   # the checker's words
        raise PtrRuntimeError(f"{what} needs {n} vectors on {reg}:, which has {have}")
    vals = self.stacks[reg][-n:]
    for i, v in enumerate(reversed(vals)):
        if not isinstance(v, Vector):
            raise PtrTypeError(f"{what} pops {n} vectors; {reg}:[{i}] is a {type_name(v)}",
                               hint="record pushes the pointer's tip as a vector")
    Rref = self.world.abs_loc(self.cursor("R")).R
    axes = st.axes or "zx"
    try:
        f = fits.fit(st.kind, np.array([v.v for v in vals]), Rref=Rref,
                     counts=counts if st.kind == "frame" else None, axes=axes)
    except fits.FitError as e:
        raise PtrRuntimeError(f"{what} {' '.join(map(str, counts))}: {e}") from None
    stats = _stats(self, f, n)
    ev = Evidence("fit", tuple(_input_ev(self, v) for v in vals),
                  (st.kind, tuple(counts), axes, tuple(float(x) for x in Rref.ravel())),
                  stats=stats)
    for _ in range(n):
        self.pop(reg)
    self.push(reg, Trans(f.R, f.p, ev=ev))
    self.last_fit = f
    self.out(report(self, what, stats, n))


# -- stores keep evidence -------------------------------------------------------------------
def after_store(session, node, v, mode: str) -> None:
    """A node stored from a value with evidence keeps it; any other store forgets what the
    node had (it no longer describes the location).  A store into POINTER replaces its
    calibration."""
    ev = getattr(v, "ev", None)
    if node is session.node_pointer or ev is None or ev.op == "literal":
        if node.evidence is not None:
            session.world.set_evidence(node, None)
        return
    session.world.set_evidence(node, NodeEvidence(mode, ev, now()))


# -- show -------------------------------------------------------------------------------------
def _joints_text(session, q) -> str:
    kinds = getattr(session.arm, "joint_kinds", None) if session.has_arm else None
    if kinds is not None and len(kinds) == len(q):
        vals = [math.degrees(x) if k == "revolute" else x / session.metres for x, k in zip(q, kinds)]
    elif len(q) == 6:
        vals = session.joints_user(q)
    else:
        vals = list(q)
    return " ".join(_g(x) for x in vals)


def _pointer_text(session, p: Pointing) -> str:
    t = session._to_trans(p.pointer_matrix())
    return t.typeout(digits=4)


def _describe(ev: Evidence) -> str:
    if ev.op == "fit":
        kind, counts = ev.params[0], ev.params[1]
        extra = f" ({' '.join(map(str, counts))}, {ev.params[2]})" if kind == "frame" else ""
        return f"fit {kind} of {sum(counts)} points{extra}"
    if ev.op == "construct":
        return "construct" + ("" if ev.params[0] == "zx" else f" {ev.params[0]}") + " of 3 points"
    if ev.op in ("dpart", "vtrans"):
        return f"{ev.op} of " + _describe(ev.inputs[0])
    if ev.op == "pointer":
        return "a pointing"
    return "a value"


def evidence_lines(session, node) -> list[str]:
    """What ``show`` says of a node's evidence (or POINTER's calibration)."""
    ne = node.evidence
    u, m = session.units, session.metres
    if isinstance(ne, Calibration):
        tip = Vector(np.array(ne.tip) / m).typeout(digits=6)
        return [f"  calibrated by calibrate {ne.n} at {ne.time}: tip {tip} in ARM's frame",
                f"    residuals mean {_g(ne.mean / m)}, max {_g(ne.max / m)} {u}; "
                f"leave-one-out predicted tip error {_g(ne.loo / m)} {u}"]
    if not isinstance(ne, NodeEvidence):
        return []
    ev = ne.ev
    how = "absolute" if ne.mode == "abs" else "relative (XF)"
    lines = [f"  evidence: {_describe(ev)}, stored {how} at {ne.time}"]
    st = ev.stats
    if st is not None:
        lines.append("    " + report(session, _describe(ev).split(" of ")[0], st, st.n)
                     .split(": ", 1)[1])
    for i, p in enumerate(pointings(ev), 1):
        lines.append(f"    pointing {i} at {p.time}: joints {_joints_text(session, p.q)}; "
                     f"POINTER {_pointer_text(session, p)}")
    return lines


# -- calibrate ----------------------------------------------------------------------------------
def x_calibrate(self, st: A.Calibrate) -> None:
    n = self._atom(st.count)
    if n != int(n) or n < 4:
        raise PtrRuntimeError("calibrate takes the number of touches, a whole number ≥ 4",
                              st.count.pos)
    n = int(n)
    arm = self.arm                      # NoArm raises here: no arm, nothing to calibrate
    queued = self.queue[:n]
    points = {(a.frame, tuple(np.round(a.offset_m, 12))) for a in queued if a.kind == "touch"}
    if len(points) > 1:
        raise PtrRuntimeError(f"calibrate {n} touches one point from several directions; the "
                              f"queued touches name {len(points)} different points",
                              hint="hand touch FRAME from v dx dy dz, the same FRAME (and "
                                   "offset) each time")
    if len(self.queue) < n and not (self.interactive and self.jog_hook is not None):
        raise PtrRuntimeError(f"calibrate {n} carries out {n} touches, but {len(self.queue)} "
                              f"{'is' if len(self.queue) == 1 else 'are'} queued",
                              hint="queue them first: hand touch FRAME from v dx dy dz, once "
                                   "for each direction")
    believed = _pointer_m(self)
    direction = believed[:3, 3] if np.linalg.norm(believed[:3, 3]) > 1e-9 else None
    # the directions the person was asked for can be checked before anything moves
    given = [a.direction for a in queued if a.kind == "touch" and a.direction is not None]
    if len(given) == n:
        frame_R = self._arm_call(lambda: arm.frame_pose(queued[0].frame))[:3, :3]
        dirs = [frame_R @ d for d in given]
        for i in range(n):
            for j in range(i + 1, n):
                ang = math.degrees(math.acos(max(-1.0, min(1.0, float(dirs[i] @ dirs[j])))))
                if ang < 20.0:
                    raise PtrRuntimeError(
                        f"calibrate {n}: touches {i + 1} and {j + 1} come from directions only "
                        f"{ang:.1f}° apart; every two must differ by at least 20°",
                        hint="approach the point from more different directions")
    poses, pts = [], []
    for _ in range(n):      # each touch is a free: the queued action, or the person guides
        self._x_Free(A.Free(pos=st.pos, via=st.via))
        q = np.asarray(arm.q, float)
        poses.append(np.asarray(arm.arm_pose(q), float))
        pts.append(pointing_now(self))
    try:
        r = fits.calibrate_tcp(poses, direction=direction)
    except fits.FitError as e:
        raise PtrRuntimeError(f"calibrate {n}: {e}") from None
    old = self.node_pointer.xf
    tip_u = self._from_si(r.tip)
    self.world.set_xf(self.node_pointer, Trans(old.R, tip_u))
    cal = Calibration(tuple(float(x) for x in r.tip), n, float(r.residuals.mean()),
                      float(r.residuals.max()), r.loo_rms, now(), tuple(pts))
    self.world.set_evidence(self.node_pointer, cal)
    self.last_calibration = r
    self.sync_arm()
    u, m = self.units, self.metres
    self.out(f"calibrate {n}: POINTER's tip is {Vector(tip_u).typeout(digits=6)} in ARM's frame; "
             f"residuals mean {_g(cal.mean / m)}, max {_g(cal.max / m)} {u}; leave-one-out "
             f"predicted tip error {_g(cal.loo / m)} {u}")
    self.dirty = True


def load_calibration(self, cal, path) -> None:
    """A model saved with a calibration brings it back: POINTER's tip is the saved one."""
    if not isinstance(cal, Calibration) or not self.has_arm:
        return
    old = self.node_pointer.xf
    tip_u = self._from_si(np.array(cal.tip))
    self.world.set_xf(self.node_pointer, Trans(old.R, tip_u))
    self.world.set_evidence(self.node_pointer, cal)
    self.sync_arm()
    self.out(f"POINTER: the calibration saved in {path} (calibrate {cal.n} at {cal.time}): "
             f"tip {Vector(tip_u).typeout(digits=6)} in ARM's frame; leave-one-out predicted "
             f"tip error {_g(cal.loo / self.metres)} {self.units}")


# -- refit --------------------------------------------------------------------------------------
def x_refit(self, st: A.Refit) -> None:
    root = self.node(st.spec) if st.spec is not None else self.cursor("N")
    w = self.world
    nodes = [n for n, _ in w.walk(root)]
    with_ev = [n for n in nodes if isinstance(n.evidence, NodeEvidence) and not n.flags & SYSTEM]
    if not with_ev:
        self.out(f"refit {w.path(root)}: no node here has evidence (locations stored from "
                 "record, construct or a fit)")
        return
    arm = self.arm
    pointer = _pointer_m(self)
    dof = len(np.asarray(arm.q))

    def pose(p: Pointing):
        if len(p.q) != dof:
            raise PtrRuntimeError(f"refit: a pointing was made with an arm of {len(p.q)} joints; "
                                  f"this one has {dof}")
        return np.asarray(arm.arm_pose(np.array(p.q)), float) @ pointer

    before = {n.id: w.abs_loc(n) for n in nodes}
    for node in with_ev:          # pre-order: a father before his sons
        ne = node.evidence
        try:
            M = recompute(ne.ev, pose)
        except fits.FitError as e:
            raise PtrRuntimeError(f"refit: {node.pname}: {e}") from None
        if M.shape != (4, 4):
            continue
        value = self._to_trans(M)
        if ne.mode == "rel" or node.how == INDEPENDENT or node.dad is None:
            w.force_xf(node, value)
        else:
            w.force_xf(node, w.abs_loc(node.dad).inverse() * value)
    lines = [f"refit {w.path(root)}: {len(with_ev)} node{'s' if len(with_ev) != 1 else ''} "
             f"from evidence, with POINTER at {self.node_pointer.xf.typeout(digits=4)}"]
    width = max(len(n.pname) for n in nodes)
    for n in nodes:
        d, ang = distance(before[n.id], w.abs_loc(n))
        d, ang = (d if d > 1e-9 else 0.0), (ang if ang > 1e-7 else 0.0)  # below the rounding
        has = n in with_ev
        if has or d > 1e-9 or ang > 1e-7:
            why = "" if has else "  (moved with its father)"
            lines.append(f"  {n.pname.ljust(width)}  moved {_g(d)} {self.units}, {_g(ang)}°{why}")
    self.out("\n".join(lines))
    self.dirty = True
