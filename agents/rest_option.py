"""A rest option beside the actor (config key ``rest_option: true``; SAC, TQC and CrossQ on
the muscle-driven jumpers): the policy rests, every excitation 0, wherever its own critic
values resting above the actor's action, in training rollouts and in evaluation alike.
``rest_option: bootstrap`` (SAC and TQC) makes the critic's targets follow the option too.

Why: at 30 ms control steps SAC's critic rated relaxing first above the actor's own first
action in two seeds of three, and the actor, a gradient step on the critic at its own action,
never got there: Q over the eight excitations is not concave between pushing and resting
(docs/rl-exploration.md, ``scripts/relaxed_prefix.py --critic``).  Comparing the critic at two
candidates is the smallest case of maximising Q over actions by search, as QT-Opt
(Kalashnikov et al. 2018) does with the cross-entropy method.  Rest is the lower bound of the
agents' [-1, 1] box, excitation 0 under every action map (``agents.scoring.ACTION_MAPS``).

The option lives in the policy's ``_predict``, which SB3 calls for rollouts (then adds any
action noise, e.g. a relaxed lead-in) and for ``predict``; the actor's loss is SB3's own, so
the actor keeps learning the best action near its own.  It is not saved in the model file:
``agents.train`` and ``agents.evaluate`` install it from the run's config.

Why ``bootstrap``: with the option in the rollouts only, the critic's target at the next state
is the actor's action there, so its value of resting is that of resting once and then pushing,
never of the longer rest the option then takes; after 0.21 s relaxed the shipped Jump-v0 SAC
rated resting 0.034 m below what resting returned, and stopped.  With ``bootstrap`` the next
action of every target is chosen as the rollouts choose it (rest where the online critic
values it above the actor's sample, with no entropy term for that deterministic choice) and
valued by the target critic, as Double Q-learning (van Hasselt et al. 2016) selects with one
network and evaluates with the other.  It paid only with one-step targets: under SB3's
n-step returns the first n - 1 rewards are the behaviour's, and the critic stayed 0.04 below
its own backup of resting (docs/rl-exploration.md, "the critic's targets at rest").
"""

from __future__ import annotations

from typing import Any

REST_ENVS = ("Jump-v0", "JumpLand-v0", "AnkleJump-v0")
BOOTSTRAP = "bootstrap"
# CrossQ has no target critic, and its critic's batch normalisation runs over the current and
# next states in one pass: another pass inside its target would shift the running statistics.
BOOTSTRAP_ALGOS = ("sac", "tqc")


def check_rest_option(algo: str, cfg: dict[str, Any]) -> None:
    """``rest_option``: absent, or true or false for an off-policy algorithm on a
    muscle-driven jumper."""
    from agents.config import OFF_POLICY

    flag = cfg.get("rest_option")
    if flag is None:
        return
    if not isinstance(flag, bool) and flag != BOOTSTRAP:
        raise ValueError(f"rest_option must be true, false or {BOOTSTRAP!r}, got {flag!r}")
    if flag and algo not in OFF_POLICY:
        raise ValueError(f"rest_option compares critic values; the algo is {algo!r}")
    if flag == BOOTSTRAP and algo not in BOOTSTRAP_ALGOS:
        raise ValueError(
            f"rest_option {BOOTSTRAP!r} needs a target critic beside the online one "
            f"({', '.join(BOOTSTRAP_ALGOS)}); the algo is {algo!r}"
        )
    if flag and cfg["base_env"] not in REST_ENVS:
        raise ValueError(f"rest_option relaxes muscles; {cfg['base_env']!r} has none")


def critic_values(policy, obs, actions):
    """The value the actor of an SB3 SAC, TQC or CrossQ policy maximises, (batch,): SAC and
    CrossQ the lower of their critics, TQC the mean of its quantiles."""
    import torch as th

    q = policy.critic(obs, actions)
    if isinstance(q, (tuple, list)):  # SAC, CrossQ: (batch, 1) per critic
        return th.cat(q, dim=1).min(dim=1).values
    return q.mean(dim=(1, 2))  # TQC: (batch, critics, quantiles)


def rest_where_better(policy, obs, actions):
    """Rest (the box's lower bound, shaped as ``actions``) and, per row, whether the policy's
    critic values it above ``actions``: the option's one choice, in rollouts and targets."""
    import torch as th

    rest = th.full_like(actions, -1.0)
    return rest, critic_values(policy, obs, rest) > critic_values(policy, obs, actions)


def install_rest_option(model) -> None:
    """Make ``model``'s policy rest wherever its critic values rest above the actor's action
    (deterministic or sampled, as SB3 asks)."""
    import torch as th

    policy = model.policy
    actor_predict = policy._predict

    def _predict(observation, deterministic: bool = False):
        action = actor_predict(observation, deterministic=deterministic)
        with th.no_grad():
            rest, better = rest_where_better(policy, observation, action)
        return th.where(better[:, None], rest, action)

    _predict.rest_option = True  # how a test or a caller tells the option is installed
    policy._predict = _predict


def install_rest_targets(model) -> None:
    """Make the critic targets of ``model`` (SAC or TQC) follow the rest option: the actor's
    sampled next action is replaced by rest, with a log-probability of 0, wherever the online
    critic values rest above it.

    SB3's ``train`` asks the actor for the next actions under ``torch.no_grad`` and for the
    actor's and entropy coefficient's losses with gradients on; only the former is changed
    (tests/test_rest_option.py holds SB3 to that)."""
    import torch as th

    policy = model.policy
    actor_log_prob = policy.actor.action_log_prob

    def action_log_prob(obs):
        actions, log_prob = actor_log_prob(obs)
        if th.is_grad_enabled():
            return actions, log_prob
        rest, better = rest_where_better(policy, obs, actions)
        return (
            th.where(better[:, None], rest, actions),
            th.where(better, th.zeros_like(log_prob), log_prob),
        )

    action_log_prob.rest_targets = True
    policy.actor.action_log_prob = action_log_prob
