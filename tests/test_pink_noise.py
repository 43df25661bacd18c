"""Pink rollout noise (agents.pink_noise): correlated in the rollout, white in training,
the mean when deterministic, seeded, and refused where it does not apply."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("pink")

import torch as th
from stable_baselines3 import SAC

from agents.config import check_config, load_config
from agents.pink_noise import PinkRolloutNoise, install_pink_noise


def _sac(seed: int = 0, steps_done: int = 0) -> SAC:
    import gymnasium as gym

    import envs  # noqa: F401

    cfg = load_config("sac", "Jump-v0-pink")
    model = SAC("MlpPolicy", gym.make("Jump-v0"), seed=seed, learning_starts=0)
    install_pink_noise(model, cfg, seed, steps_done)
    return model


def _gaussian_noise(model: SAC, obs: np.ndarray, n: int) -> np.ndarray:
    """The standardised Gaussian noise of ``n`` rollout samples at one observation."""
    dist = model.policy.actor.action_dist
    out = []
    for _ in range(n):
        model.predict(obs, deterministic=False)
        g = dist.gaussian_actions
        out.append(((g - dist.distribution.mean) / dist.distribution.stddev).detach().numpy()[0])
    return np.array(out)


def test_rollout_noise_is_correlated_along_the_episode_and_seeded():
    model = _sac()
    assert isinstance(model.policy.actor.action_dist, PinkRolloutNoise)
    assert model.policy.actor.action_dist.process.time_steps == 200  # Jump-v0's 2 s at 10 ms
    obs = np.zeros(model.observation_space.shape, np.float32)
    noise = _gaussian_noise(model, obs, 200)
    lag1 = np.mean([np.corrcoef(noise[:-1, j], noise[1:, j])[0, 1] for j in range(8)])
    assert lag1 > 0.5, lag1  # white noise: ~0
    again = _gaussian_noise(_sac(), obs, 200)
    np.testing.assert_array_equal(noise, again)
    other = _gaussian_noise(_sac(steps_done=10_000), obs, 200)
    assert not np.allclose(noise, other)


def test_training_samples_are_white_and_leave_the_rollout_sequence_alone():
    model = _sac()
    dist = model.policy.actor.action_dist
    obs = th.zeros((256, *model.observation_space.shape))
    before = dist.process.idx
    with th.no_grad():
        _, log_prob = model.policy.actor.action_log_prob(obs)
    assert dist.process.idx == before
    assert log_prob.shape == (256,) and th.isfinite(log_prob).all()
    g = ((dist.gaussian_actions - dist.distribution.mean) / dist.distribution.stddev).numpy()
    assert abs(np.corrcoef(g[:-1].ravel(), g[1:].ravel())[0, 1]) < 0.1  # rows independent
    assert 0.8 < g.std() < 1.2


def test_the_deterministic_action_is_the_mean():
    model = _sac()
    obs = np.zeros(model.observation_space.shape, np.float32)
    pink, _ = model.predict(obs, deterministic=True)
    white = SAC("MlpPolicy", model.env, seed=0)
    white.policy.load_state_dict(model.policy.state_dict())
    np.testing.assert_array_equal(pink, white.predict(obs, deterministic=True)[0])


@pytest.mark.parametrize(
    ("algo", "config", "change", "match"),
    [
        ("sac", "Jump-v0-pink", {"pink_noise": 1}, "pink_noise must be true or false, got 1"),
        ("sac", "Jump-v0-pink", {"use_sde": True}, "pink_noise and use_sde"),
        ("ppo", "Jump-v0", {"pink_noise": True}, "the algo is 'ppo'"),
    ],
)
def test_pink_noise_refused_where_it_does_not_apply(algo, config, change, match):
    with pytest.raises(ValueError, match=match):
        check_config(algo, {**load_config(algo, config), **change}, 1000)


def test_a_pink_run_trains_and_resumes(tmp_path):
    from agents.train import train

    common = {"seed": 0, "run_root": tmp_path, "eval_freq": 200, "eval_episodes": 1}
    run = train("Jump-v0-pink", "sac", timesteps=300, progress=False, **common)
    train("Jump-v0-pink", "sac", timesteps=600, progress=False, resume=run, **common)
    assert (run / "best_model.zip").exists()
