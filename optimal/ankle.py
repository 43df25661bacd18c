"""The optimum of AnkleJump-v0 and the reproduction of Zajac, Wicke & Levine (1984).

    python -m optimal.ankle --calibrate     # T0's two constants from A's and B's nominal P'
    python -m optimal.ankle --solve         # the shipped optima (optimal/reference/AnkleJump-v0-*)
    python -m optimal.ankle --table         # ZWL's results table beside ours
    python -m optimal.ankle --figures       # ZWL-like figures under runs/reports/
    python -m optimal.ankle --replay        # the shipped optima replayed, beside ZWL's answer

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

from envs.ankle.params import MODELS, ZWL_ACTUATOR
from envs.ankle.simulator import AnkleSimulator
from optimal.ankle_ode import replay as ode_replay
from optimal.ankle_optimum import env_optimum, plant_for, three_phase_answers
from optimal.ankle_reference import ENV_ID, ENV_VERSION, AnkleReference, write_reference
from optimal.ankle_search import OUT_DIR as SEARCH_DIR

LEAN_DEG = 1.0  # the env's default start (envs.ankle.env)
CONTROL_DT_S = 0.01
T_MAX_S = 2.0
CALIBRATION_TARGETS = {"A": 0.0762, "B": 0.134}  # ZWL Fig. 5 (L526) and Fig. 6 (L582)
# A candidate optimum ships only if the reduced-coordinate ODE (optimal.ankle_ode) gives its
# excitation the same height within this: a heel grazing the floor scored 1.7 % above the
# ODE (model A's polish); the shipped calf-only countermovements differ from it by 0.005-0.5 %
# at the 0.25 ms step (pymunk's first-order error in their fast foot motion; docs).
ODE_TOLERANCE = 1e-2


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


def replay_figures(model: str, u: np.ndarray, dt: float) -> dict:
    """A per-physics-step excitation replayed through the pymunk jumper: P', lift-off, the
    last heel-off before it and how often the heel came back down."""
    from envs.ankle.kernel import SAMPLE_DTYPE

    sim = AnkleSimulator(model, dt)
    sim.reset(LEAN_DEG)
    out = np.zeros(len(u), SAMPLE_DTYPE)
    done = sim.run(u, n_steps=len(u), out=out)
    flat = out["bodies"][:done, 0, 0] >= sim._model["flat_phi0"][0]
    if not sim.at_apex():
        return {"jump_height": -math.inf}
    lift = round(sim.lift_off_step_end / dt)
    on = np.flatnonzero(flat[:lift])
    return {
        "jump_height": sim.height_function() - sim.standing_com_height,
        "lift_off_time": sim.lift_off_time,
        # the end of the first step with the heel off (the simulator's heel_off_time)
        "heel_off_time": (on[-1] + 2) * dt if on.size else 0.0,
        "heel_returns": int(np.sum(flat[1:lift] & ~flat[: lift - 1])),
    }


def per_step_mean(levels, ends, dt: float, n_steps: int) -> np.ndarray:
    """A piecewise-constant excitation's mean over each of ``n_steps`` steps of ``dt``."""
    edges = np.arange(n_steps + 1) * dt
    cum = np.concatenate([[0.0], np.asarray(ends, float)])
    vals = np.asarray(levels, float)

    def integral(t):  # integral of u from 0 to t
        k = np.searchsorted(cum, t, side="right") - 1
        k = np.clip(k, 0, len(vals) - 1)
        past = np.concatenate([[0.0], np.cumsum(vals * np.diff(cum))])
        return past[k] + vals[k] * (t - cum[k])

    return np.clip(np.diff(integral(edges)) / dt, 0.0, 1.0)


