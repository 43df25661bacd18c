"""Memory layouts shared by the simulator and its compiled step kernel: the one source.

The kernel (``envs.jumper.kernel``) is numba code that reads and writes numpy arrays; these
layouts name every slot of them.  Structured dtypes (numba reads their fields by name as cheaply
as array slots) hold the per-simulator constants, the mutable body state and one recorded
sample per physics step; an enum names the kernel's events (a body record's columns are
``envs.ground.chipmunk``'s).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

from envs.ground.chipmunk import N_BODY_COLUMNS, chipmunk_dtype
from envs.jumper.muscle_params import N_MUSCLES

N_SEGMENTS = 4  # foot, shank, thigh, HAT (envs.jumper.body)

_F8 = np.float64

MODEL_DTYPE = np.dtype(
    [
        ("dt", _F8),  # physics step (s)
        ("gravity", _F8),  # m/s^2
        ("mass", _F8, (N_SEGMENTS,)),  # segment masses (kg)
        ("total_mass", _F8),  # kg
        ("n_legs", _F8),  # actuators are one leg; the skeleton carries both
        # Joint anchors along each segment axis from its COM (m): the proximal ends of foot,
        # shank, thigh ([0:3]) and the distal ends of all four ([3:7]; the foot's is the toe).
        ("anchors", _F8, (7,)),
        ("flat_phi0", _F8),  # foot direction (rad) above which the heel counts as off
        ("hip_to_hat_com", _F8),  # m, for the collapse test
        ("collapse_hip_height", _F8),  # m
        ("max_angular_velocity", _F8),  # rad/s
        ("max_joint_gap", _F8),  # m
        ("landing", _F8),  # 1: fly on past the apex to touch-down (JumpLand); 0: stop at the apex
        ("heel_anchor", _F8, (2,)),  # the heel in the foot's frame, from its COM (m)
    ],
    align=True,
)
"""Constants of one simulator, fixed at construction (one record)."""

BODY_STATE_DTYPE = np.dtype(
    [
        ("bodies", _F8, (N_SEGMENTS, N_BODY_COLUMNS)),  # body records, columns ANGLE..OMEGA
        ("v_prev", _F8, (N_SEGMENTS, 2)),  # COM velocities at the end of the previous step
        ("com", _F8, (2,)),  # whole-body COM (m)
        ("com_velocity", _F8, (2,)),  # m/s
        ("grf", _F8, (2,)),  # mean ground reaction over the last step (N)
        ("grf_prev", _F8, (2,)),  # the same over the step before
        ("joint_angles", _F8, (3,)),  # ankle, knee, hip (rad), for the muscles
        ("joint_velocities", _F8, (3,)),  # rad/s
        ("passive_moments", _F8, (3,)),  # passive joint moments of ONE leg, last step (N m)
        ("torques", _F8, (N_SEGMENTS,)),  # segment torques of the last step (N m)
        ("time", _F8),  # s since reset
        ("heel_off_time", _F8),  # end of the first step with the heel off (s); -1: not yet
        ("max_ground_height", _F8),  # highest H = y + max(v_y, 0)^2 / 2g on the ground (m)
        ("pin_point", _F8, (2,)),  # where the foot is pinned to the ground (m)
        ("pin_anchor", _F8, (2,)),  # the pinned foot point in the foot's frame, from its COM
        ("heel_pinned", _F8),  # 1: the heel is the pinned point (landed heel first)
        ("landed", _F8),  # 1 from the first touch-down on
        ("heel_up", _F8),  # landed, on the toe: the heel is off the ground (heel-down to come)
        ("landing_grf_peak", _F8),  # highest vertical reaction since then (N; no impulses)
    ],
    align=True,
)
"""The simulator's mutable state between kernel calls (one record)."""

SAMPLE_DTYPE = np.dtype(
    [
        ("bodies", _F8, (N_SEGMENTS, N_BODY_COLUMNS)),
        ("com", _F8, (2,)),
        ("com_velocity", _F8, (2,)),
        ("grf", _F8, (2,)),
        ("activation", _F8, (N_MUSCLES,)),
        ("tendon_force", _F8, (N_MUSCLES,)),
        ("excitation", _F8, (N_MUSCLES,)),
    ],
    align=True,
)
"""One recorded sample, taken at the end of every physics step (``simulate(record=True)``)."""

CHIPMUNK_DTYPE = chipmunk_dtype(N_SEGMENTS)
"""Addresses of the Chipmunk objects the kernel calls into (one record)."""


class Event(IntEnum):
    """Why the kernel returned."""

    RAN = 0  # all steps taken
    LIFT_OFF = 1  # the vertical reaction turned negative: the caller removes the toe pin
    APEX = 2  # the flight apex
    COLLAPSE = 3  # the hip sank below the collapse height or the trunk tipped past horizontal
    MUSCLE_FAILURE = 4
    NOT_FINITE = 5
    SPIN = 6
    GAP = 7
    TOUCH_DOWN = 8  # landing: a foot point reached the ground in flight (the caller's impact)
    TOE_DOWN = 9  # landing on the heel: the toe reached the ground (the foot comes flat)
    HEEL_DOWN = 10  # landed on the toe: the heel reached the ground (the foot comes flat)


def failure_reasons(max_angular_velocity: float, max_joint_gap: float) -> dict[Event, str]:
    """``info["failure"]`` for the events that end a simulation abnormally."""
    return {
        Event.MUSCLE_FAILURE: "muscle state not finite",
        Event.NOT_FINITE: "state not finite",
        Event.SPIN: f"angular velocity above {max_angular_velocity} rad/s",
        Event.GAP: f"joint gap above {max_joint_gap * 1e3:.0f} mm",
    }
