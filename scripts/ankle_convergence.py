"""Step-refinement study of AnkleJump-v0's physics step (the choice of DEFAULT_PHYSICS_DT_S).

    python scripts/ankle_convergence.py [--models A B C] [--figure runs/reports/ankle-convergence.png]

For each torque model, the shipped three-phase policy (``optimal.ankle_policy``, the
reference's physics-step parameters) is run at physics steps from 1 ms down to 62.5 us; the
excitation it applied is replayed in the reduced-coordinate ODE (``optimal.ankle_ode``).
Prints the height, its change against dt/4 and the difference from the ODE, and draws the
heights against dt.
"""

from __future__ import annotations

import argparse
import math
import platform
from pathlib import Path

from envs.ankle.simulator import AnkleSimulator
from optimal.ankle_ode import replay
from optimal.ankle_optimum import plant_for
from optimal.ankle_policy import ThreePhasePolicy, run_policy
from optimal.reference import load_reference

STEPS_S = (1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5)


def study(model: str) -> list[tuple[float, float, float]]:
    """(dt, pymunk height, ODE height of the same excitation) per physics step."""
    ref = load_reference("AnkleJump-v0", model)
    pol = ref.solver["physics_step_policy"]
    plant, rows = plant_for(model), []
    for dt in STEPS_S:
        policy = ThreePhasePolicy(plant, pol["relax_s"], math.radians(pol["switch_theta2_deg"]),
                                  dt, pol["margin_Nm"])  # fmt: skip
        run = run_policy(AnkleSimulator(model, dt), policy, ref.lean_deg)
        ode = replay(plant, run.excitation, dt, ref.lean_deg)
        rows.append((dt, run.jump_height, ode.jump_height))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", nargs="+", default=["A", "B", "C"])
    ap.add_argument("--figure", type=Path, default=None)
    args = ap.parse_args()
    print(f"AnkleJump-v0 physics-step study, the shipped three-phase policies; {platform.machine()}")
    print(f"{'model':>5} {'physics_dt (s)':>14} {'P (m)':>9} {'vs dt/4':>8} {'vs ODE':>8}")
    results = {}
    for m in args.models:
        rows = results[m] = study(m)
        for i, (dt, h, ode) in enumerate(rows):
            q = rows[i + 2][1] if i + 2 < len(rows) else math.nan
            print(f"{m:>5} {dt:14.6f} {h:9.6f} {(h / q - 1) * 100:7.3f}% {(h / ode - 1) * 100:7.3f}%")
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5.5, 3.5))
        for m, rows in results.items():
            ax.semilogx([r[0] * 1e3 for r in rows], [(r[1] / r[2] - 1) * 100 for r in rows],
                        "o-", label=f"model {m}")  # fmt: skip
        ax.axhspan(-0.1, 0.1, color="0.9")
        ax.axvline(AnkleSimulator().physics_dt * 1e3, color="0.5", ls=":")
        ax.set_xlabel("physics step (ms)")
        ax.set_ylabel("pymunk P' vs ODE (%)")
        ax.legend()
        fig.tight_layout()
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.figure, dpi=90)
        print(args.figure)


if __name__ == "__main__":
    main()
