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


def test_unknown_config_raises():
    with pytest.raises(ValueError, match="no ppo hyperparameters"):
        load_config("ppo", "Nope-v0")
    with pytest.raises(ValueError, match="unknown algo"):
        load_config("a2c", "RodJump-v0")


@pytest.mark.parametrize("model_dir", sorted(PRETRAINED.glob("*-*")) if PRETRAINED.exists()
                         else [], ids=lambda p: p.name)  # fmt: skip
def test_pretrained_models_reproduce_their_recorded_height(model_dir):
    recorded = json.loads((model_dir / "evaluation.json").read_text())
    res = evaluate(model_dir, episodes=recorded["episodes"], seed=recorded.get("eval_seed", 0))
    assert res["height_mean"] == pytest.approx(recorded["height_mean"], rel=1e-2)
