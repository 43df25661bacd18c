"""The compiled physics-step loop of the jumper (numba), calling Chipmunk directly.

One physics step: joint angles from the body records -> one step of the eight muscles
(``envs.jumper.muscles.step_kernel``) plus the passive joint moments
(``envs.jumper.joint_passive``) -> segment torques -> Chipmunk's step -> every body read
back -> COM, COM velocity and the ground reaction from the momentum change -> events and
blow-up checks -> an optional recorded sample.  :func:`run_kernel` loops over steps until
one ends in an event; ``envs.jumper.simulator.JumperSimulator`` owns the arrays it is given,
whose layouts are in ``envs.jumper.layout``:

==================  =========================================================================
argument            what
==================  =========================================================================
``u0s, u1s, tss``   excitations before / after a switch, switch times in the step: (1, 8)
                    for every step or (n_steps, 8), one row per step
``on_ground``       the toe is pinned (fixed during a call: lift-off returns to Python)
``chip``            ``CHIPMUNK_DTYPE`` record: the Space, the four bodies, the batch reader
``batch_count``     the batch reader's fill counter (``BodyBatch.count``)
``batch``           the batch reader's float records (``BodyBatch.values``)
``model``           ``MODEL_DTYPE`` record: physics step, masses, anchors, failure limits
``state``           ``BODY_STATE_DTYPE`` record: body records, COM, ground reaction, clock
``m*``              ``MuscleSet``'s state, table, scalars, geometry and outputs
``passive``         ``PASSIVE_DTYPE`` record: the passive joint moments' parameters
``samples``         ``SAMPLE_DTYPE`` array (n_steps rows, or 0: nothing recorded)
==================  =========================================================================
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from envs.ground.chipmunk import (
    ANGLE,
    OMEGA,
    VY,
    X,
    Y,
    batch_view,
    cp_body_set_torque,
    cp_space_each_body,
    cp_space_step,
    lower_bodies,
)
from envs.ground.contact import read_momentum as _read_momentum
from envs.jumper.joint_passive import passive_moments
from envs.jumper.layout import Event
from envs.jumper.muscles import step_kernel


@njit(cache=True)
def segment_torques(m_ankle, m_knee, m_hip, out):
    """Joint extension moments (ankle, knee, hip) -> torques on foot, shank, thigh, HAT."""
    out[0] = -m_ankle
    out[1] = m_ankle + m_knee
    out[2] = -m_knee - m_hip
    out[3] = m_hip


@njit(cache=True)
def _joint_torques(s, m, u0, u1, ts, mstate, mtable, mscalars, mgeometry, mout, passive):
    """Joint angles from the body records, one muscle step, the passive joint moments,
    segment torques; 0 or 1 (bad)."""
    rec = s.bodies
    q = s.joint_angles
    qd = s.joint_velocities
    q[0] = math.pi - rec[0, ANGLE] + rec[1, ANGLE]  # envs.jumper.body.joint_angles
    q[1] = math.pi - rec[2, ANGLE] + rec[1, ANGLE]
    q[2] = math.pi + rec[3, ANGLE] - rec[2, ANGLE]
    qd[0] = rec[1, OMEGA] - rec[0, OMEGA]
    qd[1] = rec[1, OMEGA] - rec[2, OMEGA]
    qd[2] = rec[3, OMEGA] - rec[2, OMEGA]
    flag = step_kernel(mstate, u0, u1, ts, q, qd, m.dt, mtable, mscalars, mgeometry, mout)
    moments = mout[0].moments
    pm = s.passive_moments
    passive_moments(q, qd, passive, pm)
    ma = (moments[0] + pm[0]) * m.n_legs
    mk = (moments[1] + pm[1]) * m.n_legs
    mh = (moments[2] + pm[2]) * m.n_legs
    segment_torques(ma, mk, mh, s.torques)
    if not (math.isfinite(ma) and math.isfinite(mk) and math.isfinite(mh)):
        return 1
    return flag


@njit(cache=True)
def read_momentum(batch, state, model):
    """Copy the body records from the batch into ``state``, then COM, COM velocity and the
    ground reaction F = sum m_i dv_i / dt + M g over the last step
    (``envs.ground.contact.read_momentum``)."""
    _read_momentum(batch, state[0], model[0])


@njit(cache=True)
def max_joint_gap(state, model, on_ground):
    """Largest anchor separation (m) of the ankle, knee, hip joints and (on the ground) the
    foot's pin, from the body records of ``state``."""
    s = state[0]
    return _max_joint_gap(s.bodies, model[0].anchors, on_ground, s.pin_point, s.pin_anchor)


