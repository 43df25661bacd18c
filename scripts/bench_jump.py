"""Benchmark: Jump-v0 and AnkleJump-v0 env steps/s and real-time factor beside Hopper-v5.

    python scripts/bench_jump.py [--seconds 10] [--no-vector] [--baseline DIR [--rounds 3]]

Random actions, one process, the same run measures both (Hopper-v5 needs `pip install mujoco`;
it is skipped with a note if absent).  Then the native vector envs
(``gym.make_vec(..., vectorization_mode="vector_entry_point")``) of Jump-v0, AnkleJump-v0 and
RodJump-v0 at N = 1, 4, 16, 64 beside ``SyncVectorEnv`` of N single envs (steps/s summed over the
sub-envs), the runs per second of the simulation core on the squat optimum (what the
bang-bang solver evaluates), the time of one reset and peak memory per env (tracemalloc of
constructing and stepping one env).

``--baseline DIR`` compares this tree with another checkout of the project (e.g. a
``git worktree`` of an earlier commit) in the same run: each round measures Jump-v0 and
RodJump-v0 in a fresh process of each tree, the two at the same time on one core each (swapped
every round), in CPU time as the best of ten windows, and the table gives the median steps/s
of each and their ratio.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym

import envs  # noqa: F401


def steps_per_second(
    env_id: str, seconds: float, windows: int = 1, clock=time.perf_counter, **kwargs
) -> tuple[float, float]:
    """(steps/s, real-time factor) of random actions, the best of ``windows`` equal windows
    of ``clock`` (on a shared machine the best window is the one least disturbed)."""
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(200):  # warm-up (numba compile, caches)
        _, _, te, tr, _ = env.step(env.action_space.sample())
        if te or tr:
            env.reset()
    best = 0.0
    for _ in range(windows):
        n, t0 = 0, clock()
        while clock() - t0 < seconds / windows:
            _, _, te, tr, _ = env.step(env.action_space.sample())
            n += 1
            if te or tr:
                env.reset()
        best = max(best, n / (clock() - t0))
    return best, best * env.unwrapped.dt


def vector_steps_per_second(
    env_id: str, num_envs: int, mode: str, seconds: float, **kwargs
) -> float:
    """Sub-env steps/s summed over ``num_envs`` (random actions, next-step autoreset) of
    ``gym.make_vec`` in ``mode``: "vector_entry_point" (the native vector env) or "sync"."""
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode, **kwargs)
    venv.reset(seed=0)
    venv.action_space.seed(0)
    for _ in range(max(20, 200 // num_envs)):  # warm-up (numba compile, caches)
        venv.step(venv.action_space.sample())
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        venv.step(venv.action_space.sample())
        n += num_envs
    rate = n / (time.perf_counter() - t0)
    venv.close()
    return rate


def vector_table(seconds: float, hopper: float | None, sizes=(1, 4, 16, 64)) -> None:
    """The native vector envs against SyncVectorEnv of the same single envs, by size."""
    print(f"{'vector env':<16} {'N':>3} {'native/s':>10} {'sync/s':>10} {'native/sync':>12} "
          f"{'vs Hopper':>10}")  # fmt: skip
    for env_id, kwargs in (("Jump-v0", {}), ("AnkleJump-v0", {"model": "C"}), ("RodJump-v0", {})):
        for n in sizes:
            native = vector_steps_per_second(env_id, n, "vector_entry_point", seconds, **kwargs)
            sync = vector_steps_per_second(env_id, n, "sync", seconds, **kwargs)
            rel = f"{native / hopper:9.2f}x" if hopper else "      n/a"
            print(f"{env_id:<16} {n:3d} {native:10.0f} {sync:10.0f} {native / sync:12.2f} {rel}")


def simulations_per_second(repeats: int = 20) -> float:
    """Simulation-core runs per second (main-thread CPU time, best of ``repeats``) of the
    shipped squat optimum, as the optimiser evaluates it (no recording)."""
    from envs.jumper.sim import simulate

    try:
        from optimal.reference import load_reference
    except ImportError:  # a checkout from before optimal.reference existed
        from optimal.bangbang import load_reference
    schedule = load_reference("Jump-v0", "squat").schedule
    simulate(schedule, record=False)  # warm-up
    best = math.inf
    for _ in range(repeats):
        t0 = time.thread_time()
        simulate(schedule, record=False)
        best = min(best, time.thread_time() - t0)
    return 1.0 / best


def _start_in(tree: Path, seconds: float, core: int) -> subprocess.Popen:
    """A process measuring Jump-v0 and RodJump-v0 with ``tree``'s packages on one core, in
    the main thread's CPU time (the best of ten windows), printing JSON."""
    code = (
        "import json, sys, time; sys.argv = ['bench']; import bench_jump as b; "
        f"r = {{e: b.steps_per_second(e, {seconds}, 10, time.thread_time)[0] "
        "for e in ('Jump-v0', 'RodJump-v0')}; r['simulate()'] = b.simulations_per_second(); "
        "print(json.dumps(r))"
    )
    env = {**os.environ, "PYTHONPATH": f"{tree}{os.pathsep}{Path(__file__).parent}"}
    cmd = [sys.executable, "-c", code]
    if hasattr(os, "sched_setaffinity"):
        cmd = ["taskset", "-c", str(core), *cmd]
    return subprocess.Popen(cmd, env=env, cwd=tree, stdout=subprocess.PIPE, text=True)


