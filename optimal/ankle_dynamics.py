"""The ankle-only jumper in reduced coordinates: an integration independent of pymunk.

Generalised coordinates theta1 (foot) and theta2 (body) with the toes pinned (Zajac, Wicke &
Levine 1984; our reconstruction of their lost equations of motion from the Lagrangian):

    M11 th1'' + M12 th2'' - h sin(th1 + th2) w2^2 + g A1 cos th1 = T + R
    M12 th1'' + M22 th2'' - h sin(th1 + th2) w1^2 + g m2 l3 cos th2 = T

with M11 = I1 + m1 l1^2 + m2 Lf^2, M22 = I2 + m2 l3^2, M12 = h cos(th1 + th2),
h = m2 Lf l3, A1 = m1 l1 + m2 Lf, Lf = l1 + l2, T the ankle torque (it extends
theta = th1 + th2) and R >= 0 the heel's moment about the toe while the heel is down
(th1 = 34.31 deg, th1'' = 0).  The heel lifts when T exceeds :func:`boundary_torque`, the
torque that puts the centre of pressure at the toes (R = 0).  The vertical ground reaction is
``Fv = M (y'' + g)`` with the COM of ZWL App. A; lift-off when it would turn negative.

The torque models are those of ``envs.ankle.actuator`` written as ODEs (:func:`state_rate`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from envs.ankle.params import AnkleActuator, AnkleBody
from envs.constants import GRAVITY as G


class Inertia(NamedTuple):
    """The constants of the equations of motion (module docstring)."""

    m11: float
    m22: float
    h: float
    a1: float
    m2l3: float


@dataclass(frozen=True)
class Plant:
    """One model: body, actuator and torque model ("A", "B", "C")."""

    body: AnkleBody
    actuator: AnkleActuator
    model: str

    @property
    def theta1_flat(self) -> float:
        return math.radians(self.body.theta1_flat_deg)

    def constants(self) -> Inertia:
        b = self.body
        lf = b.foot_m
        return Inertia(
            m11=b.i1_kgm2 + b.m1_kg * b.l1_m**2 + b.m2_kg * lf**2,
            m22=b.i2_kgm2 + b.m2_kg * b.l3_m**2,
            h=b.m2_kg * lf * b.l3_m,
            a1=b.m1_kg * b.l1_m + b.m2_kg * lf,
            m2l3=b.m2_kg * b.l3_m,
        )

    # ------------------------------------------------------------------ actuator
    def torque(self, x: float, theta: float) -> float:
        """Ankle torque (N m) of actuator state ``x`` at ankle angle ``theta``."""
        a = self.actuator
        if self.model == "A":
            return a.t0(theta) * x
        if self.model == "B":
            return x
        return a.stiffness_offset_Nm * math.expm1(a.stiffness_per_m * x) if x > 0 else 0.0

    def state_for_torque(self, t: float, theta: float) -> float:
        """The actuator state whose torque is ``t`` at ``theta`` (the inverse of torque)."""
        a = self.actuator
        if self.model == "A":
            return t / a.t0(theta)
        if self.model == "B":
            return t
        return math.log1p(t / a.stiffness_offset_Nm) / a.stiffness_per_m

    def state_rate(self, x: float, u: float, theta: float, omega: float) -> float:
        """d(state)/dt under excitation ``u`` at ankle angle ``theta``, rate ``omega``."""
        a = self.actuator
        if self.model == "A":
            return (u - x) / a.tau_s
        t0 = a.t0(theta)
        if self.model == "B":
            return (t0 * u - x) / a.tau_s
        rb = a.moment_arm_m * a.damping_Nspm
        return -a.moment_arm_m * omega - (self.torque(x, theta) - t0 * u) / rb

    def excitation_for_torque_rate(self, x: float, tdot: float, theta: float, omega: float):
        """The excitation that makes the torque change at ``tdot`` (N m/s) from state ``x``."""
        a = self.actuator
        t0, t = a.t0(theta), self.torque(x, theta)
        if self.model == "A":  # T = T0(theta) a: T' = T0' a w + T0 a'
            dt0 = a.t0_slope(theta) * omega
            adot = (tdot - dt0 * x) / t0
            return x + a.tau_s * adot
        if self.model == "B":
            return (t + a.tau_s * tdot) / t0
        # C: T' = k_s (T + k_T0) x', x' = -r w - (T - T0 u) / (r b)
        rb = a.moment_arm_m * a.damping_Nspm
        xdot = tdot / (a.stiffness_per_m * (t + a.stiffness_offset_Nm))
        return (t + rb * (xdot + a.moment_arm_m * omega)) / t0

    # ------------------------------------------------------------------ mechanics
    def heel_down(self, th2: float, w2: float, t: float) -> tuple[float, float]:
        """(theta2'', heel moment R) with the heel down under torque ``t``."""
        c = self.constants()
        th1 = self.theta1_flat
        m12 = c.h * math.cos(th1 + th2)
        acc = (t - G * c.m2l3 * math.cos(th2)) / c.m22
        r = m12 * acc - c.h * math.sin(th1 + th2) * w2**2 + G * c.a1 * math.cos(th1) - t
        return acc, r

    def boundary_torque(self, th2: float, w2: float) -> float:
        """T*: the torque with the heel down and the centre of pressure at the toes (R = 0)."""
        c = self.constants()
        th1 = self.theta1_flat
        m12 = c.h * math.cos(th1 + th2)
        num = G * c.a1 * math.cos(th1) - c.h * math.sin(th1 + th2) * w2**2
        num -= m12 * G * c.m2l3 * math.cos(th2) / c.m22
        return num / (1.0 - m12 / c.m22)

    def heel_off(self, th1, th2, w1, w2, t) -> tuple[float, float]:
        """(theta1'', theta2'') with the heel off the floor (R = 0), toes pinned."""
        c = self.constants()
        m12 = c.h * math.cos(th1 + th2)
        s = math.sin(th1 + th2)
        f1 = t + c.h * s * w2**2 - G * c.a1 * math.cos(th1)
        f2 = t + c.h * s * w1**2 - G * c.m2l3 * math.cos(th2)
        det = c.m11 * c.m22 - m12 * m12
        return (c.m22 * f1 - m12 * f2) / det, (c.m11 * f2 - m12 * f1) / det

    def com(self, th1, th2, w1=0.0, w2=0.0, a1dd=0.0, a2dd=0.0):
        """COM (x, y), its velocity and vertical acceleration (ZWL App. A, eqs A3-A7)."""
        b = self.body
        p, q = b.a1_m, b.a2_m
        x = -p * math.cos(th1) + q * math.cos(th2)
        y = p * math.sin(th1) + q * math.sin(th2)
        vx = p * math.sin(th1) * w1 - q * math.sin(th2) * w2
        vy = p * math.cos(th1) * w1 + q * math.cos(th2) * w2
        ay = p * (math.cos(th1) * a1dd - math.sin(th1) * w1**2)
        ay += q * (math.cos(th2) * a2dd - math.sin(th2) * w2**2)
        return x, y, vx, vy, ay

    def vertical_reaction(self, th1, th2, w1, w2, a1dd, a2dd) -> float:
        """Fv = M (y'' + g), N."""
        ay = self.com(th1, th2, w1, w2, a1dd, a2dd)[4]
        return self.body.total_mass_kg * (ay + G)

    def jump_height(self, th1, th2, w1, w2) -> float:
        """ZWL's P' (eq. 18) if the jumper left the ground in this state, m."""
        _, y, _, vy, _ = self.com(th1, th2, w1, w2)
        return y + max(vy, 0.0) ** 2 / (2 * G) - self.body.standing_com_height_m
