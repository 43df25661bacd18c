"""How the discount factor moves the optimum of the jumping tasks (why the configs use gamma 1).

    python scripts/discount_bias.py

The tasks' objective is the undiscounted return (the rise of H to the apex).  An RL algorithm
maximises the *discounted* return instead; with gamma < 1 a later lift-off is worth less, and
a counter-movement (negative rewards first, larger positive ones later) even more so.  This
script prints the discounted return of fixed policies:

* RodJump-v0 from rest at several start angles: "push at once" (full torque) against the exact
  optimal feedback policy (``optimal.rod.OptimalRodPolicy``: lower to the horizontal first).
  A ratio above 1 means that gamma's objective prefers pushing at once to the optimum.
* Jump-v0: the shipped PPO and SAC models and the bang-bang reference (``optimal/reference``),
  each control step holding ``Reference.held_excitation`` as ``optimal.env_replay.replay`` does.

With ``--runs RUN [RUN ...]`` it prints instead, for trained runs (best models) of Jump-v0,
AnkleJump-v0 or RodJump-v0, each policy's discounted return under the run's own gamma beside
the optimum's from the same start (the rod's: the exact feedback policy): below the
optimum's, the agent failed its own objective (an exploration failure); above it, its
objective prefers what it found (a discount bias).

Everything is deterministic; no training.
"""

from __future__ import annotations

import itertools
import os
import platform
from pathlib import Path

import numpy as np

GAMMAS = (0.99, 0.995, 0.999, 1.0)
ROD_STARTS_RAD = (0.05, 0.1, 0.25, 0.5, 0.8, 1.2, 1.5)
PRETRAINED = Path(__file__).resolve().parents[1] / "agents" / "pretrained"


def _gamma_header(other_columns: int) -> str:
    head = " | ".join(f"gamma {g}" for g in GAMMAS) + " |\n"
    return head + "|" + "---|" * (other_columns + len(GAMMAS))


def discounted(rewards: list[float], gamma: float) -> float:
    return float(sum(r * gamma**t for t, r in enumerate(rewards)))


def _episode(env, policy, options=None) -> tuple[list[float], dict]:
    obs, info = env.reset(seed=0, options=options)
    rewards = []
    while True:
        obs, r, term, trunc, info = env.step(policy(obs))
        rewards.append(float(r))
        if term or trunc:
            return rewards, info


def rod_table() -> None:
    from envs.rod.env import RodJumpEnv

    env = RodJumpEnv()
    optimal = _reference_policy(env)

    def push(obs):
        return np.ones(1, dtype=np.float32)

    print("RodJump-v0 from rest: discounted return of 'push at once' / that of the optimum")
    print("| start (rad) | push / optimum, undiscounted | " + _gamma_header(2))
    for th0 in ROD_STARTS_RAD:
        rp, _ = _episode(env, push, {"angle": th0})
        ro, _ = _episode(env, optimal, {"angle": th0})
        cells = []
        for g in GAMMAS:
            dp, do = discounted(rp, g), discounted(ro, g)
            cells.append(f"{dp / do:.3f}" if do > 0 else f"optimum {do:.3f} m")
        print(f"| {th0:.2f} | {sum(rp):.4f} m / {sum(ro):.4f} m | " + " | ".join(cells) + " |")


def jump_table() -> None:
    from agents.env_factory import evaluation_env
    from agents.evaluate import load_agent
    from envs.jumper.env import JumpEnv
    from optimal.reference import load_reference

    rows = []
    for name in ("Jump-v0-ppo", "Jump-v0-sac"):
        model, cfg, norm = load_agent(PRETRAINED / name)
        env = evaluation_env(cfg)

        def policy(obs, model=model, norm=norm):
            o = norm.normalize_obs(obs[None]) if norm is not None else obs[None]
            return model.predict(o, deterministic=True)[0][0]

        rows.append((f"pretrained {name}", *_episode(env, policy)))
    ref = load_reference()
    env = JumpEnv()

    def bang_bang(obs):
        return ref.held_excitation(env.sim.time, env.dt)

    rows.append(("bang-bang reference", *_episode(env, bang_bang)))
    print("\nJump-v0: discounted return (m) of each policy")
    print(
        "| policy | jump height (m) | lift-off (s) | countermovement (cm) | steps | "
        + _gamma_header(5)
    )
    for name, rewards, info in rows:
        depth = _countermovement(rewards)
        cells = [
            f"{info['jump_height']:.4f}",
            f"{info['lift_off_time']:.3f}",
            f"{depth * 100:.1f}",
            str(len(rewards)),
        ]
        cells += [f"{discounted(rewards, g):.4f}" for g in GAMMAS]
        print(f"| {name} | " + " | ".join(cells) + " |")


