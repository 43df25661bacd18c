"""Evaluation, playback and the project's files behave as users of SB3 and Gymnasium expect."""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
import tomllib

pytest.importorskip("stable_baselines3")

from agents.evaluate import evaluate, main
from agents.train import train

ROOT = Path(__file__).resolve().parents[1]
PRETRAINED = ROOT / "agents" / "pretrained"


@pytest.fixture(scope="module")
def rod_run(tmp_path_factory):
    """A tiny PPO run on the rod with checkpoints at 64 and 128 steps."""
    return train(
        "RodJump-v0",
        "ppo",
        0,
        128,
        tmp_path_factory.mktemp("runs"),
        eval_freq=64,
        eval_episodes=1,
        progress=False,
        n_envs=1,
        overrides={"n_steps": 64, "batch_size": 32},
    )


def test_evaluate_loads_the_best_the_last_or_a_chosen_checkpoint(rod_run):
    last = evaluate(rod_run, load="last")
    chosen = evaluate(rod_run, checkpoint=rod_run / "checkpoints" / "model_128_steps.zip")
    assert last["height_mean"] == chosen["height_mean"]
    first = evaluate(rod_run, checkpoint=rod_run / "checkpoints" / "model_64_steps.zip")
    assert first["model_dir"] == str(rod_run) and first["episodes"] == 1
    with pytest.raises(ValueError, match="no checkpoint"):
        evaluate(rod_run, checkpoint=rod_run / "nope.zip")


def test_stochastic_episodes_differ_and_deterministic_ones_run_once(rod_run):
    det = evaluate(rod_run, episodes=5)
    assert det["episodes"] == 1 and det["deterministic"]  # a fixed start repeats itself
    sto = evaluate(rod_run, episodes=3, deterministic=False)
    assert sto["episodes"] == 3 and len(set(sto["height_per_episode"])) == 3


def test_evaluation_output_names_the_config_and_bad_counts_are_refused(capsys):
    main([str(PRETRAINED / "RodJump-v0-random-start-ppo"), "--start-angles", "2"])
    assert capsys.readouterr().out.startswith("RodJump-v0-random-start-long ppo seed")
    main([str(PRETRAINED / "RodJump-v0-ppo")])
    out = capsys.readouterr().out
    assert out.startswith("RodJump-v0 ppo seed") and "1 deterministic episode" in out
    with pytest.raises(SystemExit) as stop:
        main([str(PRETRAINED / "RodJump-v0-ppo"), "--episodes", "0"])
    assert stop.value.code == 2 and "episodes must be" in capsys.readouterr().err


def test_enjoy_records_a_video_of_a_trained_policy(tmp_path):
    pytest.importorskip("moviepy")
    from agents.enjoy import enjoy

    (ep,) = enjoy(PRETRAINED / "RodJump-v0-ppo", video=tmp_path)
    videos = list(tmp_path.glob("*.mp4"))
    assert ep["fraction_of_optimal"] > 0.99 and len(videos) == 1
    assert videos[0].stat().st_size > 10_000


def test_reports_print_rounded_figures_so_reruns_leave_them_unchanged(tmp_path):
    from agents.report import write_report

    texts = [
        write_report(PRETRAINED / "RodJump-v0-ppo", tmp_path / str(k)).read_text() for k in range(2)
    ]
    assert texts[0] == texts[1]
    assert not re.search(r"\d\.\d{7,}", texts[0])  # no float noise digits


def test_setting_up_an_installed_venv_again_is_quick_and_quiet():
    t0 = time.perf_counter()
    out = subprocess.run(
        ["bash", "scripts/setup_venv.sh", "rl"], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0 and out.stdout == ""
    assert time.perf_counter() - t0 < 10.0  # a reinstall takes 15 s or more


def test_the_package_declares_its_license_and_the_extras_its_tools_need():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert meta["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    extras = meta["optional-dependencies"]
    assert any(d.startswith("mujoco") for d in extras["bench"])
    assert any(d.startswith("moviepy") for d in extras["video"])
    assert any(d.startswith("ray") for d in extras["ray"])  # the studies' engine


def test_hopper_runs_beside_the_jumper_in_the_benchmark():
    pytest.importorskip("mujoco")
    sys.path.insert(0, str(ROOT / "scripts"))
    from bench_jump import steps_per_second

    rate, real_time = steps_per_second("Hopper-v5", 0.2)
    assert rate > 100 and real_time > 0
