"""The Beta policy (agents.beta_policy): its density, entropy and mode against scipy's Beta,
samples that never leave the action box, PPO training, saving and resuming with it, and the
configs it is refused in."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import torch as th
from scipy import stats

from agents.beta_policy import BetaDistribution, BetaMlpPolicy
from agents.config import check_config, load_config

LOW, HIGH = np.array([-1.0, 0.0]), np.array([1.0, 3.0])


def _dist(params):
    return BetaDistribution(2, LOW, HIGH).proba_distribution(th.tensor(params, dtype=th.float32))


def _alpha_beta(params):
    a, b = np.split(np.asarray(params, dtype=np.float64), 2, axis=-1)
    return 1 + np.log1p(np.exp(a)), 1 + np.log1p(np.exp(b))


PARAMS = [[0.3, -1.2, 2.0, 0.1], [-3.0, 4.0, 0.0, -0.5]]


def test_log_prob_and_entropy_are_scipys_beta_on_the_box():
    dist = _dist(PARAMS)
    alpha, beta = _alpha_beta(PARAMS)
    actions = np.array([[0.25, 2.5], [-0.9, 0.1]])
    expected = stats.beta.logpdf(actions, alpha, beta, loc=LOW, scale=HIGH - LOW).sum(axis=1)
    got = dist.log_prob(th.tensor(actions, dtype=th.float32)).numpy()
    np.testing.assert_allclose(got, expected, rtol=1e-5)
    entropy = stats.beta.entropy(alpha, beta, loc=LOW, scale=HIGH - LOW).sum(axis=1)
    np.testing.assert_allclose(dist.entropy().numpy(), entropy, rtol=1e-5)


def test_samples_stay_inside_the_box_with_the_beta_mean():
    th.manual_seed(0)
    params = th.tensor([[-8.0, 8.0, 8.0, -8.0]] * 20000)  # mass piled against both bounds
    samples = BetaDistribution(2, LOW, HIGH).actions_from_params(params).numpy()
    assert np.all(samples > LOW) and np.all(samples < HIGH)
    th.manual_seed(0)
    samples = _dist([PARAMS[0]] * 20000).sample().numpy()
    alpha, beta = _alpha_beta(PARAMS[0])
    mean = LOW + (HIGH - LOW) * alpha / (alpha + beta)
    np.testing.assert_allclose(samples.mean(axis=0), mean, atol=0.02)


def test_the_deterministic_action_is_the_mode_and_reaches_a_bound():
    dist = _dist(PARAMS)
    alpha, beta = _alpha_beta(PARAMS)
    x = np.linspace(0, 1, 200001)[1:-1]
    for row in range(2):
        for d in range(2):
            peak = x[np.argmax(stats.beta.pdf(x, alpha[row, d], beta[row, d]))]
            mode = (dist.mode()[row, d].item() - LOW[d]) / (HIGH[d] - LOW[d])
            assert mode == pytest.approx(peak, abs=1e-4)
    at_bound = _dist([[6.0, 6.0, -20.0, 6.0]]).mode().numpy()[0]  # beta -> 1 in dimension 0
    assert at_bound[0] == pytest.approx(HIGH[0], abs=1e-6)


def test_ppo_trains_saves_and_reloads_with_the_beta_policy(tmp_path):
    from stable_baselines3 import PPO

    from agents.env_factory import make_vec_env

    def trained():
        venv = make_vec_env("AnkleJump-v0", {"model": "B"}, 2, 0)
        model = PPO(BetaMlpPolicy, venv, n_steps=32, batch_size=32, n_epochs=2, seed=3)
        return model.learn(64), venv.reset()

    (model, obs), (again, _) = trained(), trained()
    for p, q in zip(model.policy.parameters(), again.policy.parameters(), strict=True):
        assert th.equal(p, q)  # the same seed trains the same weights, bit for bit
    assert not hasattr(model.policy, "log_std")  # no Gaussian left in the policy
    model.save(tmp_path / "beta")
    loaded = PPO.load(tmp_path / "beta")
    np.testing.assert_array_equal(
        loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )


def test_a_beta_run_trains_and_resumes(tmp_path):
    from agents.train import train

    common = {"seed": 0, "run_root": tmp_path, "eval_freq": 512, "eval_episodes": 1}
    run = train("AnkleJump-v0-B-beta", "ppo", timesteps=2048, progress=False, **common)
    train("AnkleJump-v0-B-beta", "ppo", timesteps=4096, progress=False, resume=run, **common)
    assert (run / "best_model.zip").exists()


@pytest.mark.parametrize(
    ("algo", "config", "change", "match"),
    [
        ("sac", "Jump-v0-pink", {"policy": "BetaMlpPolicy"}, "is for ppo; the algo is 'sac'"),
        ("ppo", "Jump-v0-beta", {"use_sde": True}, "has no gSDE"),
        ("ppo", "Jump-v0", {"policy": "BetaPolicy"}, "unknown policy 'BetaPolicy' for ppo"),
    ],
)
def test_the_beta_policy_refused_where_it_does_not_apply(algo, config, change, match):
    with pytest.raises(ValueError, match=match):
        check_config(algo, {**load_config(algo, config), **change}, 1000)


def test_an_unbounded_action_space_is_refused():
    from gymnasium import spaces

    box = spaces.Box(-np.inf, np.inf, (2,))
    with pytest.raises(ValueError, match="bounded Box action space"):
        BetaMlpPolicy(spaces.Box(-1, 1, (3,)), box, lambda _: 3e-4)


def test_the_mode_stays_finite_where_alpha_and_beta_round_to_1():
    # float32: 1 + softplus(-20) == 1 exactly; a policy pushed to the uniform Beta by the
    # entropy bonus gave 0 / 0 = NaN here (a Jump-v0 run's evaluation, 1.6M steps in).
    dist = _dist([[-20.0, -120.0, -21.0, -120.0]])
    assert th.all(dist.distribution.concentration1 == 1.0)
    assert th.all(dist.distribution.concentration0 == 1.0)
    mode = dist.mode().numpy()[0]
    sa, sb = np.log1p(np.exp(-20.0)), np.log1p(np.exp(-21.0))
    expected_unit = [sa / (sa + sb), 0.5]  # softplus(-120) is 0 in float32 as well
    np.testing.assert_allclose(mode, LOW + (HIGH - LOW) * np.array(expected_unit), rtol=1e-5)
    assert np.all(np.isfinite(dist.log_prob(th.tensor([[0.0, 1.5]])).numpy()))