def _countermovement(rewards: list[float]) -> float:
    """The dense rewards sum to H - H(start): their lowest partial sum is the countermovement."""
    return max(0.0, -float(np.min(np.cumsum(rewards))))


def _reference_policy(env):
    """The env's optimum as a policy: for RodJump-v0 the exact feedback policy
    (``optimal.rod.OptimalRodPolicy``), otherwise the shipped optimum's excitation held over
    each control step, the steps counted from the first call (one episode)."""
    from agents.wrappers import reference_of
    from envs.rod.env import RodJumpEnv
    from optimal.rod import OptimalRodPolicy

    if isinstance(env.unwrapped, RodJumpEnv):
        rod = OptimalRodPolicy(env.unwrapped.sim.params)
        return lambda obs: np.array([rod(float(obs[0]), float(obs[1]))], dtype=np.float32)
    ref, dt, shape = reference_of(env.unwrapped), env.unwrapped.dt, env.action_space.shape
    steps = itertools.count()

    def optimum(obs):
        return np.asarray(ref.held_excitation(next(steps) * dt, dt), np.float32).reshape(shape)

    return optimum


def run_table(run_dirs: list[Path]) -> set[float]:
    """Each run's best policy against the shipped optimum, under the run's own gamma; the
    runs' control steps (s)."""
    import gymnasium as gym

    import envs  # noqa: F401
    from agents.env_factory import evaluation_env
    from agents.evaluate import load_agent

    print(
        "| run | config | gamma | jump height (m) | % of optimum | lift-off (s) | "
        "countermovement (cm) | return, own gamma: policy | optimum | verdict |\n"
        + "|---" * 10
        + "|"
    )
    control_steps: set[float] = set()
    for run in run_dirs:
        model, cfg, norm = load_agent(Path(run))
        hp = cfg["hyperparams"]
        gamma = float(hp.get("gamma", 0.99))

        def policy(obs, model=model, norm=norm):
            o = norm.normalize_obs(obs[None]) if norm is not None else obs[None]
            return model.predict(o, deterministic=True)[0][0]

        rp, info = _episode(evaluation_env(cfg), policy)
        env = gym.make(cfg["env_id"], max_episode_steps=-1, **(hp.get("env_kwargs") or {}))
        ro, _ = _episode(env, _reference_policy(env))
        dp, do = discounted(rp, gamma), discounted(ro, gamma)
        verdict = "fails its own objective" if dp < do else "its objective prefers it"
        lift = info.get("lift_off_time")
        cells = [
            Path(run).name,
            cfg["config_name"],
            f"{gamma:g}",
            f"{info['height']:.4f}",
            f"{100 * info['fraction_of_optimal']:.1f}",
            f"{lift:.3f}" if lift is not None else "-",
            f"{100 * _countermovement(rp):.1f} (optimum {100 * _countermovement(ro):.1f})",
            f"{dp:.4f}",
            f"{do:.4f}",
            verdict,
        ]
        print("| " + " | ".join(cells) + " |")
        control_steps.add(float(env.unwrapped.dt))
    return control_steps


def main(argv: list[str] | None = None) -> None:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", nargs="+", type=Path, help="trained runs to compare with the optimum")
    args = ap.parse_args(argv)
    control_steps = {0.01}
    if args.runs:
        control_steps = run_table(args.runs)
    else:
        rod_table()
        jump_table()
    steps = ", ".join(f"{dt:g}" for dt in sorted(control_steps))
    print(f"\n(control step {steps} s; machine: {platform.machine()}, {os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
