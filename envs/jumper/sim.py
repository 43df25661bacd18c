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

In flight pymunk raises every body by ``g dt^2 / 2`` per step relative to the exact ballistic
motion (it moves the positions with the start-of-step velocity, then updates the velocities);
the flight positions are corrected by that uniform shift, which no joint notices, so the COM
flight and the apex are exact (tests/test_jumper.py checks H is constant in flight).

The simulation core, :func:`simulate`, takes an excitation schedule (switch times, exact inside
physics steps, or a callable of time) and returns the trajectory and jump height.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pymunk
import pymunk.batch
from numba import njit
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
# Two numba calls per physics step replace ~40 small numpy operations: the glue, not the
# physics, dominated the step (profiled with pyinstrument; scripts/bench_jump.py).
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
        self._no_switch = np.full(N_MUSCLES, self.physics_dt)
        self._static_cache: dict[bytes, object] = {}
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
        self._build_space(phi)
        self._prime_solver()
        self.time = 0.0
        self.on_ground = True
        self.lift_off_time: float | None = None
        self.heel_off_time: float | None = None
        self.failure: str | None = None
        self.flight_height: float | None = None
        self.initial_joint_angles = q.copy()
        self._log: list = []  # every step's excitation input, for pickling by replay
        self._read_state()
        self.grf[:] = (0.0, self.total_mass * GRAVITY)
        self.initial_com = self.com.copy()
        return self.static_excitation.copy()

    def _build_space(self, phi: np.ndarray) -> None:
        bp = self.body_params
        space = pymunk.Space()
        space.gravity = (0.0, -GRAVITY)
        space.iterations = SOLVER_ITERATIONS
        space.damping = 1.0
        space.collision_slop = 0.0
        space.idle_speed_threshold = 0.0
        space.sleep_time_threshold = math.inf
        pts = chain_points(phi, bp)
        bodies = []
        for i in range(4):
            b = pymunk.Body(bp.mass_kg[i], bp.inertia_kgm2[i])
            e = np.array([math.cos(phi[i]), math.sin(phi[i])])
            b.position = tuple(pts[i] + bp.com_from_distal_m[i] * e)
            b.angle = float(phi[i])
            bodies.append(b)
        space.add(*bodies)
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
        self.space, self.bodies, self.joints = space, bodies, joints
        self._cspace = space._space
        self._make_batch_reader()
        self._flat_phi0 = bp.foot_flat_phi0_rad - 1e-4
        self.toe_pin, self.heel_stop = toe, heel
        self._cbodies = [b._body for b in bodies]  # cffi handles: cheap torque/position sets
        self._rec = np.zeros((4, 6))  # per body: angle, x, y, vx, vy, angular velocity
        self._v_prev = np.zeros((4, 2))
        self.com = np.zeros(2)
        self.com_velocity = np.zeros(2)
        self.grf = np.zeros(2)
        self._q = np.zeros(3)
        self._qd = np.zeros(3)

    def _prime_solver(self) -> None:
        """Converge the joint solver's warm-start impulses on the static squat.

        pymunk warm-starts each step from the previous step's impulses; a fresh Space starts
        from zero, and its first steps under-load the joints (the vertical ground reaction
        swung between 0.91 and 1.12 body weights over the first steps of a static hold).
        PRIME_STEPS steps under the static muscle moments, each undone afterwards, leave the
        impulses at their equilibrium values and the bodies where they were: the first step
        of a hold then reads 1.000 body weights.
        """
        torques = moments_to_segment_torques(self.muscles.moments * N_LEGS, np.zeros(4))
        saved = [(b.position, b.velocity, b.angle, b.angular_velocity) for b in self.bodies]
        for _ in range(PRIME_STEPS):
            for b, tq in zip(self.bodies, torques, strict=True):
                b.torque = float(tq)
            self.space.step(self.physics_dt)
            for b, (p, v, a, w) in zip(self.bodies, saved, strict=True):
                b.position, b.velocity, b.angle, b.angular_velocity = p, v, a, w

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
        for entry in state["log"]:
            if isinstance(entry, tuple):
                self.step(*entry)
            else:
                self.step(entry)

    # ------------------------------------------------------------ state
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
        self._make_batch_view()

    def _make_batch_view(self) -> None:
        arr = self._batch_arr
        n = int(arr.num)
        self._batch_ptr = arr.arr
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
        if self.failure is not None:
            raise RuntimeError(f"the simulation has failed ({self.failure}); reset it")
        dt = self.physics_dt
        if not self.record_log:
            pass
        elif u_after is None and t_switch is None:
            self._log.append(np.array(u_before, dtype=float))
        else:
            self._log.append((np.array(u_before, dtype=float), np.array(u_after, dtype=float),
                              np.array(t_switch, dtype=float)))  # fmt: skip
        if u_after is None:
            u_after = u_before
        if t_switch is None:
            t_switch = self._no_switch
        ms = self.muscles
        flag = _muscle_torques_kernel(
            self._rec, ms.state, u_before, u_after, t_switch, dt, ms._ptab, ms._sc, ms._out,
            ms._work, self._q, self._qd, self._torques, float(N_LEGS),
        )  # fmt: skip
        if flag:
            self.failure = "muscle state not finite"
            return
        tq = self._torques
        set_torque = lib.cpBodySetTorque
        for i, cb in enumerate(self._cbodies):
            set_torque(cb, tq[i])
        lib.cpSpaceStep(self._cspace, dt)
        if not self.on_ground:
            self._shift_for_flight(dt)
        self.time += dt
        self._read_state()
        grf = self.grf
        if self.on_ground:
            if grf[1] < 0.0:
                # The pin pulled the body down over this step: it has left the ground.  The
                # error is one step of a reaction that is crossing zero (O(dt^2) in H).
                self.space.remove(self.toe_pin, self.heel_stop)
                self.on_ground = False
                self.lift_off_time = self.time
                self.flight_height = None
                self.flight_height = self.height_function()
                grf[:] = 0.0
            elif self.heel_off_time is None and self._rec[0, 0] < self._flat_phi0:
                self.heel_off_time = self.time
        else:
            grf[:] = 0.0
        if not math.isfinite(grf[1]):
            self.failure = "state not finite"

    def _shift_for_flight(self, dt: float) -> None:
        shift = -0.5 * GRAVITY * dt * dt  # exact ballistic flight (module docstring)
        for cb in self._cbodies:
            p = lib.cpBodyGetPosition(cb)
            lib.cpBodySetPosition(cb, ffi.new("cpVect *", (p.x, p.y + shift))[0])

    def check_failure(self) -> str | None:
        """Set and return ``failure`` if the state has blown up (NaN, joint gap, spin).

        Called once per control step by the env (the joint-gap test costs ~10 us).
        """
        if self.failure is None:
            self._check_failure()
        return self.failure

    def _check_failure(self) -> None:
        if not (np.all(np.isfinite(self.pos)) and np.all(np.isfinite(self.vel))
                and np.all(np.isfinite(self.phi_dot))):  # fmt: skip
            self.failure = "state not finite"
        elif np.max(np.abs(self.phi_dot)) > MAX_ANGULAR_VELOCITY:
            self.failure = f"angular velocity above {MAX_ANGULAR_VELOCITY} rad/s"
        elif np.max(self.joint_gaps()) > MAX_JOINT_GAP_M:
            self.failure = f"joint gap above {MAX_JOINT_GAP_M * 1e3:.0f} mm"

    def collapsed(self) -> bool:
        """The hip has sunk below COLLAPSE_HIP_HEIGHT_M or the trunk tipped past horizontal."""
        hip_y = self.pos[3, 1] - self.body_params.com_from_distal_m[3] * math.sin(self.phi[3])
        return bool(hip_y < COLLAPSE_HIP_HEIGHT_M or not (0.0 < self.phi[3] < math.pi))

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
    if isinstance(schedule, SwitchSchedule):
        inputs = step_inputs(schedule, dt, n_max)
    else:
        inputs = None
    rows: dict[str, list] = {k: [] for k in ("t", "phi", "w", "c", "cv", "g", "a", "f", "u")}
    h_max = sim.height_function()
    for k in range(n_max):
        t0 = k * dt
        if inputs is not None:
            u0 = inputs[0][k]
            sim.step(u0, inputs[1][k], inputs[2][k])
        else:
            u0 = np.clip(np.asarray(schedule(t0), dtype=float), 0.0, 1.0)
            sim.step(u0)
        if record:
            for key, val in (("t", sim.time), ("phi", sim.phi), ("w", sim.phi_dot),
                             ("c", sim.com), ("cv", sim.com_velocity), ("g", sim.grf),
                             ("a", sim.muscles.state[0]), ("f", sim.muscles.tendon_force),
                             ("u", u0)):  # fmt: skip
                rows[key].append(np.array(val, dtype=float, copy=True))
        if k % 20 == 19:
            sim.check_failure()
        if sim.failure is not None or sim.at_apex() or (sim.on_ground and sim.collapsed()):
            break
        if sim.on_ground:
            h_max = max(h_max, sim.height_function())
    sim.check_failure()
    in_flight = not sim.on_ground and sim.failure is None
    apex = sim.height_function() if in_flight else -math.inf
    arr = {k: np.array(v) for k, v in rows.items()}
    return Trajectory(
        time=arr["t"], phi=arr["phi"], phi_dot=arr["w"], com=arr["c"], com_velocity=arr["cv"],
        grf=arr["g"], activation=arr["a"], tendon_force=arr["f"], excitation=arr["u"],
        jump_height=apex - sim.standing_com_height, apex_height=apex,
        lift_off_time=sim.lift_off_time, heel_off_time=sim.heel_off_time,
        standing_com_height=sim.standing_com_height, failure=sim.failure,
        max_ground_height=h_max,
    )  # fmt: skip
