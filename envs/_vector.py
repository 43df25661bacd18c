"""The native vector env: N jumpers of one kind whose physics runs in one compiled call.

``gymnasium.make_vec(ENV_ID, num_envs=N, vectorization_mode="vector_entry_point")`` builds a
:class:`BatchedVectorEnv` subclass (``envs.jumper.vector``, ``envs.ankle.vector``,
``envs.rod.vector``).  Each sub-env is the single env itself (reset, the action
check, reward, ends and info are its own code: a step is its ``_control(action)``, the physics,
then its ``_conclude_step(control)``); only the physics of a step is batched, through the
subclass's :meth:`NativeVectorEnv._physics`.  So each sub-env's trajectory is bit for bit
the single env's given the same seed and actions (tests/test_vector_env.py).

Semantics are Gymnasium 1.x's (as ``gymnasium.vector.SyncVectorEnv``): ``reset(seed=s)``
seeds sub-env i with s + i (or takes a list of seeds), ``options`` go to every sub-env and may
carry a boolean ``"reset_mask"``; infos are dicts of arrays with ``"_key"`` masks; the
autoreset mode (``autoreset_mode=``, default next-step) is in ``metadata["autoreset_mode"]``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from envs._infos import batch_infos


class NativeVectorEnv(VectorEnv):
    """Base of the native vector envs.

    Args:
        envs: the sub-envs (unwrapped single envs of one class and one set of keywords).
        autoreset_mode: a ``gymnasium.vector.AutoresetMode`` or its value.
        max_episode_steps: truncate after this many steps, as ``gymnasium.make``'s TimeLimit
            does for the single env (``make_vec`` passes the registered value); None or -1:
            the sub-envs' own time limit only.
    """

    def __init__(
        self,
        envs: list[gym.Env],
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
    ) -> None:
        if not envs:
            raise ValueError("num_envs must be at least 1")
        limit = max_episode_steps
        if limit is not None and not (
            isinstance(limit, (int, np.integer)) and (limit > 0 or limit == -1)
        ):
            raise ValueError(f"max_episode_steps must be an int > 0, -1 or None, got {limit!r}")
        self.max_episode_steps = None if limit in (None, -1) else int(limit)
        self.envs = envs
        self.num_envs = len(envs)
        first = envs[0]
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.metadata = {**first.metadata, "autoreset_mode": self.autoreset_mode}
        self.render_mode = first.render_mode
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(first.observation_space, self.num_envs)
        self.action_space = batch_space(first.action_space, self.num_envs)
        self.dt = first.dt
        n = self.num_envs
        self._obs = np.zeros((n, *first.observation_space.shape), dtype=np.float32)
        self._rewards = np.zeros(n)
        self._terminations = np.zeros(n, dtype=np.bool_)
        self._truncations = np.zeros(n, dtype=np.bool_)
        self._autoreset = np.zeros(n, dtype=np.bool_)
        self._elapsed = np.zeros(n, dtype=np.int64)  # steps since each sub-env's reset
        # Each sub-env's own info dict of its last reset or step (an adapter can use it as is,
        # and turn off batch_infos: reset and step then return {} as infos, which is faster).
        self.sub_infos: list[dict[str, Any]] = [{} for _ in range(n)]
        self.batch_infos = True

    # ------------------------------------------------------------ the batched physics
    def _physics(self, active: np.ndarray, controls: list[Any]) -> None:
        """Run one control step of physics for the sub-envs with ``active[i]``, under
        ``controls[i]`` (what the sub-env's ``_control`` returned; None if inactive)."""
        raise NotImplementedError

    # ------------------------------------------------------------ Gymnasium API
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        seeds = _seeds(seed, self.num_envs)
        options = dict(options) if options else {}
        mask = _reset_mask(options.pop("reset_mask", None), self.num_envs)
        entries = []
        for i in np.flatnonzero(mask):
            self._obs[i], info = self.envs[i].reset(seed=seeds[i], options=options or None)
            self.sub_infos[i] = info
            entries.append((i, info))
        infos = self._batched_infos(entries)
        self._terminations[mask] = self._truncations[mask] = self._autoreset[mask] = False
        self._elapsed[mask] = 0
        return self._obs.copy(), infos

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        actions = np.asarray(actions)
        if actions.shape[:1] != (self.num_envs,):
            raise ValueError(
                f"actions must have {self.num_envs} rows (one per sub-env), got shape "
                f"{actions.shape}"
            )
        if self.autoreset_mode == AutoresetMode.DISABLED and self._autoreset.any():
            raise RuntimeError(
                f"sub-envs {np.flatnonzero(self._autoreset).tolist()} have finished; with "
                "autoreset disabled, reset them (options={'reset_mask': ...}) before stepping"
            )
        restart = self._autoreset if self.autoreset_mode == AutoresetMode.NEXT_STEP else None
        active = ~restart if restart is not None else np.ones(self.num_envs, dtype=np.bool_)
        controls = self._checked_controls(actions, active)
        self._physics(active, controls)
        entries = []
        for i in range(self.num_envs):
            env = self.envs[i]
            if not active[i]:  # next-step autoreset: this step resets the finished sub-env
                self._obs[i], info = env.reset()
                self._rewards[i] = 0.0
                self._terminations[i] = self._truncations[i] = False
                self._elapsed[i] = 0
            else:
                obs, reward, term, trunc, info = env._conclude_step(controls[i])
                self._elapsed[i] += 1
                limit = self.max_episode_steps
                if limit is not None and self._elapsed[i] >= limit:
                    trunc = True
                self._rewards[i], self._terminations[i], self._truncations[i] = reward, term, trunc
                self._obs[i] = obs
                if self.autoreset_mode == AutoresetMode.SAME_STEP and (term or trunc):
                    entries.append((i, {"final_obs": obs, "final_info": info}))
                    self._obs[i], info = env.reset()
                    self._elapsed[i] = 0
            self.sub_infos[i] = info
            entries.append((i, info))
        infos = self._batched_infos(entries)
        self._autoreset = self._terminations | self._truncations
        return (
            self._obs.copy(),
            self._rewards.copy(),
            self._terminations.copy(),
            self._truncations.copy(),
            infos,
        )

    def _checked_controls(self, actions: np.ndarray, active: np.ndarray) -> list[Any]:
        """Each active sub-env's control (its ``_control`` of its action row; None if
        inactive).  Every action is checked before any physics runs, so a bad one leaves all
        sub-envs unchanged."""
        return [
            self.envs[i]._control(actions[i]) if active[i] else None for i in range(self.num_envs)
        ]

    def _batched_infos(self, entries: list[tuple[int, dict[str, Any]]]) -> dict[str, Any]:
        """The infos of ``entries`` ((sub-env, info) in order) as Gymnasium's
        ``VectorEnv._add_info`` adds them one by one (``envs._infos``); ``{}`` when
        ``batch_infos`` is off."""
        if not self.batch_infos:
            return {}
        return batch_infos(self.num_envs, entries, self._add_info)

    def render(self) -> tuple[Any, ...] | None:
        return tuple(env.render() for env in self.envs)

    def close_extras(self, **kwargs: Any) -> None:
        for env in self.envs:
            env.close()


def check_num_envs(num_envs: Any) -> int:
    """``num_envs`` if it is an int >= 1; else ValueError naming it."""
    if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
        raise ValueError(f"num_envs must be an int >= 1, got {num_envs!r}")
    return int(num_envs)


def _seeds(seed: int | list[int | None] | None, n: int) -> list[int | None]:
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        return [int(seed) + i for i in range(n)]
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(f"seed must be an int, None or a list of {n} seeds, got {seed!r}")
    return seeds


def _reset_mask(mask: Any, n: int) -> np.ndarray:
    if mask is None:
        return np.ones(n, dtype=np.bool_)
    if not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (n,)):
        raise ValueError(
            f"options['reset_mask'] must be a bool array of shape ({n},); got {mask!r}"
        )
    if not mask.any():
        raise ValueError("options['reset_mask'] must select at least one sub-env")
    return mask


