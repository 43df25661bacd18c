"""Relaxed lead-ins kept in the replay buffer (agents.passive_lead_in): the first k stored
actions of the episodes drawn are the box's lower bound (excitation 0), k within the config's
bound, seeded; refused where they do not apply; a run trains and resumes."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")


from agents.config import check_config, load_config
from agents.passive_lead_in import PassiveLeadIn, install_passive_lead_in, lead_in_steps

CONFIG = "Jump-v0-pink-lead-in"


def _lead_ins(seed: int, steps_done: int = 0, episodes: int = 400) -> list[int]:
    """The lead-in lengths of ``episodes`` episodes of a model's installed noise."""
    from types import SimpleNamespace

    from gymnasium.spaces import Box

    model = SimpleNamespace(action_space=Box(-1.0, 1.0, (8,)), n_envs=1)
    install_passive_lead_in(model, load_config("sac", CONFIG), seed, steps_done)
    return _lengths(model.action_noise, episodes)


def _lengths(noise: PassiveLeadIn, episodes: int) -> list[int]:
    """How many relaxed steps each of ``episodes`` episodes begins with."""
    lengths = []
    for _ in range(episodes):
        k = 0
        while np.all(noise() == -2.0):
            k += 1
        lengths.append(k)
        noise.reset()
    return lengths


def test_lead_ins_are_drawn_per_episode_within_the_bound_and_seeded():
    cfg = load_config("sac", CONFIG)
    assert lead_in_steps(cfg) == 50  # 0.5 s at Jump-v0's 10 ms control step
    k = np.array(_lead_ins(seed=0))
    assert 0.4 < np.mean(k > 0) < 0.6  # fraction 0.5 of 400 episodes
    assert k.max() <= 50 and k[k > 0].min() >= 1 and len(set(k[k > 0])) > 20
    assert _lead_ins(seed=0) == list(k)
    assert _lead_ins(seed=0, steps_done=10_000) != list(k)


def test_each_env_of_a_vector_env_draws_its_own_lead_ins():
    from types import SimpleNamespace

    from gymnasium.spaces import Box
    from stable_baselines3.common.noise import VectorizedActionNoise

    model = SimpleNamespace(action_space=Box(-1.0, 1.0, (8,)), n_envs=2)
    install_passive_lead_in(model, load_config("sac", CONFIG), 0, 0)
    assert isinstance(model.action_noise, VectorizedActionNoise)
    first, second = model.action_noise.noises
    assert _lengths(first, 50) != _lengths(second, 50)


def test_the_relaxed_steps_are_stored_as_taken_at_excitation_zero():
    """SAC's rollout adds the noise to the scaled action and clips: the buffer holds -1, the
    box's lower bound, which the agents' action map sends to excitation 0."""
    import gymnasium as gym
    from stable_baselines3 import SAC
    from stable_baselines3.common.vec_env import DummyVecEnv

    import envs  # noqa: F401
    from agents.scoring import agent_view

    sent = []

    class Recorder(gym.Wrapper):
        def step(self, action):
            sent.append(np.array(action))
            return self.env.step(action)

    venv = DummyVecEnv([lambda: agent_view(Recorder(gym.make("Jump-v0")))])
    model = SAC("MlpPolicy", venv, seed=0, learning_starts=10**6)  # no updates: rollouts only
    model.action_noise = PassiveLeadIn(8, 1.0, 5, np.random.default_rng(0))  # every episode
    model.learn(400)
    n = model.replay_buffer.pos
    actions, dones = model.replay_buffer.actions[:n, 0], model.replay_buffer.dones[:n, 0]
    starts = [0, *list(np.flatnonzero(dones)[:-1] + 1)]
    assert len(starts) >= 2
    for s in starts:
        lead = int(np.argmin(np.all(actions[s:] == -1.0, axis=1)))  # length of the -1 run
        assert 1 <= lead <= 5
        assert np.all(np.array(sent[s : s + lead]) == 0.0)  # the env received excitation 0
        assert np.any(sent[s + lead] > 0.0)


@pytest.mark.parametrize(
    ("algo", "change", "match"),
    [
        ("ppo", {}, "off-policy action noise; the algo is 'ppo'"),
        ("sac", {"passive_lead_in": {"fraction": 1.5, "max_time": 0.5}}, "got 1.5"),
        ("sac", {"passive_lead_in": {"fraction": 0.5, "max_time": 2.0}}, r"\[0.01, 1\] s, got 2.0"),
        ("sac", {"passive_lead_in": {"fraction": 0.5}}, "must be {fraction, max_time}"),
        ("sac", {"passive_lead_in": {"fraction": "half", "max_time": 0.5}}, "got 'half'"),
        ("sac", {"base_env": "RodJump-v0", "env_kwargs": {}}, "'RodJump-v0' has none"),
    ],
)
def test_passive_lead_in_refused_where_it_does_not_apply(algo, change, match):
    cfg = {**load_config("sac", CONFIG), **change}
    if algo == "ppo":
        cfg = {**load_config("ppo", "Jump-v0-rest-init"), "passive_lead_in": cfg["passive_lead_in"]}
    with pytest.raises(ValueError, match=match):
        check_config(algo, cfg, 1000)


def test_a_lead_in_run_trains_and_resumes(tmp_path):
    from tests.conftest import train_and_resume

    train_and_resume(tmp_path, CONFIG, "sac")


@pytest.mark.parametrize(
    "config, collapse_s",
    [
        ("Jump-v0-pink-rest-bootstrap-1step", 0.89),
        ("Jump-v0-preferred-pink-rest-bootstrap-1step", 0.86),
        ("Jump-v0-deep-pink-rest-bootstrap-1step", 0.84),
    ],
)
def test_relaxed_from_each_configs_posture_the_jumper_collapses_after_its_longest_lead_in(
    config, collapse_s
):
    # A lead-in is a relaxed start, not a collapse: each config's bound (0.5 s) stops short of
    # where the jumper, relaxed from its posture, collapses.
    import gymnasium as gym

    import envs  # noqa: F401

    cfg = load_config("sac", config)
    kwargs = {k: v for k, v in cfg["env_kwargs"].items() if k != "control_dt"}
    env = gym.make("Jump-v0", **kwargs)  # 10 ms steps: the collapse time to 0.01 s
    env.reset(seed=0)
    steps, info = 0, {}
    while info.get("end") is None:
        *_, info = env.step(np.zeros(8, dtype=np.float32))
        steps += 1
    assert info["end"] == "collapse"
    assert steps * 0.01 == pytest.approx(collapse_s, abs=1e-9)
    assert cfg["passive_lead_in"]["max_time"] < collapse_s - 0.3
