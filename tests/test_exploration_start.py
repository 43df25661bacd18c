"""Where PPO's exploration starts and what it reaches: the rest-start initialisation
(``action_mean_init``, agents.train.set_action_mean) and scripts/exploration_reach.py."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import torch as th
from stable_baselines3 import PPO

from agents.config import check_config, load_config
from tests.conftest import script

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "agents/pretrained/Jump-v0-ppo"


def test_action_mean_init_starts_the_gaussian_mean_there_and_keeps_its_weights():
    from stable_baselines3.common.env_util import make_vec_env

    import envs  # noqa: F401
    from agents.train import set_action_mean

    model = PPO("MlpPolicy", make_vec_env("Jump-v0", n_envs=1), seed=0)
    weights = model.policy.action_net.weight.clone()
    set_action_mean(model, -2.0)
    assert th.equal(model.policy.action_net.weight, weights)
    shape = (64, *model.observation_space.shape)
    obs = th.as_tensor(np.random.default_rng(0).normal(size=shape), dtype=th.float32)
    mean = model.policy.get_distribution(obs).distribution.mean
    assert th.all((mean > -2.1) & (mean < -1.9)), mean


@pytest.mark.parametrize("algo", ["sac", "tqc", "crossq"])
def test_action_mean_init_starts_an_off_policy_actor_near_rest_before_its_squash(algo):
    from stable_baselines3.common.env_util import make_vec_env

    import envs  # noqa: F401
    from agents.config import algo_class
    from agents.train import set_action_mean

    model = algo_class(algo)("MlpPolicy", make_vec_env("Jump-v0", n_envs=1), seed=0)
    set_action_mean(model, -2.0)
    shape = (256, *model.observation_space.shape)
    obs = np.random.default_rng(0).normal(size=shape).astype(np.float32)
    mean, _ = model.predict(obs, deterministic=True)
    # tanh(-2) maps to excitation 0.018 on the [0, 1] box; the weights spread it a little.
    assert np.all(mean < 0.1) and np.median(mean) == pytest.approx(0.018, abs=0.01)


def test_a_rest_init_run_starts_at_rest_and_resumes(tmp_path):
    from agents.train import train

    common = {"seed": 0, "eval_freq": 512, "eval_episodes": 1, "progress": False}
    run = train("Jump-v0-rest-init", "ppo", timesteps=1024, run_root=tmp_path, **common)
    bias = PPO.load(run / "final_model").policy.action_net.bias
    assert th.all(bias < -1.5), bias  # one update from -2; SB3's own start is 0
    train("Jump-v0-rest-init", "ppo", timesteps=2048, resume=run, run_root=tmp_path, **common)
    assert PPO.load(run / "final_model").num_timesteps == 2048


@pytest.mark.parametrize(
    ("algo", "config", "change", "match"),
    [
        ("ppo", "Jump-v0-rest-init", {"action_mean_init": "low"}, "got 'low'"),
        ("ppo", "Jump-v0-rest-init", {"action_mean_init": float("nan")}, "got nan"),
        ("ppo", "Jump-v0-rest-init", {"action_mean_init": True}, "got True"),
        ("sac", "Jump-v0-pink-rest-init", {"action_mean_init": float("inf")}, "got inf"),
        ("ppo", "Jump-v0-rest-init", {"policy": "BetaMlpPolicy"}, "is a Beta"),
    ],
)
def test_action_mean_init_refused_where_it_does_not_apply(algo, config, change, match):
    with pytest.raises(ValueError, match=match):
        check_config(algo, {**load_config(algo, config), **change}, 1000)


def test_exploration_reach_rows_are_seeded_and_start_from_the_deterministic_score():
    import json

    mod = script("exploration_reach")
    rows = mod.reach(SHIPPED, None, episodes=3)
    assert [r[4] for r in rows] == list(mod.NOISES)
    recorded = json.loads((SHIPPED / "evaluation.json").read_text())
    assert float(rows[0][3]) == pytest.approx(100 * recorded["fraction_of_optimal_mean"], abs=0.05)
    assert mod.reach(SHIPPED, None, episodes=3) == rows
    assert rows[0][5:] != rows[1][5:]  # white and pink episodes differ


def test_exploration_reach_refuses_what_it_cannot_measure(tmp_path):
    mod = script("exploration_reach")
    with pytest.raises(SystemExit, match="no checkpoint at 123 steps"):
        mod.reach(SHIPPED, 123, episodes=1)
    with pytest.raises(SystemExit, match="sac"):
        mod.reach(ROOT / "agents/pretrained/Jump-v0-sac", None, episodes=1)
    with pytest.raises(SystemExit, match="got 0"):
        mod.main([str(SHIPPED), "--episodes", "0"])


def test_relaxed_prefix_starts_from_the_deterministic_score_and_ends_at_the_collapse():
    import json

    mod = script("relaxed_prefix")
    sac = ROOT / "agents/pretrained/Jump-v0-sac"
    config, rows = mod.after_prefix(sac, [0, 7, 14, 120])
    assert config == "Jump-v0-pink-rest-bootstrap-1step"
    recorded = json.loads((sac / "evaluation.json").read_text())
    score = rows[0][1]["fraction_of_optimal"]
    assert score == pytest.approx(recorded["fraction_of_optimal_mean"], abs=5e-4)
    # This policy rests its first seven 30 ms steps itself (agents.rest_option): the same jump.
    assert rows[1][1]["fraction_of_optimal"] == score
    # Fourteen relaxed steps, then the policy: lower (76.4 against 91.8 %).
    assert rows[2][1]["fraction_of_optimal"] < score - 0.1
    assert rows[3][1] is None  # relaxed from the squat the jumper collapses at 0.9 s
    with pytest.raises(SystemExit, match="got"):
        mod.main([str(sac), "--steps", "-1"])


def test_relaxed_prefix_critic_values_sit_near_the_returns_they_estimate():
    mod = script("relaxed_prefix")
    sac = ROOT / "agents/pretrained/Jump-v0-sac"
    config, rows = mod.critic_rows(sac, [0, 10, 120])
    assert config == "Jump-v0-pink-rest-bootstrap-1step"
    k, q_relax, q_own, backup, ret_relax, ret_own = rows[0]
    # From the squat this policy rests (agents.rest_option): its own action is rest.
    assert k == 0 and q_relax == q_own and ret_relax == ret_own
    assert q_own == pytest.approx(ret_own, abs=0.03)
    # One-step targets with the option in them: its value of resting is its own backup.
    assert q_relax == pytest.approx(backup, abs=0.003)
    # After 10 relaxed steps pushing returns more, and its critic ranks it so.
    _, q_relax, q_own, backup, ret_relax, ret_own = rows[1]
    assert ret_relax < ret_own and q_relax < q_own
    assert q_relax == pytest.approx(backup, abs=0.003)
    assert rows[2][1:] == (None,) * 5  # relaxed 120 steps the jumper has collapsed
    with pytest.raises(SystemExit, match="off-policy"):
        mod.critic_rows(SHIPPED, [0])
