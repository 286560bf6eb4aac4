"""The simulated person (a part of `SimulatedArm`): the arm moved by hand, a touch of a point
with the physical tip (straight down if it can, else tilted, or from a given direction; with
the pointing noise), and the pointer's ball tip resting tangent on a surface."""
from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from pointing.runtime.arms.base import ArmError, as_vector
from pointing.runtime.arms.shaft import TIP_FREE
from pointing.runtime.arms.touch import (_same_shaft, first_solution, reach_and_first,
                                         stanford_touch_turn)
from pointing.runtime.arms.touch_any import out_of_reach, shaft_blocked


#: :meth:`Person._touch_directions`, made once (read-only arrays: every touch tries them).
_DIRECTIONS: tuple = ()


def _directions() -> tuple:
    global _DIRECTIONS
    made = tuple(Person._touch_directions())
    for d in made:
        d.setflags(write=False)
    _DIRECTIONS = made
    return made


class Person:
    """What the simulated person does with the arm and the pointer."""

    def hand_guide(self, wait: Callable[[], None]) -> np.ndarray:
        """``free`` with nothing queued: ``wait()`` (jog mode in the REPL moves the arm while
        it runs), then the joints."""
        wait()
        return self._q.copy()

    def person_moves_to(self, q) -> np.ndarray:
        """The simulated person moves the arm by hand to joints `q`.

        Limits are checked, the path is not (a person steers round things), but the arm
        cannot be pushed into a part or the table: a colliding final configuration is an
        ArmError.  Returns the new joints.
        """
        q = self.check_limits(q)
        pairs = self.collision_pairs(q)
        if pairs:
            raise ArmError(f"the arm cannot be put there: {self._pair_text(pairs)} "
                           f"would collide", "collision")
        self._set(q)
        return q.copy()

    def touch_q(self, point_world, noise_sigma: float = 0.0, rng=None,
                direction: Sequence[float] | None = None) -> np.ndarray:
        """Joints at which the *physical* tip touches `point_world` (plus isotropic Gaussian
        noise of `noise_sigma` m), as a person pushing the arm would hold it: the pointer
        straight down if that can be done clear of everything, else tilted 20°, 40°, 60° in
        eight directions; with `direction` (world, unit: the shaft's way, tip first), only that
        one.  Of the ways to hold it so, the one nearest the current joints.
        Does not move the arm (see `person_moves_to`)."""
        point = as_vector(point_world, 3, "the point to touch")
        try:
            sigma = float(noise_sigma)
        except (TypeError, ValueError) as exc:
            raise ArmError(f"the pointing noise must be a number, not {noise_sigma!r}",
                           "input") from exc
        if not (sigma >= 0 and math.isfinite(sigma)):
            raise ArmError(f"the pointing noise must be >= 0, not {noise_sigma!r}", "input")
        if direction is None:
            directions = _DIRECTIONS or _directions()
        else:
            d = as_vector(direction, 3, "the pointer's direction")
            if np.linalg.norm(d) < 1e-9:
                raise ArmError("the pointer's direction must not be the zero vector", "input")
            directions = [d / np.linalg.norm(d)]
        fid = self._frames.get("fiducial")
        seat = fid is not None and float(np.linalg.norm(point - fid[:3, 3])) < 1e-6
        if self._ball > 0 and not seat:   # the ball rests on the surface, its centre out along
            n = self.surface_normal(point)     # the normal (the fiducial mark is a seat for it)
            if n is not None:
                point = point + self._ball * n
        if sigma > 0:
            if rng is None:   # made when first used: numpy.random costs about 20 ms to import
                rng = self.__dict__.get("_rng")
                if rng is None:
                    rng = self._rng = np.random.default_rng(0)
            gen = rng
            point = point + gen.normal(0.0, sigma, 3)
        offset = self._tip_offset
        length = float(np.linalg.norm(offset))
        u = offset / length if length > 1e-9 else np.array([0.0, 0.0, 1.0])
        directions = list(directions)
        # Any arm but the Stanford arm with a straight pointer: a direction whose shaft goes
        # into a part whatever the joints is passed over before the optimiser
        # (runtime/arms/touch_any.py); if every direction fails and one was passed over so, the
        # loop runs again without that, for the error it always gave.
        if not self._stanford and self._ik.chain is not None and _same_shaft(self, offset):
            passed: list = []
            try:
                return self._touch_along(point, directions, offset, u, passed)
            except ArmError:
                if not passed:
                    raise
        return self._touch_along(point, directions, offset, u, None)

    def _touch_along(self, point, directions, offset, u, passed: list | None) -> np.ndarray:
        """:meth:`touch_q`'s loop over the pointer's directions; with ``passed`` (a list), a
        direction along which the shaft goes into a part whatever the joints is passed over
        without the optimiser, and put in it."""
        seen_reach = False
        blocked: list[tuple[str, str]] = []
        failed = []   # (the Stanford arm) each direction tried: (d, reach, first turn)
        for d in directions:
            if not self._stanford:
                if passed is not None:
                    if out_of_reach(self, point, d, offset):
                        continue            # (the optimiser would find nothing)
                    if shaft_blocked(self, point, d, offset):
                        passed.append(d)
                        continue
                q = self._ik.solve_touch(point, d, offset, self._q)
                if q is None:
                    continue
                seen_reach = True
                pairs = self.collision_pairs(q)
                if not pairs:
                    return q
                blocked = blocked or pairs
                continue
            best, reach, first_k = stanford_touch_turn(self, point, d, u, offset)
            if best is not None:
                return best
            failed.append((d, reach, first_k))
        # None clear: what to say, as the former loop over the directions said it (a
        # direction found blocked without its solutions enumerated now enumerated)
        for d, reach, k in failed:
            if reach is None:
                reach, k = reach_and_first(self, point, d, u, offset)
            seen_reach = seen_reach or reach
            if k is not None and not blocked:   # the first solution that collides, its pairs
                first = first_solution(self, point, d, u, offset, k)
                if first is not None:
                    blocked = self.collision_pairs(first)
        if not seen_reach:
            raise ArmError(f"cannot touch {self.point_text(point)}: the pointer tip cannot "
                           "reach it within the joint limits", "unreachable")
        raise ArmError(f"cannot touch {self.point_text(point)}: every way of reaching it "
                       f"collides ({self._pair_text(blocked)})", "collision")

    def set_ball(self, radius: float) -> None:
        """``hand tip R``: the simulated person's pointer ends in a ball of radius R (m), which
        touches a surface tangent to it: its centre R out along the surface's normal."""
        r = float(radius)
        if not (r >= 0 and math.isfinite(r)):
            raise ArmError("the tip ball's radius must be a length >= 0", "input")
        if r > TIP_FREE:
            raise ArmError(f"a tip ball of radius {self.length_text(r)} is more than the pointer's "
                           f"free end ({self.length_text(TIP_FREE)})", "input")
        self._ball = r

    def surface_normal(self, point) -> np.ndarray | None:
        """The outward normal of the scene's surface nearest ``point`` (world, unit): what the
        simulated person's ball rests on (the taught shapes are not the scene); None if no
        surface is within TOUCH_GAP."""
        near = self.surfaces_near(as_vector(point, 3, "the point"), skip=self._taught)
        return min(near, key=lambda d: abs(d[0]))[2] if near else None

    @staticmethod
    def _touch_directions():
        yield np.array([0.0, 0.0, -1.0])
        for tilt in (20.0, 40.0, 60.0):
            t = math.radians(tilt)
            for k in range(8):
                a = k * math.pi / 4
                yield np.array([math.sin(t) * math.cos(a), math.sin(t) * math.sin(a),
                                -math.cos(t)])
