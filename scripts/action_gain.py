"""Whether a trained policy falls short of the optimum because its actions stop short of the
box's bounds: its score with every action scaled by a gain k and clipped to [-1, 1].

    python scripts/action_gain.py RUN [RUN ...] [--gains 1 1.02 1.05 1.1] [--start-angles 32]

For each run (a run or pretrained folder; its best model, deterministic) the policy's action
``a`` is replaced by ``clip(k a, -1, 1)`` before the run's action map.  A bang-bang optimum
lives on the bounds, which a tanh-squashed policy (SAC, TQC, CrossQ) reaches only as its mean
goes to infinity: if a gain a little above 1 recovers the shortfall, the policy had found the
movement and lost the points to the squash.  Random-start runs (RodJump-v0) are scored over
``--start-angles`` evenly spaced starts of their range, others from their fixed start.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

GAINS = (1.0, 1.02, 1.05, 1.1)


class GainedPolicy:
    """A trained model whose every action is scaled by ``gain`` and clipped to [-1, 1]."""

    def __init__(self, model, gain: float) -> None:
        self.model, self.gain = model, float(gain)

    def predict(self, obs, deterministic: bool = True):
        action, state = self.model.predict(obs, deterministic=deterministic)
        return np.clip(self.gain * action, -1.0, 1.0), state


def gained_scores(run: Path, gains: list[float], start_angles: int) -> tuple[str, list[list]]:
    """The config name and, per gain, the % of the optimum from each start."""
    from agents.env_factory import evaluation_env
    from agents.evaluate import load_agent, run_episode, start_angle_grid, starts_vary

    model, cfg, vecnorm = load_agent(run)
    env = evaluation_env(cfg)
    options = [None]
    if starts_vary(cfg) and cfg["env_id"] == "RodJump-v0":
        options = [{"angle": a} for a in start_angle_grid(cfg, start_angles)]
    scores = []
    for k in gains:
        policy = GainedPolicy(model, k)
        scores.append(
            [100 * run_episode(policy, vecnorm, env, 0, options=o)["fraction_of_optimal"]
             for o in options]
        )  # fmt: skip
    env.close()
    return cfg["config_name"], scores


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--gains", nargs="+", type=float, default=list(GAINS))
    ap.add_argument("--start-angles", type=int, default=32, help="starts of a random-start run")
    args = ap.parse_args(argv)
    if any(not k > 0 for k in args.gains):
        raise SystemExit(f"--gains must be > 0, got {args.gains}")
    if args.start_angles < 1:
        raise SystemExit(f"--start-angles must be >= 1, got {args.start_angles}")
    print("| run | config | gain | % of optimum (mean) | worst start |")
    print("|---|---|---|---|---|")
    for run in args.runs:
        config, scores = gained_scores(run, args.gains, args.start_angles)
        for k, s in zip(args.gains, scores, strict=True):
            print(f"| {run.name} | {config} | {k:g} | {np.mean(s):.2f} | {min(s):.2f} |")


if __name__ == "__main__":
    main()
