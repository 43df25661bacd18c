"""What a PPO policy's exploration reaches: its stochastic episodes from the true start under
white noise (SB3's, independent at every step) and under pink noise (``agents.pink_noise``),
the same policy, the same per-step Gaussian, the same number of seeded episodes.

    python scripts/exploration_reach.py RUN [RUN ...] [--checkpoint STEPS] [--episodes N]

For each run (its best model, or its checkpoint at ``STEPS`` env steps) and each noise, the
table gives the share of episodes that sink at least ``DEEP_SINK_M`` in H (the optimum of
Jump-v0 sinks 14.3 cm), the mean sink, the median lift-off time, the mean and best jump height
as a percentage of the shipped optimum, and the share of episodes higher than the policy's own
deterministic episode.  A countermovement the rollouts never draw is one PPO cannot learn:
its gradient only sees the episodes it samples.

Everything is seeded (episode ``i`` of every run and noise draws from seed ``i``).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

DEEP_SINK_M = 0.05  # a sink of 5 cm: beyond every quick push (0-1 cm), a third of the optimum's
NOISES = ("white", "pink")


def _noise(kind: str, action_dim: int, seq_len: int, seed: int):
    """A function of no argument giving the next step's standard Gaussian noise."""
    rng = np.random.default_rng(seed)
    if kind == "white":
        return lambda: rng.standard_normal(action_dim)
    from pink.cnrl import ColoredNoiseProcess

    from agents.pink_noise import PINK_BETA

    process = ColoredNoiseProcess(beta=PINK_BETA, size=(action_dim, seq_len), rng=rng)
    return process.sample


def episode(model, norm, env, draw=None) -> dict:
    """One episode from the true start: the mean action if ``draw`` is None, else the mean plus
    the policy's std times ``draw()``, clipped to the action box as SB3's PPO clips it."""
    import torch

    obs, info = env.reset(seed=0)
    h_start = h_min = info["height_function"]
    low, high = env.action_space.low, env.action_space.high
    while True:
        o = norm.normalize_obs(obs[None]) if norm is not None else obs[None]
        with torch.no_grad():
            dist = model.policy.get_distribution(torch.as_tensor(o, dtype=torch.float32))
        mean = dist.distribution.mean.numpy()[0]
        action = mean if draw is None else mean + dist.distribution.stddev.numpy()[0] * draw()
        obs, _, term, trunc, info = env.step(np.clip(action, low, high).astype(np.float32))
        h_min = min(h_min, info["height_function"])
        if term or trunc:
            return {
                "sink": h_start - h_min,
                "lift_off": info.get("lift_off_time"),
                "fraction": info["fraction_of_optimal"],
            }


def reach(run: Path, checkpoint: int | None, episodes: int) -> list[list[str]]:
    """The table's rows of one run: one per noise."""
    import gymnasium as gym

    from agents.beta_policy import BetaDistribution
    from agents.env_factory import evaluation_env
    from agents.evaluate import load_agent
    from agents.scoring import episode_steps

    ckpt = None
    if checkpoint is not None:
        ckpt = run / "checkpoints" / f"model_{checkpoint}_steps.zip"
        if not ckpt.exists():
            raise SystemExit(f"{run}: no checkpoint at {checkpoint} steps ({ckpt.name})")
    model, cfg, norm = load_agent(run, checkpoint=ckpt)
    if cfg["algo"] != "ppo" or isinstance(model.policy.action_dist, BetaDistribution):
        raise SystemExit(f"{run}: measures a PPO Gaussian policy; this is {cfg['algo']}'s")
    env = evaluation_env(cfg)
    action_dim = int(np.prod(env.action_space.shape))
    hp = cfg["hyperparams"]
    limit = gym.make(cfg["env_id"], max_episode_steps=-1, **(hp.get("env_kwargs") or {}))
    seq_len = episode_steps(limit)
    own = episode(model, norm, env)["fraction"]
    rows = []
    for kind in NOISES:
        eps = [
            episode(model, norm, env, _noise(kind, action_dim, seq_len, i)) for i in range(episodes)
        ]
        sink = np.array([e["sink"] for e in eps])
        frac = np.array([e["fraction"] for e in eps])
        lifts = [e["lift_off"] for e in eps if e["lift_off"] is not None]
        rows.append(
            [
                run.name,
                cfg["config_name"],
                "best" if checkpoint is None else f"{checkpoint // 1000}k",
                f"{100 * own:.1f}",
                kind,
                f"{100 * np.mean(sink >= DEEP_SINK_M):.1f} %",
                f"{100 * sink.mean():.1f}",
                f"{np.median(lifts):.3f}" if lifts else "-",
                f"{100 * frac.mean():.1f} / {100 * frac.max():.1f}",
                f"{100 * np.mean(frac > own):.1f} %",
            ]
        )
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path, help="run or pretrained folders (PPO)")
    ap.add_argument("--checkpoint", type=int, help="env steps of the checkpoint to load")
    ap.add_argument("--episodes", type=int, default=200, help="stochastic episodes a noise")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        raise SystemExit(f"--episodes must be at least 1, got {args.episodes}")
    head = [
        "run",
        "config",
        "model",
        "deterministic %",
        "noise",
        f"sink >= {100 * DEEP_SINK_M:.0f} cm",
        "mean sink (cm)",
        "median lift-off (s)",
        "% of optimum: mean / best",
        "above deterministic",
    ]
    print("| " + " | ".join(head) + " |\n" + "|---" * len(head) + "|")
    for run in args.runs:
        for row in reach(run, args.checkpoint, args.episodes):
            print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
