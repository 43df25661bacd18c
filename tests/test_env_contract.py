"""The gymnasium contract, checked on every environment this package registers.

Each test runs once per id of ``env_ids`` (tests/conftest.py: the registry's entries whose
entry point is in ``envs.``); what differs between environments is in ``ENV_CASES`` there.
"""

from __future__ import annotations

import copy
import math
import pickle
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env


def test_registry_lists_this_packages_envs(env_ids, make_env):
    assert env_ids, "no env registered with an entry point in envs."
    assert {"Jump-v0", "RodJump-v0"} <= set(env_ids)
    for env_id in env_ids:
        assert type(make_env(env_id).unwrapped).__module__.startswith("envs.")


@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_check_env_passes_without_warnings(env_id, make_env, render_mode):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(make_env(env_id, render_mode=render_mode).unwrapped, skip_render_check=False)
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("start", ["default", "random_start", "reset_options"])
def test_same_seed_and_actions_are_bit_identical(
    env_id, env_case, make_env, rollout, random_actions, start
):
    kwargs, options = {}, None
    if start == "random_start":
        if not env_case.random_start:
            pytest.skip(f"{env_id} has no seeded randomness at reset")
        kwargs = env_case.random_start
    elif start == "reset_options":
        if env_case.reset_options is None:
            pytest.skip(f"{env_id} takes no reset option")
        options = env_case.reset_options
    env = make_env(env_id, **kwargs)
    actions = random_actions(env)
    a = rollout(env, actions, seed=5, options=options)
    b = rollout(make_env(env_id, **kwargs), actions, seed=5, options=options)
    assert len(a) > 10 * env.observation_space.shape[0]
    assert a.tobytes() == b.tobytes()
    # A used env reset with the same seed runs like a fresh one.
    assert rollout(env, actions, seed=5, options=options).tobytes() == a.tobytes()
    n_obs = env.observation_space.shape[0]
    if start == "random_start":  # the seed is used: another one starts elsewhere
        assert rollout(env, actions[:1], seed=6)[:n_obs].tobytes() != a[:n_obs].tobytes()
    elif start == "reset_options":  # the option is applied
        assert rollout(env, actions[:1], seed=5)[:n_obs].tobytes() != a[:n_obs].tobytes()


def _clones_and_continuations(env_id, env_case, make_env, rollout, random_actions, render_mode):
    """Step an env 10 random actions in, copy it by pickle and deepcopy, then run the
    original and the copies on 20 more: the traces of the original, then of the copies."""
    env = make_env(env_id, render_mode=render_mode, **env_case.random_start)
    env.reset(seed=3)
    for a in random_actions(env, 10):
        env.step(a)
    if render_mode is not None:
        env.render()  # a live renderer must not stop the copy
    clones = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    actions = random_actions(env, 20)
    n_obs = env.observation_space.shape[0]
    traces = []
    for e in [env, *clones]:  # the original first: the copies must not share its state
        trace = rollout(e, actions, reset=False).reshape(-1, n_obs + 5)
        frame = e.render() if render_mode is not None else np.zeros(0, np.uint8)
        traces.append((trace, frame))
    return traces


@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_pickle_and_deepcopy_continue_identically(
    env_id, env_case, make_env, rollout, random_actions, render_mode
):
    """Observations, terminated, truncated and the rendered frame, bit for bit."""
    (ref, ref_frame), *copies = _clones_and_continuations(
        env_id, env_case, make_env, rollout, random_actions, render_mode
    )
    n_obs = ref.shape[1] - 5
    cols = [*range(n_obs), n_obs + 3, n_obs + 4]  # obs | reward, grf (2) | term, trunc
    for trace, frame in copies:
        assert trace[:, cols].tobytes() == ref[:, cols].tobytes()
        assert frame.tobytes() == ref_frame.tobytes()


def test_pickle_and_deepcopy_continue_bit_for_bit_in_rewards_and_grf(
    request, env_id, env_case, make_env, rollout, random_actions
):
    if not env_case.pickle_exact:
        mark = pytest.mark.xfail(
            raises=AssertionError, strict=True, reason=env_case.pickle_exact_reason
        )
        request.applymarker(mark)
    (ref, _), *copies = _clones_and_continuations(
        env_id, env_case, make_env, rollout, random_actions, None
    )
    for trace, _ in copies:
        assert trace.tobytes() == ref.tobytes()


def test_sparse_and_dense_returns_agree(env_id, env_case, make_env):
    if env_case.lands:
        pytest.skip("a landing env's return has a landing term (tests/test_jumpland.py)")
    returns = {}
    for mode in ("dense", "sparse"):
        env = make_env(env_id, reward_mode=mode)
        _, info = env.reset(seed=0)
        h_start, h_prev = info["height_function"], info["height_function"]
        rewards = []
        for a in env_case.jump_actions(env):
            _, r, term, trunc, info = env.step(a)
            rewards.append(r)
            if mode == "dense":  # the reward is the step's rise of H
                assert r == pytest.approx(info["height_function"] - h_prev, abs=1e-12)
            h_prev = info["height_function"]
            if term or trunc:
                break
        assert term and not trunc and info["phase"] == "flight", "the jump action must jump"
        if mode == "sparse":
            assert all(r == 0.0 for r in rewards[:-1])
        total = sum(rewards)
        # The return is the rise of H from the start to the apex.
        assert total == pytest.approx(info["height_function"] - h_start, abs=1e-12)
        assert total == pytest.approx(info["apex_height"] - h_start, abs=1e-12)
        assert total > 0.01
        returns[mode] = total
    assert returns["dense"] == pytest.approx(returns["sparse"], abs=1e-12)


