"""The compiled physics-step loop of the rod (numba), calling Chipmunk directly.

One physics step on the ground: the generator torque on the rod -> Chipmunk's step -> the body
read back -> the ground reaction from the momentum change, ``F = m dv/dt - m g``.  A step whose
reaction comes out negative (unless the rod lies on its stop) is undone, and the kernel
returns LIFT_OFF for Python to remove the pin and the stop and take the step again in flight
(``envs.rod.sim.RodSimulator``).  In flight the rod is lowered by g dt^2 / 2 per step (the
exact ballistic motion) and the kernel returns APEX after the step whose vertical velocity is
no longer positive.  The arithmetic is that of the Python step it replaces, in the same order,
so both give the same bits (tests/test_behaviour.py).
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from numba import njit

from envs.ground.chipmunk import (
    ANGLE,
    OMEGA,
    VX,
    VY,
    X,
    Y,
    batch_view,
    cp_body_set_angle,
    cp_body_set_angular_velocity,
    cp_body_set_position,
    cp_body_set_torque,
    cp_body_set_velocity,
    cp_space_each_body,
    cp_space_step,
)

_F8 = np.float64
MODEL_DTYPE = np.dtype(
    [("dt", _F8), ("gravity", _F8), ("mass", _F8)], align=True
)  # the rod's constants (one record)
STATE_DTYPE = np.dtype(
    [
        ("time", _F8),  # s since reset
        ("last_fy", _F8),  # vertical reaction of the last step on the ground (N)
        ("fy_try", _F8),  # the reaction of the step undone at lift-off (N)
        ("grf", _F8, (2,)),  # reaction over the last step (N); zero in flight
        ("grf_sum", _F8, (2,)),  # summed over the steps of the last call (N)
    ],
    align=True,
)  # the rod's mutable state between kernel calls (one record)


class Event(IntEnum):
    """Why the kernel returned."""

    RAN = 0
    LIFT_OFF = 1  # the last step was undone: take it again in flight
    APEX = 2


@njit(cache=True)
def _set_body(cbody, rec):
    cp_body_set_position(cbody, rec[X], rec[Y])
    cp_body_set_velocity(cbody, rec[VX], rec[VY])
    cp_body_set_angle(cbody, rec[ANGLE])
    cp_body_set_angular_velocity(cbody, rec[OMEGA])


@njit(cache=True)
def run_kernel(n_steps, torque, on_ground, chip, batch_count, batch, model, state):
    """Advance up to ``n_steps`` physics steps under ``torque`` (N m, on the ground); returns
    (steps taken, Event).  ``state.grf_sum`` is zeroed and then sums the steps' reactions;
    ``batch`` holds the body's record before the call and after each step."""
    c = chip[0]
    s = state[0]
    m = model[0]
    body = c.bodies[0]
    dt = m.dt
    s.grf_sum[0] = s.grf_sum[1] = 0.0
    saved = np.empty(6)
    for k in range(n_steps):
        if not on_ground:
            cp_space_step(c.space, dt)
            batch_count[0] = 0
            cp_space_each_body(c.space, c.batch_iterator, c.batch_data)
            batch[0, Y] = batch[0, Y] - 0.5 * m.gravity * dt * dt  # exact ballistic flight
            cp_body_set_position(body, batch[0, X], batch[0, Y])
            s.time += dt
            s.grf[0] = s.grf[1] = 0.0
            if batch[0, VY] <= 0.0:
                return k + 1, Event.APEX
            continue
        saved[:] = batch[0]
        cp_body_set_torque(body, torque)
        cp_space_step(c.space, dt)
        batch_count[0] = 0
        cp_space_each_body(c.space, c.batch_iterator, c.batch_data)
        fx = m.mass * (batch[0, VX] - saved[VX]) / dt
        fy = m.mass * (batch[0, VY] - saved[VY]) / dt + m.mass * m.gravity
        lying = not (0.0 < batch[0, ANGLE] < math.pi)  # on its stop: flat on the ground
        if fy < 0.0 and not lying:
            _set_body(body, saved)  # undone: Python takes the step again in flight
            batch[0, :] = saved
            cp_body_set_torque(body, 0.0)
            s.fy_try = fy
            return k, Event.LIFT_OFF
        cp_body_set_torque(body, 0.0)
        s.time += dt
        s.last_fy = fy
        s.grf[0] = fx
        s.grf[1] = fy
        s.grf_sum[0] += fx
        s.grf_sum[1] += fy
    return n_steps, Event.RAN


@njit(cache=True)
def run_batch(n_steps, active, torques, on_ground, chips, batch_addresses, batch_rows,
              count_addresses, model, states, taken, events):  # fmt: skip
    """:func:`run_kernel` for each rod ``i`` with ``active[i]``, on row ``i`` of each stacked
    argument (``envs.rod.batch``): each steps exactly as alone."""
    for i in np.flatnonzero(active):  # the others keep taken 0 and Event.RAN (the caller's)
        batch, count = batch_view(batch_addresses[i], batch_rows[i], count_addresses[i])
        taken[i], events[i] = run_kernel(
            n_steps, torques[i], on_ground[i], chips[i : i + 1], count, batch, model,
            states[i : i + 1],
        )  # fmt: skip