@njit(cache=True)
def foot_point(rec, ax, ay):
    """World position (x, y) of the point (ax, ay) of the foot's frame (from its COM)."""
    c = math.cos(rec[0, ANGLE])
    s = math.sin(rec[0, ANGLE])
    return rec[0, X] + ax * c - ay * s, rec[0, Y] + ax * s + ay * c


@njit(cache=True)
def _max_joint_gap(rec, anchors, on_ground, pin_point, pin_anchor):
    """``max_joint_gap``; ``anchors`` (7,) as ``MODEL_DTYPE.anchors``."""
    worst = 0.0
    for i in range(3):
        ax = rec[i, X] + anchors[i] * math.cos(rec[i, ANGLE])
        ay = rec[i, Y] + anchors[i] * math.sin(rec[i, ANGLE])
        bx = rec[i + 1, X] + anchors[4 + i] * math.cos(rec[i + 1, ANGLE])
        by = rec[i + 1, Y] + anchors[4 + i] * math.sin(rec[i + 1, ANGLE])
        worst = max(worst, math.hypot(ax - bx, ay - by))
    if on_ground:
        px, py = foot_point(rec, pin_anchor[0], pin_anchor[1])
        worst = max(worst, math.hypot(px - pin_point[0], py - pin_point[1]))
    return worst


@njit(cache=True)
def record_sample(samples, k, state, mstate, mout, u0):
    """Fill row ``k`` of ``samples`` (``SAMPLE_DTYPE``) from the body state and the muscles."""
    sample = samples[k]
    s = state[0]
    sample.bodies[:, :] = s.bodies
    sample.com[:] = s.com
    sample.com_velocity[:] = s.com_velocity
    sample.grf[:] = s.grf
    sample.activation[:] = mstate[0]
    sample.tendon_force[:] = mout[0].tendon_force
    sample.excitation[:] = u0


@njit(cache=True)
def collapsed(state, model):
    """The jumper has collapsed (see :func:`_collapsed`)."""
    return _collapsed(state[0].bodies, model[0])


@njit(cache=True)
def _collapsed(rec, m):
    """The hip (``m.hip_to_hat_com`` below the HAT COM along the HAT) has sunk below
    ``m.collapse_hip_height`` or the trunk has tipped past horizontal."""
    hip_y = rec[3, Y] - m.hip_to_hat_com * math.sin(rec[3, ANGLE])
    return hip_y < m.collapse_hip_height or not (0.0 < rec[3, ANGLE] < math.pi)


@njit(cache=True)
def _ground_event(s, m):
    """Event of a step on the ground; updates the heel-off time and the highest H."""
    if s.grf[1] < 0.0:
        return Event.LIFT_OFF
    if s.landed > 0.0:
        s.landing_grf_peak = max(s.landing_grf_peak, s.grf[1])
        if s.heel_pinned > 0.0:
            if foot_point(s.bodies, m.anchors[3], 0.0)[1] <= 0.0:
                return Event.TOE_DOWN
        elif s.bodies[0, ANGLE] < m.flat_phi0:
            s.heel_up = 1.0
        elif s.heel_up > 0.0:
            s.heel_up = 0.0
            return Event.HEEL_DOWN
    if s.heel_off_time < 0.0 and s.bodies[0, ANGLE] < m.flat_phi0:
        s.heel_off_time = s.time
    h = s.com[1] + max(s.com_velocity[1], 0.0) ** 2 / (2.0 * m.gravity)
    if h > s.max_ground_height:
        s.max_ground_height = h
    if _collapsed(s.bodies, m):
        return Event.COLLAPSE
    return Event.RAN


@njit(cache=True)
def _flight_event(s, m):
    """Event of a step in flight: the apex, or with ``m.landing`` a foot point (toe or
    heel) at or below the ground and moving down."""
    if m.landing == 0.0:
        return Event.APEX if s.com_velocity[1] <= 0.0 else Event.RAN
    rec = s.bodies
    c = math.cos(rec[0, ANGLE])
    sn = math.sin(rec[0, ANGLE])
    for ax, ay in ((m.anchors[3], 0.0), (m.heel_anchor[0], m.heel_anchor[1])):
        # at or below the ground and coming down (at lift-off the toe is there, going up)
        y = rec[0, Y] + ax * sn + ay * c
        vy = rec[0, VY] + rec[0, OMEGA] * (ax * c - ay * sn)
        if y <= 0.0 and vy < 0.0:
            return Event.TOUCH_DOWN
    return Event.RAN


