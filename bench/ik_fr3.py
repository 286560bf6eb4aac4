"""Inverse and forward kinematics of the Franka FR3 (7 joints) in the simulated workcell, beside
roboticstoolbox's C++ ``ik_LM`` on the same kinematics (the peer, the ``bench`` extra).

Targets: ARM (``fr3_link8``, the flange) at the forward kinematics of random joints inside the
FR3's limits (reachable by construction; collisions are not looked at).  Two seeds per target,
the same for every solver:

* near: the true joints perturbed by N(0, 5°) each, clipped to the limits;
* far: other random joints inside the limits.

Solvers:

* ours: ``SimulatedArm(arm=ArmSpec("fr3")).solve_ik(target, seed)`` (runtime/arms/ik_fast.py:
  Gauss-Newton pulled to the seed, compiled in runtime/arms/_chainik.c; the FR3's closed form
  with its redundancy q7 where that does not converge; Drake's SNOPT only if both fail);
* ours as any arm: the same arm with the generic solver (``FastIK``: the FR3's chain as any
  7-joint URDF arm without its closed form: the iteration, then seeded restarts);
* roboticstoolbox's ``ETS.ik_LM(target, q0=seed, tol=1e-16)`` (C++), the ETS built from the
  same chain (the joint placements of the plant's FR3, its mount, the flange), our limits as
  its ``qlim``;
* ours as any arm of 6 joints (far seeds only): bench/six_joint.urdf (a turning base, shoulder,
  elbow and an offset wrist of three joints), ``solve_ik`` beside ``ik_LM`` on the same chain;
* Drake's plain IK (far seeds only): ``InverseKinematics`` with a position constraint (a box of
  ±1e-6 in/√3 about the target) and an orientation constraint (1e-4°), the joint limits, the
  seed as the initial guess, ``Solve`` with its default solver and settings, once.

A solve counts only if verified: the plant's FK (Drake's, not ours) within 1e-6 inch and 1e-4°
of the target, every joint inside its limits.  Times are the CPU time of the whole call
(``time.process_time``), each target's least of three passes, ours and the peer's passes in
turns (so both see the same load); the figures are medians over the targets.

FK: the compiled chain's ``pose(q)`` (runtime/arms/_chainik.c, with its argument checks; what
the IK uses) beside pinocchio's own ``framesForwardKinematics`` + ``oMf[ARM].homogeneous`` on
the same model, per call, the least of seven runs each in turns; and ``arm_pose(q)`` (the
plant's, what a session prints) for reference.
"""
from __future__ import annotations

import math

import numpy as np

from .common import Figure, clock, cpu, median, percentile

POS_TOL = 1e-6 * 0.0254
ANG_TOL_DEG = 1e-4
NEAR_SIGMA = math.radians(5.0)
TURNS = 3
FK_RATIO = 2.0        # our FK per call over pinocchio's, at most


def _angle_deg(R: np.ndarray) -> float:
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return math.degrees(math.atan2(0.5 * float(np.linalg.norm(w)), 0.5 * (float(np.trace(R)) - 1.0)))


def _peer(kin, lo, hi, log):
    """roboticstoolbox's ETS of the same chain (None if it is not installed)."""
    try:
        import roboticstoolbox as rtb
    except ImportError:
        log("  roboticstoolbox-python is not installed (pip install -e '.[bench]'): no peer")
        return None
    model, ets = kin.model, None
    turns = (rtb.ET.Rx, rtb.ET.Ry, rtb.ET.Rz)
    for i in range(1, model.njoints):
        axis = np.asarray(model.joints[i].extract().axis, float)
        k = int(np.argmax(np.abs(axis)))
        if abs(axis[k] - 1.0) > 1e-12:
            log("  the chain's joints do not all turn about +x, +y or +z: no peer")
            return None
        e = rtb.ET.SE3(model.jointPlacements[i].homogeneous) * turns[k](jindex=i - 1)
        ets = e if ets is None else ets * e
    ets = ets * rtb.ET.SE3(model.frames[kin.frame].placement.homogeneous)
    ets.qlim = np.vstack([lo, hi])
    return ets


