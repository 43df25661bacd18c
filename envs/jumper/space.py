"""The jumper's pymunk Space: four bodies, the joints, the toe pin and the heel stop.

Four bodies (foot, shank, thigh, HAT; ``envs.jumper.body``) joined by pivot joints, the toe
pinned to the ground by a pivot joint while the vertical ground reaction is positive, and the
heel contact a unilateral rotary stop on the foot (foot angle theta1 >= 34 deg = foot flat;
Pandy et al. 1990, App. 1, used a stiff damped torsional spring for the same job).

The toe pin, the heel stop and the solver settings are the shared ones of ``envs.ground.contact``.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from envs.ground.contact import heel_stop, joint, new_space, toe_pin
from envs.jumper.body import BodyParameters
from envs.jumper.posture import chain_points

# 30 moves the squat optimum's height by 3e-6 relative against 60 at 1 ms, and joint gaps stay
# << 0.1 mm (tests/test_jumper.py); 20 moved a fixed push by 0.7 % (docs/speed.md).
SOLVER_ITERATIONS = 30


def build_space(body: BodyParameters) -> tuple[pymunk.Space, list[pymunk.Body]]:
    """A Space with the four segment bodies and no constraints (:func:`pose` adds them)."""
    space = new_space(SOLVER_ITERATIONS)
    bodies = [pymunk.Body(body.mass_kg[i], body.inertia_kgm2[i]) for i in range(4)]
    space.add(*bodies)
    return space, bodies


def pose(
    space: pymunk.Space, bodies: list[pymunk.Body], phi: np.ndarray, body: BodyParameters
) -> tuple[list[pymunk.PivotJoint], pymunk.PivotJoint, pymunk.RotaryLimitJoint]:
    """Put the bodies at rest in the chain ``phi``, toe at the origin, with new constraints.

    The constraints are made afresh every time: their warm-start impulses start from zero, as
    in a new Space, so a reset simulator runs bit for bit like a new one (Chipmunk scales the
    cached impulses of a Space's first step by 0, later ones by 1: both multiply the zero
    impulses of new joints).

    Returns:
        The ankle, knee and hip joints, the toe pin and the heel stop.
    """
    for c in list(space.constraints):
        space.remove(c)
    pts = chain_points(phi, body)
    for i, b in enumerate(bodies):
        e = np.array([math.cos(phi[i]), math.sin(phi[i])])
        b.position = tuple(pts[i] + body.com_from_distal_m[i] * e)
        b.angle = float(phi[i])
        b.velocity = (0.0, 0.0)
        b.angular_velocity = 0.0
        b.torque = 0.0
        b.force = (0.0, 0.0)
    joints = []
    c = body.com_from_distal_m
    for i in range(3):  # ankle, knee, hip: proximal end of i = distal end of i + 1
        joints.append(
            joint(bodies[i], bodies[i + 1], (body.length_m[i] - c[i], 0.0), (-c[i + 1], 0.0))
        )
    toe = toe_pin(space, bodies[0], (-c[0], 0.0))
    # Foot angle phi0 <= 146 deg (theta1 >= 34 deg): the heel cannot go below the floor.
    heel = heel_stop(space, bodies[0], body.foot_flat_phi0_rad)
    space.add(*joints, toe, heel)
    return joints, toe, heel
