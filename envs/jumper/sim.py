"""pymunk simulation of the Pandy et al. (1990) jumper, with no gymnasium in sight.

Four bodies (foot, shank, thigh, HAT; ``envs.jumper.body``) joined by pivot joints, the toe
pinned to the ground by a pivot joint while the vertical ground reaction is positive, and the
heel contact a unilateral rotary stop on the foot (foot angle theta1 >= 34 deg = foot flat;
Pandy used a stiff damped torsional spring for the same job, App. 1).  The eight muscles of
``envs.jumper.muscles`` apply equal and opposite joint moments (moment arm x tendon force) to
adjacent segments at every physics step.

Lessons from ``shared/MODEL.md`` section 5 that shape this file:

* the toe is a ``PivotJoint`` (a contact shape pins it 1-3 % wrong), removed at lift-off;
* ``Constraint.impulse`` is unsigned: the ground reaction is the bodies' momentum change,
  ``F = sum m_i dv_i / dt + M g`` (the joint impulses between bodies cancel);
* every solver setting is explicit and in SI units.

Lift-off is found at the end of the physics step whose mean vertical reaction comes out
negative; the pin's pull after the interpolated zero crossing is then given back in closed
form (:meth:`JumperSimulator._lift_off`), so the jump height is continuous in the switch
times.  In flight pymunk raises every body by ``g dt^2 / 2`` per step relative to the exact
ballistic motion (it moves the positions with the start-of-step velocity, then updates the
velocities); the flight positions are corrected by that uniform shift, which no joint notices,
so the COM flight and the apex are exact (tests/test_jumper.py checks H is constant in flight).

The physics-step loop runs compiled (``_run_kernel``, numba) and calls Chipmunk, pymunk's C
library, directly; pymunk's Python objects build the Space and handle the rare events
(reset, lift-off).

The simulation core, :func:`simulate`, takes an excitation schedule (switch times, exact inside
physics steps, or a callable of time) and returns the trajectory and jump height.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import llvmlite.binding as llvm
import numpy as np
import pymunk
import pymunk.batch
from numba import njit, types
from pymunk._chipmunk_cffi import ffi, lib

from envs.jumper.body import (
    GRAVITY,
    PANDY_BODY,
    BodyParameters,
    joint_angles,
    joint_velocities,
    segment_directions,
)
from envs.jumper.muscle_params import MUSCLES, N_LEGS, PANDY_MUSCLES, MuscleParameters
from envs.jumper.muscles import MuscleSet, step_kernel
from envs.jumper.static import static_optimization

N_MUSCLES = len(MUSCLES)
_BATCH_ITERATOR = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
_STATE_FIELDS = (
    pymunk.batch.BodyFields.ANGLE
    | pymunk.batch.BodyFields.POSITION
    | pymunk.batch.BodyFields.VELOCITY
    | pymunk.batch.BodyFields.ANGULAR_VELOCITY
)  # record layout: angle, x, y, vx, vy, angular velocity (pymunk.batch.get_body_layout)

# ---------------------------------------------------------------- solver settings (SI units)
SOLVER_ITERATIONS = 60  # enough for joint gaps << 0.1 mm (tests/test_jumper.py)
JOINT_ERROR_BIAS = 0.0  # correct all positional joint error at every step (no drift)
# The stop sits this far inside the flat-foot angle so that it is engaged from the first step
# (exactly at its limit pymunk leaves it inactive for a step: the foot sagged and the vertical
# ground reaction read 0.58 body weights in the first step of a static hold).
HEEL_STOP_PRELOAD_RAD = 1e-6
PRIME_STEPS = 30  # undone solver steps at reset that converge the warm start (_prime_solver)
# The heel stop is unilateral; pymunk switches it off when exactly at the limit, so it keeps
# 0.18 % of its penetration per second (pymunk's default rate) to stay engaged while flat.
HEEL_STOP_ERROR_BIAS = 0.9**60

# ---------------------------------------------------------------- failure thresholds
MAX_JOINT_GAP_M = 5e-3
MAX_ANGULAR_VELOCITY = 100.0  # rad/s
# Collapse: the hip sinks below this height (m) or the trunk tips past horizontal.
COLLAPSE_HIP_HEIGHT_M = 0.30

# ---------------------------------------------------------------- named postures
# Joint angles (ankle, knee, hip) in degrees, body.py conventions (upright = 124, 180, 180).
# "squat": a Pandy-like static squat (knee and hip near 90 deg flexion, the posture range of
# Pandy 1990 Fig. 4's shaded bars), trunk chosen so the COM lies over the mid-foot.
# "preferred"/"deep": Domire & Challis 2007 Table II, flexion from upright hip/knee/ankle
# 73.4/74.7/26.5 and 101.5/93.8/27.5 deg.
STANDING_DEG = (124.0, 180.0, 180.0)
POSTURES_DEG: dict[str, tuple[float, float, float]] = {
    "squat": (94.0, 90.0, 85.0),
    "preferred": (124.0 - 26.5, 180.0 - 74.7, 180.0 - 73.4),
    "deep": (124.0 - 27.5, 180.0 - 93.8, 180.0 - 101.5),
}


def posture_angles(posture: str | Sequence[float]) -> np.ndarray:
    """Joint angles (ankle, knee, hip) in rad of a named posture or of a (3,) sequence in deg."""
    if isinstance(posture, str):
        if posture not in POSTURES_DEG:
            raise ValueError(f"unknown posture {posture!r}; known: {sorted(POSTURES_DEG)}")
        return np.radians(POSTURES_DEG[posture])
    q = np.asarray(posture, dtype=float)
    if q.shape != (3,) or not np.all(np.isfinite(q)):
        raise ValueError(f"joint angles must be 3 finite numbers in degrees, got {posture!r}")
    return np.radians(q)


# ---------------------------------------------------------------- kinematics helpers
def chain_points(phi: np.ndarray, body: BodyParameters = PANDY_BODY) -> np.ndarray:
    """Joint positions (5, 2): toe, ankle, knee, hip, head, toe at the origin."""
    pts = np.zeros((5, 2))
    for i in range(4):
        pts[i + 1] = pts[i] + body.length_m[i] * np.array([math.cos(phi[i]), math.sin(phi[i])])
    return pts


def com_position(phi: np.ndarray, body: BodyParameters = PANDY_BODY) -> np.ndarray:
    """Whole-body COM (2,) for the chain with its toe at the origin."""
    pts = chain_points(phi, body)
    m = np.asarray(body.mass_kg)
    seg = np.array(
        [pts[i] + body.com_from_distal_m[i] * np.array([math.cos(phi[i]), math.sin(phi[i])])
         for i in range(4)]
    )  # fmt: skip
    return (m[:, None] * seg).sum(0) / m.sum()


def standing_com_height(body: BodyParameters = PANDY_BODY) -> float:
    """COM height (m) standing upright with the feet flat: Pandy's jump-height datum."""
    q = np.radians(STANDING_DEG)
    return float(com_position(segment_directions(*q, body.foot_flat_phi0_rad), body)[1])


