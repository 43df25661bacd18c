"""Parameters of the ankle-only jumper of Zajac, Wicke & Levine (1984) (data only).

"ZWL" below is Zajac, F. E., Wicke, R. W. & Levine, W. S. (1984), *Dependence of jumping
performance on muscle properties when humans use only calf muscles for propulsion*,
J. Biomech. 17, 513-523; "L<n>" is a line of its text as read for this project (the OCR of
the article; the equations (3)-(13) and Fig. 1 did not survive).

Reading of the Fig. 1 caption (our reconstruction of the lost figure, checked below): l1 is
the toe -> foot-COM distance, l2 the foot-COM -> ankle distance (both along the toe -> ankle
line), l3 the ankle -> body-COM distance; theta1 is the toe -> ankle line's angle above the
horizontal (34.31 deg with the heel down) and theta2 the ankle -> body-COM line's (90 deg
upright).  Check: the body's COM is over the toes at theta2 = 82.40 deg, and ZWL report the
vertical jump's reversal state at theta2 = 82.6 deg (L910); App. A's COM formulas
x = -a1 cos(theta1) + a2 cos(theta2), y = a1 sin(theta1) + a2 sin(theta2) (L1962-1986) hold.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

MODELS = ("A", "B", "C")
"""The ankle-torque models: A activation lag, B torque lag, C Hill muscle (ZWL L300-336)."""


@dataclass(frozen=True)
class AnkleBody:
    """The two segments (ZWL Fig. 1 caption, L298)."""

    l1_m: float = 0.0950  # toe -> foot COM
    l2_m: float = 0.080  # foot COM -> ankle
    l3_m: float = 1.11  # ankle -> body COM
    m1_kg: float = 2.2  # foot (both feet)
    m2_kg: float = 73.87  # the rest of the body; m1 + m2 = 76.07 kg, Pandy 1990's subject
    i1_kgm2: float = 0.008  # foot, about its COM
    i2_kgm2: float = 12.072  # body, about its COM
    theta1_flat_deg: float = 34.31  # foot angle with the heel on the floor
    theta2_upright_deg: float = 90.0  # body upright
    # The ankle's range of motion about standing (theta = 124.31 deg, the anatomical neutral):
    # dorsiflexion 20 deg, plantarflexion 50 deg (AAOS, Greene & Heckman 1994).  ZWL stop at
    # lift-off and need none; it holds the foot in flight, and every ankle angle of their
    # propulsion (about 115 -> 140 deg, L494) lies inside it.
    ankle_dorsiflexion_deg: float = 20.0
    ankle_plantarflexion_deg: float = 50.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{f.name} must be a positive finite number, got {v!r}")

    @property
    def ankle_range_rad(self) -> tuple[float, float]:
        """(min, max) ankle angle theta = theta1 + theta2 (rad)."""
        neutral = self.theta1_flat_deg + self.theta2_upright_deg
        lo, hi = neutral - self.ankle_dorsiflexion_deg, neutral + self.ankle_plantarflexion_deg
        return math.radians(lo), math.radians(hi)

    @property
    def total_mass_kg(self) -> float:
        return self.m1_kg + self.m2_kg

    @property
    def foot_m(self) -> float:
        """Toe -> ankle distance, m."""
        return self.l1_m + self.l2_m

    @property
    def a1_m(self) -> float:
        """ZWL App. A's a1 = [m1 l1 + m2 (l1 + l2)] / (m1 + m2) (L1970)."""
        return (self.m1_kg * self.l1_m + self.m2_kg * self.foot_m) / self.total_mass_kg

    @property
    def a2_m(self) -> float:
        """ZWL App. A's a2 = m2 l3 / (m1 + m2) (L1970)."""
        return self.m2_kg * self.l3_m / self.total_mass_kg

    @property
    def standing_com_height_m(self) -> float:
        """COM height standing at rest, feet flat, upright (ZWL eq. 18's y-bar_0)."""
        t1, t2 = math.radians(self.theta1_flat_deg), math.radians(self.theta2_upright_deg)
        return self.a1_m * math.sin(t1) + self.a2_m * math.sin(t2)

    @property
    def balance_theta2_deg(self) -> float:
        """Body angle (heel down) that puts the COM over the toes: x = 0."""
        c = self.a1_m * math.cos(math.radians(self.theta1_flat_deg)) / self.a2_m
        return math.degrees(math.acos(c))


@dataclass(frozen=True)
class AnkleActuator:
    """The lumped plantarflexor (all calf muscles in one, ZWL L300) and its torque models.

    The isometric torque-angle curve is not tabulated in ZWL; its variants are the nominal
    curve without saturation times a constant, then clipped at 340 N m, "equivalent to a shift
    with respect to theta" (L532), so the unsaturated curve is an exponential in the ankle
    angle theta = theta1 + theta2:
    ``T0(theta) = min(T_sat, scale * T_ref * exp(-decay * (theta - theta_ref)))``.
    Its two free constants (T_ref, decay) are calibrated on the nominal heights of models A
    (0.0762 m, Fig. 5, L526) and B (0.134 m, Fig. 6, L582) only, by
    ``python -m optimal.ankle --calibrate``; nothing else of ZWL's results is fitted.
    """

    t0_saturation_Nm: float = 340.0  # ZWL L532
    t0_ref_Nm: float = 228.60  # T0 at theta_ref (calibrated: optimal.ankle --calibrate)
    t0_decay_per_rad: float = 3.5675  # (calibrated: optimal.ankle --calibrate)
    t0_scale: float = 1.0  # a variant curve: the nominal one times this (ZWL L530)
    theta_ref_deg: float = 124.31  # standing: theta1 34.31 + theta2 90 deg
    tau_s: float = 0.100  # models A and B, nominal time constant (L546)
    moment_arm_m: float = 0.05  # constant (Fig. 1 caption, L298)
    damping_Nspm: float = 16000.0  # model C's b, nominal (L730)
    stiffness_per_m: float = 60.0  # model C's k_s, nominal (L730)
    stiffness_offset_Nm: float = 50.0  # model C's k_T0, nominal (L730)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{f.name} must be a positive finite number, got {v!r}")

    def _unsaturated(self, theta_rad: float) -> float:
        d = theta_rad - math.radians(self.theta_ref_deg)
        return self.t0_scale * self.t0_ref_Nm * math.exp(-self.t0_decay_per_rad * d)

    def t0(self, theta_rad: float) -> float:
        """Isometric torque T0 at ankle angle ``theta_rad`` (N m)."""
        return min(self.t0_saturation_Nm, self._unsaturated(theta_rad))

    def t0_slope(self, theta_rad: float) -> float:
        """dT0/dtheta (N m/rad): 0 where the curve is saturated."""
        raw = self._unsaturated(theta_rad)
        return 0.0 if raw >= self.t0_saturation_Nm else -self.t0_decay_per_rad * raw


ZWL_BODY = AnkleBody()
ZWL_ACTUATOR = AnkleActuator()
