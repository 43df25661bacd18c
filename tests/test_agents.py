"""Smoke tests of the RL baselines: train a few hundred steps, resume, evaluate, pretrained."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

pytest.importorskip("stable_baselines3")

from agents.evaluate import evaluate
from agents.train import load_config, train

PRETRAINED = Path(__file__).resolve().parents[1] / "agents" / "pretrained"


@pytest.mark.parametrize("algo", ["ppo", "sac"])
@pytest.mark.parametrize("config", ["RodJump-v0", "Jump-v0"])
def test_train_resume_and_evaluate_smoke(tmp_path, algo, config):
    run = train(config, algo, seed=0, timesteps=300, run_root=tmp_path, eval_freq=200,
                eval_episodes=1, progress=False, n_envs=1)  # fmt: skip
    for name in ("config.yml", "git_revision.txt", "best_model.zip", "evaluations.npz"):
        assert (run / name).exists(), name
    assert any((run / "tb").rglob("events.out.tfevents*"))
    first = yaml.safe_load((run / "train_log.yml").read_text())[-1]["timesteps"]
    train(config, algo, seed=0, timesteps=first + 300, run_root=tmp_path, eval_freq=200,
          eval_episodes=1, progress=False, resume=run)  # fmt: skip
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


def test_unknown_config_raises():
    with pytest.raises(ValueError, match="no ppo hyperparameters"):
        load_config("ppo", "Nope-v0")
    with pytest.raises(ValueError, match="unknown algo"):
        load_config("a2c", "RodJump-v0")


@pytest.mark.parametrize("model_dir", sorted(PRETRAINED.glob("*-*")) if PRETRAINED.exists()
                         else [], ids=lambda p: p.name)  # fmt: skip
def test_pretrained_models_reproduce_their_recorded_height(model_dir):
    recorded = json.loads((model_dir / "evaluation.json").read_text())
    grid = recorded.get("start_angle_per_episode")
    res = evaluate(model_dir, episodes=recorded["episodes"], seed=recorded.get("eval_seed", 0),
                   start_angles=len(grid) if grid else None)  # fmt: skip
    assert res["height_mean"] == pytest.approx(recorded["height_mean"], rel=1e-2)
