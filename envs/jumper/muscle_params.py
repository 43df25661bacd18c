"""Musculotendon parameters of the eight Pandy et al. (1990) actuators.

Sources: Pandy, Zajac, Sim & Levine (1990), J. Biomech. 23:1185, Table 1 (alpha0, l0M, F0,
lsT, eps0) and Appendix 2 (Vmax = 10 l0M/s, tau_rise 20 ms, tau_fall 200 ms, a_min 0.05,
eccentric asymptote 1.4 F0, k_SE = (100 P + 10 F0)/l0M).  Order of the arrays: ``MUSCLES``.

One leg or two: Table 1's F0 are single-leg sized (e.g. SOL 4235 N, VAS 5400 N against
Delp et al. 1990's one-leg soleus 3549 N and vasti 4530 N), and the calibration targets of
Fig. 4 (220, 173, 228 N m) are single-leg dynamometer peaks (Smidt 1973 knee extension), so
these actuators are ONE leg.  The segment masses of Appendix 1 are whole-body (both legs
lumped), so the skeleton must apply ``N_LEGS`` times the moments returned by this layer.

Tendon slack lengths: Pandy tuned lsT "until realistic moment-angle curves were obtained"
(Fig. 4 caption).  Because our geometry (geometry.py) differs from Pandy's
(Brand 1982) the Table 1 lsT give other operating ranges; ``lsT_m`` holds our values,
calibrated as described next to ``_LST_CAL_M``; ``lsT_table1_m`` keeps Table 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from envs._common import check_factor

MUSCLES = ("SOL", "GAS", "OPF", "TA", "VAS", "RF", "HAMS", "GMAX")  # the order of every array
N_MUSCLES = len(MUSCLES)
N_LEGS = 2  # actuators are one leg; whole-body skeleton (App. 1) needs both (see above)


def _arr(values: tuple[float, ...]) -> np.ndarray:
    a = np.array(values, dtype=np.float64)
    a.setflags(write=False)
    return a


#                       SOL     GAS     OPF     TA      VAS     RF      HAMS    GMAX
_ALPHA0_DEG = (20.0, 12.0, 10.0, 5.0, 10.0, 14.0, 9.0, 0.0)  # Table 1
_L0M_M = (0.034, 0.062, 0.036, 0.070, 0.090, 0.075, 0.106, 0.182)  # Table 1
_F0_N = (4235.0, 2370.0, 3590.0, 1400.0, 5400.0, 930.0, 2350.0, 2650.0)  # Table 1
_LST_TABLE_M = (0.360, 0.411, 0.405, 0.265, 0.206, 0.323, 0.390, 0.090)  # Table 1
_EPS0 = (0.025, 0.039, 0.026, 0.027, 0.030, 0.026, 0.026, 0.053)  # Table 1 (strain at F0)
# Calibrated lsT (m) for our geometry (envs.jumper.geometry; standing lengths of the Delp 1990
# paths): lsT = (l_MT(q_ref) - l0M cos alpha0)/(1 + eps0), i.e. the fibre is at l0M under F0 at
# the reference posture q_ref (ankle, knee, hip deg) of LST_REFERENCE_DEG, chosen against
# Fig. 4 (tests/test_muscles.py recomputes these numbers):
# * SOL at ankle 105: SOL still pulls at 149 deg (Pandy switches it off only past 150,
#   p. 1192) yet is not stretched so far in the squat (94 deg) that TA cannot hold it;
#   GAS 100, OPF and TA 110, the middle of their ranges;
# * VAS at knee 100: the knee curve is flat from 90 to 150 deg, as Smidt (1973) in Fig. 4b;
# * RF at knee 100, hip 120: it stays taut in the squat (calibrated at hip 180 it was slack
#   there and did negative work over the whole jump);
# * HAMS, GMAX at hip 100: the hip curve peaks in flexion (Nemeth et al. 1983 in Fig. 4c).
# Ratios to Table 1: SOL 0.76, GAS 0.97, OPF 0.77, TA 0.84, VAS 0.72, RF 1.06, HAMS 1.01,
# GMAX 1.02.  SOL, OPF, TA and VAS stay outside +-15 %: the Delp paths are shorter than
# Pandy's Brand (1982) paths (our standing soleus l_MT is 0.297 m, below Table 1's lsT 0.360 m,
# which would leave SOL slack at every posture); Delp's own soleus lsT is 0.25 m.
LST_REFERENCE_DEG = {
    "SOL": (105.0, 180.0, 180.0),
    "GAS": (100.0, 180.0, 180.0),
    "OPF": (110.0, 180.0, 180.0),
    "TA": (110.0, 180.0, 180.0),
    "VAS": (90.0, 100.0, 180.0),
    "RF": (90.0, 100.0, 120.0),
    "HAMS": (90.0, 180.0, 100.0),
    "GMAX": (90.0, 180.0, 100.0),
}
_LST_CAL_M = (0.2728, 0.3986, 0.3116, 0.2237, 0.1482, 0.3430, 0.3954, 0.0922)


@dataclass(frozen=True)
class MuscleParameters:
    """Parameters of the eight actuators (arrays of shape (8,), order ``MUSCLES``).

    Attributes:
        F0_N: peak isometric force (N), Table 1.
        l0M_m: optimal fibre length (m), Table 1.
        alpha0_rad: pennation at l0M (rad), Table 1.
        lsT_m: tendon slack length used (m), calibrated (see module docstring).
        lsT_table1_m: Table 1 tendon slack length (m), kept for reference.
        eps0: tendon strain at F0, Table 1.
        vmax_m_s: maximum shortening velocity 10 l0M/s, App. 2.
        tau_rise_s, tau_fall_s, a_min: activation dynamics, App. 2 eq. (A2.14).
        fv_eccentric_max: eccentric force asymptote / F0, App. 2 Fig. A1 (1.4).
        fv_hill_a: Hill curvature a/F0 of the concentric hyperbola.  Not readable in Pandy
            (App. 2 gives only Vmax = 10 l0M/s and Fig. A1).  0.41: Domire & Challis (2007,
            J. Sports Sci., App. eq. A3 and Table I: F_V = (Vmax - v)/(Vmax + k v), k = 2.44,
            i.e. a/F0 = 1/k), the usual value for mixed human muscle in jumping models.  The
            earlier 0.25 (Hill 1938, frog; Zajac 1989) gave a bang-bang optimum of only 22 cm:
            the area under this curve sets the work a muscle delivers in a jump, as Pandy et
            al. (1990, Discussion) note; see optimal/reference for the effect.
        fl_width: Gaussian active force-length width gamma, Thelen (2003, J. Biomech. Eng.
            125:70, eq. 5: exp(-(l-1)^2/gamma), gamma = 0.45).
        fpe_strain: passive fibre strain at which the PE reaches F0 (0.6, Thelen 2003).
        fpe_k: passive exponential shape factor (4, Thelen 2003).
        damping: normalized fibre damping beta (F0 per Vmax); Millard et al. (2012,
            J. Biomech. Eng. 135:021005) use 0.1 in their damped equilibrium model; we take
            0.01 so that Pandy's force-velocity curve is altered by < 1 % of F0 while the
            implicit fibre equation stays uniquely solvable at any activation.
        max_pennation_rad: largest pennation allowed, acos(0.1) = 84.3 deg (Millard 2012);
            sets the minimum fibre length l0M sin(alpha0)/sin(max).
        min_fibre_ratio: minimum fibre length / l0M for unpennated fibres (0.01; Millard
            2012 uses the force-length curve's lower end, ours is a Gaussian with no end).
    """

    F0_N: np.ndarray = field(default_factory=lambda: _arr(_F0_N))
    l0M_m: np.ndarray = field(default_factory=lambda: _arr(_L0M_M))
    alpha0_rad: np.ndarray = field(
        default_factory=lambda: _arr(tuple(map(math.radians, _ALPHA0_DEG)))
    )
    lsT_m: np.ndarray = field(default_factory=lambda: _arr(_LST_CAL_M))
    lsT_table1_m: np.ndarray = field(default_factory=lambda: _arr(_LST_TABLE_M))
    eps0: np.ndarray = field(default_factory=lambda: _arr(_EPS0))
    vmax_m_s: np.ndarray = field(default_factory=lambda: _arr(tuple(10.0 * x for x in _L0M_M)))
    tau_rise_s: float = 0.020
    tau_fall_s: float = 0.200
    a_min: float = 0.05
    fv_eccentric_max: float = 1.4
    fv_hill_a: float = 1.0 / 2.44  # Domire & Challis 2007, k = 2.44 (docstring)
    fl_width: float = 0.45
    fpe_strain: float = 0.6
    fpe_k: float = 4.0
    damping: float = 0.01
    max_pennation_rad: float = math.acos(0.1)
    min_fibre_ratio: float = 0.01

    def scaled(
        self, strength: float = 1.0, speed: float = 1.0, compliance: float = 1.0
    ) -> MuscleParameters:
        """A copy with every muscle's F0 times ``strength``, Vmax times ``speed`` and tendon
        strain at F0 (eps0) times ``compliance``; the tendon slack lengths are kept, so a
        compliant tendon is the same tendon, softer (k_T = F0/(eps0 lsT), eq. A2.4).

        Raises:
            ValueError: if a factor is not a finite number > 0 (naming it).
        """
        return replace(
            self,
            F0_N=self.F0_N * check_factor("strength", strength),
            vmax_m_s=self.vmax_m_s * check_factor("speed", speed),
            eps0=self.eps0 * check_factor("compliance", compliance),
        )

    def kernel_table(self) -> np.ndarray:
        """Per-muscle constants for the numba kernel: a structured array (8,) of
        ``MUSCLE_TABLE_DTYPE``.

        h = l0M sin(alpha0) is the constant fibre thickness (eq. A2.5), k_T = F0/(eps0 lsT)
        the tendon stiffness (eq. A2.4), l_min the minimum fibre length; the reciprocals are
        stored because divisions are the kernel's slowest operations.
        """
        h = self.l0M_m * np.sin(self.alpha0_rad)
        l_min = np.maximum(h / math.sin(self.max_pennation_rad), self.min_fibre_ratio * self.l0M_m)
        columns = {
            "F0": self.F0_N,
            "l0M": self.l0M_m,
            "h": h,
            "lsT": self.lsT_m,
            "kT": self.F0_N / (self.eps0 * self.lsT_m),
            "vmax": self.vmax_m_s,
            "l_min": l_min,
            "inv_l0M": 1.0 / self.l0M_m,
            "inv_F0": 1.0 / self.F0_N,
            "inv_vmax": 1.0 / self.vmax_m_s,
        }
        table = np.zeros(N_MUSCLES, dtype=MUSCLE_TABLE_DTYPE)
        for name, values in columns.items():
            table[name] = values
        return table

    def kernel_scalars(self) -> np.ndarray:
        """Constants shared by all muscles for the kernel: one record of
        ``MUSCLE_SCALARS_DTYPE`` (a structured array of shape (1,))."""
        scalars = np.zeros(1, dtype=MUSCLE_SCALARS_DTYPE)
        for name in MUSCLE_SCALARS_DTYPE.names:
            scalars[name] = getattr(self, name)
        return scalars


_TABLE_FIELDS = "F0 l0M h lsT kT vmax l_min inv_l0M inv_F0 inv_vmax".split()
MUSCLE_TABLE_DTYPE = np.dtype([(name, np.float64) for name in _TABLE_FIELDS], align=True)
"""Fields of :meth:`MuscleParameters.kernel_table`, read by name in ``envs.jumper.muscles``."""

_SCALAR_FIELDS = "tau_rise_s tau_fall_s a_min fv_eccentric_max fv_hill_a fl_width".split()
_SCALAR_FIELDS += "fpe_strain fpe_k damping".split()
MUSCLE_SCALARS_DTYPE = np.dtype([(name, np.float64) for name in _SCALAR_FIELDS], align=True)
"""Fields of :meth:`MuscleParameters.kernel_scalars`: the attributes of the same names."""

PANDY_MUSCLES = MuscleParameters()