@njit(cache=True)
def _blow_up(s, m, on_ground, event):
    """``event``, or the failure the state shows: not finite, spinning, joints apart."""
    rec = s.bodies
    finite = math.isfinite(s.grf[0]) and math.isfinite(s.grf[1])
    spin = 0.0
    for i in range(4):
        spin = max(spin, abs(rec[i, OMEGA]))
        for j in range(5):
            finite = finite and math.isfinite(rec[i, j])
    if not (finite and math.isfinite(spin)):
        return Event.NOT_FINITE
    if spin > m.max_angular_velocity:
        return Event.SPIN
    if _max_joint_gap(rec, m.anchors, on_ground, s.pin_point, s.pin_anchor) > m.max_joint_gap:
        return Event.GAP
    return event


@njit(cache=True)
def run_kernel(
    n_steps,
    u0s,
    u1s,
    tss,
    on_ground,
    chip,
    batch_count,
    batch,
    model,
    state,
    mstate,
    mtable,
    mscalars,
    mgeometry,
    mout,
    passive,
    samples,
):
    """Advance up to ``n_steps`` physics steps; returns (steps taken, Event).

    Arguments: the module docstring's table.  It stops early after a step that ends in an
    event: the ground reaction turned negative (LIFT_OFF: the caller removes the toe pin),
    the flight apex (or, landing, a touch-down), a toe-down on a pinned heel, a collapse, a
    failure.  In flight every body is lowered by g dt^2 / 2
    per step: pymunk moves the positions with the start-of-step velocity, so its flight rises
    that much above the exact ballistic motion, uniformly, which no joint notices.
    """
    c = chip[0]
    s = state[0]
    m = model[0]
    shift = -0.5 * m.gravity * m.dt * m.dt
    muscles = (mstate, mtable, mscalars, mgeometry, mout)
    for k in range(n_steps):
        r = k if u0s.shape[0] > 1 else 0
        u0 = u0s[r]
        if _joint_torques(s, m, u0, u1s[r], tss[r], *muscles, passive):
            return k, Event.MUSCLE_FAILURE
        for i in range(4):
            cp_body_set_torque(c.bodies[i], s.torques[i])
        cp_space_step(c.space, m.dt)
        s.time += m.dt
        batch_count[0] = 0
        cp_space_each_body(c.space, c.batch_iterator, c.batch_data)
        if not on_ground:
            lower_bodies(c.bodies, batch, shift)
        s.grf_prev[1] = s.grf[1]
        s.grf_prev[0] = s.grf[0]
        _read_momentum(batch, s, m)
        if on_ground:
            event = _ground_event(s, m)
        else:
            s.grf[0] = s.grf[1] = 0.0
            event = _flight_event(s, m)
        event = _blow_up(s, m, on_ground, event)
        if samples.shape[0] > 0:
            record_sample(samples, k, state, mstate, mout, u0)
        if event != Event.RAN:
            return k + 1, event
    return n_steps, Event.RAN


@njit(cache=True)
def run_batch(
    n_steps,
    active,
    us,
    no_switch,
    on_ground,
    chips,
    batch_addresses,
    batch_rows,
    count_addresses,
    model,
    states,
    mstates,
    mtable,
    mscalars,
    mgeometry,
    mouts,
    passive,
    samples,
    taken,
    events,
):
    """:func:`run_kernel` for each simulator ``i`` with ``active[i]``, in one call: the same
    code on row ``i`` of each stacked argument (``envs.jumper.batch``), so each simulator steps
    exactly as it would alone.  ``us`` (n, 8) holds each one's excitations for all its steps;
    its batch reader is reached through addresses (``envs.ground.chipmunk.batch_view``);
    ``taken[i]`` and ``events[i]`` receive what ``run_kernel`` returned."""
    for i in np.flatnonzero(active):  # the others keep taken 0 and Event.RAN (the caller's)
        batch, count = batch_view(batch_addresses[i], batch_rows[i], count_addresses[i])
        u = us[i : i + 1]
        taken[i], events[i] = run_kernel(
            n_steps,
            u,
            u,
            no_switch,
            on_ground[i],
            chips[i : i + 1],
            count,
            batch,
            model,
            states[i : i + 1],
            mstates[i],
            mtable,
            mscalars,
            mgeometry,
            mouts[i : i + 1],
            passive,
            samples,
        )
