"""ZWL's three-phase jump as a feedback policy on the pymunk jumper (``envs.ankle``).

The policy reads the simulator's state (angles, rates, the torque model's state) and returns
the excitation: phase I relax (u = 0) for ``relax_s`` then brake (u = 1) until the torque
reaches T*; phase II the excitation that keeps the torque on T* (the centre of pressure at the
toes), tracking it with a first-order correction; phase III u = 1 once theta2 has fallen to
``switch_theta2``.  :func:`run_policy` runs it at every physics step (the optimum) or held over
control steps (what the env can do); the excitation it applied is returned per physics step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from envs.ankle.simulator import AnkleSimulator
from optimal.ankle_dynamics import Plant
from optimal.ankle_phases import boundary_excitation

TRACKING_S = 2e-3  # phase II pulls the torque back onto T* at least this slowly (s)


@dataclass
class ThreePhasePolicy:
    """ZWL's three phases as a feedback law.

    ``hold_s``: how long each excitation is held (the physics step, or the env's control
    step): phase II aims the torque at T* at the end of the hold, ``margin_Nm`` below it, and
    the phase-I brake hands over to phase II as soon as full excitation held that long would
    carry the torque past that target (a torque above T* lifts the heel).
    """

    plant: Plant
    relax_s: float
    switch_theta2: float  # rad
    hold_s: float = 5e-4
    margin_Nm: float = 0.0
    mode: int = 1  # the phase the policy is in
    switch_time: float | None = None  # when phase III began (s)

    def reset(self) -> None:
        self.mode, self.switch_time = 1, None

    def __call__(self, t: float, sim: AnkleSimulator) -> float:
        p = self.plant
        th2, (w1, w2) = sim.theta2, sim.omega
        if self.mode != 3 and ((self.mode == 2 and th2 <= self.switch_theta2) or not sim.on_ground):
            self.mode, self.switch_time = 3, t
        if self.mode == 3:
            return 1.0
        if self.mode == 1 and t < self.relax_s:
            return 0.0
        theta, omega, x = sim.theta1 + th2, w1 + w2, sim.actuator_state
        tau = max(TRACKING_S, self.hold_s)
        target = p.boundary_torque(th2, w2) - self.margin_Nm
        u_on = p.excitation_for_torque_rate(x, 0.0, theta, omega)  # holds the torque
        u_ff = boundary_excitation(p, th2, w2)  # keeps T on T* if it is on it
        u_fb = p.excitation_for_torque_rate(x, (target - sim.torque) / tau, theta, omega)
        u = float(np.clip(u_ff + u_fb - u_on, 0.0, 1.0))
        if self.mode == 1:
            full = sim.torque + self.hold_s * _torque_rate(p, x, 1.0, theta, omega)
            if full < target:
                return 1.0
            self.mode = 2
        return u


def _torque_rate(p: Plant, x: float, u: float, theta: float, omega: float) -> float:
    """dT/dt under excitation ``u`` (finite difference of the torque along the state rate)."""
    xdot = p.state_rate(x, u, theta, omega)
    h = 1e-7 * max(1.0, abs(x))
    return (p.torque(x + h * xdot, theta) - p.torque(x, theta)) / h


@dataclass
class PolicyRun:
    jump_height: float  # -inf without a flight apex
    lift_off_time: float | None
    heel_off_time: float | None
    end: str
    excitation: np.ndarray  # per physics step


def run_policy(sim: AnkleSimulator, policy, lean_deg: float, t_max: float = 2.0,
               hold_steps: int = 1) -> PolicyRun:  # fmt: skip
    """Run ``policy(t, sim) -> u`` from the lean at rest to the apex (or a fall, or t_max),
    re-evaluated every ``hold_steps`` physics steps and held in between."""
    sim.reset(lean_deg)
    if hasattr(policy, "reset"):
        policy.reset()
    dt, n_max = sim.physics_dt, round(t_max / sim.physics_dt)
    us, end = [], "time_limit"
    while len(us) < n_max:
        u = float(policy(len(us) * dt, sim))
        k = min(hold_steps, n_max - len(us))
        taken = sim.run(u, n_steps=k)
        us.extend([u] * taken)
        if sim.failure is not None:
            end = "failure"
            break
        if sim.at_apex():
            end = "apex"
            break
        if sim.fallen():
            end = "fall"
            break
    h = sim.height_function() - sim.standing_com_height if end == "apex" else -math.inf
    return PolicyRun(h, sim.lift_off_time, sim.heel_off_time, end, np.array(us))
