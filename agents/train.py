"""Train PPO, SAC (stable-baselines3), TQC or CrossQ (sb3-contrib), monitored in TensorBoard.

    python -m agents.train --env Jump-v0 --algo ppo --seed 0 [--timesteps N]
    python -m agents.train --env Jump-v0 --algo sac --seed 0 --hyperparams gamma=1.0
    python -m agents.train --resume runs/Jump-v0/ppo/0_20261213-071500

Hyperparameters come from ``agents/hyperparams/<algo>.yml`` keyed by the config name
(``--env``: the env id, or e.g. ``RodJump-v0-random-start``).  A run folder
``runs/<env>/<algo>/<seed>_<timestamp>/`` holds the resolved config, the git revision,
TensorBoard events (``tb/``), checkpoints with their VecNormalize statistics, the best model
(by a separate evaluation env) and its statistics, and the evaluations.  ``--resume`` continues
from the newest checkpoint (the end of every training call writes one), keeping the
TensorBoard run, the evaluations and the step count; a finished run continues only with a
larger ``--timesteps``.  ``--eval-freq 0`` turns evaluation off, ``--save-freq 0`` periodic
checkpoints.

TensorBoard (``tensorboard --logdir runs``): SB3's scalars plus ``jump/height``,
``jump/fraction_of_optimal``, ``jump/lift_off_time`` (training episodes), ``eval/...`` the same
for the deterministic evaluation episodes, and ``charts/steps_per_second``.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path
from typing import Any

import yaml

from agents.config import (
    ALGOS,
    UsageError,
    algo_class,
    algo_kwargs,
    normalize_kwargs,
    parse_overrides,
    policy_class,
)
from agents.run_folder import (
    checkpoint_paths,
    keep_latest_replay_buffer,
    new_run_record,
    resumed_run,
    write_new_run,
)

os.environ.setdefault("OMP_NUM_THREADS", "1")


def _validation_starts(cfg: dict[str, Any], env_kwargs: dict[str, Any]) -> list[float] | None:
    """The evaluation env's start angles that pick the best model (agents.wrappers), if any."""
    if not cfg.get("eval_start_angles"):
        return None
    from agents.wrappers import StartAngleCycle

    if "start_angle_range" not in env_kwargs:
        raise ValueError("eval_start_angles needs env_kwargs.start_angle_range (RodJump-v0)")
    lo, hi = env_kwargs["start_angle_range"]
    return StartAngleCycle.from_config(lo, hi, cfg["eval_start_angles"])


