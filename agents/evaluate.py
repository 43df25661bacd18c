"""Evaluate a trained agent against the optimum, deterministically.

    python -m agents.evaluate RUN_DIR_or_MODEL_DIR [--episodes N] [--json OUT] [--report DIR]

A model folder holds ``best_model.zip`` (or ``model.zip``), ``vecnormalize.pkl`` (optional)
and ``config.yml`` (written by ``agents.train``).  Prints and writes, per episode and on
average, the height (apex gain for the rod, Pandy's jump height for the jumper), the fraction
of the optimum, the lift-off time and the countermovement depth.  ``--report`` also writes a
Markdown report with figures comparing the policy with the optimum (for Jump-v0: excitations
against the bang-bang reference like Pandy's Fig. 8, segment angles, ground reaction forces)
and a side-by-side stick-figure animation (GIF).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.env_factory import evaluation_env

os.environ.setdefault("OMP_NUM_THREADS", "1")


MODEL_CHOICES = ("best", "last")


def model_path(
    model_dir: Path, load: str = "best", checkpoint: Path | None = None, normalized: bool = False
) -> Path:
    """The model zip to load from a run or pretrained folder.

    Args:
        load: "best" (``best_model.zip``, else ``model.zip`` or ``final_model.zip``) or "last"
            (the run's newest saved state, ``agents.run_folder.latest_state``).
        checkpoint: a model zip given explicitly (wins over ``load``).
    """
    from agents.run_folder import latest_state

    model_dir = Path(model_dir)
    if checkpoint is not None:
        if not Path(checkpoint).exists():
            raise ValueError(f"no checkpoint {checkpoint}")
        return Path(checkpoint)
    if load not in MODEL_CHOICES:
        raise ValueError(f"load must be one of {MODEL_CHOICES}, got {load!r}")
    if load == "last":
        state = latest_state(model_dir, needs_vecnormalize=normalized)
        if state is None:
            raise ValueError(f"{model_dir} has no checkpoint or final model")
        return state.model
    zips = [model_dir / n for n in ("best_model.zip", "model.zip", "final_model.zip")]
    path = next((p for p in zips if p.exists()), None)
    if path is None:
        raise ValueError(f"no model zip in {model_dir}")
    return path


def _vecnormalize_path(model_dir: Path, path: Path) -> Path:
    """The VecNormalize statistics saved with the model at ``path``."""
    steps = path.stem.split("_")[1] if path.stem.startswith("model_") else None
    if steps is not None and path.parent.name == "checkpoints":
        return path.parent / f"model_vecnormalize_{steps}_steps.pkl"
    if path.name == "final_model.zip":
        return model_dir / "final_vecnormalize.pkl"
    return model_dir / "vecnormalize.pkl"


def load_agent(model_dir: Path, load: str = "best", checkpoint: Path | None = None):
    """(model, config, VecNormalize or None) from a run or pretrained folder; ``load`` and
    ``checkpoint`` as in :func:`model_path`."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from agents.config import algo_class

    model_dir = Path(model_dir)
    cfg_path = model_dir / "config.yml"
    if not cfg_path.exists():
        raise ValueError(f"{model_dir} has no config.yml (not a run or pretrained folder)")
    cfg = yaml.safe_load(cfg_path.read_text())
    from agents.config import normalize_kwargs

    normalized = normalize_kwargs(cfg["hyperparams"]) is not None
    path = model_path(model_dir, load, checkpoint, normalized)
    with warnings.catch_warnings():
        # A SAC with n-step returns is saved with SB3's NStepReplayBuffer, and loading it warns
        # that `n_steps` "is ignored": the buffer's saved kwargs keep it, and evaluation never
        # uses the buffer.
        warnings.filterwarnings("ignore", message=r"`n_steps=\d+` is ignored", category=UserWarning)
        model = algo_class(cfg["algo"]).load(str(path), device="cpu")
    if cfg["hyperparams"].get("rest_option"):
        from agents.rest_option import install_rest_option

        install_rest_option(model)
    norm = None
    stats = _vecnormalize_path(model_dir, path)
    if normalized and not stats.exists():
        raise ValueError(
            f"{path.name} was trained on normalised observations but {stats} is missing"
        )
    if stats.exists():
        dummy = DummyVecEnv([lambda: evaluation_env(cfg)])
        norm = VecNormalize.load(str(stats), dummy)
        norm.training = False
        norm.norm_reward = False
    return model, cfg, norm


def starts_vary(cfg: dict) -> bool:
    """Whether a run's evaluation episodes can start differently (random start angles or
    joint-angle noise); if not, deterministic episodes all repeat the first."""
    kwargs = cfg["hyperparams"].get("env_kwargs") or {}
    return bool(kwargs.get("start_angle_range")) or float(kwargs.get("reset_noise_scale", 0)) > 0


def agent_steps(model, norm, env, obs, deterministic: bool = True):
    """Steps ``env`` from ``obs`` with the agent's actions to the episode's end: yields, per
    step, the normalised observation the action came from, the action, the step's reward and
    its info."""
    while True:
        o = norm.normalize_obs(obs[None]) if norm is not None else obs[None]
        action = model.predict(o, deterministic=deterministic)[0][0]
        obs, reward, term, trunc, info = env.step(action)
        yield o, action, float(reward), info
        if term or trunc:
            return


def run_episode(
    model,
    norm,
    env,
    seed: int,
    record: bool = False,
    options: dict[str, Any] | None = None,
    deterministic: bool = True,
) -> dict[str, Any]:
    obs, info = env.reset(seed=seed, options=options)
    start_angle = info.get("start_angle")
    h_start = h_min = info["height_function"]
    rows, frames = [], []
    for _, action, _, info in agent_steps(model, norm, env, obs, deterministic):
        h_min = min(h_min, info["height_function"])
        if record:
            u = env.unwrapped
            # What the env was given: the agent_view's action map (affine or rectified).
            u_env = np.clip(env.action(action), 0.0, 1.0)
            rows.append(
                (
                    info["time"],
                    u_env,
                    info["grf"].copy(),
                    np.array(getattr(u.sim, "phi", [0.0]), dtype=float).copy(),
                    info.get("phase"),
                )
            )
            if u.render_mode == "rgb_array":
                frames.append(env.render())
    return {
        "height": float(info["height"]),
        "fraction_of_optimal": info["fraction_of_optimal"],
        "optimal_height": info["optimal_height"],
        "lift_off_time": info.get("lift_off_time"),
        # How far H (COM height plus the rise its upward speed buys) falls below its start
        # value: the depth of a countermovement (Jump-v0) or of the lowering (RodJump-v0).
        "countermovement_depth": float(h_start - h_min),
        "start_angle": start_angle,
        "rows": rows,
        "frames": frames,
    }


def start_angle_range(cfg: dict) -> tuple[float, float] | None:
    """The run's RodJump-v0 ``start_angle_range`` (None: every episode starts lying flat)."""
    return (cfg["hyperparams"].get("env_kwargs") or {}).get("start_angle_range")


def start_angle_grid(cfg: dict, n: int) -> list[float]:
    """``n`` evenly spaced RodJump-v0 start angles over the run's ``start_angle_range``."""
    if cfg["env_id"] != "RodJump-v0":
        raise ValueError(f"start angles are a RodJump-v0 option, not {cfg['env_id']}")
    if n < 1:
        raise ValueError(f"need at least one start angle, got {n}")
    lo, hi = start_angle_range(cfg) or (0.0, 0.0)
    return [float(a) for a in np.linspace(lo, hi, n)]


def evaluate(
    model_dir: Path,
    episodes: int = 5,
    seed: int = 0,
    start_angles: int | None = None,
    load: str = "best",
    checkpoint: Path | None = None,
    deterministic: bool = True,
) -> dict[str, Any]:
    """Episodes of a trained policy: ``episodes`` seeded resets, or (RodJump-v0) one episode
    from each of ``start_angles`` evenly spaced start angles of the run's range.  A
    deterministic policy from a fixed start repeats itself, so it runs one episode.

    Raises:
        ValueError: ``episodes`` or ``start_angles`` below 1, or no such model.
    """
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes must be a whole number >= 1, got {episodes!r}")
    model, cfg, norm = load_agent(model_dir, load, checkpoint)
    env = evaluation_env(cfg)
    grid = None
    if start_angles is not None:
        grid = start_angle_grid(cfg, start_angles)
        eps = [
            run_episode(model, norm, env, seed, options={"angle": a}, deterministic=deterministic)
            for a in grid
        ]
    else:
        if deterministic and not starts_vary(cfg):
            episodes = 1  # every further episode would be this one again
        eps = [
            run_episode(model, norm, env, seed + k, deterministic=deterministic)
            for k in range(episodes)
        ]
    env.close()
    return _summary(model_dir, cfg, eps, grid, deterministic)


def _summary(model_dir, cfg, eps, grid, deterministic: bool) -> dict[str, Any]:
    fr = [e["fraction_of_optimal"] for e in eps if e["fraction_of_optimal"] is not None]
    lift_off = [e["lift_off_time"] for e in eps if e["lift_off_time"] is not None]
    return {
        "model_dir": str(model_dir),
        "env_id": cfg["env_id"],
        "config": cfg["config_name"],
        "algo": cfg["algo"],
        "seed": cfg["seed"],
        "episodes": len(eps),
        "deterministic": deterministic,
        "height_mean": float(np.mean([e["height"] for e in eps])),
        "height_per_episode": [e["height"] for e in eps],
        "optimal_height_per_episode": [e["optimal_height"] for e in eps],
        "fraction_of_optimal_mean": float(np.mean(fr)) if fr else None,
        "fraction_of_optimal_per_episode": fr,
        "fraction_of_optimal_min": float(min(fr)) if fr else None,
        "start_angle_per_episode": grid,
        "lift_off_time_mean": float(np.mean(lift_off or [math.nan])),
        "countermovement_depth_mean": float(np.mean([e["countermovement_depth"] for e in eps])),
    }


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description="Evaluate a trained agent against the optimum.")
    ap.add_argument("model_dir", type=Path)
    ap.add_argument("--episodes", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--report", type=Path, default=None, help="write a report into this folder")
    ap.add_argument(
        "--start-angles",
        type=int,
        default=None,
        metavar="N",
        help="RodJump-v0: one episode from each of N evenly spaced start angles "
        "of the run's start_angle_range (instead of --episodes)",
    )
    which = ap.add_mutually_exclusive_group()
    which.add_argument(
        "--load-best",
        dest="load",
        action="store_const",
        const="best",
        help="the best model (default)",
    )
    which.add_argument(
        "--load-last",
        dest="load",
        action="store_const",
        const="last",
        help="the run's newest checkpoint or final model",
    )
    which.add_argument("--checkpoint", type=Path, default=None, help="a model zip to load")
    ap.add_argument("--stochastic", action="store_true", help="sample the policy's actions")
    ap.set_defaults(load="best")
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = _parser()
    args = ap.parse_args(argv)
    try:
        res = evaluate(
            args.model_dir,
            args.episodes,
            args.seed,
            args.start_angles,
            args.load,
            args.checkpoint,
            not args.stochastic,
        )
    except ValueError as exc:
        ap.error(str(exc))
    fr = res["fraction_of_optimal_mean"]
    worst = res["fraction_of_optimal_min"]
    pct = (
        f"{fr * 100:.1f} % of optimum, worst episode {worst * 100:.1f} %"
        if fr is not None
        else "no optimum shipped"
    )
    kind = "deterministic" if res["deterministic"] else "stochastic"
    print(
        f"{res['config']} {res['algo']} seed {res['seed']}: height {res['height_mean']:.4f} m"
        f" ({pct}), lift-off {res['lift_off_time_mean']:.3f} s, countermovement "
        f"{res['countermovement_depth_mean'] * 100:.1f} cm, "
        f"{res['episodes']} {kind} episode{'s' if res['episodes'] > 1 else ''}"
    )
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        finite = {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in res.items()
        }  # JSON has no NaN
        args.json.write_text(json.dumps(finite, indent=1))
    if args.report:
        from agents.report import write_report

        path = write_report(
            args.model_dir, args.report, args.load, args.checkpoint, not args.stochastic
        )
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
