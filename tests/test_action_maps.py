"""The agents' action maps ([-1, 1] onto the env's [0, 1] excitations) and
scripts/action_gain.py (whether a policy's shortfall is its actions stopping short of the
bounds)."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import envs  # noqa: F401
from agents.scoring import SATURATION_REACH, RectifiedAction, SaturatingAction, agent_view
from tests.conftest import script

ROOT = Path(__file__).resolve().parents[1]


def test_rectified_actions_relax_the_lower_half_of_the_box():
    def trajectory(action):
        env = agent_view(gym.make("Jump-v0"), action_map="rectified")
        env.reset(seed=0)
        return [env.step(action)[0] for _ in range(5)]

    off = trajectory(np.zeros(8, np.float32))
    assert all(
        np.array_equal(a, b)
        for a, b in zip(off, trajectory(np.full(8, -0.7, np.float32)), strict=True)
    )
    on = trajectory(np.ones(8, np.float32))
    assert not np.array_equal(off[-1], on[-1])
    env = RectifiedAction(gym.make("Jump-v0"))
    assert np.array_equal(
        env.action(np.array([-1, -0.2, 0, 0.3, 1, 0.5, -0.5, 0.9])),
        np.array([0, 0, 0, 0.3, 1, 0.5, 0, 0.9], np.float32),
    )
    with pytest.raises(ValueError, match="shape"):
        env.action(np.zeros(3))
    with pytest.raises(ValueError, match="unknown action_map"):
        agent_view(gym.make("Jump-v0"), action_map="sigmoid")
    # A report records what the env was given, through the run's own action map.
    from agents.evaluate import run_episode

    class Half:  # a stand-in for an SB3 model: every action -0.5
        def predict(self, obs, deterministic=True):
            return np.full((1, 8), -0.5, np.float32), None

    for action_map, u in (("rectified", 0.0), ("affine", 0.25), ("saturating", 0.5 - 0.5 / 1.8)):
        env = agent_view(gym.make("Jump-v0"), action_map=action_map)
        rows = run_episode(Half(), None, env, 0, record=True)["rows"]
        assert rows and all(np.array_equal(r[1], np.full(8, u, np.float32)) for r in rows)


def test_saturating_actions_reach_the_bounds_inside_the_box():
    env = SaturatingAction(gym.make("Jump-v0"))
    reach = SATURATION_REACH
    a = np.array([-1, -reach, -reach / 2, 0, reach / 2, reach, 1, 0.999], np.float32)
    u = env.action(a)
    assert u.dtype == np.float32
    np.testing.assert_allclose(u[:7], [0, 0, 0.25, 0.5, 0.75, 1, 1], atol=1e-6)
    assert u[7] == 1.0  # tanh(3.8): short of the affine map's bound, on this one's
    with pytest.raises(ValueError, match="shape"):
        env.action(np.zeros(3))
    with pytest.raises(ValueError, match="actions in \\[0, 1\\]"):
        SaturatingAction(gym.make("Pendulum-v1"))


def test_action_gain_reproduces_the_recorded_score_at_gain_one():
    mod = script("action_gain")

    class Constant:  # a stand-in for an SB3 model
        def predict(self, obs, deterministic=True):
            return np.array([[0.6, -0.6]], np.float32), None

    action, _ = mod.GainedPolicy(Constant(), 2.0).predict(None)
    np.testing.assert_array_equal(action, [[1.0, -1.0]])
    sac = ROOT / "agents/pretrained/RodJump-v0-random-start-sac"
    recorded = json.loads((sac / "evaluation.json").read_text())
    config, scores = mod.gained_scores(sac, [1.0], recorded["episodes"])
    assert config == recorded["config"]
    assert np.mean(scores[0]) == pytest.approx(100 * recorded["fraction_of_optimal_mean"], abs=1e-9)
    with pytest.raises(SystemExit, match="got"):
        mod.main([str(sac), "--gains", "0"])
