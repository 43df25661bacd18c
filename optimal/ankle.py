"""The optimum of AnkleJump-v0 and the reproduction of Zajac, Wicke & Levine (1984).

    python -m optimal.ankle --calibrate     # T0's two constants from A's and B's nominal P'
    python -m optimal.ankle --solve         # the shipped optima (optimal/reference/AnkleJump-v0-*)
    python -m optimal.ankle --table         # ZWL's results table beside ours
    python -m optimal.ankle --figures       # ZWL-like figures under runs/reports/

``--solve`` reads the direct search's records (``python -m optimal.ankle_search``) when they
exist and ships the best jump known.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from envs.ankle.params import MODELS, ZWL_ACTUATOR, AnkleActuator
from envs.ankle.simulator import AnkleSimulator
from optimal.ankle_ode import replay as ode_replay
from optimal.ankle_optimum import env_optimum, plant_for, three_phase_answers
from optimal.ankle_reference import ENV_ID, ENV_VERSION, AnkleReference, write_reference
from optimal.ankle_search import OUT_DIR as SEARCH_DIR

LEAN_DEG = 1.0  # the env's default start (envs.ankle.env)
CONTROL_DT_S = 0.01
T_MAX_S = 2.0
CALIBRATION_TARGETS = {"A": 0.0762, "B": 0.134}  # ZWL Fig. 5 (L526) and Fig. 6 (L582)


def calibrate(start=(228.0, 3.5)) -> dict:
    """T0's (T_ref, decay) that give ZWL's nominal three-phase P' of models A and B."""
    from scipy.optimize import least_squares

    def heights(x):
        act = dataclasses.replace(ZWL_ACTUATOR, t0_ref_Nm=x[0], t0_decay_per_rad=x[1])
        return {m: three_phase_answers(m, act).jump_height for m in CALIBRATION_TARGETS}

    def residual(x):
        h = heights(x)
        return [h[m] / target - 1.0 for m, target in CALIBRATION_TARGETS.items()]

    fit = least_squares(residual, start, diff_step=1e-4, xtol=1e-10, ftol=1e-12)
    return {"t0_ref_Nm": float(fit.x[0]), "t0_decay_per_rad": float(fit.x[1]),
            "relative_residuals": [float(r) for r in fit.fun], "evaluations": int(fit.nfev),
            "jacobian": fit.jac.tolist()}  # fmt: skip


def search_records(model: str) -> list[dict]:
    """The direct search's records for ``model`` (``optimal.ankle_search``), if any."""
    return [json.loads(p.read_text()) for p in sorted(SEARCH_DIR.glob(f"{model}-*.json"))]


def env_replay(model: str, excitation_control: np.ndarray, physics_dt: float) -> float:
    """The jump height the env reaches under the per-control-step excitation."""
    from envs.ankle.env import AnkleJumpEnv

    env = AnkleJumpEnv(model=model, control_dt=CONTROL_DT_S, physics_dt=physics_dt)
    env.reset(seed=0)
    info = {}
    for u in excitation_control:
        _, _, term, trunc, info = env.step([u])
        if term or trunc:
            break
    return info.get("jump_height") or -math.inf


def solve(model: str) -> AnkleReference:
    p, sim = plant_for(model), AnkleSimulator(model)
    dt = sim.physics_dt
    sep = three_phase_answers(model)
    n_sub = round(CONTROL_DT_S / dt)
    phys = env_optimum(sim, p, sep, LEAN_DEG, 1, T_MAX_S)
    ctrl = env_optimum(sim, p, sep, LEAN_DEG, n_sub, T_MAX_S)
    u_ctrl = ctrl.run.excitation[::n_sub]
    env_h = env_replay(model, u_ctrl, dt)
    ode = ode_replay(p, phys.run.excitation, dt, LEAN_DEG)
    searches = search_records(model)
    best_search = max((r["jump_height"] for r in searches), default=-math.inf)
    if best_search > phys.run.jump_height:
        print(f"{model}: the direct search beats the three-phase jump: {best_search:.5f} m")

    def policy_record(o):
        return {"relax_s": o.relax_s, "switch_theta2_deg": o.switch_theta2_deg,
                "margin_Nm": o.margin_Nm, "hold_steps": o.hold_steps,
                "jump_height": o.run.jump_height, "lift_off_time": o.run.lift_off_time,
                "evaluations": o.evaluations}  # fmt: skip

    solver = {
        "method": "three-phase feedback policy (optimal.ankle_policy), parameters by scan + "
        "Nelder-Mead (optimal.ankle_optimum)",
        "three_phase_zwl": {
            "jump_height": sep.jump_height,
            "switch_theta2_deg": math.degrees(sep.switch_state[0]),
            "switch_omega2_deg_s": math.degrees(sep.switch_state[1]),
            "propulsion_s": sep.propulsion_s,
            "ankle_heel_off_deg": sep.ankle_heel_off_deg,
            "ankle_lift_off_deg": sep.ankle_lift_off_deg,
            "max_phase_two_excitation": sep.max_boundary_excitation,
        },
        "physics_step_policy": policy_record(phys),
        "control_step_policy": policy_record(ctrl),
        "ode_replay": {"jump_height": ode.jump_height, "lift_off_time": ode.lift_off_time,
                       "relative_difference": phys.run.jump_height / ode.jump_height - 1.0},
        "direct_search": [{k: r[k] for k in ("start", "seed", "jump_height", "evaluations",
                                             "heel_returns", "lift_off_time")} for r in searches],
        "actuator": dataclasses.asdict(ZWL_ACTUATOR),
    }  # fmt: skip
    switch = phys.run.excitation  # the policy's phase-III start: the last u < 1 before lift-off
    below = np.flatnonzero(switch < 1.0)
    heel_off = (below[-1] + 1) * dt if below.size else 0.0
    ref = AnkleReference(
        ENV_ID, ENV_VERSION, model, LEAN_DEG, phys.run.jump_height, phys.run.lift_off_time,
        heel_off, dt, CONTROL_DT_S, phys.run.excitation, u_ctrl, env_h, solver,
    )  # fmt: skip
    write_reference(ref)
    return ref


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--calibrate", action="store_true")
    ap.add_argument("--solve", action="store_true")
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--figures", action="store_true")
    ap.add_argument("--models", nargs="+", default=list(MODELS), choices=MODELS)
    args = ap.parse_args(argv)
    if args.calibrate:
        fit = calibrate()
        print(json.dumps({k: v for k, v in fit.items() if k != "jacobian"}, indent=1))
        print(f"shipped: T_ref {ZWL_ACTUATOR.t0_ref_Nm}, decay {ZWL_ACTUATOR.t0_decay_per_rad}")
    if args.solve:
        for m in args.models:
            ref = solve(m)
            zwl, ode = ref.solver["three_phase_zwl"], ref.solver["ode_replay"]
            print(
                f"{m}: {ref.jump_height:.5f} m (ZWL three-phase {zwl['jump_height']:.5f}, "
                f"control step {ref.control_jump_height:.5f}, ODE "
                f"{ode['relative_difference']:+.1e}), lift-off {ref.lift_off_time:.3f} s"
            )
    if args.table:
        from optimal.ankle_table import print_table

        print_table()
    if args.figures:
        from optimal.ankle_figures import draw_all

        for path in draw_all(Path("runs/reports")):
            print(path)
    return 0


def actuator_variant(**changes) -> AnkleActuator:
    """ZWL's nominal plantarflexor with ``changes`` applied."""
    return dataclasses.replace(ZWL_ACTUATOR, **changes)


if __name__ == "__main__":
    raise SystemExit(main())