class BatchedVectorEnv(NativeVectorEnv):
    """A native vector env of ``env_class`` sub-envs whose simulators ``batch_class`` steps
    together (``envs.ground.batch``); the subclass names the two and the shape of a control.

    Args:
        num_envs: number of sub-envs.
        autoreset_mode, max_episode_steps: as :class:`NativeVectorEnv`.
        env_kwargs: keywords of every sub-env.
    """

    env_class: type
    batch_class: type
    control_shape: tuple[int, ...] = ()

    def __init__(
        self,
        num_envs: int = 1,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        **env_kwargs: Any,
    ) -> None:
        envs = [self.env_class(**env_kwargs) for _ in range(check_num_envs(num_envs))]
        super().__init__(envs, autoreset_mode, max_episode_steps)
        self._batch = self.batch_class([env.sim for env in self.envs])
        self._controls = np.zeros((num_envs, *self.control_shape))

    def _checked_controls(self, actions: np.ndarray, active: np.ndarray) -> list[Any]:
        """As the base class's, with all rows checked and mapped at once (the sub-env's
        ``_controls_of``) when they are finite real numbers of the action shape; otherwise
        (to raise the sub-env's own error) row by row."""
        if not (
            actions.dtype.kind in "biuf"
            and actions.shape == (self.num_envs, *self.single_action_space.shape)
            and np.isfinite(actions).all()
            and not any(self.envs[i]._done for i in np.flatnonzero(active))
        ):
            return super()._checked_controls(actions, active)
        mapped = self.envs[0]._controls_of(actions[active].astype(np.float64))
        controls: list[Any] = [None] * self.num_envs
        for k, i in enumerate(np.flatnonzero(active)):
            controls[i] = mapped[k].copy() if self.control_shape else float(mapped[k])
        return controls

    def _physics(self, active: np.ndarray, controls: list[Any]) -> None:
        for i, control in enumerate(controls):
            if control is not None:
                self._controls[i] = control
        self._batch.run(self._controls, active, self.envs[0].n_substeps)
