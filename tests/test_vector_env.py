"""The native vector envs (``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``)
against Gymnasium's SyncVectorEnv of the same single envs: bit for bit, in every autoreset mode.

Every env of this package with a vector entry point is covered (``VECTOR_ENV_IDS``).  The
sub-envs are seeded, start at random (the conftest's ``random_start`` keywords), and act
differently: one jumps (the conftest's jumping policy), one takes random actions, one holds
still, so the batch sees lift-offs, collapses and time limits in different sub-envs at
different steps, and each sub-env runs more than one episode.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import registry
from gymnasium.vector import AutoresetMode

from tests.conftest import ENV_CASES, ENV_IDS, EnvCase

VECTOR_ENV_IDS = [e for e in ENV_IDS if registry[e].vector_entry_point is not None]
N_ENVS = 3


def _case(env_id: str) -> EnvCase:
    return ENV_CASES.get(env_id, EnvCase(env_id))


def _pair(env_id: str, mode: AutoresetMode, n: int = N_ENVS, **kwargs: Any):
    """(native vector env, SyncVectorEnv) of ``n`` sub-envs with the same keywords."""
    native = gym.make_vec(
        env_id, num_envs=n, vectorization_mode="vector_entry_point", autoreset_mode=mode, **kwargs
    )
    sync = gym.make_vec(
        env_id,
        num_envs=n,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": mode},
        **kwargs,
    )
    return native, sync


def _actions(env_id: str, steps: int) -> np.ndarray:
    """(steps, N_ENVS, *action shape): sub-env 0 jumps, 1 acts at random, 2 holds the low end
    of the action box; the jump restarts every episode length of the time limit."""
    single = gym.make(env_id)
    space = single.action_space
    jump = _case(env_id).jump_actions(single)
    rng = np.random.default_rng(5)
    out = np.empty((steps, N_ENVS, *space.shape), dtype=space.dtype)
    for k in range(steps):
        out[k, 0] = jump[k % len(jump)]
        out[k, 1] = rng.uniform(space.low, space.high).astype(space.dtype)
        out[k, 2] = space.low
    single.close()
    return out


def _same(a: Any, b: Any) -> bool:
    """Equal bit for bit: arrays (object arrays element by element), dicts key by key,
    tuples item by item."""
    if isinstance(a, tuple) or isinstance(b, tuple):
        return (
            isinstance(a, tuple)
            and isinstance(b, tuple)
            and len(a) == len(b)
            and all(_same(x, y) for x, y in zip(a, b, strict=True))
        )
    if isinstance(a, dict) or isinstance(b, dict):
        return (
            isinstance(a, dict)
            and isinstance(b, dict)
            and a.keys() == b.keys()
            and all(_same(a[k], b[k]) for k in a)
        )
    if not isinstance(a, np.ndarray) or not isinstance(b, np.ndarray):
        if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
            return False
        return type(a) is type(b) and (a == b or (a != a and b != b))  # NaN equals NaN
    if a.dtype == object or b.dtype == object:
        return a.shape == b.shape and all(
            _same(x, y) for x, y in zip(a.ravel(), b.ravel(), strict=True)
        )
    nan = a.dtype.kind in "fc"
    return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=nan)


@pytest.mark.parametrize("mode", list(AutoresetMode))
@pytest.mark.parametrize("env_id", VECTOR_ENV_IDS)
def test_native_vector_env_matches_sync_vector_env(env_id: str, mode: AutoresetMode) -> None:
    native, sync = _pair(env_id, mode, **_case(env_id).random_start)
    assert isinstance(native.unwrapped, gym.vector.VectorEnv)
    assert native.metadata["autoreset_mode"] == mode
    assert native.single_observation_space == sync.single_observation_space
    assert native.single_action_space == sync.single_action_space
    steps = 2 * gym.make(env_id).spec.max_episode_steps + 10
    results = [native.reset(seed=11), sync.reset(seed=11)]
    assert _same(*results), "reset"
    ends = np.zeros(N_ENVS, dtype=int)
    reasons = set()
    for k, action in enumerate(_actions(env_id, steps)):
        results = [native.step(action), sync.step(action)]
        for name, x, y in zip(
            ("obs", "reward", "terminated", "truncated", "info"), *results, strict=True
        ):
            assert _same(x, y), f"step {k}: {name} differs"
        done = results[0][2] | results[0][3]
        ends += done
        info = results[0][4]
        info = info.get("final_info", info) if mode == AutoresetMode.SAME_STEP else info
        reasons |= {info["end"][i] for i in np.flatnonzero(done)}
        if _case(env_id).lands:  # a landing env's episodes go on: did one land?
            reasons |= {"landed" for i in np.flatnonzero(done) if info["touch_down_time"][i]}
        if mode == AutoresetMode.DISABLED and done.any():
            results = [env.reset(options={"reset_mask": done}) for env in (native, sync)]
            assert _same(*results), f"step {k}: the masked reset differs"
    assert (ends >= 2).all(), f"each sub-env should finish at least two episodes, got {ends}"
    jumped = "landed" if _case(env_id).lands else "apex"
    assert jumped in reasons, f"no sub-env jumped (episode ends: {reasons})"
    native.close()
    sync.close()


@pytest.mark.parametrize("env_id", VECTOR_ENV_IDS)
def test_native_vector_env_seeds_each_sub_env(env_id: str) -> None:
    """reset(seed=s) seeds sub-env i with s + i; a seed list gives each its own."""
    kwargs = _case(env_id).random_start
    native = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", **kwargs)
    obs, _ = native.reset(seed=4)
    single = gym.make(env_id, **kwargs)
    for i in range(2):
        np.testing.assert_array_equal(obs[i], single.reset(seed=4 + i)[0])
    obs_list, _ = native.reset(seed=[5, 4])
    np.testing.assert_array_equal(obs_list[1], obs[0])
    assert not np.array_equal(obs_list[0], obs[0])


@pytest.mark.parametrize("env_id", VECTOR_ENV_IDS)
def test_native_vector_env_bad_input(env_id: str) -> None:
    native = gym.make_vec(
        env_id,
        num_envs=2,
        vectorization_mode="vector_entry_point",
        autoreset_mode=AutoresetMode.DISABLED,
    )
    native.reset(seed=0)
    space = native.single_action_space
    with pytest.raises(ValueError, match="2 rows"):
        native.step(np.zeros((3, *space.shape), dtype=space.dtype))
    bad = np.zeros((2, *space.shape), dtype=space.dtype)
    bad[1].flat[0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        native.step(bad)
    with pytest.raises(ValueError, match="reset_mask"):
        native.reset(options={"reset_mask": np.array([1, 0])})
    with pytest.raises(ValueError, match="seed"):
        native.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="num_envs"):
        gym.make_vec(env_id, num_envs=0, vectorization_mode="vector_entry_point")


def _infos_one_by_one(n: int, entries: list) -> dict:
    vec = gym.vector.SyncVectorEnv([lambda: gym.make("RodJump-v0")] * n)
    infos: dict = {}
    for i, info in entries:
        infos = vec._add_info(infos, info, i)
    vec.close()
    return infos


_AWKWARD_INFOS = {
    "same keys": [(k, {"t": 0.1 * k, "g": np.full(2, k), "p": "flat"}) for k in range(3)],
    "subsets and None": [
        (0, {"h": 1.5, "end": None, "phase": "flat"}),
        (2, {"h": None, "end": "apex", "extra": 3}),  # None after a float reads NaN
        (3, {"end": "apex", "h": 2.0, "k": np.float32(1.0)}),
    ],
    "None first": [(0, {"h": None}), (1, {"h": 0.5}), (2, {"b": True})],
    "types mixed": [(0, {"x": 1}), (1, {"x": 2.5}), (2, {"x": np.float64(3.5)})],
    "same step finals": [
        (0, {"final_obs": np.ones(3), "final_info": {"h": 1.0, "end": "apex"}}),
        (0, {"h": 0.0, "end": None}),
        (1, {"h": 0.3, "end": None, "d": {"a": 1}}),
    ],
    "arrays of two kinds": [
        (0, {"a": np.ones(2)}),
        (1, {"a": np.ones(2, dtype=np.float32)}),
        (3, {"a": np.ones(2)}),
    ],
}


@pytest.mark.parametrize("case", list(_AWKWARD_INFOS))
def test_batched_infos_are_gymnasiums(case: str) -> None:
    """envs._infos.batch_infos gives the dict Gymnasium's _add_info builds one entry at a
    time: same keys, arrays, dtypes, masks and values, in these awkward cases too."""
    from envs._infos import batch_infos

    entries = _AWKWARD_INFOS[case]
    expected = _infos_one_by_one(4, entries)
    vec = gym.vector.SyncVectorEnv([lambda: gym.make("RodJump-v0")] * 4)
    got = batch_infos(4, entries, vec._add_info)
    vec.close()
    assert _same(got, expected), (got, expected)
