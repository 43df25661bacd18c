"""Benchmark: Jump-v0 env steps/s and real-time factor beside gymnasium's Hopper-v5.

    python scripts/bench_jump.py [--seconds 10]

Random actions, one process, the same run measures both (Hopper-v5 needs `pip install mujoco`;
it is skipped with a note if absent).  Also reports the time of one reset and peak memory per
env (tracemalloc of constructing and stepping one env).
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import tracemalloc

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym

import envs  # noqa: F401


def steps_per_second(env_id: str, seconds: float, **kwargs) -> tuple[float, float]:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(200):  # warm-up (numba compile, caches)
        _, _, te, tr, _ = env.step(env.action_space.sample())
        if te or tr:
            env.reset()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        _, _, te, tr, _ = env.step(env.action_space.sample())
        n += 1
        if te or tr:
            env.reset()
    rate = n / (time.perf_counter() - t0)
    return rate, rate * env.unwrapped.dt


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args()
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
    rows.append(("RodJump-v0", *steps_per_second("RodJump-v0", args.seconds)))
    ref = rows[0][1] if rows[0][0] == "Hopper-v5" else None
    print(f"{'env':<12} {'steps/s':>10} {'real-time x':>12} {'vs Hopper':>10}")
    for name, rate, rtf in rows:
        rel = f"{rate / ref:9.2f}x" if ref else "      n/a"
        print(f"{name:<12} {rate:10.0f} {rtf:12.1f} {rel}")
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
