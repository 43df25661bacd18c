"""Step-refinement study of AnkleJump-v0's physics step (the choice of DEFAULT_PHYSICS_DT_S).

    python scripts/ankle_convergence.py [--models A B C] [--figure PNG] [--three-phase]

For each torque model, the shipped optimum's excitation (piecewise constant on the
reference's physics steps) is replayed through the pymunk jumper at physics steps from 1 ms
down to 62.5 us (averaged over each step where the step is coarser), and once through the
reduced-coordinate ODE (``optimal.ankle_ode``).  Prints the height, its change against
dt/4 and its difference from the ODE, and draws the difference against dt (points beyond the
plotted +-2 % are marked at its edge).  ``--three-phase`` studies the three-phase feedback
policy instead (the reference's physics-step parameters, re-run at every step, each run's own
excitation replayed in the ODE).
"""

from __future__ import annotations

import argparse
import math
import platform
from pathlib import Path

import numpy as np

from envs.ankle.simulator import DEFAULT_PHYSICS_DT_S
from optimal.ankle import replay_figures
from optimal.ankle_ode import replay
from optimal.ankle_optimum import plant_for
from optimal.reference import load_reference

STEPS_S = (1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5)


def resampled(u: np.ndarray, dt_u: float, dt: float) -> np.ndarray:
    """``u`` (one value per step of ``dt_u``) as the mean over each step of ``dt``."""
    fine = np.repeat(u, 8)  # 8 sub-samples per original step: every dt above is a multiple
    per = round(dt / dt_u * 8)
    n = len(fine) // per
    return fine[: n * per].reshape(n, per).mean(axis=1)


def study(model: str) -> tuple[list[tuple[float, float]], float]:
    """(dt, pymunk height) per physics step, and the ODE's height of the excitation."""
    ref = load_reference("AnkleJump-v0", model)
    u, dt_u = ref.excitation_physics, ref.physics_dt
    rows = [(dt, replay_figures(model, resampled(u, dt_u, dt), dt)["jump_height"])
            for dt in STEPS_S]  # fmt: skip
    ode = replay(plant_for(model), u, dt_u, ref.lean_deg).jump_height
    return rows, ode


def study_three_phase(model: str) -> tuple[list[tuple[float, float]], list[float]]:
    """The three-phase policy at every physics step: (dt, height) and each run's ODE height."""
    from envs.ankle.simulator import AnkleSimulator
    from optimal.ankle_policy import ThreePhasePolicy, run_policy

    ref = load_reference("AnkleJump-v0", model)
    pol = ref.solver["physics_step_policy"]
    plant, rows, odes = plant_for(model), [], []
    for dt in STEPS_S:
        policy = ThreePhasePolicy(plant, pol["relax_s"], math.radians(pol["switch_theta2_deg"]),
                                  dt, pol["margin_Nm"])  # fmt: skip
        run = run_policy(AnkleSimulator(model, dt), policy, ref.lean_deg)
        rows.append((dt, run.jump_height))
        ok = math.isfinite(run.jump_height)
        odes.append(replay(plant, run.excitation, dt, ref.lean_deg).jump_height if ok else math.nan)
    return rows, odes


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", nargs="+", default=["A", "B", "C"])
    ap.add_argument("--figure", type=Path, default=None)
    ap.add_argument("--three-phase", action="store_true")
    args = ap.parse_args()
    print(f"AnkleJump-v0 physics-step study, the shipped optima replayed; {platform.machine()}")
    print(f"{'model':>5} {'physics_dt (s)':>14} {'P (m)':>9} {'vs dt/4':>8} {'vs ODE':>8}")
    results = {}
    for m in args.models:
        if args.three_phase:
            rows, odes = study_three_phase(m)
        else:
            rows, ode = study(m)
            odes = [ode] * len(rows)
        results[m] = (rows, odes)
        for i, ((dt, h), ode) in enumerate(zip(rows, odes, strict=True)):
            q = rows[i + 2][1] if i + 2 < len(rows) else math.nan
            vs_q, vs_ode = (h / q - 1) * 100, (h / ode - 1) * 100
            print(f"{m:>5} {dt:14.6f} {h:9.6f} {vs_q:7.3f}% {vs_ode:7.3f}%  (ODE {ode:.6f})")
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5.5, 3.5))
        for m, (rows, odes) in results.items():
            diff = np.array([(r[1] / o - 1) * 100 for r, o in zip(rows, odes, strict=True)])
            ax.semilogx([r[0] * 1e3 for r in rows], np.clip(diff, -2, 2), "o-", label=f"model {m}")
        ax.set_ylim(-2.1, 2.1)
        ax.axhspan(-0.1, 0.1, color="0.9")
        ax.axvline(DEFAULT_PHYSICS_DT_S * 1e3, color="0.5", ls=":")
        ax.set_xlabel("physics step (ms)")
        ax.set_ylabel("pymunk P' vs ODE (%)")
        ax.legend()
        fig.tight_layout()
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.figure, dpi=90)
        print(args.figure)


if __name__ == "__main__":
    main()
