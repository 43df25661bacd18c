"""The three-phase maximum-height jump of the ankle-only jumper (Zajac, Wicke & Levine 1984).

ZWL L346 (after Levine et al. 1983): phase I, fall forward from rest to the balance point
(COM over the toes); phase II, heels still down, a feedback control u < 1 keeps the centre of
pressure at the toes (the unique torque T* at each instant); phase III, u = 1 from one state
of the phase-II trajectory until lift-off.  Integrated here in reduced coordinates
(``optimal.ankle_dynamics``, scipy ``solve_ivp``, rtol 1e-10), independent of pymunk.

ZWL's phase I ends at the balance equilibrium at rest; phase II then runs along the
separatrix, the phase-II trajectory through that equilibrium.  From a lean at rest in finite
time it is approached, not reached: ``optimal.ankle_policy`` and ``optimal.ankle_optimum``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from optimal.ankle_dynamics import Plant

RTOL, ATOL = 1e-10, 1e-12
FALL_THETA2 = math.radians(45.0)
_FD = 1e-6  # finite-difference step of dT*/dt's partial derivatives


def _ev(fn, terminal=True, direction=0.0):
    fn.terminal, fn.direction = terminal, direction
    return fn


def boundary_rhs(p: Plant):
    """Phase II's ODE in (theta2, omega2): heel down, T = T*."""

    def rhs(t, y):
        acc, _ = p.heel_down(y[0], y[1], p.boundary_torque(y[0], y[1]))
        return [y[1], acc]

    return rhs


def boundary_excitation(p: Plant, th2: float, w2: float) -> float:
    """The excitation that keeps T = T* along phase II at (theta2, omega2)."""
    th = p.theta1_flat + th2
    t_star = p.boundary_torque(th2, w2)
    acc, _ = p.heel_down(th2, w2, t_star)
    d_th = (p.boundary_torque(th2 + _FD, w2) - p.boundary_torque(th2 - _FD, w2)) / (2 * _FD)
    d_w = (p.boundary_torque(th2, w2 + _FD) - p.boundary_torque(th2, w2 - _FD)) / (2 * _FD)
    tdot = d_th * w2 + d_w * acc
    return p.excitation_for_torque_rate(p.state_for_torque(t_star, th), tdot, th, w2)


def _phase_three(p: Plant, th2: float, w2: float, t0: float, t_max: float):
    th1 = p.theta1_flat
    x0 = p.state_for_torque(p.boundary_torque(th2, w2), th1 + th2)

    def rhs(t, y):
        torque = p.torque(y[4], y[0] + y[1])
        a1, a2 = p.heel_off(y[0], y[1], y[2], y[3], torque)
        return [y[2], y[3], a1, a2, p.state_rate(y[4], 1.0, y[0] + y[1], y[2] + y[3])]

    def reaction(t, y):
        a1, a2 = rhs(t, y)[2:4]
        return p.vertical_reaction(y[0], y[1], y[2], y[3], a1, a2)

    heel = _ev(lambda t, y: y[0] - th1 + 1e-9 if t > t0 + 1e-3 else 1.0, True, -1.0)
    return solve_ivp(rhs, (t0, t_max), [th1, th2, 0.0, w2, x0], "DOP853",
                     events=(_ev(reaction, True, -1.0), heel), rtol=RTOL, atol=ATOL,
                     dense_output=True)  # fmt: skip


# ---------------------------------------------------------------- ZWL's answer: the separatrix
@dataclass
class SeparatrixOptimum:
    """Phase II from the balance equilibrium at rest, phase III from its best state."""

    jump_height: float
    switch_state: tuple[float, float]  # (theta2, omega2), rad, rad/s
    lift_off_state: tuple[float, float, float, float]
    propulsion_s: float  # heel-off -> lift-off
    ankle_heel_off_deg: float
    ankle_lift_off_deg: float
    max_boundary_excitation: float  # the largest u phase II needs before the switch


def separatrix(p: Plant, forward: bool = True, span_s: float = 12.0, delta: float = 1e-7):
    """The phase-II trajectory leaving the balance equilibrium forward (or backward: the two
    branches of its unstable manifold), from theta2_b -+ delta: a dense solution in time."""
    th_b = math.radians(p.body.balance_theta2_deg)
    rhs = boundary_rhs(p)
    eps = 1e-6
    slope = (rhs(0, [th_b + eps, 0.0])[1] - rhs(0, [th_b - eps, 0.0])[1]) / (2 * eps)
    lam = math.sqrt(slope)  # the unstable eigenvalue
    sign = -1.0 if forward else 1.0
    stop = _ev(lambda t, y: abs(y[0] - 0.5 * math.pi) - FALL_THETA2, True, 1.0)
    pull = _ev(lambda t, y: p.boundary_torque(y[0], y[1]), True, -1.0)  # T* < 0: infeasible
    y0 = [th_b + sign * delta, sign * lam * delta]
    return solve_ivp(rhs, (0.0, span_s), y0, "DOP853", events=(stop, pull), rtol=RTOL,
                     atol=ATOL, dense_output=True)  # fmt: skip


def separatrix_optimum(p: Plant) -> SeparatrixOptimum:
    """ZWL's three-phase optimum: the best phase-III start on either branch of the
    separatrix (a coarse scan over the signed time along it, then a bounded scalar search;
    negative times are on the backward branch)."""
    from scipy.optimize import minimize_scalar

    fwd, bwd = separatrix(p, True), separatrix(p, False)

    def state(t):
        return fwd.sol(t) if t >= 0 else bwd.sol(-t)

    def height(t):
        th2, w2 = state(t)
        sol = _phase_three(p, th2, w2, 0.0, 2.0)
        if not sol.t_events[0].size:
            return -math.inf, sol
        return p.jump_height(*sol.y_events[0][0][:4]), sol

    # the solver's own steps: dense where the state moves (the branches leave the
    # equilibrium exponentially), with the midpoints between them
    nodes = [np.concatenate([b.t, 0.5 * (b.t[1:] + b.t[:-1])]) for b in (fwd, bwd)]
    grid = np.unique(np.concatenate([nodes[0], -nodes[1]]))
    values = [height(t)[0] for t in grid]
    k = int(np.argmax(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    res = minimize_scalar(lambda t: -height(t)[0], bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-7})  # fmt: skip
    h, sol = height(res.x)
    th2, w2 = state(res.x)
    y_l = sol.y_events[0][0]
    u_max = max(boundary_excitation(p, *state(t)) for t in np.linspace(0, res.x, 200))
    th1 = p.theta1_flat
    return SeparatrixOptimum(
        h, (float(th2), float(w2)), tuple(float(v) for v in y_l[:4]), float(sol.t_events[0][0]),
        math.degrees(th1 + th2), math.degrees(y_l[0] + y_l[1]), float(u_max),
    )  # fmt: skip
