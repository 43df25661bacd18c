"""TensorBoard metrics of the jump: height, fraction of the optimum, lift-off time, speed."""

from __future__ import annotations

import os
import time

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback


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


class JumpEvalCallback(EvalCallback):
    """SB3's EvalCallback that also logs ``eval/height`` and ``eval/fraction_of_optimal``.

    With ``eval_seed`` every evaluation reseeds the eval env first, so every evaluation sees
    the same start states: with random starts (RodJump-v0-random-start) the best model is
    then chosen on the same episodes each time, not on the luck of the draw.
    """

    def __init__(self, *args, eval_seed: int | None = None, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._jump_infos: list[dict] = []
        self.eval_seed = eval_seed

    def _log_success_callback(self, locals_: dict, globals_: dict) -> None:
        super()._log_success_callback(locals_, globals_)
        if locals_["done"]:
            self._jump_infos.append(locals_["info"])

    def _on_step(self) -> bool:
        self._jump_infos = []
        if self.eval_seed is not None and self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            self.eval_env.seed(self.eval_seed)
        best_before = self.best_mean_reward
        cont = super()._on_step()
        vn = self.model.get_vec_normalize_env()
        if self.best_mean_reward > best_before and vn is not None and self.best_model_save_path:
            # Keep the normalisation statistics the best model was evaluated with.
            vn.save(os.path.join(self.best_model_save_path, "vecnormalize.pkl"))
        infos = [i for i in self._jump_infos if "height" in i]
        if infos:
            hs = [i["height"] for i in infos if np.isfinite(i["height"])]
            if hs:
                self.logger.record("eval/height", float(np.mean(hs)))
            fr = [i["fraction_of_optimal"] for i in infos
                  if i.get("fraction_of_optimal") is not None]  # fmt: skip
            if fr:
                self.logger.record("eval/fraction_of_optimal", float(np.mean(fr)))
            lo = [i["lift_off_time"] for i in infos if i.get("lift_off_time") is not None]
            if lo:
                self.logger.record("eval/lift_off_time", float(np.mean(lo)))
            self.logger.dump(self.num_timesteps)
        return cont
