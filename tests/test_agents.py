"""Smoke tests of the RL baselines: train a few hundred steps, resume, evaluate, pretrained."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from agents.config import load_config, parse_overrides
from agents.evaluate import evaluate
from agents.train import main, train

PRETRAINED = Path(__file__).resolve().parents[1] / "agents" / "pretrained"


def short_run(tmp_path, config: str, algo: str, timesteps: int, eval_freq: int, **kwargs):
    """A few hundred steps of ``agents.train.train`` into ``tmp_path``, seed 0, one
    evaluation episode, no progress bar."""
    return train(
        config,
        algo,
        seed=0,
        timesteps=timesteps,
        run_root=tmp_path,
        eval_freq=eval_freq,
        eval_episodes=1,
        progress=False,
        **kwargs,
    )


@pytest.mark.parametrize(
    ("algo", "config"),
    [(a, c) for a in ("ppo", "sac") for c in ("RodJump-v0", "Jump-v0")]
    + [("tqc", "RodJump-v0"), ("crossq", "Jump-v0")],
)
def test_train_resume_and_evaluate_smoke(tmp_path, algo, config):
    run = short_run(
        tmp_path,
        config,
        algo,
        timesteps=300,
        eval_freq=200,
        n_envs=1,
    )
    for name in ("config.yml", "git_revision.txt", "best_model.zip", "evaluations.npz"):
        assert (run / name).exists(), name
    assert any((run / "tb").rglob("events.out.tfevents*"))
    first = yaml.safe_load((run / "train_log.yml").read_text())[-1]["timesteps"]
    short_run(
        tmp_path,
        config,
        algo,
        timesteps=first + 300,
        eval_freq=200,
        resume=run,
    )
    log = yaml.safe_load((run / "train_log.yml").read_text())
    assert len(log) == 2 and log[-1]["timesteps"] >= first + 300
    # The resumed run logs into the same TensorBoard run.
    assert len([p for p in (run / "tb").iterdir() if p.is_dir()]) == 1
    res = evaluate(run, episodes=1)
    assert res["env_id"] == config and res["episodes"] == 1
    if config == "RodJump-v0":
        assert res["fraction_of_optimal_mean"] is not None


def test_exploring_starts_draw_lowering_states_deterministically():
    import math

    import gymnasium as gym

    import envs  # noqa: F401
    from agents.wrappers import ExploringStarts

    def starts(seed):
        env = ExploringStarts(gym.make("RodJump-v0", start_angle_range=(0.0, 1.55)))
        out = [env.reset(seed=seed)[1]]
        out += [env.reset()[1] for _ in range(199)]
        return [(i["start_angle"], i["start_angular_velocity"]) for i in out]

    a = starts(3)
    assert a == starts(3) and a != starts(4)
    p = gym.make("RodJump-v0").unwrapped.params
    falling = [(th, w) for th, w in a if w != 0.0]
    assert 70 < len(falling) < 130  # fraction 0.5
    for th, w in a:
        assert 0.0 <= th <= 1.55 and w <= 0.0
        # the speed of a rod released at rest from at most 1.4 rad, with no torque
        w0_sq = 1.5 * p.gravity / p.length
        assert w * w <= 2 * w0_sq * max(math.sin(1.4) - math.sin(th), 0.0) + 1e-12
    with pytest.raises(ValueError, match="fraction"):
        ExploringStarts(gym.make("RodJump-v0"), fraction=2.0)
    with pytest.raises(TypeError, match="RodJump"):
        ExploringStarts(gym.make("Jump-v0"))


def test_passive_starts_begin_in_a_relaxed_sink_deterministically():
    import gymnasium as gym
    import numpy as np

    import envs  # noqa: F401
    from agents.wrappers import PassiveStarts

    def starts(seed, fraction=0.5):
        env = PassiveStarts(gym.make("Jump-v0"), fraction=fraction, max_time=0.25)
        out = [env.reset(seed=seed)]
        out += [env.reset() for _ in range(39)]
        return [(o, i) for o, i in out]

    a = starts(3)
    assert [i.get("passive_steps") for _, i in a] == [i.get("passive_steps") for _, i in starts(3)]
    assert all(np.array_equal(o, o2) for (o, _), (o2, _) in zip(a, starts(3), strict=True))
    squat = gym.make("Jump-v0").reset(seed=0)[0]
    k = [i.get("passive_steps") for _, i in a]
    assert 8 < sum(x is not None for x in k) < 32  # fraction 0.5
    for o, i in a:
        if i.get("passive_steps") is None:
            np.testing.assert_array_equal(o, squat)
        else:
            assert 1 <= i["passive_steps"] <= 25
            assert i["time"] == pytest.approx(0.01 * i["passive_steps"])
            # relaxed: activations fall towards their floor; sinking: COM lower, moving down
            assert np.all(o[8:16] <= squat[8:16]) and o[8:16].sum() < squat[8:16].sum()
            assert o[26] < squat[26] and o[28] < 0.0
    assert all(i.get("passive_steps") is None for _, i in starts(3, fraction=0.0))
    with pytest.raises(ValueError, match="max_time"):
        PassiveStarts(gym.make("Jump-v0"), max_time=0.0)
    with pytest.raises(TypeError, match="Jump-v0"):
        PassiveStarts(gym.make("RodJump-v0"))


@pytest.mark.parametrize("env_id, steps", [("RodJump-v0", 300), ("Jump-v0", 200)])
def test_time_feature_runs_from_one_to_zero_at_the_time_limit(env_id, steps):
    import gymnasium as gym
    import numpy as np

    import envs  # noqa: F401
    from agents.scoring import episode_steps, time_feature

    env = time_feature(gym.make(env_id))
    assert episode_steps(env) == steps
    obs, _ = env.reset(seed=0)
    assert obs[-1] == 1.0
    if env_id == "Jump-v0":  # holding the static squat's excitations keeps it standing
        action = env.unwrapped.static_excitation.astype(np.float32)
    else:  # no torque: the rod lies on the ground until the time limit
        action = np.zeros(1, np.float32)
    for k in range(1, steps + 1):
        obs, _, term, trunc, _ = env.step(action)
        assert obs[-1] == pytest.approx(1.0 - k / steps)
        assert not term and trunc == (k == steps)


def test_model_selection_cycles_through_validation_start_angles(tmp_path):
    import gymnasium as gym
    import numpy as np

    import envs  # noqa: F401
    from agents.wrappers import StartAngleCycle

    env = StartAngleCycle(gym.make("RodJump-v0", start_angle_range=(0.0, 1.55)), [0.1, 0.2, 0.3])
    angles = [env.reset(seed=1)[1]["start_angle"]]
    angles += [env.reset()[1]["start_angle"] for _ in range(3)]
    assert angles == [0.1, 0.2, 0.3, 0.1]
    assert env.reset(seed=2)[1]["start_angle"] == 0.1  # every evaluation starts the list again
    assert env.reset(options={"angle": 0.7})[1]["start_angle"] == 0.7
    mid = StartAngleCycle.bin_midpoints(0.0, 1.55, 16)
    assert mid[0] == pytest.approx(1.55 / 32) and mid[-1] == pytest.approx(1.55 - 1.55 / 32)
    run = short_run(
        tmp_path,
        "RodJump-v0-random-start",
        "ppo",
        timesteps=512,
        eval_freq=200,
        n_envs=1,
        overrides={"eval_start_angles": 3, "n_steps": 256},
    )
    ev = np.load(run / "evaluations.npz")
    assert ev["results"].shape[1] == 3  # one validation episode per start angle


def test_best_model_on_the_worst_validation_start(tmp_path):
    """``best_model_metric: worst_fraction`` keeps the model whose lowest fraction of the
    optimum over the validation starts is highest; the record beside it is what the saved
    model and statistics reproduce, and a resumed run starts from that record."""
    from agents.evaluate import load_agent, run_episode
    from agents.wrappers import StartAngleCycle

    assert StartAngleCycle.from_config(0.0, 1.5, {"n": 3, "include_ends": True}) == [0, 0.75, 1.5]
    assert StartAngleCycle.from_config(0.0, 1.5, 2) == [0.375, 1.125]
    assert StartAngleCycle.from_config(0.0, 1.5, {"n": 2}) == [0.375, 1.125]
    for bad in ({"n": 1, "include_ends": True}, {"m": 3}, True, "3"):
        with pytest.raises(ValueError):
            StartAngleCycle.from_config(0.0, 1.5, bad)
    overrides = {
        "eval_start_angles": {"n": 3, "include_ends": True},
        "n_steps": 128,
        "best_model_metric": "worst_fraction",
    }
    run = short_run(
        tmp_path,
        "RodJump-v0-random-start",
        "ppo",
        timesteps=512,
        eval_freq=128,
        n_envs=1,
        overrides=overrides,
    )
    best = json.loads((run / "best_model.json").read_text())
    assert best["metric"] == "worst_fraction" and best["timesteps"] in (128, 256, 384, 512)
    model, cfg, norm = load_agent(run)
    from agents.env_factory import evaluation_env

    env = evaluation_env(cfg)
    worst = min(
        run_episode(model, norm, env, 0, options={"angle": a})["fraction_of_optimal"]
        for a in (0.0, 0.775, 1.55)
    )
    assert worst == pytest.approx(best["value"], abs=1e-12)
    short_run(
        tmp_path,
        "RodJump-v0-random-start",
        "ppo",
        timesteps=640,
        eval_freq=128,
        resume=run,
    )
    again = json.loads((run / "best_model.json").read_text())
    assert again["value"] >= best["value"]
    assert again == best or again["timesteps"] == 640
    # The benchmark's learning curve of the run: every evaluation, the resumed ones included.
    from agents.benchmark import learning_curve, plot_learning_curves

    curve = learning_curve(run)
    assert curve["timesteps"] == [128, 256, 384, 512, 640]
    worst_seen = max(curve["worst_fraction_of_optimal"])  # TensorBoard keeps float32
    assert worst_seen == pytest.approx(again["value"], rel=1e-6)
    assert all(
        w <= m
        for w, m in zip(
            curve["worst_fraction_of_optimal"], curve["fraction_of_optimal"], strict=True
        )
    )
    rec = {"config": "RodJump-v0-random-start", "algo": "ppo", "seed": 0, "learning_curve": curve}
    png = plot_learning_curves([rec], tmp_path / "curves.png")
    assert png.read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(ValueError, match="best_model_metric"):
        short_run(
            tmp_path,
            "RodJump-v0",
            "ppo",
            timesteps=64,
            eval_freq=64,
            n_envs=1,
            overrides={"best_model_metric": "median", "n_steps": 64, "batch_size": 64},
        )


def test_start_angle_grid_evaluation():
    from agents.evaluate import start_angle_grid

    cfg = {"env_id": "RodJump-v0", "hyperparams": {"env_kwargs": {"start_angle_range": [0, 1.5]}}}
    assert start_angle_grid(cfg, 3) == [0.0, 0.75, 1.5]
    with pytest.raises(ValueError, match="RodJump-v0 option"):
        start_angle_grid({"env_id": "Jump-v0", "hyperparams": {}}, 3)
    with pytest.raises(ValueError, match="at least one"):
        start_angle_grid(cfg, 0)
    model_dir = PRETRAINED / "RodJump-v0-ppo"  # trained from lying flat: no range, angle 0
    if model_dir.exists():
        res = evaluate(model_dir, start_angles=2)
        assert res["episodes"] == 2 and res["start_angle_per_episode"] == [0.0, 0.0]
        assert res["fraction_of_optimal_min"] == pytest.approx(res["fraction_of_optimal_mean"])


def test_a_rerun_of_a_seed_replaces_its_benchmark_record():
    from agents.benchmark import replace_record

    def rec(config, seed, run):
        return {"config": config, "algo": "ppo", "seed": seed, "run_dir": run}

    old = [rec("RodJump-v0", 0, "a"), rec("RodJump-v0", 1, "b"), rec("Jump-v0", 0, "c")]
    new = replace_record(old, rec("RodJump-v0", 0, "d"))
    assert sorted(r["run_dir"] for r in new) == ["b", "c", "d"]
    assert len(replace_record(new, rec("RodJump-v0", 0, "d"))) == 3  # re-recording a run


def test_the_table_names_a_seed_that_never_lifts_off():
    # A best model that never leaves the ground scores -inf m (fraction 0): the height column
    # averages the seeds that jumped and names the one that did not, instead of -inf +- nan.
    from agents.benchmark import height_cell

    assert height_cell(np.array([0.1, 0.3]), [0, 1]) == "0.2000 +- 0.1000"
    assert height_cell(np.array([0.1, -np.inf, 0.3]), [0, 1, 2]) == (
        "0.2000 +- 0.1000 (seed 1: no lift-off)"
    )
    assert height_cell(np.array([-np.inf]), [4]) == "no lift-off (seed 4)"


def test_a_sweep_started_again_skips_only_finished_recorded_runs(tmp_path):
    from agents.benchmark import recorded

    done, gone = tmp_path / "done", tmp_path / "gone"
    done.mkdir()
    (done / "train_log.yml").write_text("[]")
    records = [
        {"config": "Jump-v0", "algo": "ppo", "seed": 0, "run_dir": str(done)},
        {"config": "Jump-v0", "algo": "ppo", "seed": 1, "run_dir": str(gone)},
    ]
    assert recorded(records, "Jump-v0", "ppo", 0)
    assert not recorded(records, "Jump-v0", "ppo", 1)  # its run folder is not here
    assert not recorded(records, "Jump-v0", "sac", 0)


def test_the_entropy_schedule_falls_to_zero_and_resumes_along_it(tmp_path):
    from stable_baselines3 import PPO

    from agents.callbacks import EntropyAnneal

    assert EntropyAnneal(0.01, 200).coefficient(50) == pytest.approx(0.0075)
    assert EntropyAnneal(0.01, 200).coefficient(400) == 0.0
    held = EntropyAnneal(0.01, 200, hold_timesteps=100)
    assert held.coefficient(0) == held.coefficient(100) == 0.01
    assert held.coefficient(150) == pytest.approx(0.005)
    assert held.coefficient(250) == 0.0
    schedule = {"ent_coef": 0.01, "ent_coef_anneal_timesteps": 256, "n_steps": 64,
                "batch_size": 64}  # fmt: skip
    run = short_run(tmp_path, "RodJump-v0", "ppo", 128, 1000, n_envs=1, overrides=schedule)
    # The update after the rollout ending at step 128 used half the starting coefficient.
    assert PPO.load(str(run / "final_model.zip")).ent_coef == pytest.approx(0.005)
    short_run(tmp_path, "RodJump-v0", "ppo", 320, 1000, resume=run)
    assert PPO.load(str(run / "final_model.zip")).ent_coef == 0.0
    for algo, bad in (
        ("sac", {}),
        ("ppo", {"ent_coef": 0.0}),
        ("ppo", {"ent_coef_hold_timesteps": 100}),
    ):
        with pytest.raises(SystemExit):
            main(["--env", "RodJump-v0", "--algo", algo, "--runs", str(tmp_path), "--hyperparams",
                  "ent_coef_anneal_timesteps=100",
                  *(f"{k}={v}" for k, v in bad.items())])  # fmt: skip


def test_a_remedy_config_has_its_base_config_target():
    from agents.benchmark import target_of

    assert target_of("Jump-v0-passive-starts") == target_of("Jump-v0") == 98.0
    assert target_of("RodJump-v0-random-start") == 99.5
    assert target_of("AnkleJump-v0-B-passive-starts") == 99.0
    assert target_of("Jump-v0-preferred") == 98.0
    assert target_of("JumpLand-v0") is None


def test_variants_compete_for_their_config_s_pretrained_model_demonstrations_apart():
    from agents.benchmark import export_name

    def rec(config, algo="ppo", demo=False):
        return {"config": config, "algo": algo, "uses_optimum": demo}

    assert export_name(rec("Jump-v0-passive-starts")) == "Jump-v0-ppo"
    assert export_name(rec("Jump-v0-reference-starts", demo=True)) == "Jump-v0-ppo-demonstrations"
    assert export_name(rec("RodJump-v0-random-start", "sac")) == "RodJump-v0-random-start-sac"
    assert export_name(rec("AnkleJump-v0-B-passive-starts")) == "AnkleJump-v0-B-ppo"
    assert export_name(rec("Jump-v0-deep")) == "Jump-v0-deep-ppo"  # another task, not a variant
    assert export_name(rec("Other-v0")) is None


def test_an_export_keeps_a_shipped_model_that_scores_at_least_the_best_record(tmp_path, capsys):
    import json

    from agents.benchmark import export_pretrained, shipped_fraction

    (tmp_path / "Jump-v0-ppo").mkdir()
    (tmp_path / "Jump-v0-ppo" / "evaluation.json").write_text(
        json.dumps({"fraction_of_optimal_mean": 0.908})
    )
    assert shipped_fraction(tmp_path / "Jump-v0-ppo") == 0.908
    assert shipped_fraction(tmp_path / "none") is None
    rec = {"config": "Jump-v0-gsde", "algo": "ppo", "seed": 0, "fraction_of_optimal": 0.82,
           "run_dir": str(tmp_path / "no-such-run")}  # fmt: skip
    assert export_pretrained([rec], out=tmp_path) == []  # kept: nothing copied
    assert "kept" in capsys.readouterr().out


def test_unknown_config_raises():
    with pytest.raises(ValueError, match="no ppo hyperparameters"):
        load_config("ppo", "Nope-v0")
    with pytest.raises(ValueError, match="unknown algo"):
        load_config("a2c", "RodJump-v0")


def test_hyperparameter_overrides_reach_the_model_and_the_run_record(tmp_path):
    assert parse_overrides(["gamma=1.0", "policy_kwargs={net_arch: [8, 8]}"]) == {
        "gamma": 1.0,
        "policy_kwargs": {"net_arch": [8, 8]},
    }
    with pytest.raises(ValueError, match="KEY=VALUE"):
        parse_overrides(["gamma"])
    run = short_run(
        tmp_path,
        "RodJump-v0",
        "sac",
        timesteps=200,
        eval_freq=1000,
        overrides={
            "gamma": 1.0,
            "target_entropy": -0.5,
            "time_feature": True,
            "replay_buffer_kwargs": {"handle_timeout_termination": False},
        },
    )
    meta = yaml.safe_load((run / "config.yml").read_text())
    assert meta["hyperparams"]["gamma"] == 1.0 and meta["hyperparams"]["target_entropy"] == -0.5
    assert "--hyperparams 'gamma=1.0'" in meta["command"]
    from stable_baselines3 import SAC

    model = SAC.load(str(run / "final_model.zip"), device="cpu")
    assert model.gamma == 1.0 and model.target_entropy == -0.5
    assert model.observation_space.shape == (6,)  # the rod's 5 + the time feature
    assert not model.replay_buffer.handle_timeout_termination
    res = evaluate(run, episodes=1)  # evaluation adds the same time feature
    assert res["fraction_of_optimal_mean"] is not None
    with pytest.raises(SystemExit):  # a resumed run keeps its recorded config
        main(["--resume", str(run), "--hyperparams", "gamma=0.5"])


@pytest.mark.parametrize(
    "model_dir", sorted(PRETRAINED.glob("*-*")) if PRETRAINED.exists() else [], ids=lambda p: p.name
)
def test_pretrained_models_reproduce_their_recorded_height(model_dir):
    recorded = json.loads((model_dir / "evaluation.json").read_text())
    grid = recorded.get("start_angle_per_episode")
    res = evaluate(
        model_dir,
        episodes=recorded["episodes"],
        seed=recorded.get("eval_seed", 0),
        start_angles=len(grid) if grid else None,
    )
    assert res["height_mean"] == pytest.approx(recorded["height_mean"], rel=1e-2)


def test_countermovement_depth_of_the_exact_rod_optimum():
    """The exact optimum lowers the rod onto the ground stop before pushing: H falls from its
    start value (L/2) sin(theta0) to 0 there, so the depth is (L/2) sin(theta0); lying flat
    at the start there is nothing to lower."""
    import gymnasium as gym

    import envs  # noqa: F401
    from agents.evaluate import run_episode
    from agents.scoring import agent_view
    from optimal.rod import OptimalRodPolicy

    env = agent_view(gym.make("RodJump-v0", start_angle_range=(0.0, 1.55)))
    params = env.unwrapped.params
    policy = OptimalRodPolicy(params)

    class Exact:  # a stand-in for an SB3 model: the optimal torque as an action in [-1, 1]
        def predict(self, obs, deterministic=True):
            u = policy(float(obs[0][0]), float(obs[0][1]))
            return np.array([[2.0 * u - 1.0]], dtype=np.float32), None

    for theta0 in (0.0, 0.8):
        ep = run_episode(Exact(), None, env, seed=0, options={"angle": theta0})
        assert ep["fraction_of_optimal"] > 0.99
        depth = params.length / 2 * np.sin(theta0)
        # H is sampled at the 10 ms control steps; the push starts within the step of the
        # impact, so the lowest sample may lie up to a step's rise (< 1 mm) above 0.
        assert depth - 1e-3 < ep["countermovement_depth"] <= depth + 1e-9


def test_a_run_without_logged_fractions_gets_its_checkpoints_scored(tmp_path):
    """JumpLand-v0 trained with no evaluations: the learning curve scores its checkpoints
    against the multiphase optimum, each as agents.evaluate scores it."""
    from agents.benchmark import checkpoint_curve, learning_curve

    run = short_run(
        tmp_path, "JumpLand-v0", "ppo", timesteps=256, eval_freq=0, save_freq=128, n_envs=1,
        overrides={"n_steps": 128, "batch_size": 64},
    )  # fmt: skip
    curve = learning_curve(run)
    assert curve == checkpoint_curve(run)
    assert curve["timesteps"] == [128, 256]
    again = evaluate(run, 1, seed=1000, checkpoint=run / "checkpoints/model_256_steps.zip")
    assert curve["fraction_of_optimal"][1] == again["fraction_of_optimal_mean"]
    assert checkpoint_curve(run, points=1)["timesteps"] == [256]  # the last kept