def _reference_starts(cfg: dict[str, Any], steps_done: int) -> dict[str, Any] | None:
    """ReferenceStarts' keywords (agents.wrappers) for each of ``n_envs`` training envs: the
    config's annealing time and the steps already taken, in steps of one env."""
    spec = cfg.get("reference_starts")
    if not spec:
        return None
    n_envs = int(cfg["n_envs"])
    return {
        "fraction": spec["fraction"],
        "anneal_steps": max(1, int(spec["anneal_timesteps"]) // n_envs),
        "steps_done": int(steps_done) // n_envs,
    }


def _train_and_eval_envs(cfg: dict[str, Any], seed: int, eval_episodes: int, steps_done: int = 0):
    """(training vector env, evaluation vector env, evaluation episodes) of a config;
    ``steps_done``: the steps a resumed run has taken."""
    from agents.env_factory import make_vec_env

    env_id, env_kwargs = cfg["base_env"], dict(cfg.get("env_kwargs") or {})
    action_map = cfg.get("action_map", "affine")
    venv = make_vec_env(
        env_id,
        env_kwargs,
        int(cfg["n_envs"]),
        seed,
        exploring_starts=cfg.get("exploring_starts"),
        passive_starts=cfg.get("passive_starts"),
        reference_starts=_reference_starts(cfg, steps_done),
        use_time_feature=bool(cfg.get("time_feature")),
        action_map=action_map,
        vec_env=cfg.get("vec_env", "dummy"),
    )
    cycle = _validation_starts(cfg, env_kwargs)
    if cycle is not None:
        eval_episodes = len(cycle)
    eval_env = make_vec_env(
        env_id,
        env_kwargs,
        1,
        seed + 10_000,
        use_time_feature=bool(cfg.get("time_feature")),
        start_angle_cycle=cycle,
        action_map=action_map,
    )
    return venv, eval_env, eval_episodes


def _model(run_dir: Path, algo: str, seed: int, cfg: dict[str, Any], venv, state):
    """A new model, or the model of a saved state with its VecNormalize statistics and
    replay buffer."""
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.passive_lead_in import install_passive_lead_in
    from agents.pink_noise import install_pink_noise
    from agents.rest_option import BOOTSTRAP, install_rest_option, install_rest_targets

    algo_cls = algo_class(algo)
    if state is None:
        norm = normalize_kwargs(cfg)
        if norm is not None:
            venv = VecNormalize(venv, gamma=cfg.get("gamma", 0.99), **norm)
        model = algo_cls(
            policy_class(algo, cfg.get("policy", "MlpPolicy")),
            venv,
            seed=seed,
            verbose=0,
            tensorboard_log=str(run_dir / "tb"),
            **algo_kwargs(cfg),
        )
    else:
        if state.vecnormalize is not None:
            venv = VecNormalize.load(str(state.vecnormalize), venv)
        model = algo_cls.load(
            str(state.model), env=venv, seed=seed, tensorboard_log=str(run_dir / "tb")
        )
        if state.replay_buffer is not None and hasattr(model, "load_replay_buffer"):
            model.load_replay_buffer(str(state.replay_buffer))
        print(f"resuming {run_dir} from {state.model.name} ({state.steps} steps)")
    if state is None and "action_mean_init" in cfg:
        set_action_mean(model, float(cfg["action_mean_init"]))
    if cfg.get("pink_noise"):
        install_pink_noise(model, cfg, seed, 0 if state is None else state.steps)
    if cfg.get("passive_lead_in"):
        install_passive_lead_in(model, cfg, seed, 0 if state is None else state.steps)
    if cfg.get("rest_option"):
        install_rest_option(model)
    if cfg.get("rest_option") == BOOTSTRAP:
        install_rest_targets(model)
    return model


def set_action_mean(model, value: float) -> None:
    """Start a new policy's Gaussian mean at ``value`` in every action dimension: the output
    layer's bias, its weights kept. PPO's mean is in the policy's action units, its samples
    clipped to the box (SB3 initialises the weights orthogonal with gain 0.01, so the mean
    stays within a few hundredths of ``value``). SAC's, TQC's and CrossQ's is the mean before
    the tanh squash, which maps -1..1 onto the box: at -2 the mean action sits 1.8 % up it."""
    import torch as th

    layer = model.policy.action_net if hasattr(model.policy, "action_net") else model.actor.mu
    with th.no_grad():
        layer.bias.fill_(value)


def _save_final(model, run_dir: Path, cfg: dict[str, Any], steps: int, wall: float) -> None:
    """The final model (and VecNormalize statistics), a checkpoint of the same state (what a
    resumed run continues from) and a ``train_log.yml`` record."""
    from stable_baselines3.common.vec_env import VecNormalize

    n = int(model.num_timesteps)
    model_path, stats_path, buffer_path = checkpoint_paths(run_dir, n)
    model_path.parent.mkdir(parents=True, exist_ok=True)
    model.save(str(run_dir / "final_model"))
    if isinstance(model.get_env(), VecNormalize):
        model.get_env().save(str(run_dir / "final_vecnormalize.pkl"))
    # The checkpoint in SB3's order (model, replay buffer, statistics): the last file written
    # marks a complete checkpoint (agents.run_folder.latest_state).
    model.save(str(model_path))
    if cfg.get("save_replay_buffer", True) and getattr(model, "replay_buffer", None) is not None:
        model.save_replay_buffer(str(buffer_path))
    if isinstance(model.get_env(), VecNormalize):
        model.get_env().save(str(stats_path))
    keep_latest_replay_buffer(run_dir)
    segment = run_dir / SEGMENT_FILE
    lost = yaml.safe_load(segment.read_text())["interrupted_s"] if segment.exists() else 0.0
    with open(run_dir / "train_log.yml", "a") as fh:
        record = {
            "timesteps": n,
            # with the time of killed segments up to the checkpoints they left
            "wall_time_s": round(wall + lost, 1),
            "steps_per_second": round(steps / max(wall, 1e-9), 1),
        }
        if lost:
            record["interrupted_s"] = round(lost, 1)
        yaml.safe_dump([record], fh)
    segment.unlink(missing_ok=True)


SEGMENT_FILE = "segment.yml"  # the segment in progress: its start, and killed ones before it


def _start_segment(run_dir: Path, state, t0: float) -> None:
    """Note a training segment's start.  A segment file left by a killed segment adds that
    segment's time up to the checkpoint this run resumes from (its later work is redone)."""
    path = run_dir / SEGMENT_FILE
    lost = 0.0
    if path.exists() and state is not None:
        old = yaml.safe_load(path.read_text())
        done = max(0.0, state.model.stat().st_mtime - float(old["start_time"]))
        lost = float(old["interrupted_s"]) + done
    path.write_text(yaml.safe_dump({"start_time": t0, "interrupted_s": lost}))


def train(
    env_name: str,
    algo: str,
    seed: int,
    timesteps: int | None = None,
    run_root: Path = Path("runs"),
    eval_freq: int = 10000,
    eval_episodes: int = 5,
    progress: bool = True,
    resume: Path | None = None,
    n_envs: int | None = None,
    overrides: dict[str, Any] | None = None,
    save_freq: int | None = None,
) -> Path:
    """Train (or resume) one run; returns its run folder.

    ``overrides`` replace hyperparameters of the config (``--hyperparams KEY=VALUE``); the
    resolved config in the run folder records them, and ``--resume`` reads it back.
    ``eval_freq`` and ``save_freq`` (default: ``eval_freq``, or 10000 without evaluation)
    are in env steps; <= 0 turns evaluation or periodic checkpoints off.  They and
    ``eval_episodes`` are recorded too: a resumed run keeps its own.

    Raises:
        UsageError: a bad config or argument, found while the envs and the model are built
            and before anything is written; or a resume of a finished run with no larger
            ``timesteps``.
    """
    import torch

    torch.set_num_threads(1)
    run = _prepare(
        env_name,
        algo,
        seed,
        timesteps,
        run_root,
        eval_freq,
        eval_episodes,
        progress,
        resume,
        n_envs,
        overrides,
        save_freq,
    )
    model, state = run["model"], run["state"]
    remaining = int(run["timesteps"]) - model.num_timesteps
    t0 = time.time()
    _start_segment(run["run_dir"], state, t0)
    model.learn(
        total_timesteps=remaining,
        callback=run["callbacks"],
        tb_log_name="run",
        reset_num_timesteps=state is None,
        progress_bar=False,
    )
    wall = time.time() - t0
    _save_final(model, run["run_dir"], run["cfg"], remaining, wall)
    print(f"trained {remaining} steps in {wall:.0f} s -> {run['run_dir']}")
    return run["run_dir"]


def _prepare(
    env_name,
    algo,
    seed,
    timesteps,
    run_root,
    eval_freq,
    eval_episodes,
    progress,
    resume,
    n_envs,
    overrides,
    save_freq,
) -> dict[str, Any]:
    """Everything a training call needs, built before anything is written; a ValueError on
    the way is the caller's bad input (UsageError)."""
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.callbacks import build_callbacks

    try:
        if resume is not None:
            meta, timesteps, state = resumed_run(Path(resume), timesteps)
            run_dir = Path(resume)
            settings = meta.get("run") or {}
            eval_freq = settings.get("eval_freq", eval_freq)
            eval_episodes = settings.get("eval_episodes", eval_episodes)
            save_freq = settings.get("save_freq", save_freq)
        else:
            state, run_dir = None, None
        if eval_freq > 0 and (isinstance(eval_episodes, bool) or eval_episodes < 1):
            raise ValueError(f"eval_episodes must be >= 1, got {eval_episodes!r}")
        if save_freq is None:
            save_freq = eval_freq if eval_freq > 0 else 10_000
        settings = {"eval_freq": eval_freq, "eval_episodes": eval_episodes, "save_freq": save_freq}
        if resume is None:
            meta = new_run_record(env_name, algo, seed, timesteps, n_envs, overrides, settings)
            timesteps = meta["timesteps"]
        algo, seed, cfg = (meta[k] for k in ("algo", "seed", "hyperparams"))
        set_random_seed(seed)
        venv, eval_env, eval_episodes = _train_and_eval_envs(
            cfg, seed, eval_episodes, state.steps if state is not None else 0
        )
        model = _model(run_dir or Path("."), algo, seed, cfg, venv, state)
    except UsageError:
        raise
    except (ValueError, TypeError, AssertionError) as exc:
        raise UsageError(str(exc)) from exc
    if run_dir is None:
        run_dir = write_new_run(run_root, meta)
        model.tensorboard_log = str(run_dir / "tb")
    elif timesteps != meta["timesteps"]:  # the run's new target (a later plain resume reads it)
        meta["timesteps"] = timesteps
        (run_dir / "config.yml").write_text(yaml.safe_dump(meta, sort_keys=False))
    norm = normalize_kwargs(cfg)
    if norm is not None and norm["norm_obs"]:
        eval_env = VecNormalize(eval_env, norm_obs=True, norm_reward=False, training=False)
    callbacks = build_callbacks(
        run_dir,
        eval_env,
        cfg,
        int(cfg["n_envs"]),
        eval_freq,
        save_freq,
        eval_episodes,
        progress,
        eval_seed=seed + 10_000,
    )
    return {
        "run_dir": run_dir,
        "cfg": cfg,
        "model": model,
        "state": state,
        "timesteps": timesteps,
        "callbacks": callbacks,
    }


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description="Train PPO/SAC on the jumping environments.")
    ap.add_argument("--env", default="Jump-v0", help="config name in the hyperparams YAML")
    ap.add_argument("--algo", default="ppo", choices=ALGOS)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timesteps", type=int, default=None)
    ap.add_argument("--n-envs", type=int, default=None)
    ap.add_argument(
        "--eval-freq", type=int, default=10000, help="env steps between evals (<= 0: none)"
    )
    ap.add_argument(
        "--save-freq",
        type=int,
        default=None,
        help="env steps between checkpoints (default: --eval-freq; <= 0: only at the end)",
    )
    ap.add_argument("--eval-episodes", type=int, default=5)
    ap.add_argument("--runs", type=Path, default=Path("runs"))
    ap.add_argument("--resume", type=Path, default=None, help="run folder to continue")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument(
        "--hyperparams",
        nargs="+",
        action="extend",
        default=[],
        metavar="KEY=VALUE",
        help="override config values (YAML), e.g. gamma=1.0 learning_rate=1e-3; repeatable",
    )
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = _parser()
    args = ap.parse_args(argv)
    if args.resume is not None and args.hyperparams:
        ap.error("--hyperparams cannot change a resumed run (its config.yml is reused)")
    try:
        overrides = parse_overrides(args.hyperparams)
        train(
            args.env,
            args.algo,
            args.seed,
            args.timesteps,
            args.runs,
            args.eval_freq,
            args.eval_episodes,
            not args.no_progress,
            args.resume,
            args.n_envs,
            overrides,
            args.save_freq,
        )
    except UsageError as exc:  # errors during training itself keep their traceback
        ap.error(str(exc))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
