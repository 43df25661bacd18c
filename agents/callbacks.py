"""TensorBoard metrics of the jump: height, fraction of the optimum, lift-off time, speed."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback

from agents.run_folder import keep_latest_replay_buffer


class JumpMetricsCallback(BaseCallback):
    """Logs ``jump/*`` at the end of every training episode and ``charts/steps_per_second``."""

    def _on_training_start(self) -> None:
        self._t0 = time.time()
        self._n0 = self.num_timesteps

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"], strict=True):
            if not done:
                continue
            h = info.get("height")
            if h is not None and np.isfinite(h):
                self.logger.record_mean("jump/height", float(h))
            f = info.get("fraction_of_optimal")
            if f is not None:
                self.logger.record_mean("jump/fraction_of_optimal", float(f))
            t = info.get("lift_off_time")
            if t is not None:
                self.logger.record_mean("jump/lift_off_time", float(t))
        return True

    def _on_rollout_end(self) -> None:
        dt = time.time() - self._t0
        if dt > 0:
            self.logger.record("charts/steps_per_second", (self.num_timesteps - self._n0) / dt)


BEST_MODEL_METRICS = ("mean_return", "worst_fraction")


class JumpEvalCallback(EvalCallback):
    """SB3's EvalCallback that also logs ``eval/height``, ``eval/fraction_of_optimal`` and
    ``eval/worst_fraction_of_optimal`` (the lowest of the evaluation episodes).

    With ``eval_seed`` every evaluation reseeds the eval env first, so every evaluation sees
    the same start states: with random starts (RodJump-v0-random-start) the best model is
    then chosen on the same episodes each time, not on the luck of the draw.

    ``best_model_metric`` (config key) is what picks the best model: ``mean_return`` (SB3's
    mean evaluation return) or ``worst_fraction``, the lowest fraction of the optimum over the
    evaluation episodes: the criterion of a target "from each start".  The best value so far is
    kept in ``best_model.json`` beside the model, so a resumed run keeps its best model unless
    a later evaluation beats it.
    """

    def __init__(
        self, *args, eval_seed: int | None = None, best_model_metric: str = "mean_return", **kwargs
    ) -> None:
        if best_model_metric not in BEST_MODEL_METRICS:
            raise ValueError(
                f"unknown best_model_metric {best_model_metric!r}; known: {BEST_MODEL_METRICS}"
            )
        self.metric = best_model_metric
        self.save_dir = kwargs.get("best_model_save_path")
        if self.metric != "mean_return":
            kwargs["best_model_save_path"] = None  # the model is saved here, not by SB3
        super().__init__(*args, **kwargs)
        self._jump_infos: list[dict] = []
        self.eval_seed = eval_seed
        self.best_value = -np.inf
        record = os.path.join(self.save_dir, "best_model.json") if self.save_dir else None
        if record and os.path.exists(record):
            with open(record) as fh:
                saved = json.load(fh)
            if saved.get("metric") != self.metric:
                raise ValueError(
                    f"{record} was written for best_model_metric "
                    f"{saved.get('metric')!r}, not {self.metric!r}"
                )
            self.best_value = float(saved["value"])
            if self.metric == "mean_return":
                self.best_mean_reward = self.best_value

    def _init_callback(self) -> None:
        """A resumed run keeps the evaluations up to the step it resumes from (SB3 would
        start the file again and drop them)."""
        super()._init_callback()
        if self.log_path is None or not os.path.exists(self.log_path + ".npz"):
            return
        with np.load(self.log_path + ".npz") as saved:
            keep = saved["timesteps"] <= self.model.num_timesteps
            self.evaluations_timesteps = [int(t) for t in saved["timesteps"][keep]]
            self.evaluations_results = [list(r) for r in saved["results"][keep]]
            self.evaluations_length = [list(n) for n in saved["ep_lengths"][keep]]
            if "successes" in saved:
                self.evaluations_successes = [list(x) for x in saved["successes"][keep]]

    def _log_success_callback(self, locals_: dict, globals_: dict) -> None:
        super()._log_success_callback(locals_, globals_)
        if locals_["done"]:
            self._jump_infos.append(locals_["info"])

    def _save_best(self, value: float) -> None:
        self.best_value = value
        if not self.save_dir:
            return
        os.makedirs(self.save_dir, exist_ok=True)
        if self.metric != "mean_return":  # SB3 saved it already otherwise
            self.model.save(os.path.join(self.save_dir, "best_model"))
        vn = self.model.get_vec_normalize_env()
        if vn is not None:
            # Keep the normalisation statistics the best model was evaluated with.
            vn.save(os.path.join(self.save_dir, "vecnormalize.pkl"))
        with open(os.path.join(self.save_dir, "best_model.json"), "w") as fh:
            json.dump(
                {"metric": self.metric, "value": value, "timesteps": int(self.num_timesteps)}, fh
            )

    def _on_step(self) -> bool:
        self._jump_infos = []
        if self.eval_seed is not None and self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            self.eval_env.seed(self.eval_seed)
        best_before = self.best_mean_reward
        cont = super()._on_step()
        if self.metric == "mean_return" and self.best_mean_reward > best_before:
            self._save_best(float(self.best_mean_reward))
        infos = [i for i in self._jump_infos if "height" in i]
        if infos:
            hs = [i["height"] for i in infos if np.isfinite(i["height"])]
            if hs:
                self.logger.record("eval/height", float(np.mean(hs)))
            fr = [
                i["fraction_of_optimal"] for i in infos if i.get("fraction_of_optimal") is not None
            ]
            if fr:
                self.logger.record("eval/fraction_of_optimal", float(np.mean(fr)))
                self.logger.record("eval/worst_fraction_of_optimal", float(np.min(fr)))
            lo = [i["lift_off_time"] for i in infos if i.get("lift_off_time") is not None]
            if lo:
                self.logger.record("eval/lift_off_time", float(np.mean(lo)))
            if self.metric == "worst_fraction":
                worst = float(np.min(fr)) if len(fr) == len(infos) else -np.inf
                if worst > self.best_value:
                    self._save_best(worst)
            self.logger.dump(self.num_timesteps)
        return cont


class LatestBufferCheckpoint(CheckpointCallback):
    """SB3's CheckpointCallback that keeps only the newest replay buffer on disk."""

    def _on_step(self) -> bool:
        cont = super()._on_step()
        if self.save_replay_buffer and self.n_calls % self.save_freq == 0:
            keep_latest_replay_buffer(Path(self.save_path).parent)
        return cont


class EntropyAnneal(BaseCallback):
    """PPO's entropy coefficient held at ``start`` for the first ``hold_timesteps`` env steps,
    then falling linearly to 0 at ``anneal_timesteps``, then 0: wide exploration early, a
    policy free to narrow late.  Set before every update from the model's step count, so a
    resumed run goes on along the same schedule."""

    def __init__(self, start: float, anneal_timesteps: int, hold_timesteps: int = 0) -> None:
        super().__init__()
        if not 0 <= hold_timesteps < anneal_timesteps:
            raise ValueError(
                f"hold_timesteps must lie in [0, anneal_timesteps={anneal_timesteps}), "
                f"got {hold_timesteps!r}"
            )
        self.start, self.anneal_timesteps = float(start), int(anneal_timesteps)
        self.hold_timesteps = int(hold_timesteps)

    def coefficient(self, timesteps: int) -> float:
        left = (self.anneal_timesteps - timesteps) / (self.anneal_timesteps - self.hold_timesteps)
        return self.start * min(1.0, max(0.0, left))

    def _set(self) -> None:
        self.model.ent_coef = self.coefficient(self.model.num_timesteps)
        self.logger.record("train/ent_coef", self.model.ent_coef)

    def _on_training_start(self) -> None:
        self._set()

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:  # PPO's update follows each rollout
        self._set()


def build_callbacks(
    run_dir: Path,
    eval_env,
    cfg: dict,
    n_envs: int,
    eval_freq: int,
    save_freq: int,
    eval_episodes: int,
    progress: bool,
    eval_seed: int | None = None,
):
    """Metrics; the entropy schedule, if the config has one; checkpoints every ``save_freq``
    env steps (with VecNormalize statistics and the newest replay buffer, unless the config
    says ``save_replay_buffer: false``); the evaluation that keeps the best model every
    ``eval_freq`` env steps.  A frequency <= 0 turns that callback off."""
    from stable_baselines3.common.callbacks import CallbackList, ProgressBarCallback

    cbs = [JumpMetricsCallback()]
    if cfg.get("ent_coef_anneal_timesteps"):
        cbs.append(
            EntropyAnneal(
                cfg["ent_coef"],
                cfg["ent_coef_anneal_timesteps"],
                cfg.get("ent_coef_hold_timesteps", 0),
            )
        )
    if save_freq > 0:
        cbs.append(
            LatestBufferCheckpoint(
                save_freq=max(save_freq // n_envs, 1),
                save_path=str(run_dir / "checkpoints"),
                name_prefix="model",
                save_vecnormalize=True,
                save_replay_buffer=bool(cfg.get("save_replay_buffer", True)),
            )
        )
    if eval_freq > 0:
        cbs.append(
            JumpEvalCallback(
                eval_env,
                n_eval_episodes=eval_episodes,
                eval_freq=max(eval_freq // n_envs, 1),
                best_model_save_path=str(run_dir),
                log_path=str(run_dir),
                deterministic=True,
                verbose=0,
                eval_seed=eval_seed,
                best_model_metric=cfg.get("best_model_metric", "mean_return"),
            )
        )
    if progress:
        cbs.append(ProgressBarCallback())
    return CallbackList(cbs)