def _nan(n):
    a = np.full(n, 0.5)
    a[-1] = np.nan
    return a


BAD_ACTIONS = {
    "nan": (_nan, "NaN"),
    "inf": (lambda n: np.full(n, np.inf), "NaN or inf"),
    "-inf": (lambda n: np.full(n, -np.inf), "NaN or inf"),
    "too_long": (lambda n: np.full(n + 1, 0.5), "shape"),
    "too_short": (lambda n: np.full(n - 1, 0.5), "shape"),
    "2d": (lambda n: np.full((2, n), 0.5), "shape"),
    "string": (lambda n: "x", "real numbers"),
    "strings": (lambda n: ["a"] * n, "real numbers"),
    "none": (lambda n: None, "real numbers"),
    "complex": (lambda n: np.full(n, 0.5 + 0.1j), "real numbers"),
    "ragged": (lambda n: [[0.5], [0.5, 0.5]], "real numbers"),
}


@pytest.mark.parametrize("kind", list(BAD_ACTIONS))
def test_bad_actions_raise(env_id, make_env, rollout, random_actions, kind):
    make_bad, message = BAD_ACTIONS[kind]
    env = make_env(env_id)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(make_bad(env.action_space.shape[0]))
    # The refused action left the episode untouched: it goes on like a fresh one.
    actions = random_actions(env, 10)
    fresh = make_env(env_id)
    fresh.reset(seed=0)
    ref = rollout(fresh, actions, reset=False)
    assert rollout(env, actions, reset=False).tobytes() == ref.tobytes()


def test_out_of_range_actions_are_clipped(env_id, make_env, rollout, rng):
    env = make_env(env_id)
    space = env.action_space
    span = space.high - space.low
    wild = rng.uniform(space.low - span, space.high + span, (40, *space.shape))
    assert np.any(wild < space.low) and np.any(wild > space.high)
    clipped = np.clip(wild, space.low, space.high)
    a = rollout(env, wild, seed=0)
    b = rollout(make_env(env_id), clipped, seed=0)
    assert a.tobytes() == b.tobytes()


def test_render_rgb_array_frame(env_id, env_case, make_env):
    env = make_env(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8
    assert frame.ndim == 3 and frame.shape[2] == 3
    if env_case.frame_shape is not None:
        assert frame.shape == env_case.frame_shape
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 1, "blank frame"
    for a in env_case.jump_actions(env)[:20]:
        env.step(a)
    moved = env.render()
    assert moved.shape == frame.shape and moved.dtype == np.uint8
    assert not np.array_equal(moved, frame), "the frame does not follow the state"


def test_render_without_render_mode_warns_and_returns_none(env_id, make_env):
    env = make_env(env_id)
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.unwrapped.render() is None


PATTERNS = {
    "random": lambda space, rng, k: rng.uniform(space.low, space.high),
    "low": lambda space, rng, k: space.low,
    "high": lambda space, rng, k: space.high,
    "alternating": lambda space, rng, k: space.high if k % 2 else space.low,
}
MIN_STEPS = 2500  # steps per pattern, over as many episodes as that takes


@pytest.mark.parametrize("pattern", list(PATTERNS))
def test_episodes_end_within_the_time_limit_and_stay_in_bounds(
    env_id, env_case, make_env, max_steps, rng, pattern
):
    env = make_env(env_id, **env_case.random_start)
    space, limit = env.action_space, max_steps(env)
    assert limit > 0
    total, episode = 0, 0
    while total < MIN_STEPS:
        obs, info = env.reset(seed=episode)
        assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        for k in range(1, limit + 1):
            a = np.asarray(PATTERNS[pattern](space, rng, k), dtype=space.dtype)
            obs, r, term, trunc, info = env.step(a)
            assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs), obs
            assert isinstance(r, float) and math.isfinite(r)
            if term or trunc:
                break
        assert term or trunc, f"episode {episode} still running after {limit} steps"
        assert not trunc or info["time"] == pytest.approx(env.unwrapped.time_limit)
        with pytest.raises(RuntimeError, match="reset"):
            env.step(a)
        total += k
        episode += 1


def test_info_has_the_shared_keys(env_id, env_case, make_env):
    env = make_env(env_id)
    keys, final_keys = env_case.info_keys, env_case.final_info_keys
    assert {"phase", "time", "grf", "height_function"} <= keys
    assert {"apex_height", "lift_off_time"} <= final_keys
    _, info = env.reset(seed=0)
    infos = [info]
    for a in env_case.jump_actions(env):
        _, _, term, trunc, info = env.step(a)
        infos.append(info)
        if term or trunc:
            break
    assert term
    dt = env.unwrapped.dt
    for k, info in enumerate(infos):
        assert keys <= set(info), keys - set(info)
        grf = info["grf"]
        assert isinstance(grf, np.ndarray) and grf.shape == (2,) and np.all(np.isfinite(grf))
        assert math.isfinite(info["height_function"])
        if env_case.phases is not None:
            assert info["phase"] in env_case.phases
        if k < len(infos) - 1:  # the last step may stop early, at the apex
            assert info["time"] == pytest.approx(k * dt)
            assert final_keys.isdisjoint(info)
    assert 0 < infos[-1]["time"] <= (len(infos) - 1) * dt + 1e-9
    assert final_keys <= set(infos[-1]), final_keys - set(infos[-1])
    assert infos[-1]["apex_height"] == infos[-1]["height_function"]
    assert 0 < infos[-1]["lift_off_time"] <= infos[-1]["time"]
    assert infos[1]["grf"][1] > 0  # the ground pushes up while standing
    if not env_case.lands:  # and not at all at the apex
        assert infos[-1]["phase"] == "flight" and np.all(infos[-1]["grf"] == 0.0)
