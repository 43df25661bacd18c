"""agents.native_vec: SB3's VecEnv over the native vector envs, against DummyVecEnv of the
single envs as agents.env_factory builds them: the same steps, infos and training, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from agents.env_factory import make_vec_env
from agents.scoring import SATURATION_REACH
from tests.conftest import ENV_CASES

N_ENVS = 3


def _pair(env_id: str, **wrappers):
    return [
        make_vec_env(env_id, {}, N_ENVS, 7, vec_env=kind, **wrappers)
        for kind in ("native", "dummy")
    ]


def _agent_actions(env_id: str, steps: int, action_map: str) -> np.ndarray:
    """(steps, N_ENVS, dim) in [-1, 1]: sub-env 0 jumps (the conftest's policy), the others
    act at random."""
    import gymnasium as gym

    single = gym.make(env_id)
    jump = ENV_CASES[env_id].jump_actions(single)
    rng = np.random.default_rng(3)
    out = rng.uniform(-1, 1, (steps, N_ENVS, *single.action_space.shape)).astype(np.float32)
    for k in range(steps):
        u = jump[k % len(jump)]
        if action_map == "affine":
            out[k, 0] = 2 * u - 1
        elif action_map == "saturating":
            out[k, 0] = 2 * SATURATION_REACH * (u - 0.5)
        else:
            out[k, 0] = u
    return out


def _same_info(a: dict, b: dict) -> bool:
    a, b = dict(a), dict(b)
    ep_a, ep_b = a.pop("episode", None), b.pop("episode", None)
    if (ep_a is None) != (ep_b is None):
        return False
    if ep_a is not None:  # the wall-clock time "t" differs, nothing else may
        if {k: v for k, v in ep_a.items() if k != "t"} != {
            k: v for k, v in ep_b.items() if k != "t"
        }:
            return False
    if a.keys() != b.keys():
        return False
    return all(np.array_equal(np.asarray(a[k], dtype=object), np.asarray(b[k], dtype=object))
               if not isinstance(a[k], dict) else _same_info(a[k], b[k]) for k in a)  # fmt: skip


@pytest.mark.parametrize(
    ("env_id", "time_feature", "action_map"),
    [
        ("Jump-v0", False, "affine"),
        ("AnkleJump-v0", True, "rectified"),
        ("AnkleJump-v0", False, "saturating"),
    ],
)
def test_native_vec_env_steps_as_dummy_vec_env(env_id, time_feature, action_map):
    native, dummy = _pair(env_id, use_time_feature=time_feature, action_map=action_map)
    assert native.observation_space == dummy.observation_space
    assert native.action_space == dummy.action_space
    for venv in (native, dummy):
        venv.seed(11)
    np.testing.assert_array_equal(native.reset(), dummy.reset())
    episodes, best = 0, -np.inf
    steps = 250 if env_id == "Jump-v0" else 420
    for k, actions in enumerate(_agent_actions(env_id, steps, action_map)):
        (o1, r1, d1, i1), (o2, r2, d2, i2) = native.step(actions), dummy.step(actions)
        np.testing.assert_array_equal(o1, o2, err_msg=f"step {k}: observations")
        np.testing.assert_array_equal(r1, r2, err_msg=f"step {k}: rewards")
        assert r1.dtype == r2.dtype
        np.testing.assert_array_equal(d1, d2, err_msg=f"step {k}: dones")
        for x, y in zip(i1, i2, strict=True):
            assert _same_info(x, y), f"step {k}: infos {x} != {y}"
        episodes += int(d1.sum())
        if d1[0]:
            best = max(best, i1[0]["fraction_of_optimal"])
    assert episodes >= N_ENVS
    assert best > 0.5, "the jumping sub-env did not jump"


def test_ppo_trains_bit_for_bit_on_the_native_vec_env():
    from stable_baselines3 import PPO

    params = []
    for venv in _pair("AnkleJump-v0", use_time_feature=True):
        model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=2, seed=5,
                    policy_kwargs={"net_arch": [16, 16]}, device="cpu")  # fmt: skip
        model.learn(2 * 64 * N_ENVS)
        params.append([p.detach().numpy().copy() for p in model.policy.parameters()])
    for a, b in zip(*params, strict=True):
        np.testing.assert_array_equal(a, b)


def test_native_vec_env_rejects_what_it_cannot_do():
    with pytest.raises(ValueError, match="no native vector env"):
        make_vec_env("Pendulum-v1", {}, 2, 0, vec_env="native")
    with pytest.raises(ValueError, match="start wrappers"):
        make_vec_env("Jump-v0", {}, 2, 0, vec_env="native", passive_starts={"fraction": 0.5})
    with pytest.raises(ValueError, match="vec_env"):
        make_vec_env("Jump-v0", {}, 2, 0, vec_env="subproc")
