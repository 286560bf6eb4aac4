"""``hand touch X; record`` in a session, the Stanford arm's and the FR3's (issue #30): the CPU
time of the one statement, as the simulated person finds a way to hold the pointer at X (the
pointer straight down if that is clear of everything, else tilted, turned about its axis) and
the session records the touch.

Each touch starts from the same joints (the arm after ``hand touch fiducial; setfid``), so that
every pass does the same work; a touch's time is its least of three passes (CPU,
``time.process_time``), the figure the median over the touches.  The touches are the scene's
frames and points near them, among them some whose straight-down pointer collides with the
part (then the tilted ones are tried).  A touch the arm cannot make (out of the FR3's reach)
is counted, not timed.  ``--quick``: the first five touches, two passes.

The same touches (the FR3's): :func:`same_touches` runs ``touch_q`` beside the former loop
(:func:`former_touch`: before runtime/arms/touch_any.py, a new SNOPT program for each
optimisation, the polish in numpy on the plant) on points about the scene's parts and random
reachable ones, and measures how far SNOPT's own answer moves when its starts move by 1e-9 or
its tolerances are tightened to 1e-10: the bound within which two answers are the same touch.
"""
from __future__ import annotations

import numpy as np

from .common import Figure, cpu, median

TOUCHES = ("bracket", "bracket v 0 0 1", "bracket v 1 0 0", "bracket::bore", "bracket::handle",
           "beam", "beam v 0 0 1", "beam::bore", "bolt", "bolt::grasp")
TARGET_MS = 5.0
PASSES = 3


def _arm_touches(label: str, arm, log, quick: bool) -> list[Figure]:
    from pointing.runtime.session import Session

    out: list = []
    s = Session(arm=arm, out=out.append, note=out.append, warn=out.append)
    errors: list = []
    s.run_text("hand touch fiducial; setfid\n", "bench.ptr", on_error=errors.append)
    if errors:
        raise RuntimeError(f"{label}: the calibration failed: {errors[0]}")
    start = arm.q.copy()
    times, failed = [], []
    for text in TOUCHES[:5] if quick else TOUCHES:
        best, ok = None, True
        for _ in range(2 if quick else PASSES):
            arm.person_moves_to(start)
            s.run_text("", "bench.ptr")      # (the session reads the arm's joints back)
            errs: list = []
            t = cpu()
            s.run_text(f"hand touch {text}; record\n", "bench.ptr", on_error=errs.append)
            dt = cpu() - t
            if errs:
                ok = False
                break
            best = dt if best is None else min(best, dt)
        if ok:
            times.append(best)
            log(f"  {label}: hand touch {text}; record: {best * 1e3:.2f} ms (CPU)")
        else:
            failed.append(text)
            log(f"  {label}: hand touch {text}: not made ({str(errs[0]).splitlines()[0]})")
    med = median(times) * 1e3
    return [Figure("touch", f"{label}: hand touch X; record, median (ms, CPU)", med, "ms",
                   ("<=", TARGET_MS), fmt="{:.2f}",
                   shown_target=f"<= {TARGET_MS:g} (max {max(times) * 1e3:.1f}; "
                                f"{len(times)} made, {len(failed)} out of reach)",
                   extra={"made": len(times), "not_made": failed})]


#: The random reachable touches of :func:`same_touches` (``--quick``: 50).
SAME = 500


def former_solve_touch(ik, point, direction, offset, seed, restarts=2, jitter=None,
                       options=None):
    """``DrakeIK.solve_touch`` before runtime/arms/touch_any.py: a new program for each
    optimisation (the same polish); ``jitter`` (a generator) moves each start by N(0, 1e-9),
    ``options`` replaces SNOPT's."""
    u = offset / np.linalg.norm(offset)

    def task(k):
        k.AddPositionCost(ik.world, point, ik.frame, offset, np.eye(3))
        k.AddAngleBetweenVectorsCost(ik.world, direction, ik.frame, u, 1.0)

    saved = ik._options
    if options is not None:
        ik._options = options
    try:
        for start in ik._starts(seed, restarts):
            if jitter is not None:
                start = start + jitter.normal(0.0, 1e-9, len(start))
            q = ik._optimise(task, start, seed, True)
            if q is None:
                continue
            q = ik._optimise(task, q, None, True)
            if q is None:
                continue
            polished = ik.polish_touch(q, point, direction, offset, u)
            if polished is not None:
                return polished
        return None
    finally:
        ik._options = saved


def former_touch(arm, point, directions):
    """``touch_q``'s loop before (any arm but the Stanford arm): (joints, direction) or the
    error's text."""
    offset = arm._tip_offset
    seen, blocked = False, []
    for d in directions:
        q = former_solve_touch(arm._ik, point, d, offset, arm._q)
        if q is None:
            continue
        seen = True
        pairs = arm.collision_pairs(q)
        if not pairs:
            return q, d
        blocked = blocked or pairs
    if not seen:
        return (f"cannot touch {arm.point_text(point)}: the pointer tip cannot reach it within "
                "the joint limits")
    return f"cannot touch {arm.point_text(point)}: every way of reaching it collides " \
           f"({arm._pair_text(blocked)})"


