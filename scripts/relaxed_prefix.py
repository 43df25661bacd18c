"""What relaxing first is worth to a trained policy: its jump after k control steps with every
excitation at zero from the true start, for several k.

    python scripts/relaxed_prefix.py RUN [RUN ...] [--steps 0 10 20 30 40] [--critic]

For each run (a run or pretrained folder; its best model, deterministic) the episode begins
with ``k`` relaxed steps, then the policy acts to the end.  If a longer prefix gives a higher
jump, the policy's own greedy improvement at the start is to relax: an agent that pushes at
once there has failed its own objective along a path of one-step changes, not only across a
valley.  A prefix that ends the episode (a collapse) gives no row.  Jump-v0 and AnkleJump-v0
(the lower bound of the agents' action box is excitation 0 under every action map).

``--critic`` (SAC, TQC, CrossQ) asks the run's critic instead: after ``k`` relaxed steps, its
value of relaxing one step more and of the policy's own action, beside the returns each
actually gives (the rest of the episode's rewards, the policy acting after that step), and
its one-step backup of relaxing: that step's reward plus gamma times its own higher value of
relaxing and of the policy's action at the state that step leads to (the rest option's
choice, ``agents.rest_option``).  A value of relaxing far from its own backup is a critic
that has not fit the one-step Bellman equation there.  The
critic's value is what the actor climbs (SAC and CrossQ: the lower of the two critics; TQC:
the mean of the quantiles), and a soft critic also counts the entropy bonus, small once
``ent_coef`` has fallen.  If the returns rank relaxing first and the critic ranks the
policy's action first, the critic is wrong there; if both rank relaxing first, the actor
failed to follow its critic.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

STEPS = (0, 5, 10, 20, 30, 40, 50)


def after_prefix(run: Path, steps: list[int]) -> tuple[str, list[tuple[int, dict]]]:
    """The config name and, per prefix length, the episode's last info (or None)."""
    from agents.env_factory import evaluation_env
    from agents.evaluate import load_agent

    model, cfg, vecnorm = load_agent(run)
    env = evaluation_env(cfg)
    relax = env.action_space.low.copy()
    rows = []
    for k in steps:
        _, seen, info = _episode(model, vecnorm, env, relax, k)
        rows.append((k, None if seen is None else info))
    return cfg["config_name"], rows


def critic_value(model, obs, action) -> float:
    """The value the actor of an SB3 SAC, TQC or CrossQ maximises at (obs, action)."""
    import torch as th

    from agents.rest_option import critic_values

    model.policy.set_training_mode(False)
    with th.no_grad():
        obs_t, _ = model.policy.obs_to_tensor(obs)
        act_t = th.as_tensor(np.asarray(action, np.float32)[None])
        return float(critic_values(model.policy, obs_t, act_t)[0])


def _episode(model, vecnorm, env, relax, k: int) -> tuple[list[float], np.ndarray | None, dict]:
    """The episode with ``k`` relaxed steps first, then the policy: its rewards, the
    normalised observation after the prefix (None if the prefix ends the episode) and the
    last info."""
    from agents.evaluate import agent_steps

    obs, info = env.reset(seed=0)
    rewards = []
    for _ in range(k):
        obs, r, term, trunc, info = env.step(relax)
        rewards.append(float(r))
        if term or trunc:
            return rewards, None, info
    seen = None
    for o, _, r, info in agent_steps(model, vecnorm, env, obs):  # noqa: B007 (the last info)
        seen = o if seen is None else seen
        rewards.append(r)
    return rewards, seen, info


def critic_rows(run: Path, steps: list[int]) -> tuple[str, list[tuple]]:
    """Per prefix length k: (k, critic's value of relaxing, of the policy's action, its
    one-step backup of relaxing, return after relaxing, return of the policy's action), the
    returns from step k on; None values where a prefix of k or k + 1 steps ends the
    episode."""
    from agents.env_factory import evaluation_env
    from agents.evaluate import load_agent

    model, cfg, vecnorm = load_agent(run)
    if not hasattr(model, "critic"):
        raise SystemExit(f"{run}: --critic needs an off-policy run (SAC, TQC, CrossQ)")
    env = evaluation_env(cfg)
    relax = env.action_space.low.copy()
    rows = []
    for k in steps:
        own, seen, _ = _episode(model, vecnorm, env, relax, k)
        more, after, _ = _episode(model, vecnorm, env, relax, k + 1)
        if seen is None or after is None:
            rows.append((k, None, None, None, None, None))
            continue
        action = model.predict(seen, deterministic=True)[0][0]
        next_action = model.predict(after, deterministic=True)[0][0]
        backup = more[k] + model.gamma * max(
            critic_value(model, after, relax), critic_value(model, after, next_action)
        )
        rows.append((k, critic_value(model, seen, relax), critic_value(model, seen, action),
                     backup, sum(more[k:]), sum(own[k:])))  # fmt: skip
    return cfg["config_name"], rows


def _print_critic(runs: list[Path], steps: list[int]) -> None:
    print("| run | config | relaxed steps | critic: relax | critic: own action | "
          "critic: backup of relax | return: relax | return: own action |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for run in runs:
        config, rows = critic_rows(run, steps)
        for k, *values in rows:
            if values[0] is None:
                print(f"| {run.name} | {config} | {k} | (the prefix ends the episode) | | | | |")
                continue
            print(f"| {run.name} | {config} | {k} | " + " | ".join(f"{v:.4f}" for v in values)
                  + " |")  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--steps", nargs="+", type=int, default=list(STEPS), help="prefix lengths")
    ap.add_argument("--critic", action="store_true", help="the critic's values (off-policy)")
    args = ap.parse_args(argv)
    if any(k < 0 for k in args.steps):
        raise SystemExit(f"--steps must be >= 0, got {args.steps}")
    if args.critic:
        _print_critic(args.runs, args.steps)
        return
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
