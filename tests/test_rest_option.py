"""The rest option (agents.rest_option): the policy rests where its critic values rest above
the actor's action and acts as the actor elsewhere; refused where it does not apply; a run
trains, resumes and is evaluated with it."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import torch as th

from agents.config import check_config, load_config
from agents.rest_option import critic_values, install_rest_option, install_rest_targets

CONFIG = "Jump-v0-pink-rest-option"


def _agent(algo: str = "sac"):
    from stable_baselines3.common.env_util import make_vec_env

    import envs  # noqa: F401
    from agents.config import algo_class
    from agents.scoring import SaturatingAction

    venv = make_vec_env("Jump-v0", n_envs=1, wrapper_class=SaturatingAction)
    return algo_class(algo)("MlpPolicy", venv, seed=0, learning_starts=0)


class _Critic(th.nn.Module):
    """A stand-in critic of two heads whose value is highest at ``best`` (batch, dim)."""

    def __init__(self, best) -> None:
        super().__init__()
        self.best = best

    def set_training_mode(self, mode: bool) -> None:  # as SB3's critics
        self.train(mode)

    def forward(self, obs, actions):
        q = -((actions - self.best(actions)) ** 2).sum(dim=1, keepdim=True)
        return q, q + 1.0


def test_the_policy_rests_exactly_where_its_critic_prefers_rest():
    model = _agent()
    obs = model.env.reset()
    actor_action = model.predict(obs, deterministic=True)[0]
    install_rest_option(model)
    assert model.policy._predict.rest_option
    model.policy.critic = _Critic(lambda a: th.full_like(a, -1.0))
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], -np.ones((1, 8)))
    model.policy.critic = _Critic(lambda a: th.full_like(a, 0.3))  # the actor's side
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], actor_action)
    # Sampled actions (rollouts) go through the same comparison.
    model.policy.critic = _Critic(lambda a: th.full_like(a, -1.0))
    np.testing.assert_array_equal(model.predict(obs, deterministic=False)[0], -np.ones((1, 8)))


def test_the_targets_rest_exactly_where_the_critic_prefers_rest():
    model = _agent()
    obs = th.as_tensor(model.env.reset(), dtype=th.float32).repeat(4, 1)
    install_rest_targets(model)
    log_prob_of = model.policy.actor.action_log_prob
    assert log_prob_of.rest_targets
    model.policy.critic = _Critic(lambda a: th.full_like(a, -1.0))
    with th.no_grad():  # a target: rest, with no entropy term
        actions, log_prob = log_prob_of(obs)
    assert (actions == -1.0).all() and (log_prob == 0.0).all()
    actions, log_prob = log_prob_of(obs)  # the actor's loss: its own samples
    assert (actions > -1.0).all() and log_prob.requires_grad
    model.policy.critic = _Critic(lambda a: a.detach())  # every action as good as rest
    with th.no_grad():
        actions, log_prob = log_prob_of(obs)
    assert (actions > -1.0).all() and (log_prob != 0.0).all()


@pytest.mark.parametrize("algo", ["sac", "tqc"])
def test_sb3_asks_for_next_actions_once_per_gradient_step_without_gradients(monkeypatch, algo):
    """What install_rest_targets relies on in SB3's and sb3-contrib's train: one call under
    no_grad a step."""
    import agents.rest_option as rest_option

    model = _agent(algo)
    model.learn(300)
    install_rest_targets(model)
    calls = []

    def counted(policy, obs, actions):
        calls.append(th.is_grad_enabled())
        return critic_values(policy, obs, actions)

    monkeypatch.setattr(rest_option, "critic_values", counted)
    model.train(gradient_steps=3, batch_size=16)
    assert calls == [False] * 6  # rest and the actor's sample, at each of three steps


def test_critic_values_are_what_each_actor_maximises():
    obs, actions = th.zeros(3, 4), th.zeros(3, 2)
    q1, q2 = th.tensor([[1.0], [5.0], [2.0]]), th.tensor([[3.0], [4.0], [0.0]])

    class Policy:
        critic = staticmethod(lambda o, a: (q1, q2))

    assert critic_values(Policy, obs, actions).tolist() == [1.0, 4.0, 0.0]  # SAC: the lower
    quantiles = th.arange(3 * 2 * 5, dtype=th.float32).reshape(3, 2, 5)

    class Tqc:
        critic = staticmethod(lambda o, a: quantiles)

    np.testing.assert_allclose(critic_values(Tqc, obs, actions), quantiles.mean(dim=(1, 2)))


@pytest.mark.parametrize(
    ("algo", "config", "change", "match"),
    [
        ("sac", CONFIG, {"rest_option": 1}, "true, false or 'bootstrap'"),
        ("crossq", "Jump-v0-pink", {"rest_option": "bootstrap"}, "target critic"),
        ("ppo", "Jump-v0", {"rest_option": True}, "critic values"),
        ("sac", "RodJump-v0-random-start", {"rest_option": True}, "has none"),
    ],
)
def test_rest_option_refused_where_it_does_not_apply(algo, config, change, match):
    cfg = {**load_config(algo, config), **change}
    with pytest.raises(ValueError, match=match):
        check_config(algo, cfg, 1000)


def test_a_rest_option_run_trains_resumes_and_evaluates_with_it(tmp_path):
    from agents.evaluate import load_agent
    from tests.conftest import train_and_resume

    run = train_and_resume(tmp_path, CONFIG, "sac")
    model, cfg, _ = load_agent(run)
    assert cfg["hyperparams"]["rest_option"] is True
    assert getattr(model.policy._predict, "rest_option", False)


def test_a_bootstrapped_rest_option_run_trains_and_resumes_with_it(tmp_path, monkeypatch):
    import agents.rest_option as rest_option
    from agents.evaluate import load_agent
    from tests.conftest import train_and_resume

    installed = []

    def install(model):
        installed.append(model)
        install_rest_targets(model)

    monkeypatch.setattr(rest_option, "install_rest_targets", install)
    run = train_and_resume(tmp_path, "Jump-v0-pink-rest-bootstrap", "sac")
    # agents.train installs the targets on the new model and again on the resumed one.
    assert len(installed) == 2
    assert all(m.policy.actor.action_log_prob.rest_targets for m in installed)
    model, cfg, _ = load_agent(run)
    assert cfg["hyperparams"]["rest_option"] == "bootstrap"
    assert getattr(model.policy._predict, "rest_option", False)