def touch_points(arm, rng, n_random: int) -> list:
    """Points on and just above the scene's frames (where the shaft meets the parts), then
    ``n_random`` random reachable ones (the tip at random joints inside the limits)."""
    frames = arm.scene_frames()
    lo, hi = arm.joint_limits
    out = []
    for name in sorted(frames):
        for dz in (0.0, 0.01, 0.03):
            out.append(frames[name][:3, 3] + np.array([0.0, 0.0, dz]) + rng.normal(0, 0.005, 3))
    tip = arm._tip_offset
    for _ in range(n_random):
        T = arm.arm_pose(rng.uniform(lo, hi))
        out.append(T[:3, 3] + T[:3, :3] @ tip)
    return out


def turn_about(arm, qa, qb) -> float:
    """The turn (rad) about the pointer between the flange's orientations at qa and qb."""
    from pointing.runtime.kinematics import rot_log

    u = arm._tip_offset / np.linalg.norm(arm._tip_offset)
    Ra, Rb = arm.arm_pose(qa)[:3, :3], arm.arm_pose(qb)[:3, :3]
    return abs(float(rot_log(Ra.T @ Rb) @ u))


def same_touches(arm, n_random: int, log) -> dict:
    """touch_q against the former loop, and SNOPT's own answer moved, on the scene's points and
    ``n_random`` random reachable ones, each from current joints near home."""
    from pydrake.solvers import SolverOptions

    from pointing.runtime.arms.base import ArmError

    rng, jit = np.random.default_rng(30), np.random.default_rng(9)
    ik = arm._ik
    tight = SolverOptions()
    sid = ik._solver.solver_id()
    tight.SetOption(sid, "Major feasibility tolerance", 1e-10)
    tight.SetOption(sid, "Major optimality tolerance", 1e-10)
    home, (lo, hi) = arm.home_q, arm.joint_limits
    dirs = list(arm._touch_directions())
    r = {"made": 0, "errors": 0, "new_joints": 0.0, "new_turn": 0.0, "own_joints": 0.0,
         "own_turn": 0.0, "own_n": 0}
    own: list[float] = []
    for point in touch_points(arm, rng, n_random):
        start = np.clip(home + rng.normal(0.0, 0.2, len(home)), lo, hi)
        if arm.in_collision(start):
            start = home
        arm.set_q(start)
        old = former_touch(arm, point, dirs)
        try:
            new = arm.touch_q(point)
        except ArmError as exc:
            if not isinstance(old, str) or str(exc) != old:
                raise AssertionError(f"a different outcome at {point}: {exc} / {old}")
            r["errors"] += 1
            continue
        if isinstance(old, str):
            raise AssertionError(f"a different outcome at {point}: a touch / {old}")
        q_old, d = old
        r["made"] += 1
        r["new_joints"] = max(r["new_joints"], float(np.abs(new - q_old).max()))
        r["new_turn"] = max(r["new_turn"], turn_about(arm, new, q_old))
        for kw in ({"jitter": jit}, {"options": tight}):   # SNOPT's own answer, moved
            q = former_solve_touch(ik, point, d, arm._tip_offset, arm._q, **kw)
            if q is not None:
                r["own_n"] += 1
                own.append(float(np.abs(q - q_old).max()))
                r["own_joints"] = max(r["own_joints"], own[-1])
                r["own_turn"] = max(r["own_turn"], turn_about(arm, q, q_old))
    arm.set_q(home)
    r["own_median"] = median(own) if own else 0.0
    log(f"  FR3 same touches: {r['made']} made, {r['errors']} the same error; touch_q against "
        f"the former loop: joints {r['new_joints']:.1e} rad, turn {r['new_turn']:.1e} rad; "
        f"SNOPT's own answer moved (starts ±1e-9, tolerance 1e-10; {r['own_n']}): joints "
        f"median {r['own_median']:.1e}, max {r['own_joints']:.1e} rad, turn max "
        f"{r['own_turn']:.1e} rad")
    return r


def touch(quick: bool, log) -> list[Figure]:
    from pointing.runtime.arms.sim import SimulatedArm
    from pointing.runtime.arms.workcell import ArmSpec

    figs = _arm_touches("Stanford arm", SimulatedArm(), log, quick)
    fr3 = SimulatedArm(arm=ArmSpec("fr3"))
    figs += _arm_touches("FR3", fr3, log, quick)
    r = same_touches(fr3, 50 if quick else SAME, log)
    figs.append(Figure("touch", "FR3: touch_q against the former loop, largest joint difference "
                       "(rad)", r["new_joints"], "rad", ("<=", r["own_median"]), fmt="{:.1e}",
                       shown_target=f"<= SNOPT's own move, median {r['own_median']:.1e} "
                                    f"(max {r['own_joints']:.1e}; turn {r['new_turn']:.1e} "
                                    f"against {r['own_turn']:.1e}; {r['made']} touches, "
                                    f"{r['errors']} errors alike)",
                       extra=r))
    return figs
