"""Body-segment parameters of the Pandy et al. (1990) jumper (whole body, both legs lumped).

Source: Pandy, Zajac, Sim & Levine (1990), J. Biomech. 23:1185, Appendix 1 (masses, COM
distances, lengths, HAT inertia). Where the OCR of Appendix 1 is unreadable the value is taken
from the cited source named next to it.

Conventions (used throughout the package):

* The jumper faces +x; y is up; the toe is the origin of the ground frame.
* Each segment is a straight line from its *distal* end (nearer the ground in the chain
  toe -> ankle -> knee -> hip -> head) to its *proximal* end.
* ``phi[i]`` is the direction of segment i's distal->proximal vector, counter-clockwise from
  +x, in radians.  Foot: toe->ankle, shank: ankle->knee, thigh: knee->hip, HAT: hip->top.
* Pandy's segment angles (Fig. 2) are ``theta1 = pi - phi[0]`` (the foot is flat at
  theta1 = 34 deg, the foot running from the toe up and back to the ankle) and
  ``theta_i = phi[i-1]`` for the shank, thigh and HAT.  With this mapping the joint angles of
  Fig. 4's caption become (extension larger, 180 deg = straight knee/hip)::

      ankle = theta1 + theta2          = pi - phi0 + phi1
      knee  = pi - theta3 + theta2     = pi - phi2 + phi1
      hip   = pi + theta4 - theta3     = pi + phi3 - phi2

  Standing upright with the foot flat: ankle = 34 + 90 = 124 deg, knee = hip = 180 deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from envs._common import check_factor


@dataclass(frozen=True)
class BodyParameters:
    """Segment properties, index order foot, shank, thigh, HAT.

    Attributes:
        mass_kg: segment masses, Pandy 1990 App. 1.
        com_from_distal_m: distance of the segment COM from its distal end (toe for the foot),
            Pandy 1990 App. 1.
        length_m: segment lengths, Pandy 1990 App. 1.
        inertia_kgm2: moments of inertia about the COM.  HAT 6.814 is read from App. 1; the
            shank value 0.126 is the legible part of the garbled App. 1 row and agrees with
            Winter (2009, Table 4.1: radius of gyration 0.302 L -> 0.129); the foot value 0.008
            is Zajac, Wicke & Levine (1984, same 2.2 kg foot); the thigh value uses Winter
            (2009, Table 4.1) radius of gyration 0.323 L: 15.15 * (0.323 * 0.400)^2 = 0.253.
        foot_flat_theta1_rad: Pandy's foot angle when the foot is flat (34 deg, App. 1).
    """

    mass_kg: tuple[float, float, float, float] = (2.2, 7.5, 15.15, 51.22)
    com_from_distal_m: tuple[float, float, float, float] = (0.095, 0.274, 0.251, 0.343)
    length_m: tuple[float, float, float, float] = (0.175, 0.435, 0.400, 0.343)
    inertia_kgm2: tuple[float, float, float, float] = (0.008, 0.126, 0.253, 6.814)
    foot_flat_theta1_rad: float = math.radians(34.0)

    def scaled(self, mass: float = 1.0) -> BodyParameters:
        """A copy with every segment's mass and moment of inertia times ``mass`` (the same
        shape and mass distribution, a heavier body).

        Raises:
            ValueError: if ``mass`` is not a finite number > 0.
        """
        f = check_factor("mass", mass)
        return replace(
            self,
            mass_kg=tuple(m * f for m in self.mass_kg),
            inertia_kgm2=tuple(i * f for i in self.inertia_kgm2),
        )

    @property
    def foot_flat_phi0_rad(self) -> float:
        """Direction of the toe->ankle vector when the foot is flat (146 deg)."""
        return math.pi - self.foot_flat_theta1_rad


PANDY_BODY = BodyParameters()


def joint_angles(phi: np.ndarray) -> np.ndarray:
    """Joint angles (ankle, knee, hip) in rad from the segment directions ``phi`` (4,).

    See the module docstring for the derivation from Pandy's Fig. 2 / Fig. 4 caption.
    """
    return np.array(
        [math.pi - phi[0] + phi[1], math.pi - phi[2] + phi[1], math.pi + phi[3] - phi[2]]
    )


def joint_velocities(phi_dot: np.ndarray) -> np.ndarray:
    """Joint angular velocities (ankle, knee, hip) in rad/s, extension positive."""
    return np.array([phi_dot[1] - phi_dot[0], phi_dot[1] - phi_dot[2], phi_dot[3] - phi_dot[2]])


def segment_directions(ankle: float, knee: float, hip: float, phi0: float) -> np.ndarray:
    """Inverse of :func:`joint_angles` given the foot direction ``phi0`` (rad)."""
    phi1 = ankle - math.pi + phi0
    phi2 = math.pi - knee + phi1
    phi3 = hip - math.pi + phi2
    return np.array([phi0, phi1, phi2, phi3])
