"""Inverse kinematics of the Franka FR3 (7 joints) in the simulated workcell, from far seeds.

Targets: ARM (``fr3_link8``, the flange) at the forward kinematics of random joints inside the
FR3's limits (reachable by construction; collisions are not looked at).  Each target's seed is
other random joints inside the limits (a far seed), the same for both solvers:

* ours: ``SimulatedArm(arm=ArmSpec("fr3")).solve_ik(target, seed)`` (runtime/arms/ik.py:
  Drake's InverseKinematics + SNOPT at tolerances 1e-8 in the cost formulation with a pull to
  the seed, Newton-polished, verified, up to 40 seeded restarts);
* Drake's plain IK: ``InverseKinematics`` with a position constraint (a box of ±1e-6 in/√3 about
  the target for the flange's origin) and an orientation constraint (1e-4°), the joint limits,
  the seed as the initial guess, ``Solve`` with its default solver and default settings, once.

A solve counts only if verified: the plant's FK within 1e-6 inch and 1e-4° of the target, every
joint inside its limits.  Times are wall times of the whole call, over every target.
"""
from __future__ import annotations

import math

import numpy as np

from .common import Figure, clock, median, percentile

POS_TOL = 1e-6 * 0.0254
ANG_TOL_DEG = 1e-4


def _angle_deg(R: np.ndarray) -> float:
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return math.degrees(math.atan2(0.5 * float(np.linalg.norm(w)), 0.5 * (float(np.trace(R)) - 1.0)))


def ik_fr3(quick: bool, log) -> list[Figure]:
    from pydrake.math import RotationMatrix
    from pydrake.multibody.inverse_kinematics import InverseKinematics
    from pydrake.solvers import Solve

    from pointing.runtime.arms.base import ArmError
    from pointing.runtime.arms.sim import ArmSpec, SimulatedArm

    n = 50 if quick else 1000
    t = clock()
    cell = SimulatedArm(arm=ArmSpec("fr3"))
    log(f"  SimulatedArm(arm=ArmSpec('fr3')) built in {clock() - t:.2f} s")
    plant, flange, world = cell.plant, cell.plant.GetFrameByName("fr3_link8"), None
    world = plant.world_frame()
    lo, hi = cell.joint_limits

    def verified(q, T) -> bool:
        if q is None or not np.all(np.isfinite(q)):
            return False
        A = cell.arm_pose(q)
        return (float(np.linalg.norm(A[:3, 3] - T[:3, 3])) <= POS_TOL
                and _angle_deg(T[:3, :3].T @ A[:3, :3]) <= ANG_TOL_DEG
                and bool(np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)))

    def plain(T, seed):
        ik = InverseKinematics(plant, with_joint_limits=True)
        box = POS_TOL / math.sqrt(3.0)
        ik.AddPositionConstraint(flange, np.zeros(3), world, T[:3, 3] - box, T[:3, 3] + box)
        ik.AddOrientationConstraint(world, RotationMatrix(T[:3, :3]), flange, RotationMatrix(),
                                    math.radians(ANG_TOL_DEG))
        prog = ik.get_mutable_prog()
        prog.SetInitialGuess(ik.q(), seed)
        result = Solve(prog)
        return result.GetSolution(ik.q()), bool(result.is_success())

    rng = np.random.default_rng(274)
    q0 = rng.uniform(lo, hi)                       # warm up both (SNOPT's first solve)
    cell.solve_ik(cell.arm_pose(q0), q0)
    plain(cell.arm_pose(q0), q0)
    rec = {"ours": {"t": [], "ok": 0}, "plain": {"t": [], "ok": 0, "said": 0}}
    for _ in range(n):
        T = cell.arm_pose(rng.uniform(lo, hi))
        seed = rng.uniform(lo, hi)
        t = clock()
        try:
            q = cell.solve_ik(T, seed)
        except ArmError:
            q = None
        rec["ours"]["t"].append(clock() - t)
        rec["ours"]["ok"] += verified(q, T)
        t = clock()
        qd, said = plain(T, seed)
        rec["plain"]["t"].append(clock() - t)
        rec["plain"]["ok"] += verified(qd, T)
        rec["plain"]["said"] += said
    figs = []
    for key, label in (("ours", "ours"), ("plain", "Drake plain IK (default settings)")):
        r = rec[key]
        r["median_ms"] = median(r["t"]) * 1e3
        r["p90_ms"] = percentile(r["t"], 90) * 1e3
        r["rate"] = 100.0 * r["ok"] / n
        log(f"  FR3 IK far seed, {label}: verified {r['ok']}/{n}"
            + (f" (said success {r['said']})" if "said" in r else "")
            + f", median {r['median_ms']:.2f} ms, 90th pct {r['p90_ms']:.2f} ms")
        target = (">=", 99.9) if key == "ours" else None
        figs.append(Figure("ik_fr3", f"FR3 IK far seed, {label}: verified (%)", r["rate"], "%",
                           target, fmt="{:.1f}",
                           shown_target=(">= 99.9" if key == "ours" else
                                         f"(said success {r['said']}/{n})") + f" of {n}",
                           extra={"ok": r["ok"], "n": n}))
        figs.append(Figure("ik_fr3", f"FR3 IK far seed, {label}: median (ms)", r["median_ms"],
                           "ms", None, fmt="{:.2f}", shown_target=f"(90th pct {r['p90_ms']:.2f})"))
    return figs
