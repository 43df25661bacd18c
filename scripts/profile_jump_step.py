"""Profile: the cost of one Jump-v0 physics step, by part.

    python scripts/profile_jump_step.py [--steps 20000] [--rounds 5]

From the static squat, each part is timed alone in a compiled loop of ``--steps`` calls (the
best of ``--rounds``, in CPU time, so a shared machine disturbs it less): the whole kernel step
(``envs.jumper.kernel.run_kernel``, holding the squat with the static excitations), the eight
muscles (``envs.jumper.muscles.step_kernel``), the passive joint moments, Chipmunk's step
(each undone, so the state stays the squat's) and the read of the bodies with the momentum
balance.  Prints a table of microseconds per physics step and the machine's load.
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
from envs.jumper.simulator import JumperSimulator
from envs.jumper.space import SOLVER_ITERATIONS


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


def profile(steps: int, rounds: int) -> dict[str, float]:
    """Microseconds per physics step of each part."""
    sim = JumperSimulator()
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
        f"Chipmunk step ({SOLVER_ITERATIONS} iterations, undone)": chipmunk,
        "body read + momentum balance": read,
    }
    for fn in parts.values():  # compile
        fn()
    return {name: _best(fn, rounds) * 1e6 for name, fn in parts.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args(argv)
    result = profile(args.steps, args.rounds)
    print(
        f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; best of "
        f"{args.rounds} rounds of {args.steps} steps, CPU time"
    )
    print("| part | us per physics step |\n|---|---|")
    for name, us in result.items():
        print(f"| {name} | {us:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
