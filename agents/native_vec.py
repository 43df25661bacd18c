"""SB3's ``VecEnv`` over a native vector env (``envs._vector``): the training env of
``agents.train`` for the envs that have one (config key ``vec_env``).

Each sub-env is seen as :func:`agents.scoring.agent_view` shows a single env: scored
(:class:`agents.scoring.Score`), optionally with the time feature, and acting in [-1, 1]
through the same action map, applied to all sub-envs at once with the same arithmetic.  Steps
follow SB3's ``DummyVecEnv`` exactly: a finished sub-env is reset in the same step, its last
observation in ``info["terminal_observation"]``, ``info["TimeLimit.truncated"]`` set, rewards
as float32, seeds from :meth:`seed` used at the next :meth:`reset`, and ``info["episode"]``
as SB3's Monitor writes it (so the vector env is not wrapped, like the evaluation env).  So
training on it is bit for bit training on ``DummyVecEnv`` of the single envs
(tests/test_native_vec.py), only faster.
"""

from __future__ import annotations

import time
from functools import partial
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers.utils import rescale_box
from stable_baselines3.common.vec_env import VecEnv

from agents.scoring import (
    ACTION_MAPS,
    MONITOR_KEYWORDS,
    Score,
    episode_steps,
    rectified_excitation,
    saturating_excitation,
)


def has_native_vector_env(env_id: str) -> bool:
    """Whether ``env_id`` registers a vector entry point (``envs._vector``)."""
    import envs  # noqa: F401

    return gym.spec(env_id).vector_entry_point is not None


