"""An independent model of the jumper's skeleton through flight, impact and stance (drop tests).

Reduced (generalized) coordinates q = (x_toe, y_toe, phi0..phi3), Lagrange's equations from
the segment COM Jacobians, ground contacts as constraint rows with multipliers, impacts by
the generalized impulse-momentum equations, and scipy's solve_ivp with events for touch-down,
heel strike, heel-off and lift-off.  It shares nothing with the simulator but the body
parameters; the segment torques over time are the input (from a simulator run), so it checks
the rigid-body side: pymunk's chain, the landing's impact and the re-pinned stance.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from envs.constants import GRAVITY
from envs.jumper.body import PANDY_BODY

B = PANDY_BODY
M_SEG = np.asarray(B.mass_kg)
C_SEG = np.asarray(B.com_from_distal_m)
L_SEG = np.asarray(B.length_m)
I_SEG = np.asarray(B.inertia_kgm2)
FLAT = B.foot_flat_phi0_rad
# the heel from the toe in the foot's frame: the floor point under the ankle of the flat foot
_REACH = L_SEG[0] * math.cos(B.foot_flat_theta1_rad)
HEEL = _REACH * np.array([math.cos(B.foot_flat_theta1_rad), math.sin(B.foot_flat_theta1_rad)])
ROWS = {  # contact -> constraint rows on (x_toe, y_toe, phi0, ...)
    "flight": np.zeros((0, 6)),
    "toe": np.eye(6)[:2],
    "flat": np.eye(6)[:3],
}


LEVER = np.array([[L_SEG[j] if j < i else (C_SEG[i] if j == i else 0.0) for j in range(4)]
                  for i in range(4)])  # (i, j): lever of segment j in segment i's COM  # fmt: skip
W = M_SEG @ LEVER  # (j,): sum_i m_i a_ij
G = LEVER.T @ np.diag(M_SEG) @ LEVER  # (j, k): sum_i m_i a_ij a_ik


def positions(q) -> np.ndarray:
    """(4, 2) segment COMs: toe + sum_j a_ij e_j."""
    e = np.column_stack([np.cos(q[2:6]), np.sin(q[2:6])])
    return q[:2] + LEVER @ e


def com_jacobians(q) -> np.ndarray:
    """(4, 2, 6): d(COM of segment i)/dq, columns x_toe, y_toe, phi0..phi3."""
    jac = np.zeros((4, 2, 6))
    jac[:, 0, 0] = jac[:, 1, 1] = 1.0
    for j in range(4):
        jac[:, :, 2 + j] = LEVER[:, j, None] * np.array([-math.sin(q[2 + j]), math.cos(q[2 + j])])
    return jac


def heel_y(q) -> float:
    c, s = math.cos(q[2]), math.sin(q[2])
    return q[1] + s * HEEL[0] + c * HEEL[1]


@njit(cache=True)
def mass_matrix(q) -> np.ndarray:
    """sum_i m_i J_i^T J_i + the segment inertias, J_i the COM Jacobians."""
    m = np.zeros((6, 6))
    m[0, 0] = m[1, 1] = M_SEG.sum()
    for j in range(4):
        m[0, 2 + j] = m[2 + j, 0] = -W[j] * math.sin(q[2 + j])
        m[1, 2 + j] = m[2 + j, 1] = W[j] * math.cos(q[2 + j])
        for k in range(4):
            m[2 + j, 2 + k] = G[j, k] * math.cos(q[2 + j] - q[2 + k])
        m[2 + j, 2 + j] += I_SEG[j]
    return m


@njit(cache=True)
def forces(q, qd, torques) -> np.ndarray:
    """Generalized forces of gravity, the velocity terms and the segment torques."""
    f = np.zeros(6)
    f[1] = -M_SEG.sum() * GRAVITY
    for j in range(4):
        w2 = qd[2 + j] ** 2
        f[0] += W[j] * w2 * math.cos(q[2 + j])
        f[1] += W[j] * w2 * math.sin(q[2 + j])
        f[2 + j] = torques[j] - GRAVITY * W[j] * math.cos(q[2 + j])
        for k in range(4):
            f[2 + j] += G[j, k] * math.sin(q[2 + k] - q[2 + j]) * qd[2 + k] ** 2
    return f


@njit(cache=True)
def _solve_kkt(q, qd, torques, n_rows):
    """q'' and the multipliers of the first ``n_rows`` of (x_toe, y_toe, phi0) fixed."""
    k = 6 + n_rows
    kkt = np.zeros((k, k))
    kkt[:6, :6] = mass_matrix(q)
    rhs = np.zeros(k)
    rhs[:6] = forces(q, qd, torques)
    for r in range(n_rows):
        kkt[r, 6 + r] = -1.0
        kkt[6 + r, r] = 1.0
    return np.linalg.solve(kkt, rhs)


@njit(cache=True)
def _rhs(y, torques, n_rows):
    out = np.empty(12)
    out[:6] = y[6:]
    out[6:] = _solve_kkt(y[:6], y[6:], torques, n_rows)[:6]
    return out


class Torques:
    """Segment torques held over each step: ``values[k]`` from ``times[k]`` on."""

    def __init__(self, times, values):
        self.times, self.values = np.asarray(times, float), np.asarray(values, float)

    def __call__(self, t: float) -> np.ndarray:
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        return self.values[min(max(k, 0), len(self.values) - 1)]


def accelerations(q, qd, torques, contact: str) -> tuple[np.ndarray, np.ndarray]:
    """q'' and the constraint multipliers (forces on the chain along the rows)."""
    sol = _solve_kkt(np.asarray(q, float), np.asarray(qd, float), np.asarray(torques, float),
                     ROWS[contact].shape[0])  # fmt: skip
    return sol[:6], sol[6:]


def impact(q, qd, contact: str) -> tuple[np.ndarray, np.ndarray]:
    """Velocities after an inelastic impact into ``contact``, and the impulse (rows)."""
    a = ROWS[contact]
    m_inv = np.linalg.inv(mass_matrix(q))
    impulse = -np.linalg.solve(a @ m_inv @ a.T, a @ qd)
    return qd + m_inv @ a.T @ impulse, impulse


def _events(contact: str, torque_of):
    def touch(t, y):
        return min(y[1], heel_y(y[:6]))

    def heel_strike(t, y):
        return FLAT - y[2]

    def heel_off(t, y):
        return -accelerations(y[:6], y[6:], torque_of(t), "flat")[1][2]

    def lift_off(t, y):
        return accelerations(y[:6], y[6:], torque_of(t), contact)[1][1]

    chosen = {"flight": [touch], "toe": [lift_off, heel_strike], "flat": [lift_off, heel_off]}
    for e in chosen[contact]:
        e.terminal, e.direction = True, -1
    return chosen[contact]


def admissible(y, torques, contact: str) -> str:
    """The contact the ground can hold from state ``y``: the heel lets go where it would
    have to pull the foot down, the toe where the reaction would pull it down."""
    if contact == "flat" and accelerations(y[:6], y[6:], torques, "flat")[1][2] > 0.0:
        contact = "toe"
    if contact == "toe" and accelerations(y[:6], y[6:], torques, "toe")[1][1] < 0.0:
        contact = "flight"
    return contact


def run(q0, qd0, torque_of: Torques, t_end: float, t_eval, max_step=1e-3, rtol=1e-9):
    """Integrate from (q0, qd0) in flight to ``t_end``; returns (times, states (n, 12),
    events [(time, name, impulse, contact after)])."""
    y = np.r_[q0, qd0]
    t, contact, log, out_t, out_y = 0.0, "flight", [], [], []
    while t < t_end:
        events = _events(contact, torque_of)

        def rhs(tt, yy, n_rows=ROWS[contact].shape[0]):
            return _rhs(yy, torque_of(tt), n_rows)

        keep = t_eval[(t_eval >= t) & (t_eval <= t_end)]
        sol = solve_ivp(rhs, (t, t_end), y, events=events, t_eval=keep, rtol=rtol,
                        atol=rtol * 1e-2, max_step=max_step, method="DOP853")  # fmt: skip
        out_t.extend(sol.t)
        out_y.extend(sol.y.T)
        if sol.status != 1:
            break
        hit = next(i for i, e in enumerate(sol.t_events) if len(e))
        t, y = sol.t_events[hit][0], sol.y_events[hit][0].copy()
        name = events[hit].__name__
        after_touch = "flat" if heel_y(y[:6]) - y[1] < 1e-9 else "toe"
        after = {"touch": after_touch, "heel_strike": "flat", "heel_off": "toe"}
        contact = after.get(name, "flight")
        if name in ("touch", "heel_strike"):
            if name == "touch" and contact == "toe" and heel_y(y[:6]) < y[1]:
                raise NotImplementedError("a heel-first landing")
            y[6:], impulse = impact(y[:6], y[6:], contact)
        else:
            impulse = np.zeros(0)
        contact = admissible(y, torque_of(t), contact)
        log.append((t, name, impulse, contact))
    return np.array(out_t), np.array(out_y), log
