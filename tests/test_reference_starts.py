"""ReferenceStarts (agents.wrappers): training episodes that start part-way along the shipped
optimum, the curriculum annealed to the true start."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from agents.scoring import jump_reference_height
from agents.wrappers import ReferenceStarts
from optimal.reference import load_reference
from tests.conftest import script

ROOT = Path(__file__).resolve().parents[1]


def _finish_with_reference(env: ReferenceStarts, ref, start_step: int) -> dict:
    """Step the optimum's excitations from control step ``start_step`` to the episode's end."""
    dt, i = env.unwrapped.dt, start_step
    while True:
        action = np.asarray(ref.held_excitation(i * dt, dt), np.float32).reshape(
            env.action_space.shape
        )
        _, _, term, trunc, info = env.step(action)
        i += 1
        if term or trunc:
            return info


@pytest.mark.parametrize(
    "env_id, kwargs, ref_key",
    [("Jump-v0", {}, "squat"), ("AnkleJump-v0", {"model": "C"}, "C")],
)
def test_a_prefix_finished_by_the_optimum_is_the_optimum(env_id, kwargs, ref_key):
    """The state a prefix hands over is the optimum's own: finishing the episode with the
    optimum's remaining excitations reaches its jump height, whatever the prefix length."""
    ref = load_reference(env_id, ref_key)
    env = ReferenceStarts(gym.make(env_id, **kwargs), fraction=1.0, anneal_steps=10**9)
    plain = gym.make(env_id, **kwargs)
    plain.reset(seed=0)
    whole = _finish_with_reference(plain, ref, 0)["jump_height"]  # the replay from the start
    lengths = set()
    for seed in range(6):
        _, info = env.reset(seed=seed)
        k = info.get("reference_steps", 0)
        lengths.add(k)
        assert info["time"] == pytest.approx(k * env.unwrapped.dt)
        assert _finish_with_reference(env, ref, k)["jump_height"] == pytest.approx(whole, abs=1e-9)
    assert len(lengths) > 2  # the prefix length is drawn
    assert whole > 0.99 * ref.jump_height


def test_the_curriculum_anneals_to_the_true_start_and_resumes_where_it_was():
    env = ReferenceStarts(gym.make("Jump-v0"), fraction=1.0, anneal_steps=100)
    n = len(env.actions)
    assert n == 67  # control steps of 10 ms before the optimum's lift-off at 0.6705 s
    assert env.max_prefix() == n
    squat, _ = gym.make("Jump-v0").reset(seed=0)
    env.reset(seed=1)
    for _ in range(50):
        env.step(np.zeros(8, np.float32))
    assert env.steps == 50 and env.max_prefix() == round(n * 0.5)
    for _ in range(60):
        _, _, term, trunc, _ = env.step(np.zeros(8, np.float32))
        if term or trunc:
            env.reset()
    assert env.max_prefix() == 0
    for _ in range(5):  # annealed: every episode starts at the true start
        obs, info = env.reset()
        assert info.get("reference_steps", 0) == 0
        np.testing.assert_array_equal(obs, squat)
    resumed = ReferenceStarts(gym.make("Jump-v0"), anneal_steps=100, steps_done=75)
    assert resumed.max_prefix() == round(n * 0.25)


def test_reference_starts_are_deterministic_and_keep_a_fraction_at_the_true_start():
    def starts(seed, fraction=0.5):
        env = ReferenceStarts(gym.make("Jump-v0"), fraction=fraction, anneal_steps=10**9)
        out = [env.reset(seed=seed)] + [env.reset() for _ in range(29)]
        return [(obs, info.get("reference_steps")) for obs, info in out]

    a, b = starts(4), starts(4)
    assert [k for _, k in a] == [k for _, k in b]
    assert all(np.array_equal(o, o2) for (o, _), (o2, _) in zip(a, b, strict=True))
    drawn = sum(k is not None for _, k in a)
    assert 6 < drawn < 24  # fraction 0.5
    assert all(k is None for _, k in starts(4, fraction=0.0))


