"""Step-refinement study of AnkleJump-v0's physics step (the choice of DEFAULT_PHYSICS_DT_S).

    python scripts/ankle_convergence.py [--models A B C] [--figure PNG]

For each torque model, the shipped optimum's excitation (piecewise constant on the
reference's physics steps) is replayed through the pymunk jumper at physics steps from 1 ms
down to 62.5 us (averaged over each step where the step is coarser), and once through the
reduced-coordinate ODE (``optimal.ankle_ode``).  Prints the height, its change against
dt/4 and its difference from the ODE, and draws the difference against dt.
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", nargs="+", default=["A", "B", "C"])
    ap.add_argument("--figure", type=Path, default=None)
    args = ap.parse_args()
    print(f"AnkleJump-v0 physics-step study, the shipped optima replayed; {platform.machine()}")
    print(f"{'model':>5} {'physics_dt (s)':>14} {'P (m)':>9} {'vs dt/4':>8} {'vs ODE':>8}")
    results = {}
    for m in args.models:
        rows, ode = results[m] = study(m)
        for i, (dt, h) in enumerate(rows):
            q = rows[i + 2][1] if i + 2 < len(rows) else math.nan
            vs_q, vs_ode = (h / q - 1) * 100, (h / ode - 1) * 100
            print(f"{m:>5} {dt:14.6f} {h:9.6f} {vs_q:7.3f}% {vs_ode:7.3f}%")
        print(f"{m:>5} {'ODE':>14} {ode:9.6f}")
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5.5, 3.5))
        for m, (rows, ode) in results.items():
            ax.semilogx([r[0] * 1e3 for r in rows], [(r[1] / ode - 1) * 100 for r in rows],
                        "o-", label=f"model {m}")  # fmt: skip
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
