"""How the simulated person holds any arm but the Stanford arm to touch a point: which
directions of the pointer need Drake's optimiser at all (issue #30).

The joints of a touch are Drake's optimiser's (``DrakeIK.solve_touch``: SNOPT on the tip's
position and the pointer's direction pulled to the current joints, then on the task alone, then
a Newton polish), direction by direction (straight down, then tilted), the first whose joints
collide with nothing: that answer is what SNOPT's path from the current joints leads to, and
nothing cheaper finds the same one (the compiled minimum of the same first program lands in
another of its local minima about one time in four: bench/README.md).

What is cheaper is passing over a direction whose every way of holding the pointer collides.
When the pointer's shaft lies on the line from the flange's origin to the tip (the straight
pointer: ``touch._same_shaft``), its capsule, round about that line, is in the same place at
every turn about the pointer and at every arm configuration that holds the tip at the point with
the pointer along the direction.  One such configuration, found by the compiled chain
(runtime/arms/_chainik.c's ``touch_min`` and ``touch_near``: about 50 µs), shows where the shaft
is; if it goes more than :data:`DEPTH` into something that is not the arm (a part, the table, a
taught shape), so does the shaft at the optimiser's answer (whose tip and direction are within
1e-6 of the same), which then collides: the direction would have been passed over after the
optimiser, and is now passed over before it.  Which joints a touch finds is unchanged, to the
last bit.  Only when every direction fails does the person's loop run again without this, so
that the error (out of reach, or which parts collide) is the one it always was.

A direction along which the flange would have to be farther from the arm's first joint than any
configuration puts it (the straight pointer's flange is at the point less the pointer along the
direction; the chain's ``reach`` bounds that distance by the lengths of its links) is passed
over too: there the optimiser finds nothing, which changes nothing in the loop.
"""
from __future__ import annotations

import math

import numpy as np

from pointing.runtime.arms.ik import SEED_WEIGHT
from pointing.runtime.arms.touch import _shaft_blocked

#: How far (m) the shaft must go into something for the direction to be passed over: far more
#: than the shaft moves between two configurations that hold the tip within the IK's
#: tolerances (about 1e-7 m at the shaft's root).
DEPTH = 1e-5
#: The compiled configuration's pose error (m + rad) below which it shows where the shaft is.
EXACT = 1e-10
#: Newton steps towards the first program's minimum before the Gauss-Newton steps onto the
#: pose (any configuration holding the tip there will do: this only brings it near).
STEPS = 40
#: The steps after which the shaft is looked at first (where it is blocked, often enough).
FIRST = 10


def out_of_reach(arm, point: np.ndarray, d: np.ndarray, offset: np.ndarray) -> bool:
    """Whether no configuration holds the straight pointer's tip (``offset``) at ``point``
    along ``d``: its flange would be beyond the chain's reach (with 1e-6 m to spare)."""
    ik = arm._ik
    reach = ik.__dict__.get("_reach")
    if reach is None:
        origin = np.empty(3)
        reach = ik._reach = (origin, ik.chain.reach(origin))
    origin, r = reach
    flange = point - math.sqrt(offset.dot(offset)) * d    # (np.linalg.norm's arithmetic)
    v = flange - origin
    return math.sqrt(v.dot(v)) > r + 1e-6


def shaft_blocked(arm, point: np.ndarray, d: np.ndarray, offset: np.ndarray) -> bool:
    """Whether every way of holding the tip (``offset``, ARM's frame) at ``point`` with the
    pointer along ``d`` puts the shaft into something that is not the arm; False when that
    cannot be told cheaply (then the optimiser decides).  The caller has checked that the shaft
    lies on the line from the flange's origin to the tip."""
    ik = arm._ik
    c = ik.chain
    if c is None:
        return False
    f = np.ascontiguousarray
    point, d, offset = f(point, float), f(d, float), f(offset, float)
    q0 = f(arm._q, float)
    pull = ik.__dict__.get("_touch_pull")
    if pull is None:
        pull = ik._touch_pull = f(2.0 * SEED_WEIGHT * ik.weights ** 2, float)
    n = len(q0)
    q1, q2, q = np.empty(n), np.empty(n), np.empty(n)
    # FIRST steps, then the rest from there: touch_min's steps depend on the joints alone, so
    # these are the STEPS steps, to the bit.  Where FIRST already show the shaft blocked (an
    # exact touch, the shaft in it), the rest are not needed.
    c.touch_min(point, d, offset, pull, q0, q0, q1, FIRST)
    if c.touch_near(point, d, offset, q1, q) < EXACT:
        arm._plant.SetPositions(arm._work_plant, arm._arm, q)
        if _shaft_blocked(arm, DEPTH):
            return True
    c.touch_min(point, d, offset, pull, q0, q1, q2, STEPS - FIRST)
    if not c.touch_near(point, d, offset, q2, q) < EXACT:
        return False
    arm._plant.SetPositions(arm._work_plant, arm._arm, q)
    return _shaft_blocked(arm, DEPTH)
