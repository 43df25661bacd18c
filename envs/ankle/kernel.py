"""The compiled physics-step loop of the ankle-only jumper (numba), calling Chipmunk directly.

One physics step: ankle angle and rate from the body records -> the torque model's state over
the step (``envs.ankle.actuator``) -> the ankle torque on foot and body -> Chipmunk's step ->
both bodies read back -> COM, its velocity and the ground reaction from the momentum change
(``envs.ground.contact``) -> events and blow-up checks -> an optional recorded sample.
``envs.ankle.simulator.AnkleSimulator`` owns the arrays; their layouts are below.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from numba import njit

from envs.ankle.actuator import advance, torque
from envs.ground.chipmunk import (
    ANGLE,
    N_BODY_COLUMNS,
    OMEGA,
    X,
    Y,
    batch_view,
    cp_body_set_torque,
    cp_space_each_body,
    cp_space_step,
    lower_bodies,
)
from envs.ground.contact import read_momentum

N_BODIES = 2  # foot, body
_F8 = np.float64

MODEL_DTYPE = np.dtype(
    [
        ("dt", _F8),  # physics step (s)
        ("gravity", _F8),  # m/s^2
        ("mass", _F8, (N_BODIES,)),  # kg
        ("total_mass", _F8),  # kg
        ("foot_ankle", _F8),  # foot COM -> ankle along the foot (m): l2
        ("foot_toe", _F8),  # foot COM -> toe (m): -l1
        ("body_ankle", _F8),  # body COM -> ankle along the body (m): -l3
        ("flat_phi0", _F8),  # foot direction (rad) above which the heel counts as off
        ("fall_theta2", _F8),  # the body segment this far (rad) from vertical: a fall
        ("max_angular_velocity", _F8),  # rad/s
        ("max_joint_gap", _F8),  # m
    ],
    align=True,
)

STATE_DTYPE = np.dtype(
    [
        ("bodies", _F8, (N_BODIES, N_BODY_COLUMNS)),  # ANGLE, X, Y, VX, VY, OMEGA
        ("v_prev", _F8, (N_BODIES, 2)),
        ("com", _F8, (2,)),
        ("com_velocity", _F8, (2,)),
        ("grf", _F8, (2,)),  # mean ground reaction over the last step (N)
        ("grf_prev", _F8, (2,)),
        ("actuator", _F8),  # the torque model's state (envs.ankle.actuator)
        ("torque", _F8),  # ankle torque of the last step (N m)
        ("omega_prev", _F8),  # ankle rate at the start of the last step (rad/s)
        ("time", _F8),
        ("heel_off_time", _F8),  # end of the first step with the heel off (s); -1: not yet
        ("max_ground_height", _F8),  # highest H on the ground (m)
    ],
    align=True,
)

SAMPLE_DTYPE = np.dtype(
    [
        ("bodies", _F8, (N_BODIES, N_BODY_COLUMNS)),
        ("com", _F8, (2,)),
        ("com_velocity", _F8, (2,)),
        ("grf", _F8, (2,)),
        ("actuator", _F8),
        ("torque", _F8),
        ("excitation", _F8),
    ],
    align=True,
)


class Event(IntEnum):
    """Why the kernel returned."""

    RAN = 0
    LIFT_OFF = 1  # the vertical reaction turned negative: the caller removes the toe pin
    APEX = 2
    FALL = 3  # the body segment tipped beyond fall_theta2 from vertical on the ground
    NOT_FINITE = 4
    SPIN = 5
    GAP = 6


@njit(cache=True)
def ankle_angle(rec):
    """theta = theta1 + theta2 = pi - phi_foot + phi_body (rad) and its rate."""
    return math.pi - rec[0, ANGLE] + rec[1, ANGLE], rec[1, OMEGA] - rec[0, OMEGA]


@njit(cache=True)
def _joint_gap(rec, m, on_ground):
    """Largest anchor separation (m) of the ankle and (on the ground) the toe pin."""
    ax = rec[0, X] + m.foot_ankle * math.cos(rec[0, ANGLE])
    ay = rec[0, Y] + m.foot_ankle * math.sin(rec[0, ANGLE])
    bx = rec[1, X] + m.body_ankle * math.cos(rec[1, ANGLE])
    by = rec[1, Y] + m.body_ankle * math.sin(rec[1, ANGLE])
    worst = math.hypot(ax - bx, ay - by)
    if on_ground:
        tx = rec[0, X] + m.foot_toe * math.cos(rec[0, ANGLE])
        ty = rec[0, Y] + m.foot_toe * math.sin(rec[0, ANGLE])
        worst = max(worst, math.hypot(tx, ty))
    return worst


@njit(cache=True)
def _event(s, m, on_ground):
    """The event a step ended in; updates the heel-off time and the highest H."""
    rec = s.bodies
    finite = math.isfinite(s.grf[0]) and math.isfinite(s.grf[1]) and math.isfinite(s.torque)
    spin = 0.0
    for i in range(N_BODIES):
        spin = max(spin, abs(rec[i, OMEGA]))
        for j in range(N_BODY_COLUMNS):
            finite = finite and math.isfinite(rec[i, j])
    if not finite:
        return Event.NOT_FINITE
    if spin > m.max_angular_velocity:
        return Event.SPIN
    if _joint_gap(rec, m, on_ground) > m.max_joint_gap:
        return Event.GAP
    if not on_ground:
        return Event.APEX if s.com_velocity[1] <= 0.0 else Event.RAN
    if s.grf[1] < 0.0:
        return Event.LIFT_OFF
    if s.heel_off_time < 0.0 and rec[0, ANGLE] < m.flat_phi0:
        s.heel_off_time = s.time
    h = s.com[1] + max(s.com_velocity[1], 0.0) ** 2 / (2.0 * m.gravity)
    s.max_ground_height = max(s.max_ground_height, h)
    if abs(rec[1, ANGLE] - 0.5 * math.pi) > m.fall_theta2:
        return Event.FALL
    return Event.RAN


@njit(cache=True)
def record_sample(samples, k, s, u):
    sample = samples[k]
    sample.bodies[:, :] = s.bodies
    sample.com[:] = s.com
    sample.com_velocity[:] = s.com_velocity
    sample.grf[:] = s.grf
    sample.actuator = s.actuator
    sample.torque = s.torque
    sample.excitation = u


@njit(cache=True)
def _step_actuator(s, u0, u1, ts, dt, a):
    """Advance the torque model over the step; returns the torque applied during it.

    The torque model sees a rate extrapolated from the last two (2 w_k - w_(k-1)) and the
    ankle angle half a step ahead along it; the torque applied is the model's at the step's
    midpoint.  This scheme was chosen by measurement among three (docs/ankle-jump.md): the
    height converges at first order in every one (pymunk's step is first order), and with it
    every model's three-phase jump is within 0.1 % of the ODE at 0.25 ms; with the start-of-
    step angle model A was 0.18 % off there (the steep T0(theta) read late)."""
    theta, omega = ankle_angle(s.bodies)
    rate = 2.0 * omega - s.omega_prev
    s.omega_prev = omega
    mid, half = theta + 0.5 * dt * rate, 0.5 * dt
    x = advance(s.actuator, u0, u1, ts, mid, rate, half, a)
    t = torque(x, mid, a)
    rest = ts - half  # the switch, if any, in the second half
    s.actuator = advance(x, u0 if rest > 0.0 else u1, u1, max(rest, 0.0), mid, rate, half, a)
    s.torque = t
    return t


@njit(cache=True)
def run_kernel(n_steps, u0s, u1s, tss, on_ground, chip, batch_count, batch, model, state, act,
               samples):  # fmt: skip
    """Advance up to ``n_steps`` physics steps; returns (steps taken, Event).

    ``u0s, u1s, tss``: excitation before / after a switch and the switch time in the step,
    (1,) for every step or (n_steps,); ``chip`` the Chipmunk record (``envs.ground.chipmunk``),
    ``batch_count``/``batch`` the batch reader's counter and records, ``model``/``state``
    records of the dtypes above, ``act`` the actuator record (``envs.ankle.actuator``),
    ``samples`` a ``SAMPLE_DTYPE`` array (n_steps rows, or 0).  In flight every body is
    lowered by g dt^2 / 2 per step (``envs.ground.chipmunk.lower_bodies``).
    """
    c = chip[0]
    s = state[0]
    m = model[0]
    a = act[0]
    shift = -0.5 * m.gravity * m.dt * m.dt
    for k in range(n_steps):
        r = k if u0s.shape[0] > 1 else 0
        t = _step_actuator(s, u0s[r], u1s[r], tss[r], m.dt, a)
        cp_body_set_torque(c.bodies[0], -t)  # theta1 up (heel up) on the foot
        cp_body_set_torque(c.bodies[1], t)  # theta2 up (backward) on the body
        cp_space_step(c.space, m.dt)
        s.time += m.dt
        batch_count[0] = 0
        cp_space_each_body(c.space, c.batch_iterator, c.batch_data)
        if not on_ground:
            lower_bodies(c.bodies, batch, shift)
        s.grf_prev[0] = s.grf[0]
        s.grf_prev[1] = s.grf[1]
        read_momentum(batch, s, m)
        if not on_ground:
            s.grf[0] = s.grf[1] = 0.0
        event = _event(s, m, on_ground)
        if samples.shape[0] > 0:
            record_sample(samples, k, s, u0s[r])
        if event != Event.RAN:
            return k + 1, event
    return n_steps, Event.RAN


@njit(cache=True)
def run_batch(n_steps, active, us, no_switch, on_ground, chips, batch_addresses, batch_rows,
              count_addresses, model, states, act, samples, taken, events):  # fmt: skip
    """:func:`run_kernel` for each simulator ``i`` with ``active[i]``, in one call, on row
    ``i`` of each stacked argument (``envs.ankle.batch``): each steps exactly as alone.
    ``us`` (n,) holds each one's excitation; ``taken``/``events`` receive the results."""
    for i in np.flatnonzero(active):  # the others keep taken 0 and Event.RAN (the caller's)
        batch, count = batch_view(batch_addresses[i], batch_rows[i], count_addresses[i])
        u = us[i : i + 1]
        taken[i], events[i] = run_kernel(
            n_steps, u, u, no_switch, on_ground[i], chips[i : i + 1], count, batch, model,
            states[i : i + 1], act, samples,
        )  # fmt: skip
