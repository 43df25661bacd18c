"""Training-only wrappers (never used for evaluation or scoring)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from optimal.rod import _speed_sq  # the energy integral of optimal.rod


class ExploringStarts(gym.Wrapper):
    """RodJump-v0 episodes that may start already falling ("exploring starts").

    At each reset the start angle ``theta`` is drawn from the env's ``start_angle_range``.  With
    probability ``fraction`` the rod is then given the angular velocity it would have at
    ``theta`` after falling without torque from rest at a higher angle ``theta_1`` in
    ``[theta, max(theta, release_angle_max)]``: ``theta'^2 = 2 w0^2 (sin theta_1 - sin theta)``,
    ``w0^2 = 3 g / (2 L)`` (``optimal.rod``).  ``draw="release_angle"`` takes ``theta_1``
    uniform (slow falls are rare); ``draw="speed"`` takes the speed uniform between 0 and that
    of a release at ``release_angle_max`` (slow falls, the states where lowering begins, are
    common).  The others start at rest, as in the task.
    Such states are exactly those a rod lowering itself from rest passes through, and with
    ``theta_1 < pi / 2`` its ground reaction stays positive (a freely falling rod released at
    ``pi / 2`` just touches N = 0 at ``sin theta = 1/3``), so the foot stays on the ground.
    Scoring is unaffected: :class:`agents.scoring.ScoreWrapper` takes the optimum from the
    actual start state.

    Why: from rest, "push now" is a local optimum of the rod task.  Lowering first pays only
    if the torque stays below the gravitational moment, so small changes around "push now"
    only make the push weaker.  A rod that starts *falling* has no such valley: the less it
    brakes, the lower it reverses and the higher it flies (``optimal.rod``, point 2).

    The draws come from a generator seeded from the ``seed`` given to ``reset`` (a separate
    stream from the env's), so seeded runs stay deterministic.
    """

    def __init__(self, env: gym.Env, fraction: float = 0.5, release_angle_max: float = 1.4,
                 draw: str = "release_angle") -> None:  # fmt: skip
        super().__init__(env)
        if draw not in ("speed", "release_angle"):
            raise ValueError(f"draw must be 'speed' or 'release_angle', got {draw!r}")
        self.draw = draw
        if not 0.0 <= float(fraction) <= 1.0:
            raise ValueError(f"fraction must lie in [0, 1], got {fraction!r}")
        if not 0.0 <= float(release_angle_max) < math.pi / 2:
            raise ValueError(f"release_angle_max must lie in [0, pi/2), got {release_angle_max!r}")
        if not hasattr(env.unwrapped, "start_angle_range"):
            raise TypeError("ExploringStarts needs a RodJump-v0 env")
        self.fraction = float(fraction)
        self.release_angle_max = float(release_angle_max)
        self._rng = np.random.default_rng()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            self._rng = np.random.default_rng([int(seed), 0x5EED])
        opts = dict(options or {})
        if "angle" not in opts and "angular_velocity" not in opts:
            u = self.env.unwrapped
            lo, hi = u.start_angle_range or (0.0, 0.0)
            theta = float(self._rng.uniform(lo, hi))
            opts["angle"], opts["angular_velocity"] = theta, 0.0
            if self._rng.random() < self.fraction:

                def speed(theta_1: float) -> float:  # torque-free fall from rest at theta_1
                    return math.sqrt(max(_speed_sq(u.params, 0.0, theta_1, 0.0, theta), 0.0))

                top = max(theta, self.release_angle_max)
                if self.draw == "speed":
                    w = float(self._rng.uniform(0.0, speed(top)))
                else:
                    w = speed(float(self._rng.uniform(theta, top)))
                opts["angular_velocity"] = -w
        return self.env.reset(seed=seed, options=opts or None)