def compare(baseline: Path, seconds: float, rounds: int) -> None:
    """Median steps/s of this tree and of ``baseline``: both measured at the same time, one
    per core, the cores swapped every round, so both see the same machine."""
    here = Path(__file__).resolve().parents[1]
    trees = {"this tree": here, "baseline": baseline.resolve()}
    runs: dict[str, list[dict[str, float]]] = {k: [] for k in trees}
    for k in range(rounds):
        procs = {
            name: _start_in(tree, seconds, (i + k) % 2)
            for i, (name, tree) in enumerate(trees.items())
        }
        for name, proc in procs.items():
            out, _ = proc.communicate()
            if proc.returncode:
                raise RuntimeError(f"the {name} measurement failed")
            runs[name].append(json.loads(out.strip().splitlines()[-1]))
        new, old = runs["this tree"][-1], runs["baseline"][-1]
        print(f"round {k + 1}: " + ", ".join(f"{e} {new[e]:.1f} vs {old[e]:.1f}" for e in new))
    print(f"{'env':<12} {'this tree':>10} {'baseline':>10} {'ratio':>7}  (median of {rounds})")
    for key in ("Jump-v0", "RodJump-v0", "simulate()"):
        new, old = (statistics.median(r[key] for r in runs[k]) for k in runs)
        print(f"{key:<12} {new:10.1f} {old:10.1f} {new / old:7.3f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--baseline", type=Path, default=None, help="another checkout to compare")
    ap.add_argument("--rounds", type=int, default=3, help="with --baseline: alternating rounds")
    ap.add_argument(
        "--no-vector", dest="vector", action="store_false", help="leave out the vector envs"
    )
    args = ap.parse_args()
    if args.baseline is not None:
        print(f"machine: {platform.machine()} {os.cpu_count()} cores, load {os.getloadavg()}")
        compare(args.baseline, args.seconds, args.rounds)
        return
    print(
        f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cores, "
        f"python {platform.python_version()}"
    )
    rows = []
    try:
        rows.append(("Hopper-v5", *steps_per_second("Hopper-v5", args.seconds)))
    except Exception as exc:  # mujoco missing
        print(f"Hopper-v5 skipped: {exc}")
    rows.append(("Jump-v0", *steps_per_second("Jump-v0", args.seconds)))
    for model in ("A", "B", "C"):
        rate = steps_per_second("AnkleJump-v0", args.seconds, model=model)
        rows.append((f"AnkleJump-v0 {model}", *rate))
    rows.append(("RodJump-v0", *steps_per_second("RodJump-v0", args.seconds)))
    ref = rows[0][1] if rows[0][0] == "Hopper-v5" else None
    print(f"load average {os.getloadavg()[0]:.2f} (others' jobs share the cores)")
    print(f"{'env':<16} {'steps/s':>10} {'real-time x':>12} {'vs Hopper':>10}")
    for name, rate, rtf in rows:
        rel = f"{rate / ref:9.2f}x" if ref else "      n/a"
        print(f"{name:<16} {rate:10.0f} {rtf:12.1f} {rel}")
    if args.vector:
        vector_table(args.seconds / 2, ref)
    print(f"simulate() of the squat optimum: {simulations_per_second():.1f} runs/s (one core)")
    env = gym.make("Jump-v0")
    t0 = time.perf_counter()
    n = 20
    for k in range(n):
        env.reset(seed=k)
    print(f"Jump-v0 reset: {(time.perf_counter() - t0) / n * 1e3:.2f} ms (cached static squat)")
    tracemalloc.start()
    e = gym.make("Jump-v0")
    e.reset(seed=0)
    for _ in range(100):
        _, _, te, tr, _ = e.step(e.action_space.sample())
        if te or tr:
            e.reset()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(f"Jump-v0 peak Python memory per env: {peak / 1e6:.2f} MB (tracemalloc)")


if __name__ == "__main__":
    main()
