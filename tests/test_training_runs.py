"""Training runs keep every record: recorded commands, resumes, kills, checkpoints, bad input."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from agents.config import parse_overrides, resolve_config
from agents.run_folder import new_run_dir
from agents.train import _parser, main, train

ROD_PPO = {"n_steps": 64, "batch_size": 32}  # a few quick PPO updates on the rod


def _run(tmp_path, timesteps, **kwargs):
    kwargs.setdefault("overrides", ROD_PPO)
    return train("RodJump-v0", "ppo", 0, timesteps, tmp_path, progress=False, n_envs=1, **kwargs)


def _evaluated_steps(run: Path) -> list[int]:
    return [int(t) for t in np.load(run / "evaluations.npz")["timesteps"]]


def test_the_recorded_command_resolves_to_the_same_config(tmp_path):
    args = ["--env", "RodJump-v0", "--algo", "ppo", "--timesteps", "64", "--n-envs", "1"]
    args += ["--hyperparams", "n_steps=64", "--hyperparams", "batch_size=32", "gamma=0.95"]
    args += ["--runs", str(tmp_path), "--no-progress", "--eval-freq", "0"]
    main(args)
    (config,) = tmp_path.glob("RodJump-v0/ppo/*/config.yml")
    meta = yaml.safe_load(config.read_text())
    assert meta["hyperparams"]["n_steps"] == 64 and meta["hyperparams"]["batch_size"] == 32
    again = _parser().parse_args(shlex.split(meta["command"])[3:])
    cfg, steps = resolve_config(
        again.env, again.algo, again.timesteps, again.n_envs, parse_overrides(again.hyperparams)
    )
    assert cfg == meta["hyperparams"] and steps == meta["timesteps"]


def test_a_finished_run_resumes_only_with_more_steps_and_keeps_its_newest_model(tmp_path):
    run = _run(tmp_path, 128, eval_freq=64)
    final = (run / "final_model.zip").read_bytes()
    log = (run / "train_log.yml").read_text()
    with pytest.raises(ValueError, match="trained 128 steps already"):
        train("RodJump-v0", "ppo", 0, 128, tmp_path, progress=False, resume=run)
    assert (run / "final_model.zip").read_bytes() == final
    assert (run / "train_log.yml").read_text() == log
    train("RodJump-v0", "ppo", 0, 192, tmp_path, progress=False, resume=run, eval_freq=64)
    records = yaml.safe_load((run / "train_log.yml").read_text())
    assert [r["timesteps"] for r in records] == [128, 192]
    assert yaml.safe_load((run / "config.yml").read_text())["timesteps"] == 192
    assert all(r["steps_per_second"] > 0 for r in records)


def test_evaluations_survive_a_kill_and_a_resume(tmp_path):
    run = _run(tmp_path, 256, eval_freq=64, save_freq=128)
    assert _evaluated_steps(run) == [64, 128, 192, 256]
    # Killed after the evaluation at 192 steps: the newest state on disk is the 128 checkpoint.
    for name in ("final_model.zip", "final_vecnormalize.pkl", "train_log.yml"):
        (run / name).unlink(missing_ok=True)
    for path in (run / "checkpoints").glob("*_256_steps.*"):
        path.unlink()
    train("RodJump-v0", "ppo", 0, 256, tmp_path, progress=False, resume=run, eval_freq=64)
    assert _evaluated_steps(run) == [64, 128, 192, 256]  # 192 and 256 again, 64 and 128 kept
    assert (run / "best_model.json").exists()


def test_a_killed_segment_s_time_up_to_its_checkpoint_counts_in_the_wall_time(tmp_path):
    import os

    from agents.train import SEGMENT_FILE

    run = _run(tmp_path, 256, eval_freq=0, save_freq=128)
    assert not (run / SEGMENT_FILE).exists()  # a finished segment leaves none
    # Killed after its 128-step checkpoint, 40 s after it started: what the kill leaves.
    for name in ("final_model.zip", "final_vecnormalize.pkl", "train_log.yml"):
        (run / name).unlink(missing_ok=True)
    for path in (run / "checkpoints").glob("*_256_steps.*"):
        path.unlink()
    checkpoint = next((run / "checkpoints").glob("model_128_steps.zip"))
    start = checkpoint.stat().st_mtime - 40.0
    (run / SEGMENT_FILE).write_text(yaml.safe_dump({"start_time": start, "interrupted_s": 0.0}))
    os.utime(checkpoint, (start + 40.0, start + 40.0))
    train("RodJump-v0", "ppo", 0, 256, tmp_path, progress=False, resume=run, eval_freq=0)
    (record,) = yaml.safe_load((run / "train_log.yml").read_text())
    assert record["interrupted_s"] == pytest.approx(40.0, abs=0.1)
    assert record["wall_time_s"] > 40.0
    assert not (run / SEGMENT_FILE).exists()


def test_a_run_killed_before_its_first_checkpoint_says_it_starts_again(tmp_path, capsys):
    run = _run(tmp_path, 64, eval_freq=0)
    for path in [*(run / "checkpoints").glob("*"), run / "final_model.zip", run / "train_log.yml"]:
        path.unlink()
    train("RodJump-v0", "ppo", 0, 64, tmp_path, progress=False, resume=run, eval_freq=0)
    assert (
        "no checkpoint to resume from: training starts again at step 0" in capsys.readouterr().out
    )


def test_eval_freq_zero_means_no_evaluation_and_save_freq_its_own_checkpoints(tmp_path):
    run = _run(tmp_path, 128, eval_freq=0, save_freq=64)
    assert not (run / "evaluations.npz").exists() and not (run / "best_model.zip").exists()
    saved = sorted(p.name for p in (run / "checkpoints").glob("model_*_steps.zip"))
    assert saved == ["model_128_steps.zip", "model_64_steps.zip"]


def test_same_seed_runs_started_in_the_same_second_get_their_own_folders(tmp_path):
    folders = {new_run_dir(tmp_path, "RodJump-v0", "ppo", 0) for _ in range(3)}
    assert len(folders) == 3 and all(f.is_dir() for f in folders)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--hyperparams", "foo=1"], "unknown hyperparameter 'foo'"),
        (["--hyperparams", "env_kwargs={max_torque: -1}"], "cannot make RodJump-v0"),
        (["--n-envs", "0"], "n_envs must be a whole number >= 1"),
        (["--timesteps", "-5"], "timesteps must be a whole number >= 1"),
        (["--hyperparams", "seed=3"], "set by agents.train"),
        (["--hyperparams", "gamma=x"], "gamma must be a number"),
        (["--hyperparams", "learning_rate=abc"], "learning rate schedule"),
        (["--hyperparams", "batch_size=0"], "batch_size"),
        (["--hyperparams", "eval_start_angles={n: 5}"], "needs env_kwargs.start_angle_range"),
        (["--hyperparams", "exploring_starts={fraction: 2}"], "fraction must lie in"),
        (["--hyperparams", "n_timesteps=2e5"], "n_timesteps must be a whole number"),
    ],
)
def test_bad_training_input_is_a_usage_error_before_any_run_folder(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as stop:
        main(["--env", "RodJump-v0", "--runs", str(tmp_path), "--no-progress", *args])
    assert stop.value.code == 2 and message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_an_unknown_config_names_the_known_ones(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["--env", "Nope-v0", "--runs", str(tmp_path)])
    err = capsys.readouterr().err
    assert "no ppo hyperparameters for 'Nope-v0'" in err and "RodJump-v0" in err


def test_only_the_newest_replay_buffer_is_kept_and_none_on_request(tmp_path):
    sac = {"learning_starts": 16, "buffer_size": 2000, "batch_size": 16}
    run = train(
        "RodJump-v0", "sac", 0, 96, tmp_path, 0, progress=False, overrides=sac, save_freq=32
    )
    buffers = sorted(p.name for p in (run / "checkpoints").glob("model_replay_buffer_*"))
    assert buffers == ["model_replay_buffer_96_steps.pkl"]
    run = train(
        "RodJump-v0",
        "sac",
        0,
        64,
        tmp_path,
        0,
        progress=False,
        overrides={**sac, "save_replay_buffer": False},
        save_freq=32,
    )
    assert list((run / "checkpoints").glob("model_replay_buffer_*")) == []


def test_the_newest_complete_checkpoint_is_resumed_not_a_half_written_one(tmp_path):
    from agents.run_folder import checkpoint_paths, latest_state

    for steps, parts in ((10000, 3), (20000, 1)):  # killed while writing the 20000 buffer
        for path in checkpoint_paths(tmp_path, steps)[:parts]:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(b"x")
    assert latest_state(tmp_path).steps == 20000
    state = latest_state(tmp_path, needs_vecnormalize=True, needs_replay_buffer=True)
    assert state.steps == 10000 and state.replay_buffer is not None


def test_a_resume_keeps_the_runs_evaluation_settings(tmp_path):
    run = _run(tmp_path, 128, eval_freq=64, eval_episodes=2)
    train("RodJump-v0", "ppo", 0, 256, tmp_path, progress=False, resume=run)  # CLI defaults
    saved = np.load(run / "evaluations.npz")
    assert saved["results"].shape == (4, 2) and list(saved["timesteps"]) == [64, 128, 192, 256]


def test_an_error_while_training_is_not_reported_as_a_usage_error(monkeypatch, tmp_path):
    import agents.train as module

    def broken(*args, **kwargs):
        raise ValueError("a diverged policy")

    monkeypatch.setattr(module, "train", broken)
    with pytest.raises(ValueError, match="diverged"):
        module.main(["--env", "RodJump-v0", "--runs", str(tmp_path)])


def test_the_benchmark_sweep_runs_each_seed_as_a_ray_task_with_its_own_run(tmp_path):
    """agents.benchmark on an embedded Ray: one record per (config, algo, seed), each run in
    its own task folder with its own TensorBoard log; a task folder's unfinished run (a
    worker killed mid-run) is the one a retried task resumes."""
    pytest.importorskip("ray")
    from agents.benchmark import main as benchmark
    from agents.benchmark import unfinished_run

    out, runs = tmp_path / "bench", tmp_path / "runs"
    args = ["--configs", "RodJump-v0", "--algos", "ppo", "--seeds", "0", "1"]
    args += ["--timesteps", "256", "--episodes", "1", "--out", str(out), "--runs", str(runs)]
    assert benchmark([*args, "--workers", "2"]) == 0
    records = json.loads((out / "results.json").read_text())
    assert sorted(r["seed"] for r in records) == [0, 1]
    dirs = {Path(r["run_dir"]) for r in records}
    assert len(dirs) == 2 and all((d / "tb").is_dir() and d.is_relative_to(runs) for d in dirs)
    root = Path(records[0]["run_dir"]).parents[2]
    assert unfinished_run(root) is None  # finished runs are never resumed
    half = root / "RodJump-v0" / "ppo" / "0_killed"
    half.mkdir(parents=True)
    (half / "config.yml").write_text("{}")
    assert unfinished_run(root) == half
