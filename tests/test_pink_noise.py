"""Pink rollout noise (agents.pink_noise): correlated in the rollout, white in training,
the mean when deterministic, seeded, and refused where it does not apply; for SAC and PPO
(and a TQC and a CrossQ run)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("pink")

import torch as th
import yaml
from stable_baselines3 import PPO, SAC

from agents.config import check_config, load_config
from agents.pink_noise import PinkGaussianRollout, PinkRolloutNoise, install_pink_noise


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
        ("ppo", "Jump-v0-pink", {"policy": "BetaMlpPolicy"}, "is a Beta"),
        ("ppo", "Jump-v0-pink", {"use_sde": True}, "pink_noise and use_sde"),
    ],
)
def test_pink_noise_refused_where_it_does_not_apply(algo, config, change, match):
    with pytest.raises(ValueError, match=match):
        check_config(algo, {**load_config(algo, config), **change}, 1000)


@pytest.mark.parametrize("algo", ["sac", "tqc", "crossq"])
def test_a_pink_run_trains_and_resumes(tmp_path, algo):
    from agents.train import train

    common = {"seed": 0, "run_root": tmp_path, "eval_freq": 200, "eval_episodes": 1}
    run = train("Jump-v0-pink", algo, timesteps=300, progress=False, **common)
    assert load_config(algo, "Jump-v0-pink")["gamma"] == 1.0
    train("Jump-v0-pink", algo, timesteps=600, progress=False, resume=run, **common)
    assert (run / "best_model.zip").exists()
    log = yaml.safe_load((run / "train_log.yml").read_text())
    assert [seg["timesteps"] for seg in log] == [300, 600]


def _ppo(seed: int = 0, steps_done: int = 0) -> PPO:
    from stable_baselines3.common.env_util import make_vec_env

    import envs  # noqa: F401

    cfg = load_config("ppo", "Jump-v0-pink")
    model = PPO("MlpPolicy", make_vec_env("Jump-v0", n_envs=4), seed=seed)
    install_pink_noise(model, cfg, seed, steps_done)
    return model


def _ppo_rollout_noise(model: PPO, n: int) -> tuple[np.ndarray, list]:
    """The standardised noise of ``n`` rollout steps of 4 envs at one observation, and each
    step's (actions, stored log-probability, the Gaussian's log-probability)."""
    obs = th.zeros((4, *model.observation_space.shape))
    noise, steps = [], []
    with th.no_grad():
        for _ in range(n):
            actions, _, log_prob = model.policy(obs)
            dist = model.policy.get_distribution(obs).distribution
            noise.append(((actions - dist.mean) / dist.stddev).numpy())
            steps.append((actions, log_prob, dist.log_prob(actions).sum(dim=1)))
    return np.array(noise), steps


def test_ppo_rollout_noise_is_pink_and_seeded_and_its_log_prob_the_gaussians():
    model = _ppo()
    assert isinstance(model.policy.action_dist, PinkGaussianRollout)
    noise, steps = _ppo_rollout_noise(model, 200)
    lag1 = np.mean(
        [np.corrcoef(noise[:-1, e, j], noise[1:, e, j])[0, 1] for e in range(4) for j in range(8)]
    )
    assert lag1 > 0.5, lag1  # white noise: ~0
    assert abs(np.corrcoef(noise[:, 0].ravel(), noise[:, 1].ravel())[0, 1]) < 0.2  # envs apart
    for _, stored, gaussian in steps:  # PPO's ratio is of the per-step Gaussian density
        th.testing.assert_close(stored, gaussian)
    np.testing.assert_array_equal(noise, _ppo_rollout_noise(_ppo(), 200)[0])
    assert not np.allclose(noise, _ppo_rollout_noise(_ppo(steps_done=2048), 200)[0])


def test_ppo_training_draws_no_noise_and_the_deterministic_action_is_the_mean():
    model = _ppo()
    before = model.policy.action_dist.process.idx
    obs = th.zeros((256, *model.observation_space.shape))
    actions = th.full((256, 8), 0.5)
    _, log_prob, entropy = model.policy.evaluate_actions(obs, actions)
    assert model.policy.action_dist.process.idx == before
    assert log_prob.shape == (256,) and th.isfinite(entropy).all()
    white = PPO("MlpPolicy", model.env, seed=0)
    white.policy.load_state_dict(model.policy.state_dict())
    one = np.zeros((4, *model.observation_space.shape), np.float32)
    np.testing.assert_array_equal(
        model.predict(one, deterministic=True)[0], white.predict(one, deterministic=True)[0]
    )


def test_a_pink_ppo_run_is_bit_for_bit_from_its_seed_and_resumes(tmp_path):
    from agents.train import train

    common = {"seed": 0, "eval_freq": 512, "eval_episodes": 1, "progress": False}
    runs = [
        train("Jump-v0-pink", "ppo", timesteps=1024, run_root=tmp_path / name, **common)
        for name in ("a", "b")
    ]
    weights = [PPO.load(run / "final_model").policy.state_dict() for run in runs]
    for key, value in weights[0].items():
        assert th.equal(value, weights[1][key]), key
    train("Jump-v0-pink", "ppo", timesteps=2048, resume=runs[0], run_root=tmp_path / "a", **common)
    assert PPO.load(runs[0] / "final_model").num_timesteps == 2048
