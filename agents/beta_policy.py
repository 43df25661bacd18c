"""A Beta-distribution policy for PPO (config key ``policy: BetaMlpPolicy``).

Chou, Maturana & Scherer (2017), "Improving stochastic policy gradients in continuous control
with deep reinforcement learning using the Beta distribution" (ICML): on a bounded action box
a Gaussian policy puts mass outside the box, which the env clips.  Its mean can then drift past
the bound, where every sample clips to the same action and an entropy bonus, which rewards the
Gaussian's width, no longer buys any exploration: on Jump-v0 and AnkleJump-v0 the held bonus
kept the standard deviations at 0.5-1.6 while 74-96 % of the samples were clipped
(``scripts/action_saturation.py``; docs/rl-exploration.md).  A Beta distribution lives on the
box itself, so its entropy is the entropy of the actions the env receives, and no sample is
ever clipped.

Each action dimension is Beta(alpha, beta) on [low, high] of the action space, with alpha =
1 + softplus(a) and beta = 1 + softplus(b) from the policy network (Chou et al.'s choice: both
above 1, so the density is unimodal and vanishes at the bounds).  The deterministic action is
the mode, (alpha - 1) / (alpha + beta - 2), as SB3's Gaussian's is its mean; it reaches a
bound as one of the two parameters falls to 1, so a bang-bang excitation is reachable.

Measured (docs/rl-exploration.md): it did not help.  Every Jump-v0 seed still pushes at once,
and the excitations it sends are no more spread than the clipped Gaussian's were.
"""

from __future__ import annotations

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.distributions import Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from torch import nn
from torch.nn import functional as F

# Samples are kept this far inside the unit interval: the Beta log-density at 0 or 1 is
# -inf for alpha, beta > 1, and float32 samples can round to the bounds.
UNIT_MARGIN = 1e-6


class BetaDistribution(Distribution):
    """Independent Beta(alpha, beta) per action dimension, scaled to [low, high]."""

    def __init__(self, action_dim: int, low: np.ndarray, high: np.ndarray):
        super().__init__()
        self.action_dim = action_dim
        self.low = th.as_tensor(low, dtype=th.float32)
        self.width = th.as_tensor(high - low, dtype=th.float32)

    def proba_distribution_net(self, latent_dim: int) -> nn.Module:
        """The layer from the policy's latent to (a, b) of every action dimension."""
        return nn.Linear(latent_dim, 2 * self.action_dim)

    def proba_distribution(self, params: th.Tensor) -> BetaDistribution:
        a, b = th.chunk(params, 2, dim=-1)
        self.low, self.width = self.low.to(params.device), self.width.to(params.device)
        # alpha - 1 and beta - 1 kept apart: in float32, 1 + softplus(x) is exactly 1 for
        # x < -16.6, and the mode's (alpha - 1) / (alpha + beta - 2) would then be 0 / 0.
        self.alpha_less_1, self.beta_less_1 = F.softplus(a), F.softplus(b)
        self.distribution = th.distributions.Beta(1.0 + self.alpha_less_1, 1.0 + self.beta_less_1)
        return self

    def _to_box(self, unit: th.Tensor) -> th.Tensor:
        return self.low + self.width * unit

    def _to_unit(self, actions: th.Tensor) -> th.Tensor:
        unit = (actions - self.low) / self.width
        return unit.clamp(UNIT_MARGIN, 1.0 - UNIT_MARGIN)

    def log_prob(self, actions: th.Tensor) -> th.Tensor:
        density = self.distribution.log_prob(self._to_unit(actions)).sum(dim=-1)
        return density - th.log(self.width).sum()

    def entropy(self) -> th.Tensor:
        return self.distribution.entropy().sum(dim=-1) + th.log(self.width).sum()

    def sample(self) -> th.Tensor:
        unit = self.distribution.sample().clamp(UNIT_MARGIN, 1.0 - UNIT_MARGIN)
        return self._to_box(unit)

    def mode(self) -> th.Tensor:
        a, b = self.alpha_less_1, self.beta_less_1
        total = a + b
        # Where both underflow to 0 the Beta is uniform and has no mode: take the middle.
        unit = th.where(total > 0, a / total.clamp_min(th.finfo(total.dtype).tiny), 0.5)
        return self._to_box(unit)

    def actions_from_params(self, params: th.Tensor, deterministic: bool = False) -> th.Tensor:
        self.proba_distribution(params)
        return self.get_actions(deterministic=deterministic)

    def log_prob_from_params(self, params: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        actions = self.actions_from_params(params)
        return actions, self.log_prob(actions)


class BetaMlpPolicy(ActorCriticPolicy):
    """SB3's actor-critic MLP policy with a Beta distribution on the action box in place of
    the diagonal Gaussian.  Only for a finite ``Box`` action space and without gSDE."""

    def __init__(self, observation_space, action_space, lr_schedule, *args, **kwargs):
        if not (
            isinstance(action_space, spaces.Box)
            and np.all(np.isfinite(action_space.low))
            and np.all(np.isfinite(action_space.high))
        ):
            raise ValueError(f"BetaMlpPolicy needs a bounded Box action space, got {action_space}")
        if kwargs.get("use_sde"):
            raise ValueError("BetaMlpPolicy has no gSDE; set use_sde: false")
        super().__init__(observation_space, action_space, lr_schedule, *args, **kwargs)

    def _build(self, lr_schedule) -> None:
        # SB3 builds the Gaussian's layers; the Beta's replace them, with the same small
        # orthogonal initialisation of the output layer (alpha = beta = 1 + ln 2 at the start).
        super()._build(lr_schedule)
        low, high = self.action_space.low, self.action_space.high
        self.action_dist = BetaDistribution(int(np.prod(self.action_space.shape)), low, high)
        self.action_net = self.action_dist.proba_distribution_net(self.mlp_extractor.latent_dim_pi)
        del self.log_std
        if self.ortho_init:
            self.action_net.apply(lambda module: self.init_weights(module, gain=0.01))
        self.optimizer = self.optimizer_class(
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    def _get_action_dist_from_latent(self, latent_pi: th.Tensor) -> Distribution:
        return self.action_dist.proba_distribution(self.action_net(latent_pi))
