"""Benchmark: Jump-v0 and AnkleJump-v0 env steps/s and real-time factor beside Hopper-v5.

    python scripts/bench_jump.py [--seconds 10] [--no-vector] [--baseline DIR [--rounds 3]]

Random actions (drawn up front, so the sampler is not timed), one process, the same run
measures both, interleaved: each env one window per round, the best of 5 windows kept
(Hopper-v5 needs `pip install mujoco`; it is skipped with a note if absent).  Then the native
vector envs (``gym.make_vec(..., vectorization_mode="vector_entry_point")``) of Jump-v0,
AnkleJump-v0 and RodJump-v0 at N = 1, 4, 16, 64 beside ``SyncVectorEnv`` of N single envs
(steps/s summed over the sub-envs, and what the native env's batched physics alone would
give), the runs per second of the simulation core on the squat optimum (what the bang-bang
solver evaluates), the time of one reset and peak memory per env (tracemalloc of constructing
and stepping one env).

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
import numpy as np

import envs  # noqa: F401

WINDOWS = 5  # every rate is the best of 5 windows: the one the machine disturbed least


def _random_actions(space: gym.spaces.Box, count: int = 4096) -> np.ndarray:
    """``count`` uniform random actions of ``space``, drawn up front (seed 0): ``Box.sample``
    costs about 100 us a call here, as much as a Jump-v0 step, and would swamp the envs."""
    rng = np.random.default_rng(0)
    return rng.uniform(space.low, space.high, size=(count, *space.shape)).astype(space.dtype)


def _single_stepper(env_id: str, **kwargs):
    """A function making one random-action step of a new single env (reset when it ends)
    and returning 1, and the env's control step in s."""
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    actions = _random_actions(env.action_space)
    k = [0]

    def step() -> int:
        _, _, te, tr, _ = env.step(actions[k[0] % len(actions)])
        k[0] += 1
        if te or tr:
            env.reset()
        return 1

    return step, env.unwrapped.dt


def _vector_stepper(env_id: str, num_envs: int, mode: str, **kwargs):
    """A function making one random-action step of ``gym.make_vec`` in ``mode`` (next-step
    autoreset) and returning ``num_envs``; and its tally: sub-env steps and, for the native
    env, the seconds inside its batched physics."""
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode, **kwargs)
    tally = {"steps": 0, "physics_s": 0.0}
    batch = getattr(venv.unwrapped, "_batch", None)
    if batch is not None:
        run = batch.run

        def timed_run(*args, **kw):
            t = time.perf_counter()
            run(*args, **kw)
            tally["physics_s"] += time.perf_counter() - t

        batch.run = timed_run
    venv.reset(seed=0)
    actions = _random_actions(venv.action_space, max(16, 4096 // num_envs))
    k = [0]

    def step() -> int:
        venv.step(actions[k[0] % len(actions)])
        k[0] += 1
        tally["steps"] += num_envs
        return num_envs

    return step, tally


def best_rates(
    steppers: dict,
    seconds: float,
    rounds: int = WINDOWS,
    after_warm_up=None,
    clock=time.perf_counter,
) -> dict[str, float]:
    """Steps/s of each named stepper over ``seconds`` each, measured in turn, one window each
    per round, the best window of each kept: every stepper sees the same machine, so on a
    shared one the ratios between them mean something.  Round 0 (0.2 s each) warms up (numba
    compile, caches), then ``after_warm_up()`` is called if given.  Windows are timed by
    ``clock``."""
    best = dict.fromkeys(steppers, 0.0)
    for k in range(rounds + 1):
        if k == 1 and after_warm_up is not None:
            after_warm_up()
        for name, step in steppers.items():
            n, t0 = 0, clock()
            while clock() - t0 < (seconds / rounds if k else 0.2):
                n += step()
            if k:
                best[name] = max(best[name], n / (clock() - t0))
    return best


def steps_per_second(
    env_id: str, seconds: float, windows: int = 1, clock=time.perf_counter, **kwargs
) -> tuple[float, float]:
    """(steps/s, real-time factor) of one env alone, the best of ``windows`` windows of
    ``clock`` (``best_rates`` of one stepper)."""
    step, dt = _single_stepper(env_id, **kwargs)
    rate = best_rates({env_id: step}, seconds, windows, clock=clock)[env_id]
    return rate, rate * dt


def vector_table(seconds: float, hopper: bool, sizes=(1, 4, 16, 64)) -> None:
    """The native vector envs against SyncVectorEnv of the same single envs and Hopper-v5
    (single), by size, the three interleaved; the last column is what the native env's
    batched physics alone would give (its sub-env steps over its seconds in that call)."""
    print(f"{'vector env':<16} {'N':>3} {'native/s':>10} {'sync/s':>10} {'native/sync':>12} "
          f"{'vs Hopper':>10} {'physics/s':>10}")  # fmt: skip
    for env_id, kwargs in (("Jump-v0", {}), ("AnkleJump-v0", {"model": "C"}), ("RodJump-v0", {})):
        for n in sizes:
            native, tally = _vector_stepper(env_id, n, "vector_entry_point", **kwargs)
            steppers = {"native": native, "sync": _vector_stepper(env_id, n, "sync", **kwargs)[0]}
            if hopper:
                steppers["hopper"] = _single_stepper("Hopper-v5")[0]
            rate = best_rates(
                steppers,
                seconds,
                after_warm_up=lambda tally=tally: tally.update(steps=0, physics_s=0.0),
            )
            physics = tally["steps"] / tally["physics_s"] if tally["physics_s"] else math.nan
            rel = f"{rate['native'] / rate['hopper']:9.2f}x" if hopper else "      n/a"
            print(
                f"{env_id:<16} {n:3d} {rate['native']:10.0f} {rate['sync']:10.0f} "
                f"{rate['native'] / rate['sync']:12.2f} {rel} {physics:10.0f}"
            )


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
    names = {"Hopper-v5": ("Hopper-v5", {}), "Jump-v0": ("Jump-v0", {})}
    names |= {f"AnkleJump-v0 {m}": ("AnkleJump-v0", {"model": m}) for m in "ABC"}
    names["RodJump-v0"] = ("RodJump-v0", {})
    try:
        gym.make("Hopper-v5").close()
    except Exception as exc:  # mujoco missing
        print(f"Hopper-v5 skipped: {exc}")
        del names["Hopper-v5"]
    made = {name: _single_stepper(env_id, **kw) for name, (env_id, kw) in names.items()}
    rates = best_rates({name: m[0] for name, m in made.items()}, args.seconds)
    rows = [(name, rate, rate * made[name][1]) for name, rate in rates.items()]
    ref = rows[0][1] if rows[0][0] == "Hopper-v5" else None
    print(f"load average {os.getloadavg()[0]:.2f} (others' jobs share the cores)")
    print(f"{'env':<16} {'steps/s':>10} {'real-time x':>12} {'vs Hopper':>10}")
    for name, rate, rtf in rows:
        rel = f"{rate / ref:9.2f}x" if ref else "      n/a"
        print(f"{name:<16} {rate:10.0f} {rtf:12.1f} {rel}")
    if args.vector:
        vector_table(args.seconds / 2, ref is not None)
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
