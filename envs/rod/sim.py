"""pymunk simulation of the torque-driven rod jump (no gymnasium here).

The rod's lower end is pinned to the ground by a :class:`pymunk.PivotJoint` with
``error_bias = 0`` while the vertical ground reaction is positive (a contact shape, with the
solver's slop and bias, pins it 1-3 % wrong: measured against the exact lift-off angle).
A :class:`pymunk.RotaryLimitJoint` keeps the rod between the horizontal (lying on the
ground) and the other horizontal.  The ground reaction is
taken from the rod's momentum change over each step, ``F = m dv/dt - m g``, because
``Constraint.impulse`` is an unsigned magnitude.  A step whose reaction comes out negative is
undone and taken again with the pin and the stop removed: the rod has left the ground (unless
it lies on its stop, flat on the ground, which it cannot leave).

In flight pymunk raises the centre of mass by ``g dt^2 / 2`` per step against the exact
ballistic motion (it moves the position with the start-of-step velocity before updating the
velocity); the flight positions are corrected by that amount so the flight, and H, are exact.

The step loop runs compiled (``envs.rod.kernel``, calling Chipmunk directly); lift-off, which
removes constraints, returns to Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from envs.constants import GRAVITY
from envs.ground import chipmunk
from envs.ground.batch import adopt
from envs.rod import kernel
from envs.rod.kernel import MODEL_DTYPE, STATE_DTYPE, Event
from envs.rod.params import RodParameters

# Solver settings in SI units (pymunk's defaults are for games measured in pixels).
SOLVER_ITERATIONS = 30  # exact for one body and two constraints; cheap
# pymunk corrects a fraction 1 - error_bias**dt of a joint's positional error per step through
# pseudo-velocities that add no energy; error_bias = 0 removes all of it at every step, so the
# pin does not drift (with max_bias = 0 the pinned end drifted ~3 mm per jump at dt = 1 ms).
PIN_ERROR_BIAS = 0.0
# The stop is unilateral and pymunk deactivates it when the angle is exactly at the limit, so a
# full correction (0) makes a resting rod chatter (fall one step, caught the next).  Keeping 0.18 %
# of the penetration after 1 s (pymunk's default rate) keeps it engaged while it rests.
STOP_ERROR_BIAS = 0.9**60


@dataclass
class RodState:
    """Kinematic state of the rod (angle from the horizontal, COM position and velocity)."""

    theta: float
    theta_dot: float
    x: float
    y: float
    vx: float
    vy: float


class RodSimulator:
    """The rod on the ground, then in flight, advanced in fixed physics steps.

    Args:
        params: rod parameters (``envs.rod.params.RodParameters``).
        physics_dt: physics step in s.
    """

    def __init__(self, params: RodParameters, physics_dt: float) -> None:
        if not (math.isfinite(physics_dt) and physics_dt > 0):
            raise ValueError(f"physics_dt must be positive, got {physics_dt!r}")
        chipmunk.bind()
        self.params = params
        self.physics_dt = float(physics_dt)
        self._model = np.zeros(1, dtype=MODEL_DTYPE)
        self._model["dt"], self._model["gravity"] = self.physics_dt, params.gravity
        self._model["mass"] = params.mass
        self._state = np.zeros(1, dtype=STATE_DTYPE)
        self.failure: str | None = None  # the env checks blow-ups (envs.rod.env)
        self.record_log = False  # the env pickles by replaying its torques
        self.reset(0.0, 0.0)

    def use_storage(self, state: np.ndarray) -> None:
        """Keep the state in the caller's (1,) ``STATE_DTYPE`` view from now on (its current
        values copied in): a row of ``envs.rod.batch``'s stacked states."""
        self._state = adopt(self._state, state)

    @property
    def time(self) -> float:
        """Simulated time (s) since reset."""
        return float(self._state["time"][0])

    @property
    def last_grf(self) -> tuple[float, float]:
        """The ground reaction (Fx, Fy) in N averaged over the last step (zero in flight)."""
        g = self._state["grf"][0]
        return float(g[0]), float(g[1])

    # ------------------------------------------------------------------ set-up
    def reset(self, theta: float, theta_dot: float) -> None:
        """Rebuild the space with the rod pinned at angle ``theta`` moving at ``theta_dot``."""
        p = self.params
        space = pymunk.Space()
        space.gravity = (0.0, -p.gravity)
        space.iterations = SOLVER_ITERATIONS
        space.damping = 1.0
        space.collision_slop = 0.0
        space.idle_speed_threshold = 0.0
        space.sleep_time_threshold = math.inf
        body = pymunk.Body(p.mass, p.mass * p.length**2 / 12.0)
        half = p.length / 2
        # Start on the integrator's steady state for a rod turning at theta_dot: Chipmunk folds
        # the pin's full position correction into the velocity, so in steady state the COM
        # velocity carries an inward term (1/2) theta_dot^2 (L/2) dt and the COM sits outward
        # of the circle by (1/2) theta_dot^2 (L/2) dt^2.  Starting exactly on the circle with
        # the tangential velocity instead makes the first step's reaction miss half the
        # centripetal term (-0.18 m g at 2.8 rad/s, enough to read as a lift-off).
        dt, c, s = self.physics_dt, math.cos(theta), math.sin(theta)
        inward_v = 0.5 * theta_dot**2 * half * dt
        outward_x = inward_v * dt
        body.angle = theta
        body.position = ((half + outward_x) * c, (half + outward_x) * s)
        body.angular_velocity = theta_dot
        body.velocity = (-half * s * theta_dot - inward_v * c, half * c * theta_dot - inward_v * s)
        pin = pymunk.PivotJoint(space.static_body, body, (0.0, 0.0), (-half, 0.0))
        pin.error_bias = PIN_ERROR_BIAS
        pin.max_bias = math.inf
        pin.collide_bodies = False
        stop = pymunk.RotaryLimitJoint(space.static_body, body, 0.0, math.pi)
        stop.error_bias = STOP_ERROR_BIAS
        stop.max_bias = math.inf
        space.add(body, pin, stop)
        self.space, self.body, self.pin, self.stop = space, body, pin, stop
        self._batch = chipmunk.BodyBatch(space, 1)
        self._chip = chipmunk.handles(space, [body], self._batch)
        self.on_ground = True
        self._state[0] = 0
        self.lift_off_time: float | None = None
        self.lift_off_angle: float | None = None
        self.flight_height: float | None = None  # H in flight (constant: the apex height)
        self.apex = False  # the last run ended at the apex
        self.grf_sum = np.zeros(2)  # the reactions summed over the steps of the last run (N)

    # ------------------------------------------------------------------ stepping
    def step(self, torque: float) -> tuple[float, float]:
        """Advance one physics step with the generator torque ``torque`` (N m) while pinned.

        Returns:
            The ground reaction (Fx, Fy) in N averaged over the step (zero in flight).
        """
        self.run(torque, 1)
        return self.last_grf

    def run(self, torque: float, n_steps: int) -> tuple[bool, float, float]:
        """Advance ``n_steps`` physics steps under ``torque`` (N m, while pinned), stopping
        after the step that reaches the flight apex: (apex reached, summed Fx, summed Fy)."""
        self.start_run()
        taken, event = kernel.run_kernel(
            n_steps, float(torque), self.on_ground, self._chip, self._batch.count,
            self._batch.values, self._model, self._state,
        )  # fmt: skip
        return self.finish_run(torque, n_steps, taken, event)

    def start_run(self) -> None:
        """Before a kernel call that starts a run (:meth:`run`, ``envs.rod.batch``)."""
        self.grf_sum[:] = 0.0
        self.apex = False

    def finish_run(self, torque: float, n_steps: int, taken: int, event: int):
        """After the kernel call of a run: a lift-off is handled and the rest of the steps
        taken in flight; returns what :meth:`run` returns."""
        self.grf_sum += self._state["grf_sum"][0]
        while event == Event.LIFT_OFF:
            self._lift_off()
            taken_now, event = kernel.run_kernel(
                n_steps - taken, float(torque), self.on_ground, self._chip, self._batch.count,
                self._batch.values, self._model, self._state,
            )  # fmt: skip
            taken += taken_now
            self.grf_sum += self._state["grf_sum"][0]
        self.apex = event == Event.APEX
        return self.apex, float(self.grf_sum[0]), float(self.grf_sum[1])

    def _lift_off(self) -> None:
        """The kernel undid the step whose reaction came out negative: the pin pulled the rod
        down, so it has left the ground; the step is taken again in flight by the kernel.
        (A rod lying on the ground cannot leave it: its weight rests along its length. Right
        after it lands, the solver's warm-start impulses from the impact make the pin's
        reaction read negative for a step; the kernel does not count that as a lift-off.)"""
        s, dt, body = self._state[0], self.physics_dt, self.body
        self.space.remove(self.pin, self.stop)
        self._batch.fill()  # the static body has left the iteration
        self.on_ground = False
        # N of a step belongs to its midpoint; N = 0 lies between the last two midpoints.
        last, fy = float(s["last_fy"]), float(s["fy_try"])
        frac = last / (last - fy) if last > 0.0 else 0.0
        self.lift_off_time = max(self.time - 0.5 * dt + frac * dt, 0.0)
        self.lift_off_angle = body.angle + body.angular_velocity * (frac - 0.5) * dt
        self.flight_height = self.height_function()
        s["last_fy"] = 0.0

    # ------------------------------------------------------------------ queries
    def state(self) -> RodState:
        b = self.body
        return RodState(
            b.angle, b.angular_velocity, b.position.x, b.position.y, b.velocity.x, b.velocity.y
        )

    def height_function(self) -> float:
        """H = y_com + max(v_y, 0)^2 / 2g in m: the apex the COM would reach in flight."""
        y, vy = self.body.position.y, self.body.velocity.y
        return y + max(vy, 0.0) ** 2 / (2 * self.params.gravity)


__all__ = ["GRAVITY", "RodSimulator", "RodState"]
