"""Behaviour pinned: the shipped references and one policy episode per env.

The fixture ``tests/fixtures/behaviour.npz`` was recorded by ``scripts/record_behaviour.py``.
A refactoring must leave every sample unchanged; a change of the model that is meant to change
behaviour re-records the fixture in the same commit.  Samples are compared to 1e-9: numba
compiles for the host CPU, and across CPUs the last bits differ (measured on an AMD EPYC
against the recording machine: at most 1e-13 relative in the reference replays, 4e-12
absolute in a policy episode).  On one machine the same actions give the same trajectory bit
for bit (``tests/test_env_contract.py::test_same_seed_and_actions_are_bit_identical``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = np.load(ROOT / "tests/fixtures/behaviour.npz")
ACROSS_CPUS = {"rtol": 1e-9, "atol": 1e-9}  # see the module docstring

import sys  # noqa: E402

sys.path.insert(0, str(ROOT / "scripts"))
from record_behaviour import (  # noqa: E402
    POLICIES,
    POSTURES,
    TRAJECTORY_ARRAYS,
    TRAJECTORY_SCALARS,
)


@pytest.fixture(scope="module")
def replayed():
    from record_behaviour import reference_trajectories

    return reference_trajectories()


@pytest.mark.parametrize("posture", POSTURES)
def test_reference_replay_is_unchanged(replayed, posture):
    for name in TRAJECTORY_ARRAYS + TRAJECTORY_SCALARS:
        key = f"{posture}/{name}"
        assert np.shape(replayed[key]) == FIXTURE[key].shape, key
        np.testing.assert_allclose(replayed[key], FIXTURE[key], err_msg=key, **ACROSS_CPUS)


@pytest.mark.parametrize("env_id", sorted(POLICIES))
def test_policy_episode_is_unchanged(env_id):
    pytest.importorskip("stable_baselines3")
    from agents.env_factory import evaluation_env
    from agents.evaluate import load_agent

    model, cfg, norm = load_agent(ROOT / "agents/pretrained" / POLICIES[env_id])
    env = evaluation_env(cfg)
    obs, _ = env.reset(seed=int(FIXTURE[f"{env_id}/seed"]))
    observations, rewards, ends = [obs], [], []
    for action in FIXTURE[f"{env_id}/actions"]:
        obs, reward, term, trunc, _ = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        ends.append((term, trunc))
    np.testing.assert_allclose(
        np.array(observations), FIXTURE[f"{env_id}/observations"], **ACROSS_CPUS
    )
    np.testing.assert_allclose(np.array(rewards), FIXTURE[f"{env_id}/rewards"], **ACROSS_CPUS)
    np.testing.assert_array_equal(np.array(ends), FIXTURE[f"{env_id}/ends"])
    # The policy still picks those actions (network arithmetic may differ in the last bits
    # between CPUs, hence a tolerance here and only here).
    o = np.array(observations[:-1])
    if norm is not None:
        o = norm.normalize_obs(o)
    actions, _ = model.predict(o, deterministic=True)
    np.testing.assert_allclose(actions, FIXTURE[f"{env_id}/actions"], atol=1e-5)
