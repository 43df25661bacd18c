"""Eight Hill-type musculotendon actuators of Pandy et al. (1990), Appendix 2.

Model (per muscle; Pandy 1990 App. 2, Fig. 3): a contractile element (CE) in series with a
series-elastic element (SE), both spanned by a parallel element (PE) -- together the fibre of
length l_M -- pennated at constant thickness (l_M sin alpha = l0M sin alpha0, eq. A2.5) and in
series with a linear tendon (P_T = k_T (l_T - lsT), k_T = F0/(eps0 lsT), eq. A2.4);
l_MT = l_T + l_M cos alpha and P_T = (P_SE + P_PE) cos alpha (eq. A2.6-A2.7).  The CE force is
a F0 f_L(l_CE) f_v(v_CE) (eq. A2.1) plus a small damping beta F0 v_CE/Vmax (Millard 2012).

State (``MuscleSet.state``, shape (2, 8)): row 0 activation a, row 1 CE length l_CE (m).
The fibre length, SE stretch and tendon length are algebraic functions of (l_CE, l_MT).

Activation (eq. A2.13) is linear in a for constant u and integrated exactly (closed form),
with one switch per step per muscle.  Contraction is integrated on l_CE by backward Euler
(L-stable, first order; ``TWO_STAGE = True`` selects the second-order two-stage SDIRK of
Alexander 1977, SIAM J. Numer. Anal. 14:1006, at twice the cost), with the exact activation
at the end of the step and l_MT from the frozen MT velocity, l_MT(t + dt) = l_MT(q) - dt R(q)
qdot.  Against dt = 0.05 ms the forces of the test trajectory (bang-bang excitation, 3 Hz
joint oscillation) differ by <= 0.6 % of their peak at dt = 1 ms (SDIRK: 0.04 %, TA 0.4 %).
(The 10-15 % errors seen earlier were not the integrator's but Newton stalling at its
iteration cap on a kink near v = 0 and returning unconverged fibre lengths.)

The fibre equation of one step, its implicit solve and the guards against its singularities
are in ``envs.jumper.fibre``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from envs.ground.batch import adopt

from .fibre import MODE_ISOMETRIC, MODE_STEP, solve_fibre
from .geometry import geometry_kernel, geometry_table
from .muscle_params import N_MUSCLES, PANDY_MUSCLES, MuscleParameters

MUSCLE_OUTPUT_DTYPE = np.dtype(
    [
        ("l_mt", np.float64, (N_MUSCLES,)),  # musculotendon lengths (m) at the step's q
        ("R", np.float64, (N_MUSCLES, 3)),  # moment arms (m) about ankle, knee, hip
        ("tendon_force", np.float64, (N_MUSCLES,)),  # N, at the end of the step
        ("moments", np.float64, (3,)),  # net extension moments of ONE leg (N m)
    ],
    align=True,
)
"""What one muscle step writes (one record): ``MuscleSet.outputs``."""


@njit(cache=True, error_model="numpy")
def activation_step(a, u, h, tau_rise, tau_fall, a_min):
    """Exact solution of eq. A2.13 over ``h`` seconds at constant excitation ``u`` in [0, 1].

    da/dt = -r a + s with r = u/tau_rise + (1-u)/tau_fall, s = u/tau_rise + (1-u) a_min/tau_fall.
    """
    r = u / tau_rise + (1.0 - u) / tau_fall
    a_ss = (u / tau_rise + (1.0 - u) * a_min / tau_fall) / r
    return a_ss + (a - a_ss) * math.exp(-r * h)


_SDIRK_GAMMA = 1.0 - 1.0 / math.sqrt(2.0)
# Contraction integrator, frozen into the kernel at compile time (edit and re-import):
# False = backward Euler, 1 fibre solve per muscle and step; force error 0.6 % of the peak at
# dt = 1 ms against 0.05 ms (tests/test_muscles.py::test_step_convergence), 0.3 % at 0.5 ms.
# True = 2-stage SDIRK (Alexander 1977), 2 solves, 0.04 % at 1 ms (0.4 % for TA), ~1.5x slower.
TWO_STAGE = False


@njit(cache=True, error_model="numpy")
def _activation_to(a, ub, ua, ts, t, sc):
    """Activation at time t in the step: u = ub before the switch ts, ua after (exact)."""
    if t <= ts:
        return activation_step(a, ub, t, sc.tau_rise_s, sc.tau_fall_s, sc.a_min)
    a = activation_step(a, ub, ts, sc.tau_rise_s, sc.tau_fall_s, sc.a_min)
    return activation_step(a, ua, t - ts, sc.tau_rise_s, sc.tau_fall_s, sc.a_min)


@njit(cache=True)
def _finite3(x):
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


@njit(cache=True)
def _inputs_finite(state, u0, u1, t_switch, q, qdot, dt):
    """Every input of a step and the state are finite, and dt > 0."""
    if not (math.isfinite(dt) and dt > 0.0 and _finite3(q) and _finite3(qdot)):
        return False
    for m in range(state.shape[1]):
        if not (
            math.isfinite(u0[m])
            and math.isfinite(u1[m])
            and math.isfinite(t_switch[m])
            and math.isfinite(state[0, m])
            and math.isfinite(state[1, m])
        ):
            return False
    return True


@njit(cache=True, error_model="numpy")
def _sdirk_step(lmt, vmt, lce0, a_mid, a, dt, p, sc, x0):
    """(tendon force, l_CE) after an L-stable 2-stage SDIRK step (Alexander 1977), each stage
    a backward-Euler-type fibre solve; ``a_mid`` the activation at the first stage."""
    gam = _SDIRK_GAMMA
    inv_h = 1.0 / dt / gam
    lm1, ft, lce1 = solve_fibre(lmt + gam * dt * vmt, lce0, a_mid, inv_h, MODE_STEP, p, sc, x0)
    c = lce0 + (1.0 - gam) * dt * (lce1 - lce0) * inv_h
    x1 = math.sqrt(max(lm1 * lm1 - p.h * p.h, 0.0))
    guess = x1 + (x1 - x0) * ((1.0 - gam) / gam)  # linear predictor to t + dt
    _, ft, lce = solve_fibre(lmt + dt * vmt, c, a, inv_h, MODE_STEP, p, sc, guess)
    return ft, lce


@njit(cache=True, error_model="numpy")
def step_kernel(state, u0, u1, t_switch, q, qdot, dt, ptab, scalars, geometry, outputs):
    """One step of all muscles; see ``MuscleSet.step``.  Returns 0, or 1 for bad input.

    ``ptab``, ``scalars``: :meth:`MuscleParameters.kernel_table` and ``kernel_scalars``;
    ``geometry``: :func:`envs.jumper.geometry.geometry_table`; ``outputs``: a
    ``MUSCLE_OUTPUT_DTYPE`` record, read for the previous step's tendon forces and rewritten.
    """
    n = state.shape[1]
    sc = scalars[0]
    out = outputs[0]
    if not _inputs_finite(state, u0, u1, t_switch, q, qdot, dt):
        return 1
    lmt = out.l_mt
    R = out.R
    # Newton's starting point: the projected fibre length x = l_MT - l_T of the previous
    # step (l_MT and tendon force still in ``out``), i.e. the MT length change is put in the
    # tendon, which at small dt takes most of it (the CE is stiffened by its velocity term).
    x_prev = np.empty(n)
    for m in range(n):
        f_prev = out.tendon_force[m]
        if math.isfinite(f_prev) and f_prev > 0.0 and math.isfinite(lmt[m]):
            x_prev[m] = lmt[m] - ptab[m].lsT - f_prev / ptab[m].kT
        else:
            x_prev[m] = -1.0  # unknown: guess from l_CE
    geometry_kernel(q, geometry, lmt, R)
    m0 = 0.0
    m1 = 0.0
    m2 = 0.0
    inv_dt = 1.0 / dt
    for m in range(n):
        ts = min(max(t_switch[m], 0.0), dt)
        ub = min(max(u0[m], 0.0), 1.0)
        ua = min(max(u1[m], 0.0), 1.0)
        a0 = state[0, m]
        a = _activation_to(a0, ub, ua, ts, dt, sc)
        vmt = -(R[m, 0] * qdot[0] + R[m, 1] * qdot[1] + R[m, 2] * qdot[2])
        lce0 = state[1, m]
        p = ptab[m]
        x0 = x_prev[m]
        if x0 <= 0.0:  # l_M = l_CE + SE stretch at zero force
            x0 = math.sqrt(max(lce0 * lce0 - p.h * p.h, 0.0))
        if TWO_STAGE:
            a_mid = _activation_to(a0, ub, ua, ts, _SDIRK_GAMMA * dt, sc)
            ft, lce = _sdirk_step(lmt[m], vmt, lce0, a_mid, a, dt, p, sc, x0)
        else:  # backward Euler (L-stable, first order)
            _, ft, lce = solve_fibre(lmt[m] + dt * vmt, lce0, a, inv_dt, MODE_STEP, p, sc, x0)
        state[0, m] = a
        state[1, m] = lce
        out.tendon_force[m] = ft
        m0 += R[m, 0] * ft
        m1 += R[m, 1] * ft
        m2 += R[m, 2] * ft
    out.moments[0] = m0
    out.moments[1] = m1
    out.moments[2] = m2
    return 0


@njit(cache=True)
def isometric_kernel(lmt, a, ptab, scalars, lce_out, ft_out):
    """Isometric equilibrium (v_CE = 0) of all muscles: CE lengths and tendon forces."""
    sc = scalars[0]
    for m in range(lmt.shape[0]):
        _lm, ft, lce = solve_fibre(lmt[m], 0.0, a[m], 0.0, MODE_ISOMETRIC, ptab[m], sc, 0.0)
        lce_out[m] = lce
        ft_out[m] = ft


class MuscleSet:
    """The eight actuators with their state, stepped by one numba call.

    Attributes:
        params: the :class:`MuscleParameters`.
        state: (2, 8) float64; row 0 activation (-), row 1 CE length l_CE (m).
        table, scalars: ``params.kernel_table()`` and ``params.kernel_scalars()``.
        geometry: the moment-arm table (:func:`envs.jumper.geometry.geometry_table`).
        outputs: the ``MUSCLE_OUTPUT_DTYPE`` record the last step wrote; views of its fields:
        l_mt: (8,) MT lengths (m) at the q of the last step.
        R: (8, 3) moment arms (m) at the q of the last step, extension positive.
        tendon_force: (8,) tendon forces (N) at the end of the last step.
        moments: (3,) net joint extension moments (ankle, knee, hip) in N m of ONE leg
            (multiply by ``muscle_params.N_LEGS`` for the whole-body skeleton).
    """

    def __init__(self, params: MuscleParameters = PANDY_MUSCLES) -> None:
        self.params = params
        self.table = params.kernel_table()
        self.scalars = params.kernel_scalars()
        self.geometry = geometry_table()
        self.outputs = np.zeros(1, dtype=MUSCLE_OUTPUT_DTYPE)
        self.state = np.zeros((2, N_MUSCLES))
        self._view_outputs()
        self.init_isometric(np.radians([124.0, 180.0, 180.0]), np.full(N_MUSCLES, params.a_min))

    def _view_outputs(self) -> None:
        o = self.outputs
        self.l_mt, self.R = o["l_mt"][0], o["R"][0]
        self.tendon_force, self.moments = o["tendon_force"][0], o["moments"][0]

    def use_storage(self, state: np.ndarray, outputs: np.ndarray) -> None:
        """Keep the state and outputs in the caller's arrays from now on (their current values
        copied in): ``state`` (2, 8) float64 and ``outputs`` a (1,) ``MUSCLE_OUTPUT_DTYPE``
        view, e.g. rows of the stacked arrays of ``envs.jumper.batch``."""
        self.state, self.outputs = adopt(self.state, state), adopt(self.outputs, outputs)
        self._view_outputs()

    def init_isometric(self, q: np.ndarray, activation: np.ndarray | float) -> None:
        """Set the state to isometric equilibrium (v_CE = 0) at joint angles ``q`` (rad).

        Args:
            q: joint angles (ankle, knee, hip) in rad.
            activation: activations (8,) or a scalar, clipped to [0, 1] (0 gives the passive
                state; the activation ODE itself never goes below a_min).
        """
        a = np.clip(np.broadcast_to(np.asarray(activation, float), (N_MUSCLES,)), 0.0, 1.0)
        if not np.all(np.isfinite(q)):
            raise ValueError(f"joint angles must be finite, got {q!r}")
        geometry_kernel(np.ascontiguousarray(q, dtype=np.float64), self.geometry, self.l_mt, self.R)
        lce = np.empty(N_MUSCLES)
        ft = np.empty(N_MUSCLES)
        isometric_kernel(
            self.l_mt.copy(), np.ascontiguousarray(a, float), self.table, self.scalars, lce, ft
        )
        self.state[0] = a
        self.state[1] = lce
        self.tendon_force[:] = ft
        self.moments[:] = self.R.T @ ft

    def step(self, u_before, u_after, t_switch, q, qdot, dt: float) -> np.ndarray:
        """Advance activation and contraction by ``dt`` s; return joint moments (3,) in N m.

        Args:
            u_before: (8,) excitations in [0, 1] on [0, t_switch).
            u_after: (8,) excitations on [t_switch, dt).
            t_switch: (8,) switch times in [0, dt] (dt = no switch).
            q: (3,) joint angles (ankle, knee, hip) in rad at the start of the step.
            qdot: (3,) joint velocities in rad/s, frozen over the step.
            dt: step in s (> 0).

        Returns:
            The ``moments`` buffer (3,): ankle, knee, hip extension moments of one leg
            (R(q).T @ tendon_force at the end of the step).  Overwritten by the next call.

        Raises:
            ValueError: if any input or the state is not finite, or dt <= 0.
        """
        c = np.ascontiguousarray
        ts = np.broadcast_to(np.asarray(t_switch, float), (N_MUSCLES,))
        flag = step_kernel(
            self.state,
            c(u_before, float),
            c(u_after, float),
            c(ts),
            c(q, float),
            c(qdot, float),
            float(dt),
            self.table,
            self.scalars,
            self.geometry,
            self.outputs,
        )
        if flag:
            raise ValueError(
                f"non-finite input or state, or dt <= 0, in MuscleSet.step (dt = {dt!r})"
            )
        return self.moments


def isometric_moments(
    ankle_deg: float, knee_deg: float, hip_deg: float, activation: float = 1.0
) -> np.ndarray:
    """Each muscle's moments (8, 3) in N m about ankle, knee, hip at isometric equilibrium.

    Args:
        ankle_deg, knee_deg, hip_deg: joint angles in degrees (body.py conventions).
        activation: activation of every muscle (default full).

    Returns:
        (8, 3) array, extension positive (one leg).
    """
    ms = _shared_set()
    ms.init_isometric(np.radians([ankle_deg, knee_deg, hip_deg]), activation)
    return ms.R * ms.tendon_force[:, None]


_SHARED: list[MuscleSet] = []


def _shared_set() -> MuscleSet:
    if not _SHARED:
        _SHARED.append(MuscleSet())
    return _SHARED[0]
