"""The ground contact of a jumper standing on its toes and heel: pymunk pieces and the reaction.

Shared by the four-segment jumper (``envs.jumper``) and the ankle-only jumper
(``envs.ankle``); the rod (``envs.rod``) has no foot and keeps its own pin.

* The toe is pinned by a ``PivotJoint`` to the static body with ``error_bias = 0`` while the
  vertical ground reaction is positive: a contact shape pins it with the solver's slop and
  bias (a rod pinned that way jumped 1-3 % low; ``envs.rod.sim``).
* The heel is a unilateral ``RotaryLimitJoint`` on the foot's angle (foot flat); a limit joint
  stops the foot inelastically, so a heel that lifts can come down again.
* Every solver setting is explicit and in SI units (pymunk's defaults are for games in pixels).
* The ground reaction is the bodies' momentum change over a step,
  ``F = sum m_i dv_i / dt + M g`` (:func:`read_momentum`): pymunk's constraint impulses are
  unsigned, and the joint impulses between bodies cancel in the sum.
"""

from __future__ import annotations

import math

import pymunk
from numba import njit

from envs.constants import GRAVITY
from envs.ground.chipmunk import VX, VY, X, Y

JOINT_ERROR_BIAS = 0.0  # correct all positional joint error at every step (no drift)
# The stop sits this far inside the flat-foot angle so that it is engaged from the first step
# (exactly at its limit pymunk leaves it inactive for a step: the jumper's foot sagged and the
# vertical ground reaction read 0.58 body weights in the first step of a static hold).
HEEL_STOP_PRELOAD_RAD = 1e-6
# The heel stop is unilateral; pymunk switches it off when exactly at the limit, so it keeps
# 0.18 % of its penetration per second (pymunk's default rate) to stay engaged while flat.
HEEL_STOP_ERROR_BIAS = 0.9**60


def new_space(iterations: int) -> pymunk.Space:
    """An empty Space under gravity with every solver setting explicit, in SI units."""
    space = pymunk.Space()
    space.gravity = (0.0, -GRAVITY)
    space.iterations = iterations
    space.damping = 1.0
    space.collision_slop = 0.0
    space.idle_speed_threshold = 0.0
    space.sleep_time_threshold = math.inf
    return space


def joint(a: pymunk.Body, b: pymunk.Body, anchor_a, anchor_b) -> pymunk.PivotJoint:
    """A frictionless revolute between two bodies, its error corrected fully every step."""
    j = pymunk.PivotJoint(a, b, anchor_a, anchor_b)
    j.error_bias, j.max_bias, j.collide_bodies = JOINT_ERROR_BIAS, math.inf, False
    return j


def toe_pin(space: pymunk.Space, foot: pymunk.Body, toe_anchor, at=(0.0, 0.0)) -> pymunk.PivotJoint:
    """The toe (``toe_anchor`` in the foot's frame) pinned to the ground point ``at``."""
    return joint(space.static_body, foot, at, toe_anchor)


def heel_stop(space: pymunk.Space, foot: pymunk.Body, flat_angle: float) -> pymunk.RotaryLimitJoint:
    """The heel on the floor: the foot's pymunk angle stays <= ``flat_angle`` (foot flat)."""
    stop = pymunk.RotaryLimitJoint(space.static_body, foot, 0.0, flat_angle - HEEL_STOP_PRELOAD_RAD)
    stop.error_bias, stop.max_bias = HEEL_STOP_ERROR_BIAS, math.inf
    return stop


@njit(cache=True)
def read_momentum(batch, s, m):
    """Copy the moving bodies' records from the batch into ``s.bodies``, then the COM, its
    velocity and the mean ground reaction over the last step into ``s.com``,
    ``s.com_velocity``, ``s.grf`` (``s.v_prev`` holds the velocities of the step before).

    ``s`` is a state record with fields bodies (n, 6), v_prev (n, 2), com, com_velocity,
    grf (2,); ``m`` a model record with mass (n,), total_mass, dt, gravity.
    """
    rec = s.bodies
    v_prev = s.v_prev
    com = s.com
    com_v = s.com_velocity
    n = rec.shape[0]
    for i in range(n):
        for j in range(6):
            rec[i, j] = batch[i, j]
    com[0] = com[1] = com_v[0] = com_v[1] = 0.0
    fx = 0.0
    fy = 0.0
    for i in range(n):
        mass = m.mass[i]
        com[0] += mass * rec[i, X]
        com[1] += mass * rec[i, Y]
        com_v[0] += mass * rec[i, VX]
        com_v[1] += mass * rec[i, VY]
        fx += mass * (rec[i, VX] - v_prev[i, 0])
        fy += mass * (rec[i, VY] - v_prev[i, 1])
        v_prev[i, 0] = rec[i, VX]
        v_prev[i, 1] = rec[i, VY]
    com[0] /= m.total_mass
    com[1] /= m.total_mass
    com_v[0] /= m.total_mass
    com_v[1] /= m.total_mass
    s.grf[0] = fx / m.dt
    s.grf[1] = fy / m.dt + m.total_mass * m.gravity
