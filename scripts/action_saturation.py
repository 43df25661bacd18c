"""How much exploration a trained PPO policy has left: the share of its Gaussian samples that
fall outside the action box and are clipped, and the spread of the excitations the env
receives, along its own deterministic episode.

    python scripts/action_saturation.py RUN [RUN ...]

SB3's PPO samples a ~ N(mu(s), sigma) and clips a to the box [-1, 1] before the env maps it
to an excitation in [0, 1].  Once |mu| is a few sigma past a bound, almost every sample is
clipped to the same excitation (u = 0 or 1): the policy explores no more there, whatever its
sigma.  For each run (a run or pretrained folder; its best model) the table gives sigma and,
over the steps of the deterministic episode from the true start, the mean and the lowest
probability that a sample is clipped, for the first action dimension and averaged over all,
and the standard deviation of the excitation sent to the env (the sample clipped and mapped to
[0, 1]; ``SPREAD_DRAWS`` draws a step), averaged over the steps and the action dimensions.  A
Beta policy (``policy: BetaMlpPolicy``) samples on the box itself: it never clips, and its
spread is the measure to compare.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

SPREAD_DRAWS = 2000  # samples a step for the spread of the excitation sent (seeded)


def clipped_share(run: Path) -> dict:
    """sigma and the per-step probability of a clipped sample along the deterministic episode."""
    import torch
    from scipy.stats import norm as gaussian

    from agents.beta_policy import BetaDistribution
    from agents.env_factory import evaluation_env
    from agents.evaluate import agent_steps, load_agent

    model, cfg, vecnorm = load_agent(run)
    if cfg["algo"] != "ppo":
        raise SystemExit(f"{run}: a {cfg['algo']} run; this measures PPO's clipped Gaussian")
    env = evaluation_env(cfg)
    obs, _ = env.reset(seed=0)
    torch.manual_seed(0)
    p, means, spread = [], [], []
    for o, _, _, info in agent_steps(model, vecnorm, env, obs):  # noqa: B007 (the last is returned)
        o = torch.as_tensor(o, dtype=torch.float32)
        with torch.no_grad():
            dist = model.policy.get_distribution(o)
            if isinstance(dist, BetaDistribution):  # its mean and std on the box; never clipped
                mu = dist._to_box(dist.distribution.mean).numpy().ravel()
                sigma = (dist.width * dist.distribution.stddev).numpy().ravel()
                p.append(np.zeros_like(mu))
            else:
                mu = dist.distribution.mean.numpy().ravel()
                sigma = dist.distribution.stddev.numpy().ravel()
                p.append(gaussian.cdf(-1.0, mu, sigma) + gaussian.sf(1.0, mu, sigma))
            # (the policy's distribution object is reused: read it before drawing the batch)
            draws = model.policy.get_distribution(o.repeat(SPREAD_DRAWS, 1)).sample()
        sent = (draws.clamp(-1.0, 1.0).numpy() + 1.0) / 2.0  # the excitation the env receives
        spread.append(sent.std(axis=0))
        means.append(mu)
    return {
        "config": cfg["config_name"],
        "sigma": sigma,
        "mu": np.array(means),
        "p": np.array(p),
        "spread": np.array(spread),
        "info": info,
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    args = ap.parse_args(argv)
    print("| run | config | % of optimum | steps | sigma (first; range) | clipped, mean over "
          "steps (first; all) | clipped, lowest step (first) | excitation std, mean |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for run in args.runs:
        r = clipped_share(run)
        s, p = r["sigma"], r["p"]
        print(f"| {run.name} | {r['config']} | {100 * r['info']['fraction_of_optimal']:.1f} | "
              f"{len(p)} | {s[0]:.3f}; {s.min():.3f}-{s.max():.3f} | {100 * p[:, 0].mean():.1f} "
              f"%; {100 * p.mean():.1f} % | {100 * p[:, 0].min():.2f} % | "
              f"{r['spread'].mean():.3f} |")  # fmt: skip


if __name__ == "__main__":
    main()