class NativeVecEnv(VecEnv):
    """``n_envs`` sub-envs of ``env_id`` in one native vector env, as the agents see them.

    Args:
        env_id, env_kwargs: the env and its keywords (the same for every sub-env).
        n_envs: number of sub-envs.
        seed: sub-env i is reset with seed + i at construction (as ``agents.env_factory``).
        use_time_feature, action_map: as :func:`agents.scoring.agent_view`.
    """

    def __init__(
        self,
        env_id: str,
        env_kwargs: dict[str, Any],
        n_envs: int,
        seed: int,
        use_time_feature: bool = False,
        action_map: str = "affine",
    ) -> None:
        import envs  # noqa: F401

        if action_map not in ACTION_MAPS:
            raise ValueError(f"unknown action_map {action_map!r}; known: {ACTION_MAPS}")
        self.venv = gym.make_vec(
            env_id,
            num_envs=n_envs,
            vectorization_mode="vector_entry_point",
            autoreset_mode=AutoresetMode.DISABLED,
            max_episode_steps=-1,  # the env truncates itself at its time_limit
            **env_kwargs,
        )
        self.vec = self.venv.unwrapped
        self.vec.batch_infos = False  # each sub-env's own info dict is read from sub_infos
        self.sub_envs = self.vec.envs
        first = self.sub_envs[0]
        env_space = first.action_space
        shape = env_space.shape
        lo, hi = np.full(shape, -1.0, np.float32), np.full(shape, 1.0, np.float32)
        action_space = gym.spaces.Box(lo, hi, dtype=np.float32)
        if action_map == "affine":  # agents.scoring.rescale_action: gymnasium's RescaleAction
            _, _, self._to_env = rescale_box(env_space, lo, hi)
        elif action_map == "rectified":  # agents.scoring.RectifiedAction
            self._to_env = partial(rectified_excitation, dtype=env_space.dtype)
        else:  # agents.scoring.SaturatingAction
            self._to_env = partial(saturating_excitation, dtype=env_space.dtype)
        obs_space = first.observation_space
        self._time_feature = use_time_feature
        if use_time_feature:  # sb3-contrib's TimeFeatureWrapper (agents.scoring.time_feature)
            low = np.concatenate((obs_space.low, [0.0])).astype(obs_space.dtype)
            high = np.concatenate((obs_space.high, [1.0])).astype(obs_space.dtype)
            obs_space = gym.spaces.Box(low, high, dtype=obs_space.dtype)
            self._max_steps = episode_steps(first)
        self._steps = np.zeros(n_envs, dtype=np.int64)
        self._returns: list[list[float]] = [[] for _ in range(n_envs)]  # as SB3's Monitor
        self._t_start = time.time()
        super().__init__(n_envs, obs_space, action_space)
        self._scores = [Score(env) for env in self.sub_envs]
        self._actions: np.ndarray | None = None
        self.metadata = first.metadata
        self.render_mode = first.render_mode
        self.venv.reset(seed=seed)
        self._started(np.ones(n_envs, dtype=np.bool_))

    # ------------------------------------------------------------ the agents' view
    def _view(self, obs: np.ndarray, i: int) -> np.ndarray:
        """Sub-env ``i``'s observation as the agent sees it (with the time feature)."""
        if not self._time_feature:
            return obs
        feature = np.array(1 - (self._steps[i] / self._max_steps), dtype=obs.dtype)
        return np.append(obs, feature)

    def _started(self, mask: np.ndarray) -> list[dict[str, Any]]:
        """Note the reset of the sub-envs in ``mask``; their reset infos."""
        out = []
        for i in np.flatnonzero(mask):
            info = dict(self.vec.sub_infos[i])
            self._steps[i] = 0
            self._scores[i].start(info)
            out.append(info)
        return out

    # ------------------------------------------------------------ SB3 VecEnv
    def reset(self) -> np.ndarray:
        options = self._options[0] if self._options and self._options[0] else None
        obs, _ = self.venv.reset(seed=list(self._seeds), options=options)
        self.reset_infos = self._started(np.ones(self.num_envs, dtype=np.bool_))
        self._reset_seeds()
        self._reset_options()
        return np.stack([self._view(obs[i], i) for i in range(self.num_envs)])

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        env_actions = np.stack([self._to_env(a) for a in self._actions])
        obs, rewards, terminated, truncated, _ = self.venv.step(env_actions)
        self._steps += 1
        out_obs = [self._view(obs[i], i) for i in range(self.num_envs)]
        out_infos = [dict(info) for info in self.vec.sub_infos]
        done = terminated | truncated
        for i, info in enumerate(out_infos):
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        for i in range(self.num_envs):
            self._returns[i].append(float(rewards[i]))
        for i in np.flatnonzero(done):
            self._scores[i].finish(out_infos[i])
            out_infos[i]["episode"] = self._episode(i, out_infos[i])
            out_infos[i]["terminal_observation"] = out_obs[i]
        if done.any():
            reset_obs, _ = self.venv.reset(options={"reset_mask": done})
            for i, info in zip(np.flatnonzero(done), self._started(done), strict=True):
                self.reset_infos[i] = info
                out_obs[i] = self._view(reset_obs[i], i)
        return np.stack(out_obs), rewards.astype(np.float32), done, out_infos

    def _episode(self, i: int, info: dict[str, Any]) -> dict[str, Any]:
        """The ``info["episode"]`` SB3's Monitor adds at the end of an episode (with
        ``agents.scoring.MONITOR_KEYWORDS``); sub-env ``i``'s record restarts."""
        rewards, self._returns[i] = self._returns[i], []
        episode = {
            "r": round(sum(rewards), 6),
            "l": len(rewards),
            "t": round(time.time() - self._t_start, 6),
        }
        episode.update({key: info[key] for key in MONITOR_KEYWORDS})
        return episode

    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> list[np.ndarray]:
        return [env.render() for env in self.sub_envs]

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self.sub_envs[i], attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        for i in self._get_indices(indices):
            setattr(self.sub_envs[i], attr_name, value)

    def env_method(self, method_name: str, *args, indices=None, **kwargs) -> list[Any]:
        return [
            getattr(self.sub_envs[i], method_name)(*args, **kwargs)
            for i in self._get_indices(indices)
        ]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
