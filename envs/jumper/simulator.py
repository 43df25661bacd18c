"""The Pandy et al. (1990) jumper in pymunk, advanced in fixed physics steps (no gymnasium).

The eight muscles of ``envs.jumper.muscles`` apply equal and opposite joint moments (moment
arm x tendon force) to adjacent segments at every physics step; the Space is built by
``envs.jumper.space``; the step loop runs compiled (``envs.jumper.kernel``), and pymunk's
Python objects build the Space and handle the rare events (reset, lift-off).

* The ground reaction is the bodies' momentum change, ``F = sum m_i dv_i / dt + M g``.
* Lift-off is found at the end of the physics step whose mean vertical reaction comes out
  negative; the pin's pull after the interpolated zero crossing is then given back in closed
  form (``envs.ground.lift_off``), so the jump height is continuous in the switch times.
* In flight the kernel removes pymunk's g dt^2 / 2 per-step rise above the exact ballistic
  motion, so the COM flight and the apex are exact (tests/test_jumper.py: H is constant).
"""

from __future__ import annotations

import math
import pickle
from collections.abc import Sequence

import numpy as np

from envs.constants import GRAVITY
from envs.ground import chipmunk
from envs.ground.batch import adopt
from envs.ground.lift_off import KernelEvents, give_back, pin_release
from envs.jumper import kernel
from envs.jumper.body import (
    PANDY_BODY,
    BodyParameters,
    segment_directions,
)
from envs.jumper.joint_passive import (
    ANDERSON_1999,
    JointPassiveParameters,
    joint_passive_moments,
)
from envs.jumper.landing import (
    heel_anchor,
    heel_down,
    lift_into_flight,
    toe_anchor,
    toe_down,
    touch_down,
)
from envs.jumper.layout import (
    BODY_STATE_DTYPE,
    MODEL_DTYPE,
    SAMPLE_DTYPE,
    Event,
    failure_reasons,
)
from envs.jumper.muscle_params import N_LEGS, N_MUSCLES, PANDY_MUSCLES, MuscleParameters
from envs.jumper.muscles import MuscleSet
from envs.jumper.posture import (
    com_position,
    posture_angles,
    standing_com_height,
    static_joint_moments,
)
from envs.jumper.sim_views import StateViews
from envs.jumper.space import build_space, pose
from envs.jumper.static import static_optimization

# Chosen by the convergence study (scripts/jumper_convergence.py, tests/test_jumper.py,
# docs/speed.md): at 1 ms the jump height is within 0.5 % of the height at 0.125 ms (the squat
# optimum -0.04 %, a fixed extensor push -0.23 %); it halves the cost of 0.5 ms.
DEFAULT_PHYSICS_DT_S = 1e-3
PRIME_STEPS = 30  # undone solver steps at reset that converge the warm start (_prime_solver)
# Failure thresholds: a blow-up ends the simulation with a reason (JumperSimulator.failure).
MAX_JOINT_GAP_M = 5e-3
MAX_ANGULAR_VELOCITY = 100.0  # rad/s
# Collapse: the hip sinks below this height (m) or the trunk tips past horizontal.
COLLAPSE_HIP_HEIGHT_M = 0.30
_FAILURES = failure_reasons(MAX_ANGULAR_VELOCITY, MAX_JOINT_GAP_M)
_NO_SAMPLES = np.zeros(0, dtype=SAMPLE_DTYPE)
_STATIC_CACHE_SIZE = 64  # postures whose static optimization is kept
# the landing's events and what lands the foot (envs.jumper.landing)
_LANDING_EVENTS = {
    Event.TOUCH_DOWN: touch_down,
    Event.TOE_DOWN: toe_down,
    Event.HEEL_DOWN: heel_down,
}


def model_record(body: BodyParameters, physics_dt: float, landing: bool = False) -> np.ndarray:
    """The kernel's constants (``MODEL_DTYPE``, one record) for a body and a physics step;
    ``landing``: fly on past the apex to touch-down (``envs.jumper.landing``)."""
    model = np.zeros(1, dtype=MODEL_DTYPE)
    c, ln = np.asarray(body.com_from_distal_m), np.asarray(body.length_m)
    mass = np.asarray(body.mass_kg, dtype=float)
    model["dt"] = physics_dt
    model["gravity"] = GRAVITY
    model["mass"] = mass
    model["total_mass"] = float(mass.sum())
    model["n_legs"] = float(N_LEGS)
    model["anchors"] = np.concatenate([ln[:3] - c[:3], -c])
    model["flat_phi0"] = body.foot_flat_phi0_rad - 1e-4
    model["hip_to_hat_com"] = float(body.com_from_distal_m[3])
    model["collapse_hip_height"] = COLLAPSE_HIP_HEIGHT_M
    model["max_angular_velocity"] = MAX_ANGULAR_VELOCITY
    model["max_joint_gap"] = MAX_JOINT_GAP_M
    model["landing"] = 1.0 if landing else 0.0
    model["heel_anchor"] = heel_anchor(body)
    return model