def test_reference_starts_reject_bad_input_by_name():
    with pytest.raises(ValueError, match="fraction"):
        ReferenceStarts(gym.make("Jump-v0"), fraction=1.5)
    with pytest.raises(ValueError, match="anneal_steps"):
        ReferenceStarts(gym.make("Jump-v0"), anneal_steps=0)
    with pytest.raises(TypeError, match="Jump-v0 or AnkleJump-v0"):
        ReferenceStarts(gym.make("RodJump-v0"))
    with pytest.raises(TypeError):
        ReferenceStarts(gym.make("JumpLand-v0"))  # its optimum is a multiphase one
    # The squat's optimum is no demonstration from another start.
    with pytest.raises(ValueError, match="posture='deep'"):
        ReferenceStarts(gym.make("Jump-v0"), fraction=1.0).reset(
            seed=0, options={"posture": "deep"}
        )
    with pytest.raises(ValueError, match=r"lean_deg=3\.0"):
        env = ReferenceStarts(gym.make("AnkleJump-v0", model="B"), fraction=1.0)
        env.reset(seed=0, options={"lean_deg": 3.0})
    # Nor is it one for another model: another physics step, another plantarflexor.
    with pytest.raises(ValueError, match=r"physics_dt=0\.0002"):
        ReferenceStarts(gym.make("Jump-v0", physics_dt=0.0002))
    from envs.ankle.params import AnkleActuator

    with pytest.raises(ValueError, match="actuator=AnkleActuator"):
        ReferenceStarts(gym.make("AnkleJump-v0", model="B", actuator=AnkleActuator(t0_scale=0.9)))


def test_a_config_with_bad_reference_starts_is_a_usage_error():
    from agents.config import resolve_config

    cfg, _ = resolve_config("Jump-v0-reference-starts", "ppo")
    assert cfg["reference_starts"]["anneal_timesteps"] < cfg["n_timesteps"]
    bad = [
        {"fraction": 0.5},
        {"fraction": 2, "anneal_timesteps": 10},
        {"fraction": 0.5, "anneal_timesteps": 0},
    ]
    for spec in bad:
        with pytest.raises(ValueError, match="reference_starts"):
            resolve_config("Jump-v0", "ppo", overrides={"reference_starts": spec})
    with pytest.raises(ValueError, match="native"):
        resolve_config(
            "Jump-v0",
            "ppo",
            overrides={"reference_starts": {"fraction": 0.5, "anneal_timesteps": 9}},
        )


def test_passive_starts_relax_the_ankle_jumper_from_its_lean():
    from agents.wrappers import PassiveStarts

    env = PassiveStarts(gym.make("AnkleJump-v0", model="B"), fraction=1.0, max_time=1.0)
    lean, _ = gym.make("AnkleJump-v0", model="B").reset(seed=0)
    for seed in range(3):
        obs, info = env.reset(seed=seed)
        k = info["passive_steps"]
        assert 1 <= k <= 100 and info["time"] == pytest.approx(k * env.unwrapped.dt)
        assert not np.array_equal(obs, lean)  # moved: fallen forward, relaxed


def test_the_time_feature_counts_a_start_prefix():
    """After a relaxed prefix of k steps the remaining time is 1 - k / episode steps."""
    from agents.scoring import agent_view, episode_steps, time_feature
    from agents.wrappers import PassiveStarts

    # As in training: scored (the score reads the start's lean from the reset info).
    env = agent_view(PassiveStarts(gym.make("AnkleJump-v0", model="A"), 1.0, 1.0), True)
    obs, info = env.reset(seed=2)
    assert info["lean_deg"] == gym.make("AnkleJump-v0").reset(seed=0)[1]["lean_deg"]
    n = episode_steps(env)
    assert obs[-1] == pytest.approx(1 - info["passive_steps"] / n)
    obs, *_ = env.step(-np.ones(1, np.float32))  # relaxed, in the agent's [-1, 1]
    assert obs[-1] == pytest.approx(1 - (info["passive_steps"] + 1) / n)
    plain = time_feature(gym.make("AnkleJump-v0", model="A"))
    assert plain.reset(seed=2)[0][-1] == 1.0


@pytest.mark.parametrize(
    "model, config, gamma",
    [
        ("AnkleJump-v0-C-ppo", "AnkleJump-v0-C-edge-pink", "1"),
        ("RodJump-v0-tqc", "RodJump-v0", "0.99"),
    ],
)
def test_the_diagnosis_compares_a_run_with_the_optimum_under_its_own_gamma(
    capsys, model, config, gamma
):
    """scripts/discount_bias.py --runs: the shipped AnkleJump-v0-C PPO (gamma 1) reaches
    99.1 % of the optimum and the rod's TQC (gamma 0.99, from lying flat, where pushing at once
    is optimal under any gamma) 99.4 %, so each one's return under its own gamma is below the
    optimum's (the rod's: the exact feedback policy's)."""
    mod = script("discount_bias")
    mod.main(["--runs", str(ROOT / "agents/pretrained" / model)])
    rows = [r for r in capsys.readouterr().out.splitlines() if r.startswith("| ")]
    row = rows[-1].split(" | ")
    assert row[1] == config and row[2] == gamma
    policy, optimum = float(row[7]), float(row[8])
    assert policy < optimum < 1.05 * policy
    assert row[9].startswith("fails its own objective")