def static_joint_moments(phi: np.ndarray, body: BodyParameters = PANDY_BODY) -> np.ndarray:
    """Extension moments (ankle, knee, hip) in N m (whole body) that hold ``phi`` still.

    Gravity's generalized force on segment j of the toe-pinned chain is
    Q_j = -g cos(phi_j) (m_j c_j + l_j sum_{i>j} m_i); joint moments act on the segments as
    tau = (-M_a, M_a + M_k, -M_k - M_h, M_h), and tau_j + Q_j = 0 for the shank, thigh, HAT.
    """
    m, c, ln = body.mass_kg, body.com_from_distal_m, body.length_m
    q_grav = [
        -GRAVITY * math.cos(phi[j]) * (m[j] * c[j] + ln[j] * sum(m[j + 1 :])) for j in range(4)
    ]
    m_hip = -q_grav[3]
    m_knee = q_grav[2] + q_grav[3]
    m_ankle = -q_grav[1] - q_grav[2] - q_grav[3]
    return np.array([m_ankle, m_knee, m_hip])


def moments_to_segment_torques(moments: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Joint extension moments (ankle, knee, hip) -> torques on foot, shank, thigh, HAT."""
    ma, mk, mh = moments[0], moments[1], moments[2]
    out[0] = -ma
    out[1] = ma + mk
    out[2] = -mk - mh
    out[3] = mh
    return out


# ---------------------------------------------------------------- the substep hot path
# The whole physics-step loop runs in one numba function (_run_kernel): muscles, joint torques,
# Chipmunk's step, the state read and the ground reaction, with Chipmunk's C functions called
# through ctypes handles.  From Python the glue cost more than the physics (~20 us per step
# against ~9 us of muscle and solver work; pyinstrument, scripts/bench_jump.py).
if ffi.sizeof("void *") != 8:  # the declarations below pass pointers as 64-bit ints
    raise ImportError("envs.jumper.sim needs a 64-bit platform")


def _chipmunk_function(name: str, *argtypes) -> types.ExternalFunction:
    """One of pymunk's compiled Chipmunk functions, declared for numba (returns void).

    Its address is registered with LLVM under a private symbol name, so compiled code calls
    it directly and numba can cache that code.  Pointers are passed as 64-bit integers, and a
    ``cpVect`` argument by value as its two doubles: that is how the x86-64 System V and
    AArch64 calling conventions pass a struct of two doubles (two floating-point registers);
    ``_check_chipmunk_functions`` verifies it at import.
    """
    symbol = f"jumpenv_{name}"
    llvm.add_symbol(symbol, int(ffi.cast("uintptr_t", ffi.addressof(lib, name))))
    return types.ExternalFunction(symbol, types.void(*argtypes))


_U64, _F64 = types.uint64, types.float64
_cp_space_step = _chipmunk_function("cpSpaceStep", _U64, _F64)
_cp_body_set_torque = _chipmunk_function("cpBodySetTorque", _U64, _F64)
_cp_body_set_position = _chipmunk_function("cpBodySetPosition", _U64, _F64, _F64)
_cp_body_set_velocity = _chipmunk_function("cpBodySetVelocity", _U64, _F64, _F64)
_cp_space_each_body = _chipmunk_function("cpSpaceEachBody", _U64, _U64, _U64)


def _address(cdata) -> int:
    return int(ffi.cast("uintptr_t", cdata))


_cp_body_set_angle = _chipmunk_function("cpBodySetAngle", _U64, _F64)
_cp_body_set_angular_velocity = _chipmunk_function("cpBodySetAngularVelocity", _U64, _F64)


@njit(cache=True)
def _prime_kernel(cspace, cbodies, saved, torques, dt, n_steps):
    """``n_steps`` steps under constant torques, each undone (``saved`` as in ``_rec``)."""
    for _ in range(n_steps):
        for i in range(4):
            _cp_body_set_torque(cbodies[i], torques[i])
        _cp_space_step(cspace, dt)
        for i in range(4):
            _cp_body_set_position(cbodies[i], saved[i, 1], saved[i, 2])
            _cp_body_set_velocity(cbodies[i], saved[i, 3], saved[i, 4])
            _cp_body_set_angle(cbodies[i], saved[i, 0])
            _cp_body_set_angular_velocity(cbodies[i], saved[i, 5])


@njit(cache=True)
def _set_body_state(cbody, x, y, vx, vy):
    _cp_body_set_position(cbody, x, y)
    _cp_body_set_velocity(cbody, vx, vy)


def _check_chipmunk_functions() -> None:
    """The by-value cpVect convention of _chipmunk_function, checked on a scratch body."""
    body = pymunk.Body(1.0, 1.0)
    _set_body_state(_address(body._body), 1.25, -2.5, 3.75, -5.0)
    if tuple(body.position) != (1.25, -2.5) or tuple(body.velocity) != (3.75, -5.0):
        raise RuntimeError(
            "calling Chipmunk's cpBodySetPosition with a cpVect as two doubles does not work "
            f"on this platform (got {tuple(body.position)}, {tuple(body.velocity)})"
        )


_check_chipmunk_functions()


@njit(cache=True)
def _muscle_torques_kernel(rec, mstate, u0, u1, ts, dt, ptab, sc, mout, work, q, qd, torques,
                           n_legs):  # fmt: skip
    """Joint angles from the body records, one muscle step, segment torques; 0 or 1 (bad)."""
    q[0] = math.pi - rec[0, 0] + rec[1, 0]
    q[1] = math.pi - rec[2, 0] + rec[1, 0]
    q[2] = math.pi + rec[3, 0] - rec[2, 0]
    qd[0] = rec[1, 5] - rec[0, 5]
    qd[1] = rec[1, 5] - rec[2, 5]
    qd[2] = rec[3, 5] - rec[2, 5]
    flag = step_kernel(mstate, u0, u1, ts, q, qd, dt, ptab, sc, mout, work)
    n = mstate.shape[1]
    ma = mout[5 * n] * n_legs
    mk = mout[5 * n + 1] * n_legs
    mh = mout[5 * n + 2] * n_legs
    torques[0] = -ma
    torques[1] = ma + mk
    torques[2] = -mk - mh
    torques[3] = mh
    if not (math.isfinite(ma) and math.isfinite(mk) and math.isfinite(mh)):
        return 1
    return flag


@njit(cache=True)
def _momentum_kernel(batch, rec, v_prev, mass, total_mass, dt, g, com, com_v, grf):
    """COM, COM velocity and the ground reaction F = sum m dv/dt + M g over the last step."""
    for i in range(4):
        for j in range(6):
            rec[i, j] = batch[i, j]
    com[0] = com[1] = com_v[0] = com_v[1] = 0.0
    fx = 0.0
    fy = 0.0
    for i in range(4):
        m = mass[i]
        com[0] += m * rec[i, 1]
        com[1] += m * rec[i, 2]
        com_v[0] += m * rec[i, 3]
        com_v[1] += m * rec[i, 4]
        fx += m * (rec[i, 3] - v_prev[i, 0])
        fy += m * (rec[i, 4] - v_prev[i, 1])
        v_prev[i, 0] = rec[i, 3]
        v_prev[i, 1] = rec[i, 4]
    com[0] /= total_mass
    com[1] /= total_mass
    com_v[0] /= total_mass
    com_v[1] /= total_mass
    grf[0] = fx / dt
    grf[1] = fy / dt + total_mass * g


@njit(cache=True)
def _max_joint_gap(rec, anchors, on_ground):
    """Largest anchor separation (m) of the ankle, knee, hip joints and the toe pin.

    ``anchors`` (7,): positions along the segment axis, from the segment COM, of the proximal
    ends of foot, shank, thigh (``[0:3]``) and of the distal ends of all four (``[3:7]``; the
    foot's distal end is the toe).
    """
    worst = 0.0
    for i in range(3):
        ax = rec[i, 1] + anchors[i] * math.cos(rec[i, 0])
        ay = rec[i, 2] + anchors[i] * math.sin(rec[i, 0])
        bx = rec[i + 1, 1] + anchors[4 + i] * math.cos(rec[i + 1, 0])
        by = rec[i + 1, 2] + anchors[4 + i] * math.sin(rec[i + 1, 0])
        worst = max(worst, math.hypot(ax - bx, ay - by))
    if on_ground:
        tx = rec[0, 1] + anchors[3] * math.cos(rec[0, 0])
        ty = rec[0, 2] + anchors[3] * math.sin(rec[0, 0])
        worst = max(worst, math.hypot(tx, ty))
    return worst


@njit(cache=True)
def _record_row(o, rec, com, com_v, grf, mstate, mout, u0):
    """One row of ``_run_kernel``'s ``out``."""
    n = mstate.shape[1]
    for i in range(4):
        for j in range(6):
            o[6 * i + j] = rec[i, j]
    o[24], o[25], o[26], o[27] = com[0], com[1], com_v[0], com_v[1]
    o[28], o[29] = grf[0], grf[1]
    for m in range(n):
        o[30 + m] = mstate[0, m]
        o[30 + n + m] = mout[4 * n + m]
        o[30 + 2 * n + m] = u0[m]


@njit(cache=True)
def _collapsed(rec, hip_com, collapse_hip_y):
    """The hip (``hip_com`` below the HAT COM along the HAT) has sunk below
    ``collapse_hip_y`` or the trunk has tipped past horizontal."""
    hip_y = rec[3, 2] - hip_com * math.sin(rec[3, 0])
    return hip_y < collapse_hip_y or not (0.0 < rec[3, 0] < math.pi)


# _run_kernel's events (why it returned)
RAN, LIFT_OFF, APEX, COLLAPSE, MUSCLE_FAILURE, NOT_FINITE, REALLOCATED, SPIN, GAP = range(9)
# indices of the float status array shared by JumperSimulator and _run_kernel
_S_TIME, _S_HEEL_OFF, _S_H_MAX, _S_N_PREV, _S_FX_PREV = range(5)
_N_STATUS = 5
_NO_RECORD = np.zeros((0, 0))  # ``out`` when nothing is recorded
_FAILURES = {  # info["failure"] for the events that end a simulation abnormally
    REALLOCATED: "pymunk reallocated its batch array",  # cannot happen: 5 bodies always fit
    MUSCLE_FAILURE: "muscle state not finite",
    NOT_FINITE: "state not finite",
    SPIN: f"angular velocity above {MAX_ANGULAR_VELOCITY} rad/s",
    GAP: f"joint gap above {MAX_JOINT_GAP_M * 1e3:.0f} mm",
}
N_RECORD = 4 * 6 + 2 + 2 + 2 + 3 * N_MUSCLES  # see _run_kernel's ``out``


@njit(cache=True)
def _run_kernel(n_steps, u0s, u1s, tss, cspace, cbodies, batch_iterator, batch_data,
                batch_num, batch, batch_words, batch_ptr, on_ground, mstate, ptab, sc, mout,
                work, q, qd, torques, n_legs, rec, v_prev, mass, total_mass, dt, g, com,
                com_v, grf, flat_phi0, hip_com, collapse_hip_y, anchors, max_spin, max_gap,
                status, out):  # fmt: skip
    """Advance up to ``n_steps`` physics steps; returns (steps taken, event).

    Inputs ``u0s, u1s, tss`` have one row per step or a single row used for every step.  It
    stops early after a step that ends in an event: the ground reaction turned negative
    (LIFT_OFF: the caller removes the toe pin), the flight apex, a collapse, a failure.
    ``out`` (n_steps or 0 rows, N_RECORD) records each step: body records (24), COM (2), COM
    velocity (2), ground reaction (2), activation (8), tendon force (8), excitation (8).
    """
    shift = -0.5 * g * dt * dt  # exact ballistic flight (module docstring)
    for k in range(n_steps):
        r = k if u0s.shape[0] > 1 else 0
        u0 = u0s[r]
        if _muscle_torques_kernel(rec, mstate, u0, u1s[r], tss[r], dt, ptab, sc, mout, work,
                                  q, qd, torques, n_legs):  # fmt: skip
            return k, MUSCLE_FAILURE
        for i in range(4):
            _cp_body_set_torque(cbodies[i], torques[i])
        _cp_space_step(cspace, dt)
        status[_S_TIME] += dt
        batch_num[0] = 0
        _cp_space_each_body(cspace, batch_iterator, batch_data)
        if batch_words[1] != batch_ptr:  # pymunk reallocated its batch array
            return k + 1, REALLOCATED
        if not on_ground:
            for i in range(4):
                batch[i, 2] += shift
                _cp_body_set_position(cbodies[i], batch[i, 1], batch[i, 2])
        status[_S_N_PREV] = grf[1]
        status[_S_FX_PREV] = grf[0]
        _momentum_kernel(batch, rec, v_prev, mass, total_mass, dt, g, com, com_v, grf)
        event = RAN
        if on_ground:
            if grf[1] < 0.0:
                event = LIFT_OFF
            else:
                if status[_S_HEEL_OFF] < 0.0 and rec[0, 0] < flat_phi0:
                    status[_S_HEEL_OFF] = status[_S_TIME]
                h = com[1] + max(com_v[1], 0.0) ** 2 / (2.0 * g)
                if h > status[_S_H_MAX]:
                    status[_S_H_MAX] = h
                if _collapsed(rec, hip_com, collapse_hip_y):
                    event = COLLAPSE
        else:
            grf[0] = grf[1] = 0.0
            if com_v[1] <= 0.0:
                event = APEX
        finite = math.isfinite(grf[0]) and math.isfinite(grf[1])
        spin = 0.0
        for i in range(4):
            spin = max(spin, abs(rec[i, 5]))
            for j in range(5):
                finite = finite and math.isfinite(rec[i, j])
        if not (finite and math.isfinite(spin)):
            event = NOT_FINITE
        elif spin > max_spin:
            event = SPIN
        elif _max_joint_gap(rec, anchors, on_ground) > max_gap:
            event = GAP
        if out.shape[0] > 0:
            _record_row(out[k], rec, com, com_v, grf, mstate, mout, u0)
        if event != RAN:
            return k + 1, event
    return n_steps, RAN


# ---------------------------------------------------------------- excitation schedules
@dataclass(frozen=True)
class SwitchSchedule:
    """Bang-bang excitations: each muscle is 1 on its ``[t_on, t_off)`` intervals, else 0.

    Args:
        intervals: mapping muscle name -> list of (t_on, t_off) in s; missing muscles are off.
        base: excitation outside the intervals, per muscle (default 0).
    """

    intervals: Mapping[str, Sequence[tuple[float, float]]]
    base: np.ndarray = field(default_factory=lambda: np.zeros(N_MUSCLES))

    def __post_init__(self) -> None:
        unknown = set(self.intervals) - set(MUSCLES)
        if unknown:
            raise ValueError(f"unknown muscle(s) {sorted(unknown)}; known: {MUSCLES}")
        for name, ivs in self.intervals.items():
            for t_on, t_off in ivs:
                if not (math.isfinite(t_on) and math.isfinite(t_off) and t_off >= t_on):
                    raise ValueError(f"bad interval {(t_on, t_off)} for {name}")

    def excitation(self, t: float) -> np.ndarray:
        """Excitations (8,) at time ``t`` (right-continuous)."""
        u = np.array(self.base, dtype=float)
        for i, name in enumerate(MUSCLES):
            for t_on, t_off in self.intervals.get(name, ()):
                if t_on <= t < t_off:
                    u[i] = 1.0
        return u

    def switch_times(self) -> list[np.ndarray]:
        """Sorted switch times of each muscle."""
        return [np.sort(np.array([t for iv in self.intervals.get(n, ()) for t in iv], float))
                for n in MUSCLES]  # fmt: skip


# ---------------------------------------------------------------- the simulator
class JumperSimulator:
    """The jumper in pymunk, advanced in fixed physics steps.

    Args:
        physics_dt: physics step in s.
        body: segment parameters.
        muscle_params: musculotendon parameters.
        initial_posture: the posture the simulator starts in (``reset`` changes it).
    """

    def __init__(
        self,
        physics_dt: float,
        body: BodyParameters = PANDY_BODY,
        muscle_params: MuscleParameters = PANDY_MUSCLES,
        initial_posture: str | Sequence[float] = "squat",
    ) -> None:
        if not (math.isfinite(physics_dt) and physics_dt > 0):
            raise ValueError(f"physics_dt must be positive, got {physics_dt!r}")
        self.physics_dt = float(physics_dt)
        self.body_params = body
        self.muscles = MuscleSet(muscle_params)
        self.mass = np.asarray(body.mass_kg, dtype=float)
        self.total_mass = float(self.mass.sum())
        self.standing_com_height = standing_com_height(body)
        self._torques = np.zeros(4)
        self._no_switch = np.full((1, N_MUSCLES), self.physics_dt)  # t_switch: no switch
        self._static_cache: dict[bytes, object] = {}
        self._build_space()
        self.record_log = True  # keep step inputs so that pickling can replay them
        self.reset(posture_angles(initial_posture))

    # ------------------------------------------------------------ set-up
    def reset(self, joint_angles_rad: np.ndarray) -> np.ndarray:
        """Static squat at ``joint_angles_rad`` (ankle, knee, hip); returns the excitations
        (8,) that hold it (static optimization, ``envs.jumper.static``)."""
        bp = self.body_params
        q = np.asarray(joint_angles_rad, dtype=float)
        phi = segment_directions(q[0], q[1], q[2], bp.foot_flat_phi0_rad)
        com = com_position(phi, bp)
        heel_x = -bp.length_m[0] * math.cos(bp.foot_flat_theta1_rad)
        if not (heel_x <= com[0] <= 0.0):
            raise ValueError(
                f"posture {np.degrees(q).round(1).tolist()} puts the COM at x = {com[0]:.3f} m, "
                f"outside the foot [{heel_x:.3f}, 0]: it cannot stand still"
            )
        key = q.tobytes()
        so = self._static_cache.get(key)
        if so is None:
            moments = static_joint_moments(phi, bp) / N_LEGS
            so = static_optimization(q, moments, self.muscles.params)
            if len(self._static_cache) < 64:
                self._static_cache[key] = so
        self.muscles.init_isometric(q, so.activations)
        self.static = so
        self.static_excitation = np.asarray(so.excitations, dtype=float).copy()
        self._place(phi)
        self._prime_solver()
        self._status = np.zeros(_N_STATUS)  # time, heel-off time, max H on the ground, ...
        self._status[_S_HEEL_OFF] = -1.0
        self.on_ground = True
        self.lift_off_time: float | None = None  # interpolated: the reaction crosses zero
        self.lift_off_step_end: float | None = None  # end of the step that left the ground
        self.failure: str | None = None
        self.flight_height: float | None = None
        self.initial_joint_angles = q.copy()
        self._log: list = []  # every step's excitation input, for pickling by replay
        self._read_state()
        self.grf[:] = (0.0, self.total_mass * GRAVITY)
        self.initial_com = self.com.copy()
        self._status[_S_H_MAX] = self.height_function()
        return self.static_excitation.copy()

    def _build_space(self) -> None:
        """The Space and the four bodies, made once; :meth:`_place` poses them at reset."""
        bp = self.body_params
        space = pymunk.Space()
        space.gravity = (0.0, -GRAVITY)
        space.iterations = SOLVER_ITERATIONS
        space.damping = 1.0
        space.collision_slop = 0.0
        space.idle_speed_threshold = 0.0
        space.sleep_time_threshold = math.inf
        bodies = [pymunk.Body(bp.mass_kg[i], bp.inertia_kgm2[i]) for i in range(4)]
        space.add(*bodies)
        self.space, self.bodies = space, bodies
        self.joints: list[pymunk.PivotJoint] = []
        self.toe_pin = self.heel_stop = None
        self._cspace = space._space
        self._make_batch_reader()
        self._flat_phi0 = bp.foot_flat_phi0_rad - 1e-4
        self._hip_com = float(bp.com_from_distal_m[3])  # hip to HAT COM (m), for collapse
        c, ln = np.asarray(bp.com_from_distal_m), np.asarray(bp.length_m)
        self._anchors = np.concatenate([ln[:3] - c[:3], -c])  # for _max_joint_gap
        self._cbodies = [b._body for b in bodies]  # cffi handles: cheap torque/position sets
        self._cbody_addresses = np.array([_address(b) for b in self._cbodies], dtype=np.uint64)
        self._cspace_address = _address(self._cspace)
        self._rec = np.zeros((4, 6))  # per body: angle, x, y, vx, vy, angular velocity
        self._v_prev = np.zeros((4, 2))
        self.com = np.zeros(2)
        self.com_velocity = np.zeros(2)
        self.grf = np.zeros(2)
        self._q = np.zeros(3)
        self._qd = np.zeros(3)

    def _place(self, phi: np.ndarray) -> None:
        """Pose the bodies at rest in the chain ``phi``, toe at the origin, with new joints.

        The joints are made afresh at every reset: their warm-start impulses start from zero,
        as in a new Space, so a reset simulator runs bit for bit like a new one (Chipmunk
        scales the cached impulses of a Space's first step by 0, later ones by 1: both
        multiply the zero impulses of new joints).
        """
        bp, bodies, space = self.body_params, self.bodies, self.space
        for c in list(space.constraints):
            space.remove(c)
        pts = chain_points(phi, bp)
        for i, b in enumerate(bodies):
            e = np.array([math.cos(phi[i]), math.sin(phi[i])])
            b.position = tuple(pts[i] + bp.com_from_distal_m[i] * e)
            b.angle = float(phi[i])
            b.velocity = (0.0, 0.0)
            b.angular_velocity = 0.0
            b.torque = 0.0
            b.force = (0.0, 0.0)
        joints = []
        for i in range(3):  # ankle, knee, hip: proximal end of i = distal end of i + 1
            a, b = bodies[i], bodies[i + 1]
            j = pymunk.PivotJoint(a, b, (bp.length_m[i] - bp.com_from_distal_m[i], 0.0),
                                  (-bp.com_from_distal_m[i + 1], 0.0))  # fmt: skip
            j.error_bias, j.max_bias, j.collide_bodies = JOINT_ERROR_BIAS, math.inf, False
            joints.append(j)
        toe = pymunk.PivotJoint(space.static_body, bodies[0], (0.0, 0.0),
                                (-bp.com_from_distal_m[0], 0.0))  # fmt: skip
        toe.error_bias, toe.max_bias, toe.collide_bodies = JOINT_ERROR_BIAS, math.inf, False
        # Foot angle phi0 <= 146 deg (theta1 >= 34 deg): the heel cannot go below the floor.
        heel = pymunk.RotaryLimitJoint(space.static_body, bodies[0], 0.0,
                                       bp.foot_flat_phi0_rad - HEEL_STOP_PRELOAD_RAD)  # fmt: skip
        heel.error_bias, heel.max_bias = HEEL_STOP_ERROR_BIAS, math.inf
        space.add(*joints, toe, heel)
        self.joints, self.toe_pin, self.heel_stop = joints, toe, heel

    def _prime_solver(self) -> None:
        """Converge the joint solver's warm-start impulses on the static squat.

        pymunk warm-starts each step from the previous step's impulses; new joints start
        from zero, and the first steps under-load them (the vertical ground reaction swung
        between 0.91 and 1.12 body weights over the first steps of a static hold).
        PRIME_STEPS steps under the static muscle moments, each undone afterwards, leave the
        impulses at their equilibrium values and the bodies where they were: the first step
        of a hold then reads 1.000 body weights.
        """
        torques = moments_to_segment_torques(self.muscles.moments * N_LEGS, np.zeros(4))
        saved = np.array([(b.angle, *b.position, *b.velocity, b.angular_velocity)
                          for b in self.bodies])  # fmt: skip
        _prime_kernel(self._cspace_address, self._cbody_addresses, saved, torques,
                      self.physics_dt, PRIME_STEPS)  # fmt: skip

    def __getstate__(self) -> dict:
        # pymunk does not pickle its solver's warm-start impulses, so a pickled Space continues
        # slightly differently.  Pickle the recipe instead: rebuild, then replay every step.
        return {
            "physics_dt": self.physics_dt,
            "body_params": self.body_params,
            "muscle_params": self.muscles.params,
            "initial_joint_angles": self.initial_joint_angles,
            "log": list(self._log),
        }

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["physics_dt"], state["body_params"], state["muscle_params"])
        self.reset(state["initial_joint_angles"])
        for u0, u1, ts, n_steps in state["log"]:
            self.run(u0, u1, ts, n_steps)

    # ------------------------------------------------------------ state
    @property
    def time(self) -> float:
        """Simulated time (s) since reset."""
        return float(self._status[_S_TIME])

    @property
    def heel_off_time(self) -> float | None:
        """End of the first physics step with the heel off the ground (s), or None."""
        t = self._status[_S_HEEL_OFF]
        return None if t < 0.0 else float(t)

    @property
    def max_ground_height(self) -> float:
        """Highest H (height_function) reached while on the ground since reset (m)."""
        return float(self._status[_S_H_MAX])

    def _read_state(self) -> None:
        """Read all bodies (one pymunk.batch call), then COM, COM velocity and the ground
        reaction over the last step from the momentum change (one numba call)."""
        # pymunk.batch.get_space_bodies, without its per-call allocations: the batch record
        # struct and a numpy view of its float array are made once (_make_batch_reader).
        self._batch_arr.num = 0
        lib.cpSpaceEachBody(self._cspace, _BATCH_ITERATOR, self._batch_data)
        if self._batch_arr.arr != self._batch_ptr:  # pymunk reallocated: view again
            self._make_batch_view()
        # The static body (anchor of the toe pin) comes last in the batch: keep the first four.
        _momentum_kernel(
            self._batch_view, self._rec, self._v_prev, self.mass, self.total_mass,
            self.physics_dt, GRAVITY, self.com, self.com_velocity, self.grf,
        )  # fmt: skip

    def _make_batch_reader(self) -> None:
        self._buffer = pymunk.batch.Buffer()
        data = ffi.new("pmBatchedData *")
        data.fields = _STATE_FIELDS.value
        data.floatArray = self._buffer._float_arr
        data.intArray = self._buffer._int_arr
        self._batch_data = data
        self._batch_arr = self._buffer._float_arr
        self._batch_arr.num = 0
        lib.cpSpaceEachBody(self._cspace, _BATCH_ITERATOR, data)
        # pmFloatArray {int num; int max; double *arr}: numpy views of it for _run_kernel
        raw = ffi.buffer(self._batch_arr, ffi.sizeof("pmFloatArray"))
        self._batch_num = np.frombuffer(raw, dtype=np.int32)[:1]
        self._batch_words = np.frombuffer(raw, dtype=np.uint64)
        self._batch_data_address = _address(data)
        self._batch_iterator_address = _address(_BATCH_ITERATOR)
        self._make_batch_view()

    def _make_batch_view(self) -> None:
        arr = self._batch_arr
        n = int(arr.num)
        self._batch_ptr = arr.arr
        self._batch_ptr_address = _address(arr.arr)
        self._batch_view = np.frombuffer(ffi.buffer(arr.arr, 8 * n), dtype=np.float64).reshape(
            -1, 6
        )

    @property
    def phi(self) -> np.ndarray:
        """Segment directions (4,) in rad (a view: copy to keep)."""
        return self._rec[:, 0]

    @property
    def phi_dot(self) -> np.ndarray:
        return self._rec[:, 5]

    @property
    def pos(self) -> np.ndarray:
        """Segment COM positions (4, 2) in m."""
        return self._rec[:, 1:3]

    @property
    def vel(self) -> np.ndarray:
        return self._rec[:, 3:5]

    @property
    def joint_angles(self) -> np.ndarray:
        return joint_angles(self.phi)

    @property
    def joint_velocities(self) -> np.ndarray:
        return joint_velocities(self.phi_dot)

    @property
    def phase(self) -> str:
        if not self.on_ground:
            return "flight"
        return "flat" if self._rec[0, 0] >= self._flat_phi0 else "heel_off"

    def height_function(self) -> float:
        """H = y_com + max(v_y, 0)^2 / 2g (m): the apex the COM reaches if it flies now."""
        if self.flight_height is not None:
            return self.flight_height
        vy = self.com_velocity[1]
        return float(self.com[1] + max(vy, 0.0) ** 2 / (2 * GRAVITY))

    def joint_gaps(self) -> np.ndarray:
        """Separation (m) of the two anchors of each joint: ankle, knee, hip, toe pin."""
        gaps = [(j.a.local_to_world(j.anchor_a) - j.b.local_to_world(j.anchor_b)).length
                for j in self.joints]  # fmt: skip
        if self.on_ground:
            t = self.toe_pin
            gaps.append((t.b.local_to_world(t.anchor_b) - t.anchor_a).length)
        else:
            gaps.append(0.0)
        return np.array(gaps)

    # ------------------------------------------------------------ stepping
    def step(self, u_before: np.ndarray, u_after: np.ndarray | None = None,
             t_switch: np.ndarray | None = None) -> None:  # fmt: skip
        """Advance one physics step.

        Args:
            u_before: excitations (8,) in [0, 1] from the start of the step.
            u_after: excitations (8,) after ``t_switch`` (default: ``u_before``).
            t_switch: per-muscle switch times within the step, in [0, dt] s (default dt).
        """
        self.run(u_before, u_after, t_switch, n_steps=1)

    def run(self, u_before: np.ndarray, u_after: np.ndarray | None = None,
            t_switch: np.ndarray | None = None, n_steps: int = 1,
            out: np.ndarray | None = None) -> int:  # fmt: skip
        """Advance up to ``n_steps`` physics steps in one compiled loop; returns steps taken.

        It stops early after the step that reaches the flight apex, a collapse (the hip below
        COLLAPSE_HIP_HEIGHT_M or the trunk past horizontal) or a failure.  Lift-off is handled
        on the way (:meth:`_lift_off`).

        Args:
            u_before, u_after, t_switch: as in :meth:`step`, either (8,) for every step or
                (n_steps, 8) with one row per step.
            n_steps: number of physics steps.
            out: optional (n_steps, N_RECORD) array that receives each step's state (see
                ``_run_kernel``).
        """
        if self.failure is not None:
            raise RuntimeError(f"the simulation has failed ({self.failure}); reset it")
        u0 = np.atleast_2d(np.asarray(u_before, dtype=float))
        u1 = u0 if u_after is None else np.atleast_2d(np.asarray(u_after, dtype=float))
        ts = (self._no_switch if t_switch is None
              else np.atleast_2d(np.asarray(t_switch, dtype=float)))  # fmt: skip
        rows = {u0.shape[0], u1.shape[0], ts.shape[0]}
        if any(a.shape[1:] != (N_MUSCLES,) for a in (u0, u1, ts)) or (
            len(rows) > 1 or (rows.pop() not in (1, n_steps))
        ):
            raise ValueError(
                f"inputs must be ({N_MUSCLES},) or ({n_steps}, {N_MUSCLES}); got "
                f"{u0.shape}, {u1.shape}, {ts.shape}"
            )
        if self.record_log:
            self._log.append((u0.copy(), u1.copy(), ts.copy(), n_steps))
        record = _NO_RECORD if out is None else out
        ms = self.muscles
        done = 0
        while done < n_steps and self.failure is None:
            per_step = u0.shape[0] > 1
            sl = slice(done, None) if per_step else slice(None)
            taken, event = _run_kernel(
                n_steps - done, u0[sl], u1[sl], ts[sl], self._cspace_address,
                self._cbody_addresses, self._batch_iterator_address, self._batch_data_address,
                self._batch_num, self._batch_view, self._batch_words, self._batch_ptr_address,
                self.on_ground, ms.state, ms._ptab, ms._sc, ms._out, ms._work, self._q,
                self._qd, self._torques, float(N_LEGS), self._rec, self._v_prev, self.mass,
                self.total_mass, self.physics_dt, GRAVITY, self.com, self.com_velocity,
                self.grf, self._flat_phi0, self._hip_com, COLLAPSE_HIP_HEIGHT_M,
                self._anchors, MAX_ANGULAR_VELOCITY, MAX_JOINT_GAP_M, self._status,
                record[done:] if out is not None else _NO_RECORD,
            )  # fmt: skip
            done += taken
            if event == LIFT_OFF:
                self._lift_off()
                if out is not None:  # the lift-off step's row as corrected
                    _record_row(out[done - 1], self._rec, self.com, self.com_velocity,
                                self.grf, ms.state, ms._out, u0[done - 1 if per_step else 0])
                continue
            self.failure = _FAILURES.get(event)
            if event != RAN:
                break
        return done

    def _lift_off(self) -> None:
        """Leave the ground after the step whose mean vertical reaction came out negative.

        The toe pin held the body down for the part of that step (and possibly of the one
        before) after the reaction crossed zero.  The reaction is modelled as linear through
        the mean reactions of the last two steps (at their mid-times): it crosses zero at t*,
        the interpolated lift-off time, and the pin's impulse after t* is integrated in
        closed form and given back to the bodies as a uniform velocity and position change.
        That leaves the joints untouched and the COM (hence H) as if the pin had let go at
        t*, so the jump height is continuous in the switch times (without this it jumped by
        2.8e-4 of the height whenever lift-off moved by one physics step) and accurate to
        O(dt^3) instead of O(dt^2).  The pin's angular impulse after t* is not given back
        (it changes only the body's rotation in flight).
        """
        dt, mass = self.physics_dt, self.total_mass
        n1, n0 = self.grf[1], self._status[_S_N_PREV]  # mean reaction of this step, the last
        f1, f0 = self.grf[0], self._status[_S_FX_PREV]
        t_end = self.time
        slope = (n1 - n0) / dt  # < 0: n1 < 0 <= n0
        tau = 0.5 * dt + n1 / slope  # t_end - t*, in (dt/2, 3dt/2]
        slope_x = (f1 - f0) / dt
        # impulses and their moments over [t*, t_end] of the linear reactions
        impulse_y = 0.5 * slope * tau**2
        impulse_x = f1 * tau + 0.5 * slope_x * (0.25 * dt**2 - (0.5 * dt - tau) ** 2)
        moment_y = slope * tau**3 / 6.0
        moment_x = f1 * 0.5 * tau**2 + slope_x * (0.25 * dt * tau**2 - tau**3 / 3.0)
        dvx, dvy = -impulse_x / mass, -impulse_y / mass
        dx, dy = -moment_x / mass, -moment_y / mass
        for b, cb in zip(self.bodies, self._cbodies, strict=True):
            p, v = b.position, b.velocity
            _set_body_state(_address(cb), p.x + dx, p.y + dy, v.x + dvx, v.y + dvy)
        self.space.remove(self.toe_pin, self.heel_stop)
        self.on_ground = False
        self.lift_off_time = t_end - tau
        self.lift_off_step_end = t_end
        self._read_state()
        self.grf[:] = 0.0
        self.flight_height = None
        self.flight_height = self.height_function()

    def check_failure(self) -> str | None:
        """The reason the simulation failed, or None.

        Every physics step checks for a blow-up: a state that is not finite, an angular
        velocity above MAX_ANGULAR_VELOCITY or a joint gap above MAX_JOINT_GAP_M.
        """
        return self.failure

    def collapsed(self) -> bool:
        """The hip has sunk below COLLAPSE_HIP_HEIGHT_M or the trunk tipped past horizontal."""
        return bool(_collapsed(self._rec, self._hip_com, COLLAPSE_HIP_HEIGHT_M))

    def at_apex(self) -> bool:
        return (not self.on_ground) and self.com_velocity[1] <= 0.0


# ---------------------------------------------------------------- the simulation core
@dataclass
class Trajectory:
    """Result of :func:`simulate`; arrays are sampled at the end of every physics step."""

    time: np.ndarray
    phi: np.ndarray
    phi_dot: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    grf: np.ndarray
    activation: np.ndarray
    tendon_force: np.ndarray
    excitation: np.ndarray
    jump_height: float
    apex_height: float
    lift_off_time: float | None
    heel_off_time: float | None
    standing_com_height: float
    failure: str | None
    max_ground_height: float = -math.inf  # highest H reached while on the ground (m)
    in_flight: np.ndarray | None = None  # per sample: the toe pin has been removed


def step_inputs(schedule: SwitchSchedule, dt: float, n_steps: int):
    """Per-step excitation inputs (u_before, u_after, t_switch), each (n_steps, 8).

    A switch at time s falls in step k = floor(s / dt) and takes effect ``s - k dt`` into it,
    so the muscle sees it exactly (the activation is integrated in closed form on both sides).
    Should a muscle switch twice within one step (an interval shorter than dt), the step sees
    the first switch and the state after the last one, and its second part is lost.
    """
    u0 = np.tile(np.asarray(schedule.base, dtype=float), (n_steps, 1))
    t_start = np.arange(n_steps) * dt
    for m, name in enumerate(MUSCLES):
        for t_on, t_off in schedule.intervals.get(name, ()):
            u0[(t_start >= t_on) & (t_start < t_off), m] = 1.0
    u1 = np.empty_like(u0)
    u1[:-1] = u0[1:]
    u1[-1] = u0[-1]
    ts = np.full((n_steps, N_MUSCLES), dt)
    for m, switches in enumerate(schedule.switch_times()):
        for s_ in switches[::-1]:  # the earliest switch of a step wins
            k = math.floor(s_ / dt)
            if 0 <= k < n_steps and s_ - k * dt > 0.0:
                ts[k, m] = s_ - k * dt
    same = u0 == u1
    ts[same] = dt
    return u0, u1, ts


def simulate(
    schedule: SwitchSchedule | Callable[[float], np.ndarray],
    posture: str | Sequence[float] = "squat",
    physics_dt: float = 5e-4,
    t_max: float = 2.0,
    record: bool = True,
    sim: JumperSimulator | None = None,
) -> Trajectory:
    """Run the jumper from a static squat under an excitation schedule, to the flight apex.

    Args:
        schedule: a :class:`SwitchSchedule` (switch times placed exactly inside physics steps,
            so the result is continuous in them) or a callable ``u(t) -> (8,)`` sampled at the
            start of every physics step.
        posture: a named posture or joint angles (ankle, knee, hip) in degrees.
        physics_dt: physics step in s.
        t_max: give up at this time (s).
        record: keep the time series (off for a cheaper objective evaluation).
        sim: reuse this simulator (its physics_dt is used).

    Returns:
        The :class:`Trajectory`; ``jump_height`` is the apex COM height minus the standing COM
        height (Pandy's definition), ``-inf`` if the jumper never leaves the ground.
    """
    if sim is None:
        sim = JumperSimulator(physics_dt)
    dt = sim.physics_dt
    sim.reset(posture_angles(posture))
    sim.record_log = False  # no pickling by replay needed here
    n_max = round(t_max / dt)
    out = np.zeros((n_max, N_RECORD)) if record else None
    if isinstance(schedule, SwitchSchedule):  # one compiled run; it stops at the apex etc.
        done = sim.run(*step_inputs(schedule, dt, n_max), n_steps=n_max, out=out)
    else:  # sampled at the start of every physics step
        done = 0
        while done < n_max:
            u = np.clip(np.asarray(schedule(done * dt), dtype=float), 0.0, 1.0)
            done += sim.run(u, n_steps=1, out=None if out is None else out[done : done + 1])
            if sim.failure is not None or sim.at_apex() or (sim.on_ground and sim.collapsed()):
                break
    in_flight = not sim.on_ground and sim.failure is None
    apex = sim.height_function() if in_flight else -math.inf
    rec = out[:done] if out is not None else np.zeros((0, N_RECORD))
    bodies = rec[:, :24].reshape(-1, 4, 6)
    n = N_MUSCLES
    return Trajectory(
        time=(np.arange(1, len(rec) + 1) * dt), phi=bodies[:, :, 0], phi_dot=bodies[:, :, 5],
        com=rec[:, 24:26], com_velocity=rec[:, 26:28], grf=rec[:, 28:30],
        activation=rec[:, 30 : 30 + n], tendon_force=rec[:, 30 + n : 30 + 2 * n],
        excitation=rec[:, 30 + 2 * n : 30 + 3 * n],
        jump_height=apex - sim.standing_com_height, apex_height=apex,
        lift_off_time=sim.lift_off_time, heel_off_time=sim.heel_off_time,
        standing_com_height=sim.standing_com_height, failure=sim.failure,
        max_ground_height=sim.max_ground_height,
        in_flight=(np.zeros(len(rec), bool) if sim.lift_off_step_end is None
                   else np.arange(1, len(rec) + 1) * dt >= sim.lift_off_step_end - 0.5 * dt),
    )  # fmt: skip
