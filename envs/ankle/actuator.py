"""The ankle-torque models A, B and C of Zajac, Wicke & Levine (1984), compiled (numba).

T0(theta) is the isometric torque-angle curve (``envs.ankle.params.AnkleActuator``), u the
excitation in [0, 1], theta = theta1 + theta2 the ankle angle and omega its rate.

* **A** (ZWL L300, Fig. 2): a first-order lag, then the torque-angle curve:
  ``tau da/dt = u - a``, ``T = T0(theta) a``.  State: the activation a.
* **B** (L320-324): the curve multiplies u before the lag: ``tau dT/dt = T0(theta) u - T``.
  State: the torque T.
* **C** (L326-336): a two-component Hill muscle with a constant moment arm r.  A series
  elastic element (eq. 1) in line with a contractile element whose force-velocity relation is
  linearised (eq. 2): ``dx_c/dt = (P - P0(L) u) / b``, ``L = x_s + x_c``, no parallel
  element, ``P0(L) = T0(theta) / r`` (L is the musculotendon length, a function of theta
  alone).  Eq. (10), the torque rate, did not survive; a surviving fragment of the text shows
  the stiffness as ``k_s (T + k_T0)`` (L370) and the Results split eq. (10) into a term in
  omega and one in b (L628, L920, Fig. 14).  What we assumed: the series element's stiffness
  rises linearly with its force, ``dT/dx_s = k_s (T + k_T0)`` in torque per metre, i.e.
  ``T = k_T0 (exp(k_s x) - 1)`` for a stretch x >= 0 beyond its slack length, and the
  element is slack (T = 0) at x < 0 (a tendon cannot push).  With ``dx/dt = dL/dt - dx_c/dt``
  and ``dL/dt = -r omega`` this gives
  ``dT/dt = -r k_s (T + k_T0) omega + k_s (T + k_T0) (T0(theta) u - T) / (r b)``,
  the two terms of Fig. 14.  State: the stretch x (m), so that a slack tendon is tracked.

Each model is advanced over a physics step exactly for theta, omega frozen at the step's
start: A and B are linear lags (an exponential); C's torque obeys a logistic equation in
y = T + k_T0 while taut, ``dy/dt = k_s y (c - y / (r b))``, solved in closed form, and a
slack tendon's stretch changes at the constant rate ``-r omega + T0 u / (r b)``.  A switch of
u inside the step (at ``ts``) splits it in two, so results are continuous in switch times.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from envs.ankle.params import MODELS, AnkleActuator

MODEL_A, MODEL_B, MODEL_C = range(3)

ACTUATOR_DTYPE = np.dtype(
    [
        ("model", np.int64),  # MODEL_A, MODEL_B or MODEL_C
        ("tau", np.float64),  # s (A, B)
        ("t_sat", np.float64),  # N m
        ("t_ref", np.float64),  # N m, unsaturated T0 at theta_ref before the scale
        ("decay", np.float64),  # 1/rad
        ("scale", np.float64),  # variant curve multiplier
        ("theta_ref", np.float64),  # rad
        ("r", np.float64),  # m
        ("b", np.float64),  # N s/m (C)
        ("k_s", np.float64),  # 1/m (C)
        ("k_t0", np.float64),  # N m (C)
    ],
    align=True,
)


def actuator_record(model: str, p: AnkleActuator) -> np.ndarray:
    """The compiled code's record of model ``model`` ("A", "B" or "C") with parameters ``p``."""
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    rec = np.zeros(1, dtype=ACTUATOR_DTYPE)
    rec["model"] = MODELS.index(model)
    rec["tau"] = p.tau_s
    rec["t_sat"] = p.t0_saturation_Nm
    rec["t_ref"] = p.t0_ref_Nm
    rec["decay"] = p.t0_decay_per_rad
    rec["scale"] = p.t0_scale
    rec["theta_ref"] = math.radians(p.theta_ref_deg)
    rec["r"] = p.moment_arm_m
    rec["b"] = p.damping_Nspm
    rec["k_s"] = p.stiffness_per_m
    rec["k_t0"] = p.stiffness_offset_Nm
    return rec


@njit(cache=True)
def isometric_torque(theta, a):
    """T0(theta) of the actuator record ``a`` (N m)."""
    raw = a.scale * a.t_ref * math.exp(-a.decay * (theta - a.theta_ref))
    return min(a.t_sat, raw)


@njit(cache=True)
def torque(x, theta, a):
    """The ankle torque (N m) of state ``x`` at ankle angle ``theta``."""
    if a.model == MODEL_A:
        return isometric_torque(theta, a) * x
    if a.model == MODEL_B:
        return x
    if x <= 0.0:  # C: a slack series element
        return 0.0
    return a.k_t0 * math.expm1(a.k_s * x)


@njit(cache=True)
def _advance(x, u, theta, omega, h, a):
    """State ``x`` after ``h`` s at constant u, theta, omega (exact)."""
    if h <= 0.0:
        return x
    if a.model == MODEL_A:
        return u + (x - u) * math.exp(-h / a.tau)
    t0 = isometric_torque(theta, a)
    if a.model == MODEL_B:
        target = t0 * u
        return target + (x - target) * math.exp(-h / a.tau)
    rb = a.r * a.b
    if x < 0.0:  # slack: the contractile element shortens freely at P0 u / b
        return x + h * (-a.r * omega + t0 * u / rb)  # taut again if > 0
    y0 = a.k_t0 * math.exp(a.k_s * x)  # T + k_T0
    c = -a.r * omega + (a.k_t0 + t0 * u) / rb
    alpha = a.k_s * c
    growth = math.expm1(alpha * h) / alpha if abs(alpha * h) > 1e-12 else h
    y = y0 * math.exp(alpha * h) / (1.0 + y0 * a.k_s / rb * growth)
    return math.log(y / a.k_t0) / a.k_s  # < 0 if the tendon went slack within the step


@njit(cache=True)
def advance(x, u0, u1, ts, theta, omega, dt, a):
    """State after a physics step of ``dt`` with excitation u0 until ``ts`` and u1 after."""
    x = _advance(x, u0, theta, omega, min(ts, dt), a)
    return _advance(x, u1, theta, omega, dt - min(ts, dt), a)


def static_state(model: str, p: AnkleActuator, theta: float, holding_torque: float):
    """The state and the constant excitation that hold ``holding_torque`` (N m) still at
    ankle angle ``theta`` (rad): (state, excitation)."""
    t0 = p.t0(theta)
    u = holding_torque / t0
    if not 0.0 <= u <= 1.0:
        raise ValueError(
            f"holding {holding_torque:.1f} N m at {math.degrees(theta):.1f} deg needs an "
            f"excitation of {u:.3f}, outside [0, 1]"
        )
    if model == "A":
        return u, u
    if model == "B":
        return holding_torque, u
    return math.log1p(holding_torque / p.stiffness_offset_Nm) / p.stiffness_per_m, u
