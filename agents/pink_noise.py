"""Pink exploration noise for the rollouts of PPO and the off-policy algorithms (config key
``pink_noise: true``).

Eberhard, Hollenstein, Pinneri & Martius (2023), "Pink noise is all you need: colored noise
exploration in deep reinforcement learning" (ICLR): the policy's Gaussian samples are drawn
with noise whose power falls as 1/f along the episode instead of independently at every step,
so that a deviation can last for tens of control steps, as relaxing before a countermovement
does, and still reach every step's scale.  The noise process is the paper's own package
(pink-noise-rl, ``pink.cnrl.ColoredNoiseProcess``); this module is where it enters SB3.

Only the rollout's samples are pink.  SAC, TQC and CrossQ draw their training samples (the
actor's loss, the next actions of the critic's target) through ``log_prob_from_params``; those
stay white and independent across the batch, so the losses are the algorithm's own.  (The
package's ``PinkNoiseDist`` draws one pink vector for a whole training batch there as well, and
its training draws advance the rollout's noise sequence.)  The deterministic action, which
evaluation and the saved model use, is the mean, as without it.

PPO (Hollenstein, Martius & Piater 2024, "Colored noise in PPO", AAAI): the rollout's Gaussian
samples are drawn the same way, and the log-probability PPO stores and its ratio recomputes is
the policy's own per-step Gaussian density of the action taken, as in that paper; the training
epochs draw no samples.  Their best noise colour on average was 0.5; the one here is pink,
for the reason above.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.distributions import (
    DiagGaussianDistribution,
    SquashedDiagGaussianDistribution,
)

PINK_BETA = 1.0  # the power-law exponent of pink noise, PSD ~ 1/f^beta (Eberhard et al. 2023)


class _PinkSequences:
    """One pink noise sequence per env and action dimension, each ``seq_len`` control steps
    long (then a new one starts); a draw is one step of every sequence."""

    def __init__(self, action_dim: int, n_envs: int, seq_len: int, rng: np.random.Generator):
        from pink.cnrl import ColoredNoiseProcess

        self.n_envs = n_envs
        self.process = ColoredNoiseProcess(
            beta=PINK_BETA, size=(n_envs, action_dim, seq_len), rng=rng
        )

    def draw(self, like: th.Tensor) -> th.Tensor:
        """The next step's noise for a rollout batch shaped as ``like`` (one row an env)."""
        if like.shape[0] != self.n_envs:
            raise ValueError(
                f"pink rollout noise is drawn for {self.n_envs} envs, got a batch of "
                f"{like.shape[0]} observations"
            )
        return th.as_tensor(self.process.sample(), dtype=like.dtype)


class PinkRolloutNoise(SquashedDiagGaussianDistribution):
    """SAC's tanh-squashed Gaussian, its rollout samples driven by ``_PinkSequences``."""

    def __init__(self, action_dim: int, n_envs: int, seq_len: int, rng: np.random.Generator):
        super().__init__(action_dim)
        self.sequences = _PinkSequences(action_dim, n_envs, seq_len, rng)
        self.process = self.sequences.process

    def actions_from_params(
        self, mean_actions: th.Tensor, log_std: th.Tensor, deterministic: bool = False
    ) -> th.Tensor:
        self.proba_distribution(mean_actions, log_std)
        if deterministic:
            return self.mode()
        noise = self.sequences.draw(mean_actions)
        self.gaussian_actions = self.distribution.mean + self.distribution.stddev * noise
        return th.tanh(self.gaussian_actions)

    def log_prob_from_params(
        self, mean_actions: th.Tensor, log_std: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor]:
        self.proba_distribution(mean_actions, log_std)
        actions = super().sample()  # white, reparameterised: the training losses' own samples
        return actions, self.log_prob(actions, self.gaussian_actions)


class PinkGaussianRollout(DiagGaussianDistribution):
    """PPO's Gaussian, its rollout samples (``sample``, which the rollout's forward pass
    draws) driven by ``_PinkSequences``; ``log_prob``, ``entropy`` and ``mode`` are the
    Gaussian's own."""

    def __init__(self, action_dim: int, n_envs: int, seq_len: int, rng: np.random.Generator):
        super().__init__(action_dim)
        self.sequences = _PinkSequences(action_dim, n_envs, seq_len, rng)
        self.process = self.sequences.process

    def sample(self) -> th.Tensor:
        mean = self.distribution.mean
        return mean + self.distribution.stddev * self.sequences.draw(mean)


def check_pink_noise(cfg: dict[str, Any]) -> None:
    """``pink_noise``: absent, or a bool; true only for a Gaussian policy without gSDE (every
    algorithm of ``agents.config.ALGOS`` has one)."""
    from agents.config import BETA_POLICY

    value = cfg.get("pink_noise", False)
    if not isinstance(value, bool):
        raise ValueError(f"pink_noise must be true or false, got {value!r}")
    if not value:
        return
    if cfg.get("policy") == BETA_POLICY:
        raise ValueError(f"pink_noise drives a Gaussian; policy {BETA_POLICY!r} is a Beta")
    if cfg.get("use_sde"):
        raise ValueError("pink_noise and use_sde both set the exploration noise; choose one")


def install_pink_noise(model, cfg: dict[str, Any], seed: int, steps_done: int) -> None:
    """Give ``model``'s actor pink rollout noise, one sequence an episode long (the env's time
    limit in control steps, Eberhard et al.'s choice), seeded by the run's seed and the steps
    already done, so that a resumed run draws the same noise on every rerun."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the ids)
    from agents.scoring import episode_steps

    env = gym.make(cfg["base_env"], max_episode_steps=-1, **(cfg.get("env_kwargs") or {}))
    seq_len = episode_steps(env)
    env.close()
    args = (
        int(np.prod(model.action_space.shape)),
        model.n_envs,
        seq_len,
        np.random.default_rng([seed, steps_done]),
    )
    if hasattr(model.policy, "actor"):  # SAC, TQC, CrossQ
        model.policy.actor.action_dist = PinkRolloutNoise(*args)
    else:  # PPO
        model.policy.action_dist = PinkGaussianRollout(*args)