def _passes(solvers, cases):
    """({name: each case's least CPU time of TURNS passes}, {name: the first pass's answers}),
    the solvers' passes in turns."""
    times = {name: [math.inf] * len(cases) for name, _ in solvers}
    answers: dict[str, list] = {}
    for _ in range(TURNS):
        for name, fn in solvers:
            got = []
            for k, (T, seed) in enumerate(cases):
                t = cpu()
                got.append(fn(T, seed))
                times[name][k] = min(times[name][k], cpu() - t)
            answers.setdefault(name, got)
    return times, answers


def _verifier(cell, flange):
    """verified(q, T): the plant's FK of ``q`` (Drake's, not ours) within 1e-6 inch and 1e-4°
    of ``T``, every joint inside the limits."""
    plant = cell.plant
    ctx = plant.CreateDefaultContext()
    lo, hi = cell.joint_limits

    def verified(q, T) -> bool:
        if q is None or not np.all(np.isfinite(q)):
            return False
        plant.SetPositions(ctx, q)
        A = flange.CalcPoseInWorld(ctx).GetAsMatrix4()
        return (float(np.linalg.norm(A[:3, 3] - T[:3, 3])) <= POS_TOL
                and _angle_deg(T[:3, :3].T @ A[:3, :3]) <= ANG_TOL_DEG
                and bool(np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)))
    return verified


def _six_joint(quick: bool, log) -> list[Figure]:
    """Any arm of 6 joints (bench/six_joint.urdf, the generic solver) from far seeds beside
    ``ik_LM`` on the same chain."""
    from pathlib import Path

    from pointing.runtime.arms.base import ArmError
    from pointing.runtime.arms.sim import SimulatedArm
    from pointing.runtime.arms.workcell import ArmSpec

    cell = SimulatedArm(arm=ArmSpec(str(Path(__file__).with_name("six_joint.urdf"))))
    lo, hi = cell.joint_limits
    peer = _peer(cell._kin, lo, hi, log)
    verified = _verifier(cell, cell._arm_frame)

    def ours(T, seed):
        try:
            return cell.solve_ik(T, seed)
        except ArmError:
            return None

    rng = np.random.default_rng(275)
    cases = [(np.array(cell.arm_pose(rng.uniform(lo, hi))), rng.uniform(lo, hi))
             for _ in range(50 if quick else 1000)]
    solvers = [("ours", ours)]
    if peer is not None:
        solvers.append(("rtb", lambda T, seed: np.array(peer.ik_LM(T, q0=seed, tol=1e-16).q,
                                                        dtype=float)))
    for _, fn in solvers:     # warm up
        fn(*cases[0])
    times, answers = _passes(solvers, cases)
    rec = {}
    for name, ts in times.items():
        ok = sum(verified(q, T) for q, (T, _) in zip(answers[name], cases))
        rec[name] = (ok, len(ts), median(ts) * 1e6, percentile(ts, 90) * 1e6)
        log(f"  6-joint arm IK far seed, {name}: verified {ok}/{len(ts)}, median "
            f"{rec[name][2]:.1f} µs, 90th pct {rec[name][3]:.1f} µs (CPU)")
    ok, m, med, p90 = rec["ours"]
    figs = [Figure("ik_fr3", "any arm (6-joint URDF) IK far seed: verified (%)", 100.0 * ok / m,
                   "%", (">=", 99.9), fmt="{:.1f}", shown_target=f">= 99.9 of {m}",
                   extra={"ok": ok, "n": m})]
    if "rtb" in rec:
        r_ok, r_m, r_med, r_p90 = rec["rtb"]
        figs.append(Figure("ik_fr3", "any arm (6-joint URDF) IK far seed: median (µs, CPU)", med,
                           "µs", ("<=", r_med), fmt="{:.1f}",
                           shown_target=f"<= ik_LM's {r_med:.1f} (90th pct ours {p90:.0f}, "
                                        f"ik_LM {r_p90:.0f}; ik_LM verified {r_ok}/{r_m})"))
    return figs


