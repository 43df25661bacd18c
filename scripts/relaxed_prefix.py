"""What relaxing first is worth to a trained policy: its jump after k control steps with every
excitation at zero from the true start, for several k.

    python scripts/relaxed_prefix.py RUN [RUN ...] [--steps 0 10 20 30 40]

For each run (a run or pretrained folder; its best model, deterministic) the episode begins
with ``k`` relaxed steps, then the policy acts to the end.  If a longer prefix gives a higher
jump, the policy's own greedy improvement at the start is to relax: an agent that pushes at
once there has failed its own objective along a path of one-step changes, not only across a
valley.  A prefix that ends the episode (a collapse) gives no row.  Jump-v0 and AnkleJump-v0
(the lower bound of the agents' action box is excitation 0 under either action map).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

STEPS = (0, 5, 10, 20, 30, 40, 50)


def after_prefix(run: Path, steps: list[int]) -> tuple[str, list[tuple[int, dict]]]:
    """The config name and, per prefix length, the episode's last info (or None)."""
    from agents.env_factory import evaluation_env
    from agents.evaluate import agent_steps, load_agent

    model, cfg, vecnorm = load_agent(run)
    env = evaluation_env(cfg)
    relax = env.action_space.low.copy()
    rows = []
    for k in steps:
        obs, info = env.reset(seed=0)
        ended = False
        for _ in range(k):
            obs, _, term, trunc, info = env.step(relax)
            ended = term or trunc
            if ended:
                break
        if not ended:
            for _, _, info in agent_steps(model, vecnorm, env, obs):  # noqa: B007 (the last)
                pass
        rows.append((k, None if ended else info))
    return cfg["config_name"], rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--steps", nargs="+", type=int, default=list(STEPS), help="prefix lengths")
    args = ap.parse_args(argv)
    if any(k < 0 for k in args.steps):
        raise SystemExit(f"--steps must be >= 0, got {args.steps}")
    print("| run | config | relaxed steps | % of optimum | lift-off (s) |")
    print("|---|---|---|---|---|")
    for run in args.runs:
        config, rows = after_prefix(run, args.steps)
        for k, info in rows:
            if info is None:
                print(f"| {run.name} | {config} | {k} | (the prefix ends the episode) | - |")
                continue
            lift = info.get("lift_off_time")
            lift = "-" if lift is None else f"{lift:.3f}"
            print(f"| {run.name} | {config} | {k} | {100 * info['fraction_of_optimal']:.1f} | "
                  f"{lift} |")  # fmt: skip


if __name__ == "__main__":
    main()
