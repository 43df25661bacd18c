"""The optimum of AnkleJump-v0 from its start: ZWL's three phases, tuned to the env's clock.

ZWL's answer (``optimal.ankle_phases.separatrix_optimum``) starts phase II at the balance
equilibrium at rest, which a fall from a lean reaches only in infinite time.  From the env's
start (at rest, leaning 1 deg, a 2 s time limit) the best three-phase jump relaxes for
``relax_s``, brakes onto T*, rides phase II and switches to u = 1 at ``switch_theta2``: these
three numbers and the policy's torque margin below T* are searched here (a scan of the
relaxation time, then Nelder-Mead), once with the policy acting every physics step (the
optimum) and once with it held over the env's control step (what the env can do).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from envs.ankle.params import ZWL_ACTUATOR, ZWL_BODY, AnkleActuator
from envs.ankle.simulator import AnkleSimulator
from optimal.ankle_dynamics import Plant
from optimal.ankle_phases import SeparatrixOptimum, separatrix_optimum
from optimal.ankle_policy import PolicyRun, ThreePhasePolicy, run_policy

RELAX_GRID_S = np.arange(0.50, 1.30, 0.01)  # phase I relaxation times scanned
MARGINS_NM = {1: 0.3, 20: 1.0}  # start values of the torque margin per hold (physics steps)


@dataclass
class EnvOptimum:
    relax_s: float
    switch_theta2_deg: float
    margin_Nm: float
    hold_steps: int
    run: PolicyRun
    evaluations: int


def plant_for(model: str, actuator: AnkleActuator = ZWL_ACTUATOR) -> Plant:
    return Plant(ZWL_BODY, actuator, model)


def env_optimum(sim: AnkleSimulator, plant: Plant, sep: SeparatrixOptimum, lean_deg: float,
                hold_steps: int, t_max: float) -> EnvOptimum:  # fmt: skip
    """The best three-phase policy run from the lean within ``t_max`` (apex reached)."""
    hold_s = hold_steps * sim.physics_dt
    count = [0]

    def run(relax, switch_deg, margin):
        count[0] += 1
        policy = ThreePhasePolicy(plant, relax, math.radians(switch_deg), hold_s, max(margin, 0.0))
        return run_policy(sim, policy, lean_deg, t_max, hold_steps)

    switch0 = math.degrees(sep.switch_state[0])
    margin0 = MARGINS_NM.get(hold_steps, 1.0)
    scan = [(run(r, switch0, margin0).jump_height, r) for r in RELAX_GRID_S]
    best_h, relax0 = max(scan)
    if not math.isfinite(best_h):
        raise RuntimeError(f"no relaxation time in {RELAX_GRID_S[[0, -1]]} s gives a jump")

    def loss(x):
        h = run(*x).jump_height
        return -h if math.isfinite(h) else 1.0

    res = minimize(loss, [relax0, switch0, margin0], method="Nelder-Mead",
                   options={"initial_simplex": _simplex(relax0, switch0, margin0),
                            "xatol": 1e-5, "fatol": 1e-9, "maxfev": 300})  # fmt: skip
    x = res.x if -res.fun > best_h else np.array([relax0, switch0, margin0])
    final = run(*x)
    return EnvOptimum(float(x[0]), float(x[1]), float(max(x[2], 0.0)), hold_steps, final,
                      count[0])  # fmt: skip


def _simplex(relax, switch, margin):
    base = np.array([relax, switch, margin])
    steps = np.diag([0.01, 0.3, 0.3])
    return np.vstack([base, base + steps])


def three_phase_answers(model: str, actuator: AnkleActuator = ZWL_ACTUATOR) -> SeparatrixOptimum:
    """ZWL's three-phase optimum for a model (the paper's P')."""
    return separatrix_optimum(plant_for(model, actuator))