class JumperSimulator(KernelEvents, StateViews):
    """The jumper in pymunk, advanced in fixed physics steps.

    Args:
        physics_dt: physics step in s.
        body: segment parameters.
        muscle_params: musculotendon parameters.
        initial_posture: the posture the simulator starts in (``reset`` changes it).
        landing: fly on past the apex and land (``envs.jumper.landing``); off, a run stops
            at the apex (Jump-v0).
    """

    FAILURES = _FAILURES
    LIFT_OFF_EVENT = Event.LIFT_OFF

    def __init__(
        self,
        physics_dt: float = DEFAULT_PHYSICS_DT_S,
        body: BodyParameters = PANDY_BODY,
        muscle_params: MuscleParameters = PANDY_MUSCLES,
        initial_posture: str | Sequence[float] = "squat",
        joint_passive: JointPassiveParameters = ANDERSON_1999,
        landing: bool = False,
    ) -> None:
        if not (math.isfinite(physics_dt) and physics_dt > 0):
            raise ValueError(f"physics_dt must be positive, got {physics_dt!r}")
        chipmunk.bind()
        self.physics_dt = float(physics_dt)
        self.body_params = body
        self.muscles = MuscleSet(muscle_params)
        self.joint_passive = joint_passive
        self._passive = joint_passive.record()
        self.landing = bool(landing)
        self._model = model_record(body, self.physics_dt, self.landing)
        self.mass = self._model["mass"][0]
        self.total_mass = float(self._model["total_mass"][0])
        self.standing_com_height = standing_com_height(body)
        self._state = np.zeros(1, dtype=BODY_STATE_DTYPE)
        self._view_state()
        self._no_switch = np.full((1, N_MUSCLES), self.physics_dt)  # t_switch: no switch
        self._static_cache: dict[bytes, object] = {}
        self.space, self.bodies = build_space(body)
        self._batch = chipmunk.BodyBatch(self.space, len(self.bodies))
        self._chip = chipmunk.handles(self.space, self.bodies, self._batch)
        self.record_log = True  # keep step inputs so that pickling can replay them
        self.reset(posture_angles(initial_posture))

    def _view_state(self) -> None:
        s = self._state
        self.body_records = s["bodies"][0]  # per segment: ANGLE, X, Y, VX, VY, OMEGA
        self.com = s["com"][0]
        self.com_velocity = s["com_velocity"][0]
        self.grf = s["grf"][0]

    def use_storage(
        self, state: np.ndarray, muscle_state: np.ndarray, muscle_outputs: np.ndarray
    ) -> None:
        """Keep the body state (a (1,) ``BODY_STATE_DTYPE`` view) and the muscles' state and
        outputs (``MuscleSet.use_storage``) in the caller's arrays from now on, their current
        values copied in: the rows of ``envs.jumper.batch``'s stacked arrays."""
        self._state = adopt(self._state, state)
        self._view_state()
        self.muscles.use_storage(muscle_state, muscle_outputs)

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
        return self._start(q, phi, self._static_optimization(q, phi), prime=True)

    def _start(self, q: np.ndarray, phi: np.ndarray, so, prime: bool) -> np.ndarray:
        """Pose the chain at rest at ``q`` with its muscles holding the forces of ``so``."""
        bp = self.body_params
        self.muscles.init_isometric(q, so.activations)
        self.static = so
        self.static_excitation = np.asarray(so.excitations, dtype=float).copy()
        self.joints, toe, heel = pose(self.space, self.bodies, phi, bp)
        self.ground_constraints = [toe, heel]  # the toe pin and heel stop (landing's too)
        if prime:
            self._prime_solver(q)
        s = self._state[0]
        s["pin_point"] = (0.0, 0.0)
        s["pin_anchor"] = toe_anchor(bp)
        s["heel_pinned"] = 0.0
        s["landed"] = s["landing_grf_peak"] = s["heel_up"] = 0.0
        self.touch_down_time: float | None = None  # the first landing's (end of its step)
        self.impacts: list[dict] = []  # every landing impact (envs.jumper.landing)
        self.drop_height: float | None = None  # set by reset_drop
        self.flights: list[tuple[float, float]] = []  # (lift-off time, apex) of each flight
        s["time"] = 0.0
        s["heel_off_time"] = -1.0
        s["grf_prev"] = 0.0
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
        s["max_ground_height"] = self.height_function()
        return self.static_excitation.copy()

    def _static_optimization(self, q: np.ndarray, phi: np.ndarray):
        """The static optimization that holds ``q`` (cached per posture)."""
        key = q.tobytes()
        so = self._static_cache.get(key)
        if so is None:
            moments = static_joint_moments(phi, self.body_params) / N_LEGS
            moments = moments - joint_passive_moments(q, None, self.joint_passive)
            so = static_optimization(q, moments, self.muscles.params)
            if len(self._static_cache) < _STATIC_CACHE_SIZE:
                self._static_cache[key] = so
        return so

    def _prime_solver(self, q: np.ndarray) -> None:
        """Converge the joint solver's warm-start impulses on the static squat.

        pymunk warm-starts each step from the previous step's impulses; new joints start
        from zero, and the first steps under-load them (the vertical ground reaction swung
        between 0.91 and 1.12 body weights over the first steps of a static hold).
        PRIME_STEPS steps under the static muscle moments, each undone afterwards, leave the
        impulses at their equilibrium values and the bodies where they were: the first step
        of a hold then reads 1.000 body weights.
        """
        m = (self.muscles.moments + joint_passive_moments(q, None, self.joint_passive)) * N_LEGS
        torques = np.zeros(4)
        kernel.segment_torques(m[0], m[1], m[2], torques)
        saved = np.array(
            [(b.angle, *b.position, *b.velocity, b.angular_velocity) for b in self.bodies]
        )
        chipmunk.prime_solver(self._chip, saved, torques, self.physics_dt, PRIME_STEPS)

    def __getstate__(self) -> dict:
        # pymunk does not pickle its solver's warm-start impulses, so a pickled Space continues
        # slightly differently.  Pickle the recipe instead: rebuild, then replay every step.
        if not self.record_log and self.time > 0.0:
            raise pickle.PicklingError(
                "this simulator keeps no step log (record_log is off), so it cannot be "
                "pickled after stepping; set record_log before stepping"
            )
        return {
            "physics_dt": self.physics_dt,
            "body_params": self.body_params,
            "muscle_params": self.muscles.params,
            "joint_passive": self.joint_passive,
            "initial_joint_angles": self.initial_joint_angles,
            "landing": self.landing,
            "drop_height": self.drop_height,
            "log": list(self._log),
        }

    def __setstate__(self, state: dict) -> None:
        self.__init__(
            state["physics_dt"],
            state["body_params"],
            state["muscle_params"],
            joint_passive=state["joint_passive"],
            landing=state.get("landing", False),
        )
        if state.get("drop_height") is None:
            self.reset(state["initial_joint_angles"])
        else:
            self.reset_drop(state["initial_joint_angles"], state["drop_height"])
        for u0, u1, ts, n_steps in state["log"]:
            self.run(u0, u1, ts, n_steps)

    def reset_drop(self, joint_angles_rad: np.ndarray, height_m: float) -> np.ndarray:
        """Start at rest in the air at ``joint_angles_rad``, the foot flat and ``height_m``
        above the ground, its muscles at the excitations that hold the posture in the air
        (no net joint moment: a static optimization against the passive moments alone, so
        the chain falls rigidly until touch-down).  Needs ``landing``; returns them."""
        if not self.landing:
            raise ValueError("a drop start needs a landing simulator (landing=True)")
        q = posture_angles(np.degrees(joint_angles_rad))  # checks the angles
        phi = segment_directions(q[0], q[1], q[2], self.body_params.foot_flat_phi0_rad)
        held = -joint_passive_moments(q, None, self.joint_passive)
        try:
            so = static_optimization(q, held, self.muscles.params)
        except ValueError as exc:
            raise ValueError(
                f"the drop posture {np.degrees(q).round(1).tolist()} cannot be held in the air "
                f"(the muscles cannot cancel its passive joint moments): {exc}"
            ) from None
        self._start(q, phi, so, prime=False)
        lift_into_flight(self, height_m)
        self.drop_height = float(height_m)
        return self.static_excitation.copy()

    def after_kernel(self, event: int) -> bool:
        """As ``KernelEvents.after_kernel``, and the landing's events land the foot."""
        land = _LANDING_EVENTS.get(event)
        if land is None:
            return super().after_kernel(event)
        land(self)
        return True

    # ------------------------------------------------------------ state
    def _read_state(self) -> None:
        """Read all bodies (one Chipmunk call), then COM, COM velocity and the ground
        reaction over the last step from the momentum change (one numba call)."""
        # The static body (anchor of the toe pin) comes last in the batch; the kernel reads
        # the first four rows.
        kernel.read_momentum(self._batch.fill(), self._state, self._model)

    # ------------------------------------------------------------ stepping
    def step(
        self,
        u_before: np.ndarray,
        u_after: np.ndarray | None = None,
        t_switch: np.ndarray | None = None,
    ) -> None:
        """Advance one physics step.

        Args:
            u_before: excitations (8,) in [0, 1] from the start of the step.
            u_after: excitations (8,) after ``t_switch`` (default: ``u_before``).
            t_switch: per-muscle switch times within the step, in [0, dt] s (default dt).
        """
        self.run(u_before, u_after, t_switch, n_steps=1)

    def run(
        self,
        u_before: np.ndarray,
        u_after: np.ndarray | None = None,
        t_switch: np.ndarray | None = None,
        n_steps: int = 1,
        out: np.ndarray | None = None,
    ) -> int:
        """Advance up to ``n_steps`` physics steps in one compiled loop; returns steps taken.

        It stops early after the step that reaches the flight apex, a collapse (the hip below
        COLLAPSE_HIP_HEIGHT_M or the trunk past horizontal) or a failure.  Lift-off is handled
        on the way (:meth:`_lift_off`).

        Args:
            u_before, u_after, t_switch: as in :meth:`step`, either (8,) for every step or
                (n_steps, 8) with one row per step.
            n_steps: number of physics steps.
            out: optional ``SAMPLE_DTYPE`` array of n_steps rows that receives each step's
                sample (``envs.jumper.layout``).
        """
        if self.failure is not None:
            raise RuntimeError(f"the simulation has failed ({self.failure}); reset it")
        u0, u1, ts = self._inputs(u_before, u_after, t_switch, n_steps)
        if self.record_log:
            self._log.append((u0.copy(), u1.copy(), ts.copy(), n_steps))
        ms = self.muscles
        per_step = u0.shape[0] > 1
        done = 0
        while done < n_steps and self.failure is None:
            sl = slice(done, None) if per_step else slice(None)
            taken, event = kernel.run_kernel(
                n_steps - done,
                u0[sl],
                u1[sl],
                ts[sl],
                self.on_ground,
                self._chip,
                self._batch.count,
                self._batch.values,
                self._model,
                self._state,
                ms.state,
                ms.table,
                ms.scalars,
                ms.geometry,
                ms.outputs,
                self._passive,
                _NO_SAMPLES if out is None else out[done:],
            )
            done += taken
            go_on = self.after_kernel(event)
            if event == Event.LIFT_OFF and out is not None:  # the step's sample as corrected
                row = done - 1 if per_step else 0
                kernel.record_sample(out, done - 1, self._state, ms.state, ms.outputs, u0[row])
            if not go_on:
                break
        return done

    def _inputs(self, u_before, u_after, t_switch, n_steps):
        """The excitation inputs as float arrays of (1, 8) or (n_steps, 8); checked."""
        u0 = np.atleast_2d(np.asarray(u_before, dtype=float))
        u1 = u0 if u_after is None else np.atleast_2d(np.asarray(u_after, dtype=float))
        ts = (
            self._no_switch
            if t_switch is None
            else np.atleast_2d(np.asarray(t_switch, dtype=float))
        )
        rows = {u0.shape[0], u1.shape[0], ts.shape[0]}
        if any(a.shape[1:] != (N_MUSCLES,) for a in (u0, u1, ts)) or (
            len(rows) > 1 or (rows.pop() not in (1, n_steps))
        ):
            raise ValueError(
                f"inputs must be ({N_MUSCLES},) or ({n_steps}, {N_MUSCLES}); got "
                f"{u0.shape}, {u1.shape}, {ts.shape}"
            )
        return u0, u1, ts

    def _lift_off(self) -> None:
        """Leave the ground after the step whose mean vertical reaction came out negative,
        undoing the toe pin's pull after the interpolated zero crossing
        (``envs.ground.lift_off``)."""
        t_end = self.time
        r = pin_release(self.grf, self._state["grf_prev"][0], self.physics_dt, self.total_mass)
        give_back(r, self.bodies, self._chip["bodies"][0])
        self.space.remove(*self.ground_constraints)
        self.ground_constraints = []
        self._state["heel_pinned"] = 0.0
        self.on_ground = False
        if self.lift_off_time is None:  # the jump's; a landing's bounces come after
            self.lift_off_time = t_end - r.tau
            self.lift_off_step_end = t_end
        self._read_state()
        self.grf[:] = 0.0
        self.flight_height = None
        self.flight_height = self.height_function()
        self.flights.append((t_end - r.tau, self.flight_height))
