"""An excitation u(t) replayed in the reduced-coordinate model: the check on the pymunk height.

The same excitation the pymunk jumper received (one value per physics step) drives the
equations of motion of ``optimal.ankle_dynamics`` and the torque model as an ODE, integrated
by scipy ``solve_ivp`` (DOP853, rtol 1e-10) with the contact as a hybrid system: heel down
while its moment R >= 0, heel off (toes pinned) otherwise, a heel strike as an inelastic
impact on theta1 (the heel's angular impulse acts on theta1 alone, so theta2's generalised
momentum M12 w1 + M22 w2 is conserved through it), lift-off when the vertical reaction
turns negative.  Nothing is shared with the pymunk step loop but the parameters.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from envs.constants import GRAVITY
from optimal.ankle_dynamics import Plant

RTOL, ATOL = 1e-10, 1e-12
# A heel at rest lifts when its moment falls below -R_EPS_NM: a heel that has just struck with
# the torque a hair above T* would otherwise lift and strike again without end (Zeno).
R_EPS_NM = 1e-6
MAX_EVENTS = 10_000


@dataclass
class OdeJump:
    jump_height: float  # -inf: no lift-off within the excitation
    lift_off_time: float | None
    heel_off_time: float | None
    heel_strikes: int


def _rhs(p: Plant, u: float, heel_down: bool):
    th1f = p.theta1_flat

    def f(t, y):
        th1, th2, w1, w2, x = y
        torque = p.torque(x, th1 + th2)
        if heel_down:
            a2, _ = p.heel_down(th2, w2, torque)
            a1, w1 = 0.0, 0.0
            th1 = th1f
        else:
            a1, a2 = p.heel_off(th1, th2, w1, w2, torque)
        return [w1, w2, a1, a2, p.state_rate(x, u, th1 + th2, w1 + w2)]

    return f


def _events(p: Plant, u: float, heel_down: bool):
    f = _rhs(p, u, heel_down)

    def reaction(t, y):
        a1, a2 = f(t, y)[2:4]
        return p.vertical_reaction(y[0], y[1], y[2] * (not heel_down), y[3], a1, a2)

    def heel_moment(t, y):  # heel down: R below -R_EPS_NM lifts the heel
        return p.heel_down(y[1], y[3], p.torque(y[4], y[0] + y[1]))[1] + R_EPS_NM

    def heel_height(t, y):  # heel off: theta1 back at the flat angle (not at the lift itself)
        return y[0] - p.theta1_flat + 1e-12

    for e in (reaction, heel_moment, heel_height):
        e.terminal, e.direction = True, -1.0
    return (reaction, heel_moment) if heel_down else (reaction, heel_height)


def replay(p: Plant, excitation: np.ndarray, dt: float, lean_deg: float) -> OdeJump:
    """Integrate the jump under ``excitation`` (one value per step of ``dt``) from the lean at
    rest; constant stretches of u are integrated in one call."""
    th1 = p.theta1_flat
    th2 = math.radians(p.body.theta2_upright_deg - lean_deg)
    hold = p.body.m2_kg * GRAVITY * p.body.l3_m * math.cos(th2)
    y = np.array([th1, th2, 0.0, 0.0, p.state_for_torque(hold, th1 + th2)])
    change = np.flatnonzero(np.diff(excitation)) + 1
    bounds = np.concatenate([[0], change, [len(excitation)]])
    heel_down, heel_off_t, strikes, events = True, None, 0, 0
    for k0, k1 in itertools.pairwise(bounds):
        u, t, t_end = float(excitation[k0]), k0 * dt, k1 * dt
        while t < t_end - 1e-15:
            r = p.heel_down(y[1], y[3], p.torque(y[4], y[0] + y[1]))[1]
            if heel_down and r < -R_EPS_NM:
                heel_down = False
                heel_off_t = heel_off_t if heel_off_t is not None else t
            sol = solve_ivp(_rhs(p, u, heel_down), (t, t_end), y, "DOP853",
                            events=_events(p, u, heel_down), rtol=RTOL, atol=ATOL)  # fmt: skip
            if sol.status < 0:
                raise RuntimeError(f"solve_ivp failed at t = {sol.t[-1]:.4f} s: {sol.message}")
            t, y = sol.t[-1], sol.y[:, -1].copy()
            if sol.status != 1:
                continue
            if sol.t_events[0].size:  # lift-off
                return OdeJump(p.jump_height(*y[:4]), t, heel_off_t, strikes)
            events += 1
            if events > MAX_EVENTS:
                raise RuntimeError(f"more than {MAX_EVENTS} contact events by t = {t:.4f} s")
            if heel_down:
                heel_down, heel_off_t = False, heel_off_t if heel_off_t is not None else t
            else:  # heel strike: w1 -> 0, theta2's generalised momentum kept
                c = p.constants()
                y[3] += c.h * math.cos(y[0] + y[1]) * y[2] / c.m22
                y[0], y[2] = th1, 0.0
                heel_down, strikes = True, strikes + 1
    return OdeJump(-math.inf, None, heel_off_t, strikes)
