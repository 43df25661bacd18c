"""Lift-off: the toe pin's pull after the reaction crossed zero, given back in closed form.

Lift-off is detected at the end of the physics step whose mean vertical ground reaction comes
out negative.  The toe pin held the body down for the part of that step (and possibly of the
one before) after the reaction crossed zero.  The reaction is modelled as linear through the
mean reactions of the last two steps (at their mid-times): it crosses zero at t*, the
interpolated lift-off time, and the pin's impulse after t* is integrated in closed form and
given back to the bodies as a uniform velocity and position change.  That leaves the joints
untouched and the COM (hence H) as if the pin had let go at t*, so the jump height is
continuous in the switch times (without this it jumped by 2.8e-4 of the height whenever
lift-off moved by one physics step) and accurate to O(dt^3) instead of O(dt^2).  The pin's
angular impulse after t* is not given back (it changes only the body's rotation in flight).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class PinRelease(NamedTuple):
    """What undoing the pin's pull after t* does to every body (uniformly)."""

    tau: float  # t_end - t*, s, in (dt/2, 3 dt/2]
    dx: float  # position change, m
    dy: float
    dvx: float  # velocity change, m/s
    dvy: float


def pin_release(grf: np.ndarray, grf_prev: np.ndarray, dt: float, mass: float) -> PinRelease:
    """The correction for a lift-off step.

    Args:
        grf: mean ground reaction (2,) of the lift-off step, N (its vertical part < 0).
        grf_prev: mean ground reaction (2,) of the step before, N (vertical part >= 0).
        dt: physics step, s.
        mass: total mass, kg.
    """
    n1, n0 = grf[1], grf_prev[1]
    f1, f0 = grf[0], grf_prev[0]
    slope = (n1 - n0) / dt  # < 0: n1 < 0 <= n0
    tau = 0.5 * dt + n1 / slope
    slope_x = (f1 - f0) / dt
    # impulses and their moments over [t*, t_end] of the linear reactions
    impulse_y = 0.5 * slope * tau**2
    impulse_x = f1 * tau + 0.5 * slope_x * (0.25 * dt**2 - (0.5 * dt - tau) ** 2)
    moment_y = slope * tau**3 / 6.0
    moment_x = f1 * 0.5 * tau**2 + slope_x * (0.25 * dt * tau**2 - tau**3 / 3.0)
    return PinRelease(tau, -moment_x / mass, -moment_y / mass, -impulse_x / mass, -impulse_y / mass)


def give_back(release: PinRelease, bodies, cbodies) -> None:
    """Apply ``release`` to every body (pymunk ``bodies``, Chipmunk addresses ``cbodies``)."""
    from envs.ground.chipmunk import set_body_state

    r = release
    for b, cbody in zip(bodies, cbodies, strict=True):
        p, v = b.position, b.velocity
        set_body_state(int(cbody), p.x + r.dx, p.y + r.dy, v.x + r.dvx, v.y + r.dvy)


class KernelEvents:
    """Mixin of the footed simulators: what the event a kernel call ended with means.

    The simulator names its failures (``FAILURES``: event -> ``info["failure"]`` text) and
    its lift-off event, and has ``_lift_off`` (leave the ground) and a ``failure`` attribute.
    """

    FAILURES: dict = {}
    LIFT_OFF_EVENT: int = 1

    def after_kernel(self, event: int) -> bool:
        """Act on the event (lift-off: leave the ground; a failure: record its reason);
        whether stepping may go on (only after a lift-off)."""
        if event == self.LIFT_OFF_EVENT:
            self._lift_off()
            return True
        self.failure = self.FAILURES.get(event)
        return False