def _three_phase(model, sim, p, sep, reuse: dict | None):
    """The best three-phase runs per physics step and per control step (optimised, or the
    stored parameters of a shipped reference re-run)."""
    from optimal.ankle_optimum import EnvOptimum
    from optimal.ankle_policy import ThreePhasePolicy, run_policy

    n_sub = round(CONTROL_DT_S / sim.physics_dt)
    if reuse is None:
        return (env_optimum(sim, p, sep, LEAN_DEG, 1, T_MAX_S),
                env_optimum(sim, p, sep, LEAN_DEG, n_sub, T_MAX_S))  # fmt: skip
    runs = []
    for key in ("physics_step_policy", "control_step_policy"):
        r = reuse[key]
        policy = ThreePhasePolicy(p, r["relax_s"], math.radians(r["switch_theta2_deg"]),
                                  r["hold_steps"] * sim.physics_dt, r["margin_Nm"])  # fmt: skip
        run = run_policy(sim, policy, LEAN_DEG, T_MAX_S, r["hold_steps"])
        runs.append(EnvOptimum(r["relax_s"], r["switch_theta2_deg"], r["margin_Nm"],
                               r["hold_steps"], run, r["evaluations"]))  # fmt: skip
    return tuple(runs)


def _best_control_step(model, p, searches, u_ctrl, dt, n_sub, rejected) -> np.ndarray:
    """The best excitation per control step: the three-phase policy's held run, or a search
    record's mean over each control step that the ODE confirms (``ODE_TOLERANCE``)."""
    best, best_h = u_ctrl, env_replay(model, u_ctrl, dt)
    n = round(T_MAX_S / dt)
    for rec in searches:
        u = per_step_mean(rec["levels"], rec["ends_s"], dt, n)
        u = u[: (n // n_sub) * n_sub].reshape(-1, n_sub).mean(axis=1)
        h = env_replay(model, u, dt)
        if h <= best_h:
            continue
        check = ode_replay(p, np.repeat(u, n_sub), dt, LEAN_DEG).jump_height
        if abs(h / check - 1.0) < ODE_TOLERANCE:
            best, best_h = u, h
        else:
            rejected.append({"start": f"{rec['start']}, held per control step",
                             "jump_height": h, "ode_jump_height": check})  # fmt: skip
    return best


def solve(model: str, reuse: bool = False) -> AnkleReference:
    """Solve (or, with ``reuse``, re-run the shipped three-phase parameters), merge the direct
    search's records, and write the reference of the best jump known."""
    from optimal.ankle_needles import needle_gains
    from optimal.reference import ReferenceNotFoundError, load_reference

    p, sim = plant_for(model), AnkleSimulator(model)
    dt = sim.physics_dt
    n_sub = round(CONTROL_DT_S / dt)
    sep = three_phase_answers(model)
    old = None
    if reuse:
        try:
            old = load_reference(ENV_ID, model).solver
        except ReferenceNotFoundError:
            old = None
    phys, ctrl = _three_phase(model, sim, p, sep, old)
    searches = search_records(model)
    u_phys, method = phys.run.excitation, "three-phase feedback policy (optimal.ankle_policy)"
    u_ctrl = ctrl.run.excitation[::n_sub]
    rejected = []
    n = round(T_MAX_S / dt)
    for rec in sorted(searches, key=lambda r: -r["jump_height"]):
        if rec["jump_height"] <= phys.run.jump_height:
            break
        u_search = per_step_mean(rec["levels"], rec["ends_s"], dt, n)
        h = replay_figures(model, u_search, dt)["jump_height"]
        check = ode_replay(p, u_search, dt, LEAN_DEG).jump_height
        if not abs(h / check - 1.0) < ODE_TOLERANCE:  # an artefact of the physics step
            rejected.append({"start": rec["start"], "jump_height": h, "ode_jump_height": check})
            continue
        u_phys, method = u_search, f"direct search (optimal.ankle_search, start {rec['start']})"
        break
    u_ctrl = _best_control_step(model, p, searches, u_ctrl, dt, n_sub, rejected)
    fig = replay_figures(model, u_phys, dt)
    lift = round(fig["lift_off_time"] / dt) + 2
    u_phys = u_phys[: min(len(u_phys), lift + round(0.5 / dt))]  # to lift-off and beyond
    ode = ode_replay(p, u_phys, dt, LEAN_DEG)

    def policy_record(o):
        return {"relax_s": o.relax_s, "switch_theta2_deg": o.switch_theta2_deg,
                "margin_Nm": o.margin_Nm, "hold_steps": o.hold_steps,
                "jump_height": o.run.jump_height, "lift_off_time": o.run.lift_off_time,
                "evaluations": o.evaluations}  # fmt: skip

    solver = {
        "method": method,
        "heel_returns": fig["heel_returns"],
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
                       "heel_strikes": ode.heel_strikes,
                       "relative_difference": fig["jump_height"] / ode.jump_height - 1.0},
        "rejected_for_the_ode": rejected,
        "direct_search": [{k: r[k] for k in ("start", "seed", "jump_height", "evaluations",
                                             "heel_returns", "lift_off_time")} for r in searches],
        "actuator": dataclasses.asdict(ZWL_ACTUATOR),
    }  # fmt: skip
    ref = AnkleReference(
        ENV_ID, ENV_VERSION, model, LEAN_DEG, fig["jump_height"], fig["lift_off_time"],
        fig["heel_off_time"], dt, CONTROL_DT_S, u_phys, u_ctrl, env_replay(model, u_ctrl, dt),
        solver,
    )  # fmt: skip
    gains = needle_gains(ref)
    top = max(gains, key=lambda g: g["gain"])
    solver["needles"] = {"window_s": 5e-3, "count": len(gains), "max_gain": top["gain"],
                         "at_time": top["time"], "value": top["value"]}  # fmt: skip
    write_reference(ref)
    return ref


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--calibrate", action="store_true")
    ap.add_argument("--solve", action="store_true")
    ap.add_argument(
        "--reuse",
        action="store_true",
        help="with --solve: re-run the shipped three-phase parameters, do not re-optimise",
    )
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--figures", action="store_true")
    ap.add_argument("--replay", action="store_true")
    ap.add_argument("--models", nargs="+", default=list(MODELS), choices=MODELS)
    args = ap.parse_args(argv)
    if args.calibrate:
        fit = calibrate()
        print(json.dumps({k: v for k, v in fit.items() if k != "jacobian"}, indent=1))
        print(f"shipped: T_ref {ZWL_ACTUATOR.t0_ref_Nm}, decay {ZWL_ACTUATOR.t0_decay_per_rad}")
    if args.solve:
        for m in args.models:
            ref = solve(m, reuse=args.reuse)
            zwl, ode = ref.solver["three_phase_zwl"], ref.solver["ode_replay"]
            print(
                f"{m}: {ref.jump_height:.5f} m by {ref.solver['method']} (ZWL three-phase "
                f"{zwl['jump_height']:.5f}, control step {ref.control_jump_height:.5f}, ODE "
                f"{ode['relative_difference']:+.1e}, "
                f"needles {ref.solver['needles']['max_gain']:+.1e}),"
                f" lift-off {ref.lift_off_time:.3f} s"
            )
    if args.replay:
        from optimal.reference import load_reference

        for m in args.models:
            ref = load_reference(ENV_ID, m)
            fig = replay_figures(m, ref.excitation_physics, ref.physics_dt)
            zwl = ref.solver["three_phase_zwl"]["jump_height"]
            print(
                f"AnkleJump-v0 {m}: optimum {ref.jump_height * 100:.2f} cm (replay "
                f"{fig['jump_height'] * 100:.2f} cm, env at 10 ms "
                f"{env_replay(m, ref.excitation_control, ref.physics_dt) * 100:.2f} cm), "
                f"lift-off {ref.lift_off_time:.3f} s; ZWL's three-phase answer {zwl * 100:.2f} cm"
            )
    if args.table:
        from optimal.ankle_table import print_table

        print_table()
    if args.figures:
        from optimal.ankle_figures import draw_all

        for path in draw_all(Path("runs/reports")):
            print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
