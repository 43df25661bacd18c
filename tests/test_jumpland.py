"""JumpLand-v0: Jump-v0's propulsion, then flight and landing, and the landing's reward."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
import envs.jumper.land_env as land_env
from tests.conftest import ENV_CASES

DROP = {"start": "drop", "drop_height": 0.2, "joint_angles_deg": (112.3, 140.0, 114.6)}


def _episode(env, actions=None, options=None):
    """Rewards and infos of one episode (``actions`` per step, default: hold still)."""
    _, info = env.reset(seed=0, options=options)
    rewards, infos = [], [info]
    for k in range(10_000):
        a = env.unwrapped.static_excitation if actions is None else actions[k]
        _, r, term, trunc, info = env.step(a)
        rewards.append(r)
        infos.append(info)
        if term or trunc:
            return rewards, infos


def _jump_actions(env):
    return ENV_CASES["JumpLand-v0"].jump_actions(env)


def test_the_propulsion_and_flight_are_jump_v0s_bit_for_bit():
    jump, land = gym.make("Jump-v0"), gym.make("JumpLand-v0")
    actions = _jump_actions(land)
    rewards, infos = _episode(jump, actions)
    rewards_land, infos_land = _episode(land, actions)
    n = len(rewards) - 1  # Jump-v0's last step stops inside its control step, at the apex
    assert rewards_land[:n] == rewards[:n]
    for a, b in zip(infos[: n + 1], infos_land[: n + 1], strict=True):
        np.testing.assert_array_equal(a["com"], b["com"])
    phases = [i["phase"] for i in infos_land]
    first = {p: phases.index(p) for p in ("propulsion", "flight", "landing")}
    assert first["propulsion"] < first["flight"] < first["landing"]
    assert infos_land[-1]["jump_height"] == pytest.approx(infos[-1]["jump_height"], abs=1e-12)


@pytest.mark.parametrize("mode", ["dense", "sparse"])
def test_a_failed_landing_forfeits_the_height_and_pays_for_its_impact(mode):
    """Extensors on throughout: it jumps, lands and collapses; the return is only the
    impact penalty, the same in both reward modes."""
    env = gym.make("JumpLand-v0", reward_mode=mode, impact_penalty=0.01, grf_threshold_bw=1.0)
    rewards, infos = _episode(env, _jump_actions(env))
    last = infos[-1]
    assert last["end"] in ("collapse", "joint_range") and not last["landed"]
    assert last["jump_height"] > 0.05  # it jumped: there was a height to forfeit
    penalty = 0.01 * max(0.0, last["landing_grf_peak_bw"] - 1.0)
    assert penalty > 0.0
    assert sum(rewards) == pytest.approx(-penalty, abs=1e-12)
    assert last["episode_return"] == pytest.approx(sum(rewards), abs=1e-12)
    if mode == "sparse":
        assert all(r == 0.0 for r in rewards[:-1])


def test_coming_to_rest_ends_the_episode_and_keeps_the_height(monkeypatch):
    """With rest thresholds no motion stays under, any landing is 'at rest' from touch-down:
    the episode ends 0.2 s later, landed, the height (none, for a drop) kept."""
    monkeypatch.setattr(land_env, "REST_COM_SPEED", 1e9)
    monkeypatch.setattr(land_env, "REST_JOINT_SPEED", 1e9)
    env = gym.make("JumpLand-v0", impact_penalty=0.0)
    upright = (123.85, 179.5, 161.6)  # it collapses later than 0.2 s after touch-down
    drop = {**DROP, "drop_height": 0.01, "joint_angles_deg": upright}
    rewards, infos = _episode(env, options=drop)
    last = infos[-1]
    assert last["end"] == "rest" and last["landed"]
    dt = env.unwrapped.dt
    assert 0.0 <= last["time_to_rest"] < dt + 1e-9
    assert last["time"] == pytest.approx(last["touch_down_time"] + 0.2, abs=dt + 1e-9)
    assert sum(rewards) == 0.0 and last["impacts"][0]["point"] == "flat"
    assert last["episode_return"] == 0.0


def test_a_drop_without_a_posture_starts_from_the_drop_posture():
    from envs.jumper.landing import DROP_POSTURE_DEG

    _, info = gym.make("JumpLand-v0").reset(options={"start": "drop"})
    assert info["phase"] == "flight"
    explicit = gym.make("JumpLand-v0")
    _, same = explicit.reset(options={"start": "drop", "joint_angles_deg": DROP_POSTURE_DEG})
    np.testing.assert_array_equal(info["com"], same["com"])


def test_a_drop_starts_at_rest_in_the_air_at_its_height():
    env = gym.make("JumpLand-v0")
    _, info = env.reset(options=DROP)
    sim = env.unwrapped.sim
    assert info["phase"] == "flight" and not sim.on_ground
    assert sim.com_velocity.tolist() == [0.0, 0.0]
    standing = gym.make("JumpLand-v0")
    _, stand = standing.reset(options={"joint_angles_deg": DROP["joint_angles_deg"]})
    assert info["com"][1] - stand["com"][1] == pytest.approx(0.2, abs=1e-9)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: gym.make("JumpLand-v0", impact_penalty=-1.0), "impact_penalty .* got -1.0"),
        (lambda: gym.make("JumpLand-v0", grf_threshold_bw=0.0), "grf_threshold_bw .* got 0.0"),
        (lambda: gym.make("JumpLand-v0").reset(options={"start": "walk"}), "start .* 'walk'"),
        (
            lambda: gym.make("JumpLand-v0").reset(options={**DROP, "drop_height": -1.0}),
            "drop height .* got -1.0",
        ),
    ],
)
def test_bad_landing_input_is_a_clear_error(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_the_multiphase_problem_flies_the_shipped_propulsion_and_scores_a_fall_below_rest():
    from optimal.landing import N_NODE_PARAMS, N_PARAMS, episode, shipped_propulsion, split
    from optimal.reference import load_reference

    x = np.r_[shipped_propulsion(), np.full(N_NODE_PARAMS, 0.2)]
    first, again = episode(x), episode(x)
    assert first["score"] == again["score"]  # deterministic
    np.testing.assert_array_equal(first["x"], again["x"])
    ref = load_reference("Jump-v0", "squat")
    assert first["jump_height"] == pytest.approx(ref.jump_height, rel=2e-3)  # 5 ms steps held
    assert first["touch_down_time"] is not None and first["end"] != "rest"
    assert -1.0 <= first["score"] < -0.5 + 0.5 * 0.7  # below any landing at rest
    with pytest.raises(ValueError, match=f"expected {N_PARAMS} parameters, got 3"):
        split([0.1, 0.2, 0.3])


def test_a_feedback_landing_is_a_node_solution_replayed_bit_for_bit():
    from optimal import landing, landing_search

    rng = np.random.default_rng(3)
    z = np.r_[landing.shipped_propulsion(), rng.uniform(0.3, 0.7, landing_search.N_LAW)]
    by_law = landing_search.episode(z)
    by_nodes = landing.episode(by_law["x"])
    assert by_nodes["score"] == by_law["score"] and by_nodes["time"] == by_law["time"]
    np.testing.assert_array_equal(by_nodes["x"], by_law["x"])


def test_a_flight_ending_before_its_apex_keeps_only_the_height_reached():
    """Touching down while the COM still rises reached no ballistic apex: the flight's record
    and the env's height become the COM height at touch-down."""
    from envs.jumper.landing import _apex_reached

    env = gym.make("JumpLand-v0")
    actions = _jump_actions(env)
    env.reset(seed=0)
    sim, k = env.unwrapped.sim, 0
    while sim.lift_off_time is None:
        env.step(actions[k])
        k += 1
    predicted = sim.flights[0][1]
    assert sim.com_velocity[1] > 0.0 and predicted > sim.com[1]
    _apex_reached(sim)
    assert sim.flights[0][1] == sim.flight_height == sim.com[1]
    assert env.unwrapped._height() == sim.com[1]