def test_the_seed_diagnosis_draws_a_run_against_the_optimum(tmp_path):
    mod = script("seed_diagnosis")
    run = ROOT / "agents/pretrained/Jump-v0-ppo"
    tr = mod.policy_trace(run)
    opt = mod.optimum_trace(tr["cfg"])
    assert tr["u"].shape == (len(tr["t"]) - 1, 8) and np.all((tr["u"] >= 0) & (tr["u"] <= 1))
    assert opt["info"]["jump_height"] == pytest.approx(0.3767, abs=2e-4)  # the env replay
    assert 100 * (opt["H"][0] - opt["H"].min()) == pytest.approx(14.3, abs=0.1)  # its sink
    out = mod.draw([("shipped", tr)], opt, tmp_path / "d.png")
    assert out.stat().st_size > 10_000


def test_the_seed_diagnosis_draws_an_ankle_run_against_its_models_optimum(tmp_path):
    mod = script("seed_diagnosis")
    tr = mod.policy_trace(ROOT / "agents/pretrained/AnkleJump-v0-C-ppo")
    opt = mod.optimum_trace(tr["cfg"])
    assert tr["u"].shape == (len(tr["t"]) - 1, 1) and np.all((tr["u"] >= 0) & (tr["u"] <= 1))
    # The replay is the shipped per-control-step excitation of model C, not another model's.
    ref = load_reference("AnkleJump-v0", "C")
    assert opt["info"]["jump_height"] == pytest.approx(ref.control_jump_height, rel=1e-6)
    out = mod.draw([("shipped", tr)], opt, tmp_path / "d.png")
    assert out.stat().st_size > 10_000


def test_action_saturation_counts_the_samples_clipped_past_the_box():
    mod = script("action_saturation")
    r = mod.clipped_share(ROOT / "agents/pretrained/AnkleJump-v0-B-ppo")
    p, mu = r["p"][:, 0], r["mu"][:, 0]
    assert p.shape == mu.shape and len(p) > 10 and np.all((p >= 0) & (p <= 1))
    # Most samples are clipped where the mean lies well outside [-1, 1], few where well inside
    # (the shipped policy's sigma is about 1, so a mean near the bound is clipped about half).
    far, near = np.abs(mu) > 1.5, np.abs(mu) < 0.5
    assert far.any() and near.any()
    assert np.all(p[far] > 0.5) and np.all(p[near] < 0.5)
    # Where nearly every sample is clipped, the excitation sent hardly varies.
    assert np.all(r["spread"][p > 0.99, 0] < 0.06)


def test_graded_excitation_replays_a_policy_open_loop_to_its_height():
    mod = script("graded_excitation")
    tr = script("seed_diagnosis").policy_trace(ROOT / "agents/pretrained/Jump-v0-ppo")
    assert mod.open_loop_height(tr["u"], {}) == tr["info"]["jump_height"]  # the same env
    u = tr["u"]
    assert np.all((u[:, 7] == 0.0) | (u[:, 7] == 1.0))  # the shipped policy's GMAX is bang-bang
    heights = mod.rounded_heights(u.copy(), {})
    assert len(heights) == 2 + 8
    assert heights["GMAX rounded"] == heights["as the policy"]  # rounding it changes nothing
    # Its graded TA carries height, and rounded to 0 or 1 everywhere it is still a 10 ms
    # bang-bang schedule above the shipped optimum (docs/rl-exploration.md).
    assert heights["TA rounded"] < heights["as the policy"] - 1e-4
    assert heights["all rounded"] > jump_reference_height("squat")


def test_action_saturation_measures_the_spread_of_a_beta_policy(tmp_path):
    from agents.train import train

    mod = script("action_saturation")
    run = train(
        "AnkleJump-v0-B-beta", "ppo", timesteps=2048, progress=False, seed=0,
        run_root=tmp_path, eval_freq=1024, eval_episodes=1,
    )  # fmt: skip
    r = mod.clipped_share(run)
    assert np.all(r["p"] == 0) and np.all(np.abs(r["mu"]) < 1.0)  # on the box, never clipped
    # The Beta's own std (on [-1, 1]) is twice the std of the excitation sent (on [0, 1]).
    np.testing.assert_allclose(r["spread"][-1], r["sigma"] / 2.0, rtol=0.1)
    assert np.all(r["spread"] > 0.05)  # barely trained: still spread over the box
    shipped = mod.clipped_share(ROOT / "agents/pretrained/AnkleJump-v0-B-ppo")
    assert shipped["spread"].shape == shipped["p"].shape
    assert np.all(shipped["spread"] <= 0.5 + 1e-9)  # an excitation in [0, 1] spreads <= 1/2
