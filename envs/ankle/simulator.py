"""The ankle-only jumper of Zajac, Wicke & Levine (1984) in pymunk (no gymnasium here).

Two bodies: the foot (toe -> ankle) and the rest of the body, knees and hips locked, joined at
the ankle and driven by one lumped plantarflexor under torque model A, B or C
(``envs.ankle.actuator``).  The ground contact is the four-segment jumper's
(``envs.ground``): the toe pinned while the vertical reaction is positive, the heel a
unilateral stop at theta1 = 34.31 deg (a heel that lifts can come down again, stopped
inelastically), the reaction from the momentum change, and at lift-off the pin's pull after
the interpolated zero crossing given back in closed form.  The ankle has a range of motion
(a rotary stop, ``AnkleBody.ankle_range_rad``) that holds the light foot in flight.  The step
loop is compiled
(``envs.ankle.kernel``).

Angles: theta1 is the toe -> ankle line above the horizontal, theta2 the ankle -> body-COM
line (90 deg upright), the ankle angle theta = theta1 + theta2; pymunk's foot angle is
pi - theta1 and the body's theta2.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pymunk

from envs.ankle import kernel
from envs.ankle.actuator import actuator_record, static_state
from envs.ankle.kernel import MODEL_DTYPE, SAMPLE_DTYPE, STATE_DTYPE, Event
from envs.ankle.params import MODELS, ZWL_ACTUATOR, ZWL_BODY, AnkleActuator, AnkleBody
from envs.constants import GRAVITY
from envs.ground import chipmunk
from envs.ground.batch import adopt
from envs.ground.chipmunk import ANGLE, OMEGA
from envs.ground.contact import (
    HEEL_STOP_ERROR_BIAS,
    heel_stop,
    joint,
    new_space,
    read_momentum,
    toe_pin,
)
from envs.ground.lift_off import KernelEvents, give_back, pin_release
from envs.ground.views import FootedViews

# Chosen by the convergence study (scripts/ankle_convergence.py, docs/ankle-jump.md): at
# 0.25 ms the three-phase optimum's height is within 0.1 % of the reduced-coordinate ODE's
# (optimal.ankle_ode) for A, B and C and within 0.1 % of the 0.0625 ms height; at 0.5 ms
# model A's was 0.11 % off (pymunk's step is first order).
DEFAULT_PHYSICS_DT_S = 2.5e-4
# With the ground constraints solved first (reset); 60 changed the optimum's height by < 2e-7
# relative, 15 by 1.2e-4 (model A).
SOLVER_ITERATIONS = 30
PRIME_STEPS = 30  # undone solver steps at reset that converge the warm start
# rad/s: beyond it the simulation has failed.  Not 100 as for Jump-v0: in flight the full
# torque swings the foot (0.022 kg m^2 about the ankle) to its stop at up to 130 rad/s.
MAX_ANGULAR_VELOCITY = 300.0
MAX_JOINT_GAP_M = 5e-3
FALL_ANGLE_DEG = 45.0  # body segment this far from vertical on the ground: a fall
_FAILURES = {
    Event.NOT_FINITE: "state not finite",
    Event.SPIN: f"angular velocity above {MAX_ANGULAR_VELOCITY} rad/s",
    Event.GAP: f"joint gap above {MAX_JOINT_GAP_M * 1e3:.0f} mm",
}
_NO_SAMPLES = np.zeros(0, dtype=SAMPLE_DTYPE)


def body_poses(theta1: float, theta2: float, b: AnkleBody) -> np.ndarray:
    """(2, 3) rows (x, y, pymunk angle) of the foot and body COMs, toe at the origin."""
    e1 = np.array([-math.cos(theta1), math.sin(theta1)])  # toe -> ankle
    e2 = np.array([math.cos(theta2), math.sin(theta2)])  # ankle -> body COM
    foot = b.l1_m * e1
    body = b.foot_m * e1 + b.l3_m * e2
    return np.array([[*foot, math.pi - theta1], [*body, theta2]])


class AnkleSimulator(KernelEvents, FootedViews):
    """The two-segment jumper in pymunk, advanced in fixed physics steps.

    Args:
        model: torque model "A", "B" or "C".
        physics_dt: physics step in s.
        body: segment parameters.
        actuator: plantarflexor parameters (torque-angle curve, tau, b, k_s, k_T0).
        lean_deg: initial forward lean of the body from vertical (``reset`` changes it).
    """

    FAILURES = _FAILURES
    LIFT_OFF_EVENT = Event.LIFT_OFF

    def __init__(
        self,
        model: str = "C",
        physics_dt: float = DEFAULT_PHYSICS_DT_S,
        body: AnkleBody = ZWL_BODY,
        actuator: AnkleActuator = ZWL_ACTUATOR,
        lean_deg: float = 1.0,
    ) -> None:
        if model not in MODELS:
            raise ValueError(f"model must be one of {MODELS}, got {model!r}")
        if not (math.isfinite(physics_dt) and physics_dt > 0):
            raise ValueError(f"physics_dt must be positive, got {physics_dt!r}")
        chipmunk.bind()
        self.model, self.physics_dt = model, float(physics_dt)
        self.body_params, self.actuator = body, actuator
        self._act = actuator_record(model, actuator)
        self._model = self._model_record()
        self.total_mass = body.total_mass_kg
        self.standing_com_height = body.standing_com_height_m
        self._state = np.zeros(1, dtype=STATE_DTYPE)
        self._view_state()
        self.space = new_space(SOLVER_ITERATIONS)
        self.bodies = [
            pymunk.Body(body.m1_kg, body.i1_kgm2),
            pymunk.Body(body.m2_kg, body.i2_kgm2),
        ]
        self.space.add(*self.bodies)
        self._batch = chipmunk.BodyBatch(self.space, 2)
        self._chip = chipmunk.handles(self.space, self.bodies, self._batch)
        self._no_switch = np.full(1, self.physics_dt)
        self.record_log = True
        self.reset(lean_deg)

    def _view_state(self) -> None:
        s = self._state
        self.body_records = s["bodies"][0]  # per body: ANGLE, X, Y, VX, VY, OMEGA (views)
        self.com, self.com_velocity, self.grf = s["com"][0], s["com_velocity"][0], s["grf"][0]

    def use_storage(self, state: np.ndarray) -> None:
        """Keep the state in the caller's (1,) ``STATE_DTYPE`` view from now on (its current
        values copied in): a row of ``envs.ankle.batch``'s stacked states."""
        self._state = adopt(self._state, state)
        self._view_state()

    def _model_record(self) -> np.ndarray:
        b, m = self.body_params, np.zeros(1, dtype=MODEL_DTYPE)
        m["dt"], m["gravity"] = self.physics_dt, GRAVITY
        m["mass"] = (b.m1_kg, b.m2_kg)
        m["total_mass"] = b.total_mass_kg
        m["foot_ankle"], m["foot_toe"], m["body_ankle"] = b.l2_m, -b.l1_m, -b.l3_m
        m["flat_phi0"] = math.pi - math.radians(b.theta1_flat_deg) - 1e-4
        m["fall_theta2"] = math.radians(FALL_ANGLE_DEG)
        m["max_angular_velocity"], m["max_joint_gap"] = MAX_ANGULAR_VELOCITY, MAX_JOINT_GAP_M
        return m

    # ------------------------------------------------------------ set-up
    def reset(self, lean_deg: float = 1.0) -> float:
        """At rest, feet flat, the body leaning forward ``lean_deg`` from vertical, held
        there by the plantarflexor in isometric equilibrium; returns the constant excitation
        that holds it (``static_excitation``)."""
        b = self.body_params
        if not (math.isfinite(lean_deg) and 0.0 <= lean_deg < 90.0 - b.balance_theta2_deg):
            raise ValueError(
                f"lean_deg must be in [0, {90.0 - b.balance_theta2_deg:.2f}) deg (the COM "
                f"over the foot, behind the toes), got {lean_deg!r}"
            )
        theta1 = math.radians(b.theta1_flat_deg)
        theta2 = math.radians(b.theta2_upright_deg - lean_deg)
        holding = b.m2_kg * GRAVITY * b.l3_m * math.cos(theta2)  # body about the ankle
        state, u = static_state(self.model, self.actuator, theta1 + theta2, holding)
        for c in list(self.space.constraints):
            self.space.remove(c)
        for body, (x, y, angle) in zip(self.bodies, body_poses(theta1, theta2, b), strict=True):
            body.position, body.angle = (x, y), angle
            body.velocity, body.angular_velocity = (0.0, 0.0), 0.0
            body.force, body.torque = (0.0, 0.0), 0.0
        foot, rest = self.bodies
        self.ankle = joint(foot, rest, (b.l2_m, 0.0), (-b.l3_m, 0.0))
        self.toe_pin = toe_pin(self.space, foot, (-b.l1_m, 0.0))
        self.heel_stop = heel_stop(self.space, foot, math.pi - theta1)
        # Ground constraints first: with the ankle solved first, Chipmunk's iterations did not
        # converge on the light foot under the heavy body (a static hold oscillated and left
        # the ground within 0.1 s at 30 and 60 iterations; ground first: steady at 30).
        lo, hi = b.ankle_range_rad
        self.ankle_stop = pymunk.RotaryLimitJoint(foot, rest, lo - math.pi, hi - math.pi)
        self.ankle_stop.error_bias, self.ankle_stop.max_bias = HEEL_STOP_ERROR_BIAS, math.inf
        self.space.add(self.toe_pin, self.heel_stop, self.ankle, self.ankle_stop)
        saved = np.array(
            [(q.angle, *q.position, *q.velocity, q.angular_velocity) for q in self.bodies]
        )
        torques = np.array([-holding, holding])
        chipmunk.prime_solver(self._chip, saved, torques, self.physics_dt, PRIME_STEPS)
        s = self._state
        s["time"], s["heel_off_time"], s["grf_prev"] = 0.0, -1.0, 0.0
        s["actuator"], s["torque"], s["v_prev"], s["omega_prev"] = state, holding, 0.0, 0.0
        self.static_excitation = float(u)
        self.lean_deg = float(lean_deg)
        self.on_ground = True
        self.lift_off_time: float | None = None
        self.lift_off_step_end: float | None = None
        self.failure: str | None = None
        self.flight_height: float | None = None
        self._log: list = []
        self._read_state()
        self.grf[:] = (0.0, self.total_mass * GRAVITY)
        s["max_ground_height"] = self.height_function()
        return self.static_excitation

    def __getstate__(self) -> dict:
        # pymunk does not pickle its solver's warm-start impulses: pickle the recipe instead.
        if not self.record_log and self.time > 0.0:
            raise pickle.PicklingError(
                "this simulator keeps no step log (record_log is off), so it cannot be "
                "pickled after stepping; set record_log before stepping"
            )
        keys = ("model", "physics_dt", "body_params", "actuator", "lean_deg")
        return {**{k: getattr(self, k) for k in keys}, "log": list(self._log)}

    def __setstate__(self, state: dict) -> None:
        self.__init__(
            state["model"], state["physics_dt"], state["body_params"], state["actuator"],
            state["lean_deg"],
        )  # fmt: skip
        for args in state["log"]:
            self.run(*args)

    def _read_state(self) -> None:
        read_momentum(self._batch.fill(), self._state[0], self._model[0])

    # ------------------------------------------------------------ state
    @property
    def theta1(self) -> float:
        """Foot angle (rad): the toe -> ankle line above the horizontal."""
        return math.pi - float(self.body_records[0, ANGLE])

    @property
    def theta2(self) -> float:
        """Body angle (rad): the ankle -> body-COM line above the horizontal."""
        return float(self.body_records[1, ANGLE])

    @property
    def omega(self) -> tuple[float, float]:
        """(d theta1/dt, d theta2/dt) in rad/s."""
        return -float(self.body_records[0, OMEGA]), float(self.body_records[1, OMEGA])

    @property
    def torque(self) -> float:
        """Ankle torque of the last step (N m)."""
        return float(self._state["torque"][0])

    @property
    def actuator_state(self) -> float:
        """The torque model's state: activation (A), torque N m (B), tendon stretch m (C)."""
        return float(self._state["actuator"][0])

    def height_function(self) -> float:
        """H = y_com + max(v_y, 0)^2 / 2g (m): the apex the COM reaches if it flies now."""
        if self.flight_height is not None:
            return self.flight_height
        return float(self.com[1] + max(self.com_velocity[1], 0.0) ** 2 / (2 * GRAVITY))

    def at_apex(self) -> bool:
        return (not self.on_ground) and self.com_velocity[1] <= 0.0

    def fallen(self) -> bool:
        """On the ground with the body more than FALL_ANGLE_DEG from vertical."""
        return self.on_ground and abs(self.theta2 - 0.5 * math.pi) > math.radians(FALL_ANGLE_DEG)

    def max_joint_gap(self) -> float:
        return float(kernel._joint_gap(self._state[0]["bodies"], self._model[0], self.on_ground))

    # ------------------------------------------------------------ stepping
    def run(self, u_before, u_after=None, t_switch=None, n_steps: int = 1, out=None) -> int:
        """Advance up to ``n_steps`` physics steps; returns the steps taken.

        It stops early after the step that reaches the flight apex, a fall or a failure;
        lift-off is handled on the way.  ``u_before``/``u_after``/``t_switch``: the
        excitation before and after a switch at ``t_switch`` s into each step, scalars or
        (n_steps,) arrays; ``out``: optional ``SAMPLE_DTYPE`` array of n_steps rows.
        """
        if self.failure is not None:
            raise RuntimeError(f"the simulation has failed ({self.failure}); reset it")
        u0 = np.atleast_1d(np.asarray(u_before, dtype=float))
        u1 = u0 if u_after is None else np.atleast_1d(np.asarray(u_after, dtype=float))
        ts = self._no_switch if t_switch is None else np.atleast_1d(np.asarray(t_switch, float))
        shapes = {u0.shape, u1.shape, ts.shape}
        if shapes - {(1,), (n_steps,)}:
            raise ValueError(f"inputs must be scalars or ({n_steps},); got {sorted(shapes)}")
        if len(shapes) > 1:  # one row per step for all three
            u0, u1, ts = (np.broadcast_to(a, (n_steps,)).copy() for a in (u0, u1, ts))
        if self.record_log:
            self._log.append((u0.copy(), u1.copy(), ts.copy(), n_steps))
        per_step, done = u0.shape[0] > 1, 0
        while done < n_steps and self.failure is None:
            sl = slice(done, None) if per_step else slice(None)
            taken, event = kernel.run_kernel(
                n_steps - done, u0[sl], u1[sl], ts[sl], self.on_ground, self._chip,
                self._batch.count, self._batch.values, self._model, self._state, self._act,
                _NO_SAMPLES if out is None else out[done:],
            )  # fmt: skip
            done += taken
            go_on = self.after_kernel(event)
            if event == Event.LIFT_OFF and out is not None:
                kernel.record_sample(out, done - 1, self._state[0], u0[done - 1 if per_step else 0])
            if not go_on:
                break
        return done

    def _lift_off(self) -> None:
        """Leave the ground (``envs.ground.lift_off``): the pin's pull after the
        interpolated zero crossing of the reaction is given back."""
        t_end = self.time
        r = pin_release(self.grf, self._state["grf_prev"][0], self.physics_dt, self.total_mass)
        give_back(r, self.bodies, self._chip["bodies"][0])
        self.space.remove(self.toe_pin, self.heel_stop)
        self.on_ground = False
        self.lift_off_time = t_end - r.tau
        self.lift_off_step_end = t_end
        self._read_state()
        self.grf[:] = 0.0
        self.flight_height = None
        self.flight_height = self.height_function()
