"""Rollouts that may begin relaxed, kept in the replay buffer (config key ``passive_lead_in``;
SAC, TQC and CrossQ).

``agents.wrappers.PassiveStarts`` steps a relaxed prefix inside ``reset``: the agent never sees
those steps, so an off-policy critic learns how to push from a sunk state but never what
relaxing *into* it is worth, the step the countermovement begins with.  Here the relaxed steps
are the rollout's own: with probability ``fraction`` an episode's first ``k`` actions (``k``
uniform in ``1 .. round(max_time / dt)``) are replaced by every excitation at zero, and the
replay buffer stores them as taken, so the critic's data hold (sunk state, relax, next state)
transitions along the sink.  Off-policy learning is free to learn from any behaviour; this is
temporally extended exploration with one fixed option, as the ez-greedy of Dabney, Ostrovski &
Barreto (2021) repeats one random action for a random duration.

It enters SB3 as the algorithm's ``action_noise``: SB3 adds the noise to the scaled action in
[-1, 1], clips to the box and stores the result, so a noise of ``-2`` gives the box's lower
bound, which every action map (``agents.scoring.ACTION_MAPS``) sends to excitation 0.  SB3
resets the noise at each episode's end, where the next episode's ``k`` is drawn.  Evaluation
never uses it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.noise import ActionNoise, VectorizedActionNoise

PUSH_TO_LOWER_BOUND = -2.0  # added to a scaled action in [-1, 1]: clipped to -1, excitation 0


class PassiveLeadIn(ActionNoise):
    """The action noise of one env: ``-2`` (relax) for the first ``k`` steps of the episodes
    drawn, ``0`` otherwise."""

    def __init__(self, action_dim: int, fraction: float, max_steps: int, rng: np.random.Generator):
        super().__init__()
        self.action_dim, self.fraction, self.max_steps = action_dim, fraction, max_steps
        self._rng = rng
        self._left = 0
        self.reset()

    def reset(self) -> None:
        relaxed = self._rng.random() < self.fraction
        self._left = int(self._rng.integers(1, self.max_steps + 1)) if relaxed else 0

    def __call__(self) -> np.ndarray:
        if self._left > 0:
            self._left -= 1
            return np.full(self.action_dim, PUSH_TO_LOWER_BOUND, dtype=np.float32)
        return np.zeros(self.action_dim, dtype=np.float32)


def check_passive_lead_in(algo: str, cfg: dict[str, Any]) -> None:
    """``passive_lead_in``: absent, or {fraction in [0, 1], max_time in [dt, 1] s} for an
    off-policy algorithm on a muscle-driven jumper (Jump-v0, JumpLand-v0, AnkleJump-v0), whose
    lower action bound is excitation 0."""
    from agents.config import OFF_POLICY

    spec = cfg.get("passive_lead_in")
    if spec is None:
        return
    if algo not in OFF_POLICY:
        raise ValueError(f"passive_lead_in is an off-policy action noise; the algo is {algo!r}")
    if not isinstance(spec, dict) or set(spec) != {"fraction", "max_time"}:
        raise ValueError(f"passive_lead_in must be {{fraction, max_time}}, got {spec!r}")
    if cfg["base_env"] not in ("Jump-v0", "JumpLand-v0", "AnkleJump-v0"):
        raise ValueError(f"passive_lead_in relaxes muscles; {cfg['base_env']!r} has none")
    fraction, max_time = spec["fraction"], spec["max_time"]
    for name, value in (("fraction", fraction), ("max_time", max_time)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"passive_lead_in {name} must be a number, got {value!r}")
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"passive_lead_in fraction must lie in [0, 1], got {fraction!r}")
    lead_in_steps(cfg)


def lead_in_steps(cfg: dict[str, Any]) -> int:
    """The longest lead-in in control steps (``agents.wrappers.relaxed_steps``)."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the ids)
    from agents.wrappers import relaxed_steps

    env = gym.make(cfg["base_env"], **(cfg.get("env_kwargs") or {}))
    try:
        return relaxed_steps(env, cfg["passive_lead_in"]["max_time"])
    finally:
        env.close()


def install_passive_lead_in(model, cfg: dict[str, Any], seed: int, steps_done: int) -> None:
    """Set ``model.action_noise`` to the config's lead-ins, one per env, each seeded by the
    run's seed, the steps already done and its index, so that a resumed run draws the same."""
    fraction = float(cfg["passive_lead_in"]["fraction"])
    args = (int(np.prod(model.action_space.shape)), fraction, lead_in_steps(cfg))
    noises = [
        PassiveLeadIn(*args, np.random.default_rng([seed, steps_done, i]))
        for i in range(model.n_envs)
    ]
    if model.n_envs == 1:
        model.action_noise = noises[0]
    else:
        vectorized = VectorizedActionNoise(noises[0], model.n_envs)
        vectorized.noises = noises
        model.action_noise = vectorized
