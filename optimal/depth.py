"""Static start postures from shallow to the deepest the model can hold (the depth study).

Domire & Challis (2007) compare a standard start posture with deeper ones.  One family of
static squats, by depth: the knee flexion k (deg from straight) is the depth; the ankle
dorsiflexes in proportion, k * 27.5 / 93.8 (the ankle-to-knee flexion ratio of their deep
squats, Table II); the hip flexes until the whole-body COM is over the middle of the foot
(as the shipped "squat" posture is chosen, ``envs.jumper.posture``).  ``balanced_posture``
also places the COM anywhere over the foot with any ankle angle: the three coordinates of the
posture study (``optimal.posture_search``).  A posture is held when
the simulator can start from it: the COM over the foot and a static optimization of the
muscle forces that meets the joint moments (``JumperSimulator.reset``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from envs.jumper.body import PANDY_BODY, segment_directions
from envs.jumper.posture import STANDING_DEG, com_position

ANKLE_PER_KNEE = 27.5 / 93.8  # Domire & Challis 2007 Table II, deep squat (flexion from upright)
SHALLOWEST_KNEE_FLEXION_DEG = 30.0


def balanced_posture(
    knee_flexion_deg: float, ankle_dorsiflexion_deg: float | None = None, com_fraction: float = 0.5
) -> tuple[float, float, float]:
    """Joint angles (ankle, knee, hip) in deg of a posture at this knee flexion: the ankle
    dorsiflexed by ``ankle_dorsiflexion_deg`` (default the family's, ``ANKLE_PER_KNEE`` times
    the knee flexion) and the hip flexed until the COM is over the foot at ``com_fraction``
    of its length from the toe to the heel (default 0.5, the middle of the foot)."""
    if ankle_dorsiflexion_deg is None:
        ankle_dorsiflexion_deg = ANKLE_PER_KNEE * knee_flexion_deg
    ankle = STANDING_DEG[0] - ankle_dorsiflexion_deg
    knee = STANDING_DEG[1] - knee_flexion_deg
    body = PANDY_BODY
    com_target = -com_fraction * body.length_m[0] * math.cos(body.foot_flat_theta1_rad)

    def com_x(hip_deg: float) -> float:
        q = np.radians([ankle, knee, hip_deg])
        phi = segment_directions(q[0], q[1], q[2], body.foot_flat_phi0_rad)
        return float(com_position(phi, body)[0]) - com_target

    try:  # flexing the hip moves the COM forward
        hip = brentq(com_x, 20.0, 200.0, xtol=1e-9)
    except ValueError:
        raise ValueError(
            f"no hip angle puts the COM over the foot at {com_fraction!r} of its length with "
            f"knee flexion {knee_flexion_deg!r} and ankle dorsiflexion {ankle_dorsiflexion_deg!r}"
        ) from None
    return (round(float(ankle), 6), round(float(knee), 6), round(float(hip), 6))


def holds_statically(angles_deg: tuple[float, float, float], scaling=None) -> bool:
    """Whether the jumper (of the model scaled by ``scaling``) can start still from these
    joint angles."""
    from optimal.switch_times import worker_simulator

    try:
        worker_simulator(scaling).reset(np.radians(angles_deg))
    except ValueError:
        return False
    return True


def deepest_knee_flexion(tol_deg: float = 0.5) -> float:
    """The largest knee flexion (deg) of the family that the model holds statically,
    by bisection from a posture it holds to one it cannot (to ``tol_deg``)."""
    lo, hi = SHALLOWEST_KNEE_FLEXION_DEG, 170.0
    if not holds_statically(balanced_posture(lo)):
        raise ValueError(f"the shallowest posture {balanced_posture(lo)} cannot be held")
    while hi - lo > tol_deg:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if holds_statically(balanced_posture(mid)) else (lo, mid)
    return lo


def depth_family(count: int = 7) -> list[float]:
    """``count`` knee flexions (deg) evenly from the shallowest to the deepest held one."""
    if count < 2:
        raise ValueError(f"a depth family needs at least 2 depths, got {count!r}")
    deepest = deepest_knee_flexion()
    return [round(float(k), 3) for k in np.linspace(SHALLOWEST_KNEE_FLEXION_DEG, deepest, count)]