def _fk(log, cell, kin, qs) -> list[Figure]:
    import pinocchio as pin

    model, data, frame = kin.model, kin.model.createData(), kin.frame

    def theirs(q):
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[frame].homogeneous

    for q in qs[:20]:
        assert np.abs(theirs(q) - cell.arm_pose(q)).max() < 1e-12

    def per_call(fn):
        t = cpu()
        for q in qs:
            fn(q)
        return (cpu() - t) / len(qs)

    for q in qs[:20]:
        assert np.abs(kin.pose(q) - cell.arm_pose(q)).max() < 1e-12
    ours, peer, plant = [], [], []
    for _ in range(7):
        ours.append(per_call(kin.pose))
        peer.append(per_call(theirs))
        plant.append(per_call(cell.arm_pose))
    o, p, d = min(ours) * 1e6, min(peer) * 1e6, min(plant) * 1e6
    log(f"  FR3 FK: the compiled chain {o:.2f} µs, pinocchio {p:.2f} µs, arm_pose (the plant) "
        f"{d:.2f} µs a call (CPU)")
    return [Figure("ik_fr3", "FR3 FK, the compiled chain (µs, CPU)", o, "µs", ("<=", FK_RATIO * p),
                   fmt="{:.2f}", shown_target=f"<= {FK_RATIO:.0f} x pinocchio's {p:.2f}"),
            Figure("ik_fr3", "FR3 FK, arm_pose on the plant (µs, CPU)", d, "µs", None,
                   fmt="{:.2f}", shown_target="(what a session prints: the plant's last bits)")]


