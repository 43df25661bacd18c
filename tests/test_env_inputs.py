"""Bad input gets a clear error that names it; ends, times and limits are what they say."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from envs.jumper.env import JumpEnv
from envs.rod.env import RodJumpEnv


@pytest.mark.parametrize(
    "options, message",
    [
        ({"posture": 3}, "posture must be one of"),
        ({"posture": "crouch"}, "posture must be one of"),
        ({"joint_angles_deg": "abc"}, "joint_angles_deg must be 3 finite numbers"),
        ({"joint_angles_deg": (90, 90)}, "joint_angles_deg must be 3 finite numbers"),
        # Domire & Challis's model optimum, 40 deg of dorsiflexion: 10 deg past the ankle stop
        ({"joint_angles_deg": (84, 75, 90)}, "static optimization infeasible"),
    ],
)
def test_jump_reset_options_are_checked_each_with_its_own_message(options, message):
    env = JumpEnv()
    env.reset(seed=0)
    env.step(env.static_excitation)
    with pytest.raises(ValueError, match=message):
        env.reset(options=options)
    with pytest.raises(RuntimeError, match="call reset"):  # the old episode does not run on
        env.step(env.static_excitation)


@pytest.mark.parametrize(
    "options, message",
    [
        ({"angle": "0.5"}, "must be a finite real number"),
        ({"angle": [0.1]}, "must be a finite real number"),
        ({"angle": 2.0}, r"must lie in \[0, pi/2\]"),
        ({"angular_velocity": 1e9}, "must lie in"),
        ({"angular_velocity": float("nan")}, "finite real number"),
    ],
)
def test_rod_reset_options_are_checked(options, message):
    env = RodJumpEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.reset(options=options)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step([0.5])


def test_the_fastest_allowed_rod_start_is_physical_and_ends_cleanly():
    env = RodJumpEnv()
    w = env.params.max_start_speed
    assert 5.0 < w < 20.0  # rad/s: the speed of a hard push, not of a numerical blow-up
    env.reset(options={"angle": 0.5, "angular_velocity": w})
    total = 0.0
    while True:
        _, r, term, trunc, info = env.step([1.0])
        total += r
        if term or trunc:
            break
    assert info["failure"] is None and info["end"] == "apex"
    assert 0.0 < info["apex_height"] < 20.0 and np.isfinite(total)


@pytest.mark.parametrize("make", [RodJumpEnv, JumpEnv])
@pytest.mark.parametrize("time_limit", [0.0, -1.0, float("inf"), float("nan"), "2"])
def test_time_limit_must_be_a_finite_positive_time(make, time_limit):
    with pytest.raises(ValueError, match="time_limit"):
        make(time_limit=time_limit)


@pytest.mark.parametrize("make", [RodJumpEnv, JumpEnv])
def test_a_float32_control_step_is_the_same_env(make):
    a, b = make(control_dt=np.float32(0.01)), make()
    assert a.dt == b.dt and a.n_substeps == b.n_substeps


def _hold(env_id):
    """The action that makes an episode run to its time limit (stand still / lie still)."""
    return (
        (lambda env: env.unwrapped.static_excitation)
        if env_id == "Jump-v0"
        else (lambda env: np.zeros(1))
    )


@pytest.mark.parametrize("env_id, steps", [("Jump-v0", 200), ("RodJump-v0", 300)])
def test_registered_episode_length_and_max_episode_steps_agree_with_the_env(env_id, steps):
    assert gym.spec(env_id).max_episode_steps == steps
    for n in (steps, steps + 50):
        if n == steps:
            env = gym.make(env_id)
        else:
            env = gym.make(env_id, time_limit=n * 0.01, max_episode_steps=n)
        env.reset(seed=0)
        for k in range(1, n + 1):  # noqa: B007 (k is the steps taken)
            _, _, term, trunc, info = env.step(_hold(env_id)(env))
            assert type(term) is bool and type(trunc) is bool
            if term or trunc:
                break
        assert (k, trunc, info["end"]) == (n, True, "time_limit")
        assert info["time"] == n * env.unwrapped.dt  # counted, not accumulated


@pytest.mark.parametrize("make", [RodJumpEnv, JumpEnv])
def test_time_is_an_exact_multiple_of_the_control_step(make):
    env = make()
    env.reset(seed=0)
    for k in range(1, 31):
        _, _, term, trunc, info = env.step(env.action_space.sample() * 0)
        assert info["time"] == k * env.dt
        if term or trunc:
            break


def test_a_collapse_ends_with_its_reason():
    env = JumpEnv()
    env.reset(seed=0)
    while True:
        _, _, term, trunc, info = env.step(np.zeros(8))  # everything relaxed: it sinks
        if term or trunc:
            break
    assert term and info["end"] == "collapse" and info["failure"] is None
    assert info["jump_height"] is None


def test_the_apex_ends_with_its_reason():
    from envs.jumper.schedule import EXTENSOR_PUSH

    env = JumpEnv()
    env.reset(seed=0)
    t = 0.0
    while True:
        _, _, term, trunc, info = env.step(EXTENSOR_PUSH.excitation(t))
        t += env.dt
        if term or trunc:
            break
    assert info["end"] == "apex" and info["jump_height"] > 0


@pytest.mark.parametrize("make", [RodJumpEnv, JumpEnv])
def test_render_fps_is_real_time(make):
    assert make().metadata["render_fps"] == 100
    assert make(control_dt=0.02).metadata["render_fps"] == 50


def test_offscreen_rendering_leaves_the_video_driver_alone():
    pytest.importorskip("pygame")
    code = (
        "import os, gymnasium as gym, envs; env = gym.make('Jump-v0', render_mode='rgb_array');"
        "env.reset(); env.render(); import pygame;"
        "print(os.environ.get('SDL_VIDEODRIVER'), pygame.display.get_init())"
    )
    environ = {k: v for k, v in os.environ.items() if k != "SDL_VIDEODRIVER"}
    out = subprocess.run(
        [sys.executable, "-c", code], env=environ, capture_output=True, text=True, check=True
    )
    assert out.stdout.split()[-2:] == ["None", "False"]


def test_scoring_uses_the_start_chosen_at_reset():
    from agents.scoring import ScoreWrapper, jump_reference_height

    env = ScoreWrapper(gym.make("Jump-v0"))
    env.reset(seed=0, options={"posture": "deep"})
    assert env.score._optimum == jump_reference_height("deep") != jump_reference_height("squat")
    env.reset(seed=0, options={"joint_angles_deg": (100.0, 110.0, 100.0)})
    while True:
        _, _, term, trunc, info = env.step(np.zeros(8))
        if term or trunc:
            break
    assert info["fraction_of_optimal"] is None and "no optimum" in info["no_optimum"]


def test_a_rod_blow_up_ends_the_episode_with_a_reason():
    env = RodJumpEnv()
    env.reset(seed=0)
    env.sim.body.angular_velocity = 1e6  # as a numerical blow-up would leave it
    _, r, term, trunc, info = env.step([1.0])
    assert term and not trunc and info["end"] == "failure"
    assert "angular velocity above" in info["failure"] and np.isfinite(r)


@pytest.mark.parametrize("env_id", ["Jump-v0", "RodJump-v0", "AnkleJump-v0", "JumpLand-v0"])
def test_the_registered_reward_threshold_is_95_percent_of_the_optimum(env_id):
    from optimal.landing_reference import load_landing_reference
    from optimal.reference import load_reference
    from optimal.rod import optimal_apex_height

    env = gym.make(env_id)
    _, info = env.reset(seed=0)
    u = env.unwrapped
    if env_id == "RodJump-v0":
        apex = optimal_apex_height(u.params, 0.0, 0.0)
    elif env_id == "JumpLand-v0":  # its return: the rise from the squat, kept
        apex = load_landing_reference().figures["return"] + info["height_function"]
    elif env_id == "AnkleJump-v0":  # the default model, C
        apex = load_reference(env_id, u.model).jump_height + u.sim.standing_com_height
    else:
        apex = load_reference("Jump-v0", "squat").jump_height + u.sim.standing_com_height
    best_return = apex - info["height_function"]
    assert gym.spec(env_id).reward_threshold == math.floor(950 * best_return) / 1000
