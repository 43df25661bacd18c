"""Step-refinement study of Jump-v0's physics step and solver iterations (the choice of
DEFAULT_PHYSICS_DT_S and SOLVER_ITERATIONS).

    python scripts/jumper_convergence.py [--reference] [--iterations 60 30 20]

Runs the simulation core under a fixed excitation schedule that jumps (hip and knee extensors
at t = 0, plantarflexors at 0.15 s; or, with --reference, the shipped bang-bang optimum) at
physics steps from 2 ms down to 62.5 us and prints the jump height, the lift-off time and the
change against the step a quarter as long and against the finest step.  With
``--iterations`` one table per solver iteration count (default: the simulator's), each
against the finest step at the first count given.
"""

from __future__ import annotations

import argparse
import platform

from envs.jumper.schedule import EXTENSOR_PUSH
from envs.jumper.sim import simulate
from envs.jumper.simulator import JumperSimulator
from envs.jumper.space import SOLVER_ITERATIONS

STEPS_S = (2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5)


def heights(schedule, iterations: int) -> list[tuple[float, object]]:
    """(physics step, trajectory) at every step of STEPS_S with ``iterations``."""
    rows = []
    for dt in STEPS_S:
        sim = JumperSimulator(dt)
        sim.space.iterations = iterations
        rows.append((dt, simulate(schedule, record=False, sim=sim)))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reference", action="store_true", help="use the shipped optimum")
    ap.add_argument("--iterations", type=int, nargs="+", default=[SOLVER_ITERATIONS])
    args = ap.parse_args()
    schedule, name = EXTENSOR_PUSH, "fixed extensor schedule"
    if args.reference:
        from optimal.reference import load_reference

        schedule, name = load_reference().schedule, "shipped bang-bang reference (squat)"
    print(f"Jump-v0 physics-step study, {name}; {platform.machine()}")
    finest = None
    for iterations in args.iterations:
        rows = heights(schedule, iterations)
        finest = finest or rows[-1][1].jump_height
        print(f"solver iterations {iterations}")
        print(
            f"{'physics_dt (s)':>14} {'jump height (m)':>16} {'lift-off (s)':>12} "
            f"{'vs dt/4':>9} {'vs finest':>10}"
        )
        for i, (dt, tr) in enumerate(rows):
            quarter = rows[i + 2][1].jump_height if i + 2 < len(rows) else float("nan")
            print(
                f"{dt:14.6f} {tr.jump_height:16.6f} {tr.lift_off_time:12.5f} "
                f"{(tr.jump_height / quarter - 1) * 100:8.3f}% "
                f"{(tr.jump_height / finest - 1) * 100:9.3f}%"
            )


if __name__ == "__main__":
    main()
