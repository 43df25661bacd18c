"""Profile: the cost of one Jump-v0 physics step, by part.

    python scripts/profile_jump_step.py [--steps 20000] [--rounds 5] [--before]

From the static squat, each part is timed alone in a compiled loop of ``--steps`` calls (the
best of ``--rounds``, in CPU time, so a shared machine disturbs it less): the whole kernel step
(``envs.jumper.kernel.run_kernel``, holding the squat with the static excitations), the eight
muscles (``envs.jumper.muscles.step_kernel``), the passive joint moments, Chipmunk's step
(each undone, so the state stays the squat's) and the read of the bodies with the momentum
balance.  Prints a table of microseconds per physics step and per 10 ms control step, and the
machine's load; ``--before`` adds the previous settings (0.5 ms, 60 solver iterations) beside
the current ones.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np
from numba import njit

from envs.ground.chipmunk import cp_space_each_body, prime_solver
from envs.ground.contact import read_momentum
from envs.jumper import kernel
from envs.jumper.joint_passive import passive_moments
from envs.jumper.muscles import step_kernel
from envs.jumper.posture import posture_angles
from envs.jumper.simulator import DEFAULT_PHYSICS_DT_S, JumperSimulator
from envs.jumper.space import SOLVER_ITERATIONS

BEFORE = (5e-4, 60)  # (physics step s, solver iterations) before issue 18's study


@njit(cache=True)
def _muscles(n, mstate, u, ts, q, qd, dt, table, scalars, geometry, outputs):
    saved = mstate.copy()
    for _ in range(n):
        step_kernel(mstate, u, u, ts, q, qd, dt, table, scalars, geometry, outputs)
        mstate[:, :] = saved


@njit(cache=True)
def _passive(n, q, qd, passive, out):
    for _ in range(n):
        passive_moments(q, qd, passive, out)


@njit(cache=True)
def _read(n, chip, batch_count, batch, state, model):
    c = chip[0]
    for _ in range(n):
        batch_count[0] = 0
        cp_space_each_body(c.space, c.batch_iterator, c.batch_data)
        read_momentum(batch, state[0], model[0])


def _best(fn, rounds: int) -> float:
    """The least CPU time (s) per step of ``rounds`` calls of ``fn`` (which returns the number
    of steps it took)."""
    best = float("inf")
    for _ in range(rounds):
        t0 = time.process_time()
        n = fn()
        best = min(best, (time.process_time() - t0) / n)
    return best


def profile(steps: int, rounds: int, physics_dt: float, iterations: int) -> dict[str, float]:
    """Microseconds per physics step of each part at ``physics_dt`` and ``iterations``."""
    sim = JumperSimulator(physics_dt)
    sim.space.iterations = iterations
    u = sim.reset(posture_angles("squat"))
    ms = sim.muscles
    dt = sim.physics_dt
    ts = np.full(u.shape, dt)
    q = np.ascontiguousarray(sim.joint_angles)
    qd = np.zeros(3)
    saved = np.array([(b.angle, *b.position, *b.velocity, b.angular_velocity) for b in sim.bodies])
    torques = np.zeros(4)
    m = ms.moments * 2.0
    kernel.segment_torques(m[0], m[1], m[2], torques)

    def whole() -> int:  # a static hold: stepping stops early only if it fails
        sim.reset(posture_angles("squat"))
        return sim.run(u, n_steps=steps)

    def muscles() -> int:
        _muscles(steps, ms.state, u, ts, q, qd, dt, ms.table, ms.scalars, ms.geometry, ms.outputs)
        return steps

    def passive() -> int:
        _passive(steps, q, qd, sim._passive, np.zeros(3))
        return steps

    def chipmunk() -> int:
        prime_solver(sim._chip, saved, torques, dt, steps)
        return steps

    def read() -> int:
        _read(steps, sim._chip, sim._batch.count, sim._batch.values, sim._state, sim._model)
        return steps

    parts = {
        "whole physics step (run_kernel)": whole,
        "eight muscles (step_kernel)": muscles,
        "passive joint moments": passive,
        "Chipmunk step (undone)": chipmunk,
        "body read + momentum balance": read,
    }
    for fn in parts.values():  # compile
        fn()
    return {name: _best(fn, rounds) * 1e6 for name, fn in parts.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--before", action="store_true", help="also the settings before issue 18")
    args = ap.parse_args(argv)
    settings = [(DEFAULT_PHYSICS_DT_S, SOLVER_ITERATIONS)] + ([BEFORE] if args.before else [])
    results = [profile(args.steps, args.rounds, dt, it) for dt, it in settings]
    print(
        f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; best of "
        f"{args.rounds} rounds of {args.steps} steps, CPU time"
    )
    heads = [f"{dt * 1e3:g} ms, {it} iterations" for dt, it in settings]
    print("| part (us per physics step) | " + " | ".join(heads) + " |")
    print("|---" * (len(settings) + 1) + "|")
    for name in results[0]:
        print(f"| {name} | " + " | ".join(f"{r[name]:.2f}" for r in results) + " |")
    per_control = [r["whole physics step (run_kernel)"] * 0.01 / dt for r, (dt, _) in
                   zip(results, settings, strict=True)]  # fmt: skip
    print("| whole, per 10 ms control step | " + " | ".join(f"{c:.0f}" for c in per_control) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
