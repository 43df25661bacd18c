"""The three-phase maximum-height jump of the ankle-only jumper (Zajac, Wicke & Levine 1984).

ZWL L346 (after Levine et al. 1983): phase I, fall forward from rest to the balance point
(COM over the toes); phase II, heels still down, a feedback control u < 1 keeps the centre of
pressure at the toes (the unique torque T* at each instant); phase III, u = 1 from one state
of the phase-II trajectory until lift-off.  Integrated here in reduced coordinates
(``optimal.ankle_dynamics``, scipy ``solve_ivp``, rtol 1e-10), independent of pymunk.

Phase I from a lean at rest in finite time: relax (u = 0) for ``relax_s``, then brake with
u = 1 until the torque reaches T* (the heel would lift beyond it); phase II takes over
there.  A phase II entered before the balance point with too little forward speed falls back;
one entered with more speed passes the balance point faster than the separatrix (the phase-II
trajectory through the balance equilibrium at rest, which ZWL's phase I reaches).  The
separatrix is approached as ``relax_s`` tends to its critical value, in a time that grows like
the log of the distance to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from optimal.ankle_dynamics import Plant

RTOL, ATOL = 1e-10, 1e-12
FALL_THETA2 = math.radians(45.0)
_FD = 1e-6  # finite-difference step of dT*/dt's partial derivatives


@dataclass
class PhaseRun:
    """One three-phase run: the height and the phase times; ``jump_height`` -inf if it failed."""

    jump_height: float
    boundary_time: float | None = None  # phase II starts
    switch_time: float | None = None  # phase III starts (heel-off)
    lift_off_time: float | None = None
    switch_state: tuple[float, float] | None = None  # (theta2, omega2) at the switch, rad(/s)
    lift_off_state: tuple[float, float, float, float] | None = None
    failure: str | None = None
    samples: dict = field(default_factory=dict)  # time series if recorded


def _ev(fn, terminal=True, direction=0.0):
    fn.terminal, fn.direction = terminal, direction
    return fn


def _phase_one(p: Plant, lean_deg: float, relax_s: float, t_max: float):
    """Relax then brake to the boundary: the solutions (u = 0, then u = 1) and the end state."""
    th1 = p.theta1_flat
    th2 = math.radians(p.body.theta2_upright_deg - lean_deg)
    hold = p.body.m2_kg * 9.81 * p.body.l3_m * math.cos(th2)
    y0 = [th2, 0.0, p.state_for_torque(hold, th1 + th2)]
    sols = []
    for u, t0, t1 in ((0.0, 0.0, relax_s), (1.0, relax_s, t_max)):

        def rhs(t, y, u=u):
            torque = p.torque(y[2], th1 + y[0])
            acc, _ = p.heel_down(y[0], y[1], torque)
            return [y[1], acc, p.state_rate(y[2], u, th1 + y[0], y[1])]

        def over(t, y):  # the torque reaches T*
            return p.torque(y[2], th1 + y[0]) - p.boundary_torque(y[0], y[1])

        reach = _ev(over, True, 1.0)
        fall = _ev(lambda t, y: y[0] - (0.5 * math.pi - FALL_THETA2), True, -1.0)
        sol = solve_ivp(rhs, (t0, t1), y0, "DOP853", events=(reach, fall), rtol=RTOL, atol=ATOL,
                        dense_output=True)  # fmt: skip
        sols.append((sol, u))
        if sol.t_events[0].size:
            return sols, sol.t_events[0][0], sol.y_events[0][0]
        if sol.t_events[1].size:
            return sols, None, None
        y0 = sol.y[:, -1]
    return sols, None, None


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


def run_three_phase(p: Plant, lean_deg: float, relax_s: float, switch_theta2: float,
                    t_max: float = 2.0, record: bool = False) -> PhaseRun:  # fmt: skip
    """Phase I with ``relax_s``, phase II to theta2 = ``switch_theta2`` (rad), phase III."""
    sols1, t_b, y_b = _phase_one(p, lean_deg, relax_s, t_max)
    if t_b is None:
        return PhaseRun(-math.inf, failure="phase I never reached the boundary")
    sw = _ev(lambda t, y: y[0] - switch_theta2, True, -1.0)
    back = _ev(lambda t, y: y[1], True, 1.0)  # turning back: never reaches the switch
    if y_b[0] <= switch_theta2:
        sol2, t_s, y_s = None, t_b, y_b[:2]
    else:
        sol2 = solve_ivp(boundary_rhs(p), (t_b, t_max), y_b[:2], "DOP853", events=(sw, back),
                         rtol=RTOL, atol=ATOL, dense_output=True)  # fmt: skip
        if not sol2.t_events[0].size:
            return PhaseRun(-math.inf, t_b, failure="phase II turned back before the switch")
        t_s, y_s = sol2.t_events[0][0], sol2.y_events[0][0]
    sol3 = _phase_three(p, y_s[0], y_s[1], t_s, t_max)
    if not sol3.t_events[0].size:
        why = "the heel came down" if sol3.t_events[1].size else "no lift-off"
        return PhaseRun(-math.inf, t_b, t_s, failure=why)
    t_l, y_l = sol3.t_events[0][0], sol3.y_events[0][0]
    run = PhaseRun(p.jump_height(*y_l[:4]), t_b, t_s, t_l, (y_s[0], y_s[1]), tuple(y_l[:4]))
    if record:
        run.samples = _samples(p, sols1, sol2, sol3, t_b, t_s, t_l)
    return run


def _samples(p: Plant, sols1, sol2, sol3, t_b, t_s, t_l, n_per_s: int = 2000) -> dict:
    """Time series of a run: t, theta1, theta2, omega1, omega2, torque, u, Fv, phase."""
    th1 = p.theta1_flat
    rows = []
    t_brake = sols1[0][0].t[-1]
    spans = ((0.0, t_brake), (t_brake, t_b))
    for (sol, u), (a, b) in zip(sols1, spans, strict=False):
        for t in np.linspace(a, b, max(2, int((b - a) * n_per_s)), endpoint=False):
            y = sol.sol(t)
            torque = p.torque(y[2], th1 + y[0])
            acc, _ = p.heel_down(y[0], y[1], torque)
            rows.append((t, th1, y[0], 0.0, y[1], torque, u, _fv(p, th1, y[0], 0, y[1], 0, acc), 1))
    if sol2 is not None:
        for t in np.linspace(t_b, t_s, max(2, int((t_s - t_b) * n_per_s)), endpoint=False):
            th2, w2 = sol2.sol(t)
            torque = p.boundary_torque(th2, w2)
            acc, _ = p.heel_down(th2, w2, torque)
            u = boundary_excitation(p, th2, w2)
            rows.append((t, th1, th2, 0.0, w2, torque, u, _fv(p, th1, th2, 0, w2, 0, acc), 2))
    for t in np.linspace(t_s, t_l, max(2, int((t_l - t_s) * n_per_s)) + 1):
        y = sol3.sol(t)
        torque = p.torque(y[4], y[0] + y[1])
        a1, a2 = p.heel_off(y[0], y[1], y[2], y[3], torque)
        rows.append((t, y[0], y[1], y[2], y[3], torque, 1.0, _fv(p, *y[:4], a1, a2), 3))
    arr = np.array(rows)
    keys = ("time", "theta1", "theta2", "omega1", "omega2", "torque", "u", "fv", "phase")
    return {k: arr[:, i] for i, k in enumerate(keys)}


def _fv(p, th1, th2, w1, w2, a1, a2):
    return p.vertical_reaction(th1, th2, w1, w2, a1, a2)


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