def ik_fr3(quick: bool, log) -> list[Figure]:
    from pydrake.math import RotationMatrix
    from pydrake.multibody.inverse_kinematics import InverseKinematics
    from pydrake.solvers import Solve

    from pointing.runtime.arms.base import ArmError
    from pointing.runtime.arms.ik_fast import FastIK
    from pointing.runtime.arms.sim import SimulatedArm
    from pointing.runtime.arms.workcell import ArmSpec

    n = 50 if quick else 1000
    t = clock()
    cell = SimulatedArm(arm=ArmSpec("fr3"))
    log(f"  SimulatedArm(arm=ArmSpec('fr3')) built in {clock() - t:.2f} s "
        f"({type(cell._kin).__name__})")
    generic = SimulatedArm(arm=ArmSpec("fr3"))      # the same arm, as any 7-joint arm
    k = generic._kin
    generic._kin_made = FastIK(k.model, k.frame, k.lower, k.upper, k.weights)  # _kin's own store
    plant, flange = cell.plant, cell.plant.GetFrameByName("fr3_link8")
    world = plant.world_frame()
    lo, hi = cell.joint_limits
    peer = _peer(cell._kin, lo, hi, log)
    ctx = plant.CreateDefaultContext()

    def drake_fk(q):
        plant.SetPositions(ctx, q)
        return flange.CalcPoseInWorld(ctx).GetAsMatrix4()

    verified = _verifier(cell, flange)

    def ours(T, seed):
        try:
            return cell.solve_ik(T, seed)
        except ArmError:
            return None

    def any_arm(T, seed):
        try:
            return generic.solve_ik(T, seed)
        except ArmError:
            return None

    def theirs(T, seed):
        return np.array(peer.ik_LM(T, q0=seed, tol=1e-16).q, dtype=float)

    def plain(T, seed):
        ik = InverseKinematics(plant, with_joint_limits=True)
        box = POS_TOL / math.sqrt(3.0)
        ik.AddPositionConstraint(flange, np.zeros(3), world, T[:3, 3] - box, T[:3, 3] + box)
        ik.AddOrientationConstraint(world, RotationMatrix(T[:3, :3]), flange, RotationMatrix(),
                                    math.radians(ANG_TOL_DEG))
        prog = ik.get_mutable_prog()
        prog.SetInitialGuess(ik.q(), seed)
        result = Solve(prog)
        return result.GetSolution(ik.q())

    rng = np.random.default_rng(274)
    q0 = rng.uniform(lo, hi)                       # warm every solver up once
    ours(drake_fk(q0), q0)
    any_arm(drake_fk(q0), q0)
    plain(drake_fk(q0), q0)
    if peer is not None:
        theirs(drake_fk(q0), q0)
    figs = _fk(log, cell, cell._kin, [rng.uniform(lo, hi) for _ in range(500 if quick else 3000)])
    for mode in ("near", "far"):
        cases = []
        for _ in range(n):
            q_true = rng.uniform(lo, hi)
            seed = (np.clip(q_true + rng.normal(0, NEAR_SIGMA, 7), lo, hi) if mode == "near"
                    else rng.uniform(lo, hi))
            cases.append((drake_fk(q_true), seed))
        solvers = ([("ours", ours), ("any arm", any_arm)]
                   + ([("rtb", theirs)] if peer is not None else []))
        times, answers = _passes(solvers, cases)
        if mode == "far":
            times["plain"], answers["plain"] = [], []
            for T, seed in cases[: max(50, n // 5)]:
                t = cpu()
                answers["plain"].append(plain(T, seed))
                times["plain"].append(cpu() - t)
        rec = {}
        for name, ts in times.items():
            ok = sum(verified(q, T) for q, (T, _) in zip(answers[name], cases))
            m = len(ts)
            rec[name] = (ok, m, median(ts) * 1e6, percentile(ts, 90) * 1e6)
            log(f"  FR3 IK {mode} seed, {name}: verified {ok}/{m}, median {rec[name][2]:.1f} µs, "
                f"90th pct {rec[name][3]:.1f} µs (CPU)")
        ok, m, med, p90 = rec["ours"]
        figs.append(Figure("ik_fr3", f"FR3 IK {mode} seed, ours: verified (%)", 100.0 * ok / m, "%",
                           (">=", 99.9), fmt="{:.1f}", shown_target=f">= 99.9 of {m}",
                           extra={"ok": ok, "n": m}))
        if "rtb" in rec:
            r_ok, r_m, r_med, r_p90 = rec["rtb"]
            figs.append(Figure("ik_fr3", f"FR3 IK {mode} seed, ours: median (µs, CPU)", med, "µs",
                               ("<=", r_med), fmt="{:.1f}",
                               shown_target=f"<= ik_LM's {r_med:.1f} (90th pct ours {p90:.0f}, "
                                            f"ik_LM {r_p90:.0f}; ik_LM verified {r_ok}/{r_m})"))
        else:
            figs.append(Figure("ik_fr3", f"FR3 IK {mode} seed, ours: median (µs, CPU)", med, "µs",
                               None, fmt="{:.1f}", shown_target="(no peer installed)"))
        ok, m, med, p90 = rec["any arm"]
        figs.append(Figure("ik_fr3", f"any arm (FR3 chain) IK {mode} seed: verified (%)",
                           100.0 * ok / m, "%", (">=", 99.9), fmt="{:.1f}",
                           shown_target=f">= 99.9 of {m}", extra={"ok": ok, "n": m}))
        if "rtb" in rec:
            r_med = rec["rtb"][2]
            figs.append(Figure("ik_fr3", f"any arm (FR3 chain) IK {mode} seed: median (µs, CPU)",
                               med, "µs", ("<=", r_med), fmt="{:.1f}",
                               shown_target=f"<= ik_LM's {r_med:.1f} (90th pct ours {p90:.0f})"))
        if "plain" in rec:
            d_ok, d_m, d_med, _ = rec["plain"]
            figs.append(Figure("ik_fr3", f"FR3 IK {mode} seed, Drake plain IK: median (µs, CPU)",
                               d_med, "µs", None, fmt="{:.0f}",
                               shown_target=f"(verified {d_ok}/{d_m}; reference)"))
    return figs + _six_joint(quick, log)
