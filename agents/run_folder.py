"""Run folders: a unique name, the config record (``config.yml``), and the newest saved
state a resumed run continues from.

A run folder ``runs/<env>/<algo>/<seed>_<timestamp>[_<k>]/`` holds ``config.yml`` (the
resolved config and the command), ``git_revision.txt``, TensorBoard events (``tb/``),
checkpoints (``checkpoints/model_<N>_steps.zip`` with the VecNormalize statistics of the same
step and the latest replay buffer), the best model, ``evaluations.npz`` and ``train_log.yml``.
The end of a training call also writes a checkpoint, so the newest checkpoint is always the
newest state of the run.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from agents.config import OFF_POLICY, normalize_kwargs, resolve_config
from optimal.revision import git_revision


def new_run_dir(run_root: Path, env_id: str, algo: str, seed: int) -> Path:
    """Create and return a new run folder; a same-seed run started in the same second (a
    parallel sweep) gets a counter suffix instead of a clash."""
    parent = Path(run_root) / env_id / algo
    parent.mkdir(parents=True, exist_ok=True)
    stem = f"{seed}_{time.strftime('%Y%m%d-%H%M%S')}"
    for k in range(1, 1000):
        path = parent / (stem if k == 1 else f"{stem}_{k}")
        try:
            path.mkdir()
        except FileExistsError:
            continue
        return path
    raise RuntimeError(f"no free run folder name for {parent / stem}")


@dataclass(frozen=True)
class SavedState:
    """One saved state of a run: the model, its VecNormalize statistics and replay buffer."""

    steps: int
    model: Path
    vecnormalize: Path | None
    replay_buffer: Path | None


def checkpoint_paths(run_dir: Path, steps: int) -> tuple[Path, Path, Path]:
    """(model, VecNormalize statistics, replay buffer) of the checkpoint at ``steps``, as SB3's
    CheckpointCallback names them."""
    ckpt = Path(run_dir) / "checkpoints"
    return (
        ckpt / f"model_{steps}_steps.zip",
        ckpt / f"model_vecnormalize_{steps}_steps.pkl",
        ckpt / f"model_replay_buffer_{steps}_steps.pkl",
    )


def latest_state(
    run_dir: Path, needs_vecnormalize: bool = False, needs_replay_buffer: bool = False
) -> SavedState | None:
    """The newest complete saved state of a run.

    A checkpoint is written model, replay buffer, statistics (SB3's order), so one killed
    while being written lacks the files that come last: with ``needs_vecnormalize`` or
    ``needs_replay_buffer`` such a checkpoint is passed over for the newest complete one.  The
    final model of a run trained before final checkpoints were written counts too when it is
    newer (by ``train_log.yml``).
    """
    run_dir = Path(run_dir)
    best: SavedState | None = None
    for path in (run_dir / "checkpoints").glob("model_*_steps.zip"):
        steps = int(path.stem.split("_")[1])
        _, stats, buffer = checkpoint_paths(run_dir, steps)
        complete = (stats.exists() or not needs_vecnormalize) and (
            buffer.exists() or not needs_replay_buffer
        )
        if complete and (best is None or steps > best.steps):
            best = SavedState(
                steps, path, stats if stats.exists() else None, buffer if buffer.exists() else None
            )
    final, log = run_dir / "final_model.zip", run_dir / "train_log.yml"
    if final.exists() and log.exists():
        records = yaml.safe_load(log.read_text()) or []
        steps = int(records[-1]["timesteps"]) if records else -1
        stats = run_dir / "final_vecnormalize.pkl"
        complete = stats.exists() or not needs_vecnormalize
        if complete and (best is None or steps > best.steps):
            best = SavedState(steps, final, stats if stats.exists() else None, None)
    return best


def keep_latest_replay_buffer(run_dir: Path) -> None:
    """Delete every checkpointed replay buffer but the newest (each holds the whole
    preallocated buffer: ~80 MB for Jump-v0 SAC)."""
    buffers = sorted(
        (Path(run_dir) / "checkpoints").glob("model_replay_buffer_*_steps.pkl"),
        key=lambda p: int(p.stem.split("_")[3]),
    )
    for path in buffers[:-1]:
        path.unlink()


def run_command(
    env_name: str, algo: str, seed: int, timesteps: int, n_envs: int | None, overrides: dict
) -> str:
    """The command line that makes this run again (recorded in ``config.yml``)."""
    extra = "".join(f" '{k}={json.dumps(v)}'" for k, v in overrides.items())
    return (
        f"python -m agents.train --env {env_name} --algo {algo} --seed {seed} "
        f"--timesteps {timesteps}"
        + (f" --n-envs {n_envs}" if n_envs is not None else "")
        + (f" --hyperparams{extra}" if extra else "")
    )


def new_run_record(env_name, algo, seed, timesteps, n_envs, overrides, run_settings) -> dict:
    """The ``config.yml`` record of a new run (its config already checked)."""
    cfg, timesteps = resolve_config(env_name, algo, timesteps, n_envs, overrides)
    return {
        "config_name": env_name,
        "env_id": cfg["base_env"],
        "algo": algo,
        "seed": seed,
        "timesteps": timesteps,
        "hyperparams": cfg,
        "run": run_settings,
        "git_revision": git_revision(),
        "command": run_command(env_name, algo, seed, timesteps, n_envs, overrides or {}),
    }


def write_new_run(run_root: Path, meta: dict) -> Path:
    run_dir = new_run_dir(run_root, meta["env_id"], meta["algo"], meta["seed"])
    (run_dir / "config.yml").write_text(yaml.safe_dump(meta, sort_keys=False))
    (run_dir / "git_revision.txt").write_text(meta["git_revision"] + "\n")
    return run_dir


def resumed_run(run_dir: Path, timesteps: int | None):
    """(meta, timesteps, newest complete saved state) of a run to continue; ValueError if it
    has already trained ``timesteps`` steps."""
    path = Path(run_dir) / "config.yml"
    if not path.exists():
        raise ValueError(f"{run_dir} is not a run folder (no config.yml)")
    meta = yaml.safe_load(path.read_text())
    timesteps = meta["timesteps"] if timesteps is None else timesteps
    cfg = meta["hyperparams"]
    state = latest_state(
        run_dir,
        needs_vecnormalize=normalize_kwargs(cfg) is not None,
        needs_replay_buffer=meta["algo"] in OFF_POLICY and cfg.get("save_replay_buffer", True),
    )
    if state is not None and state.steps >= timesteps:
        raise ValueError(
            f"{run_dir} has trained {state.steps} steps already; to continue it give "
            f"--timesteps larger than {state.steps} (got {timesteps})"
        )
    if state is None:
        print(
            f"{run_dir} has no checkpoint to resume from: training starts again at step 0 "
            "(evaluations restart; TensorBoard writes a new tb/run_* folder)"
        )
    return meta, timesteps, state
