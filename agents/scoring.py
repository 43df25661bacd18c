"""Scoring against the optima: every episode's result as a fraction of the best possible.

* ``RodJump-v0``: the exact optimum of :mod:`optimal.rod` from the episode's start state; the
  score is the apex gain ``(H_apex - H_start) / (H_opt - H_start)``.
* ``Jump-v0``: the shipped bang-bang reference of :mod:`optimal.reference` for the posture; the
  score is ``jump_height / reference.jump_height`` (Pandy's jump height, apex COM height minus
  the standing COM height).
* ``AnkleJump-v0``: the shipped optimum of the torque model (``optimal.ankle``) from the
  default start (its lean, the nominal plantarflexor); the score is ZWL's P' over its P'.
* ``JumpLand-v0``: the shipped multiphase optimum (``optimal.landing_reference``) of the jump
  from the squat with the default landing penalty; the score is the jump height kept (Pandy's
  jump height, 0 for a failed landing, less the impact penalty) over the optimum's.  Not the
  return, which also counts the 0.24 m of standing up from the squat: rising to standing
  without a jump would score 43 % of the optimum's return.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import gymnasium as gym
import numpy as np

from envs.ankle.env import AnkleJumpEnv
from envs.ankle.params import ZWL_ACTUATOR
from envs.jumper.env import JumpEnv
from envs.jumper.land_env import GRF_THRESHOLD_BW, IMPACT_PENALTY, JumpLandEnv
from envs.rod.env import RodJumpEnv
from optimal.rod import optimal_apex_height


@lru_cache(maxsize=8)
def jump_reference_height(posture: str) -> float | None:
    """The reference jump height (m) for a Jump-v0 posture, or None if none is shipped (a
    shipped reference that cannot be read raises ValueError)."""
    from optimal.reference import ReferenceNotFoundError, load_reference

    try:
        return load_reference("Jump-v0", posture).jump_height
    except ReferenceNotFoundError:
        return None


@lru_cache(maxsize=8)
def ankle_reference(model: str):
    """The shipped AnkleJump-v0 optimum of a torque model, or None if none is shipped."""
    from optimal.reference import ReferenceNotFoundError, load_reference

    try:
        return load_reference("AnkleJump-v0", model)
    except ReferenceNotFoundError:
        return None


def _ankle_optimum(env: AnkleJumpEnv, lean_deg: float) -> float | None:
    """The optimum of an AnkleJump-v0 start: shipped for the default lean and plantarflexor."""
    ref = ankle_reference(env.model)
    same = ref is not None and env.actuator == ZWL_ACTUATOR and lean_deg == ref.lean_deg
    return ref.jump_height if same and env.physics_dt == ref.physics_dt else None


@lru_cache(maxsize=1)
def landing_reference_height() -> float | None:
    """The shipped JumpLand-v0 optimum's jump height kept (m), or None if none is shipped."""
    from optimal.landing_reference import PATH, load_landing_reference

    return load_landing_reference().figures["jump_height_kept"] if PATH.exists() else None


def _landing_optimum(env: JumpLandEnv, info: dict[str, Any]) -> float | None:
    """The optimum of a JumpLand-v0 start: shipped for the jump from the squat with the
    default landing penalty."""
    same = (env.impact_penalty, env.grf_threshold_bw) == (IMPACT_PENALTY, GRF_THRESHOLD_BW)
    # A jump starts on the ground ("propulsion"); a drop starts in flight.
    jump = info.get("phase") == "propulsion" and info.get("posture") == "squat"
    return landing_reference_height() if same and jump else None


# The score's info keys that SB3's Monitor copies into info["episode"] (agents.env_factory).
MONITOR_KEYWORDS = ("height", "fraction_of_optimal")


class Score:
    """The score of one env's episodes against its optimum: what :class:`ScoreWrapper` adds,
    kept apart so the native vector envs' SB3 adapter (``agents.native_vec``) scores its
    sub-envs with the same code."""

    def __init__(self, env: gym.Env) -> None:
        u = env.unwrapped
        if not isinstance(u, (RodJumpEnv, JumpEnv, AnkleJumpEnv)):
            raise TypeError(f"no optimum known for {type(u).__name__}")
        self.env = u
        self._rod = isinstance(u, RodJumpEnv)
        self._h_start = 0.0
        self._optimum: float | None = None

    def start(self, info: dict[str, Any]) -> None:
        """Note the start of an episode from the reset's ``info``."""
        u = self.env
        self._h_start = info["height_function"]
        if self._rod:
            opt = optimal_apex_height(u.params, info["start_angle"], info["start_angular_velocity"])
            self._optimum = opt - self._h_start
        elif isinstance(u, AnkleJumpEnv):
            self._optimum = _ankle_optimum(u, info["lean_deg"])
        elif isinstance(u, JumpLandEnv):
            self._optimum = _landing_optimum(u, info)
        elif info.get("posture") is None:  # joint_angles_deg: no shipped optimum
            self._optimum = None
        else:
            self._optimum = jump_reference_height(info["posture"])

    def finish(self, info: dict[str, Any]) -> None:
        """Add the score to the ``info`` of an episode's last step."""
        if self._rod:
            end = info.get("apex_height") or info["height_function"]
            height = end - self._h_start
        elif isinstance(self.env, JumpLandEnv):
            height = info["jump_height_kept"]
        else:
            h = info.get("jump_height")
            height = h if h is not None else -math.inf
        info["height"] = height
        info["optimal_height"] = self._optimum
        ok = self._optimum is not None and self._optimum > 0 and math.isfinite(height)
        info["fraction_of_optimal"] = (
            height / self._optimum if ok else (0.0 if self._optimum else None)
        )
        if self._optimum is None:
            info["no_optimum"] = "no optimum is shipped for this start"


class ScoreWrapper(gym.Wrapper):
    """Adds ``height``, ``optimal_height``, ``fraction_of_optimal`` to the last step's info.

    ``height`` is the quantity the optimum is stated in: the apex gain (m) for the rod, the
    jump height (m) for the jumper, the jump height kept (m) for the jump with landing
    (:class:`Score`).
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.score = Score(env)

    def reset(self, **kwargs: Any):
        obs, info = self.env.reset(**kwargs)
        self.score.start(info)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            self.score.finish(info)
        return obs, reward, terminated, truncated, info


def episode_steps(env: gym.Env) -> int:
    """The number of control steps after which the env truncates an episode."""
    u = env.unwrapped
    return round(float(u.time_limit) / float(u.dt))


def time_feature(env: gym.Env) -> gym.Env:
    """Append the remaining time, 1 - step / episode_steps (sb3-contrib's TimeFeatureWrapper;
    Pardo et al. 2018, "Time limits in reinforcement learning").

    With it the time limit is part of the state: a truncation is a true terminal, and with
    gamma = 1 no state loops onto itself (a rod lying still would otherwise be a fixed point
    of the Bellman backup, whose value nothing pins down).  Applied to training and
    evaluation envs alike (config key ``time_feature``), as the policy reads the feature.
    The step count starts from the env's own clock at reset (``info["time"]``), so an episode
    that a training start wrapper begins part-way in (agents.wrappers) sees its true remaining
    time.
    """
    from sb3_contrib.common.wrappers import TimeFeatureWrapper

    class EnvClockTimeFeature(TimeFeatureWrapper):
        def reset(self, **kwargs):
            obs, info = self.env.reset(**kwargs)
            self._current_step = round(float(info.get("time", 0.0)) / float(self.unwrapped.dt))
            return self._get_obs(obs), info

    return EnvClockTimeFeature(env, max_steps=episode_steps(env))


ACTION_MAPS = ("affine", "rectified", "saturating")

# Where the ``saturating`` map reaches the box's bounds: |a| = 0.9 is tanh(1.47), a finite
# mean for SAC's squashed Gaussian, whose tanh reaches +-1 only asymptotically.
SATURATION_REACH = 0.9


def agent_view(env: gym.Env, use_time_feature: bool = False, action_map: str = "affine") -> gym.Env:
    """The env as the agents see it, in training and evaluation alike: scored
    (:class:`ScoreWrapper`), optionally with the time feature, actions in [-1, 1] mapped onto
    the env's [0, 1] by ``action_map`` (config key): ``affine`` (:func:`rescale_action`),
    ``rectified`` (:class:`RectifiedAction`) or ``saturating`` (:class:`SaturatingAction`)."""
    if action_map not in ACTION_MAPS:
        raise ValueError(f"unknown action_map {action_map!r}; known: {ACTION_MAPS}")
    env = ScoreWrapper(env)
    if use_time_feature:
        env = time_feature(env)
    if action_map == "affine":
        return rescale_action(env)
    return RectifiedAction(env) if action_map == "rectified" else SaturatingAction(env)


def rectified_excitation(action, dtype=np.float32) -> np.ndarray:
    """[-1, 1] to [0, 1] as the positive part, u = max(a, 0) (:class:`RectifiedAction`)."""
    return np.clip(np.asarray(action, dtype=np.float64), 0.0, 1.0).astype(dtype)


def saturating_excitation(action, dtype=np.float32) -> np.ndarray:
    """[-1, 1] to [0, 1], affine with the bounds reached at a = -+``SATURATION_REACH``, clipped
    beyond (:class:`SaturatingAction`)."""
    a = np.asarray(action, dtype=np.float64)
    return np.clip(0.5 + a / (2.0 * SATURATION_REACH), 0.0, 1.0).astype(dtype)


class _UnitBoxAction(gym.ActionWrapper):
    """Actions in [-1, 1] for an env whose actions are in [0, 1]; ``to_env`` maps them."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        space = env.action_space
        if not (np.all(space.low == 0.0) and np.all(space.high == 1.0)):
            raise ValueError(f"{type(self).__name__} needs an env with actions in [0, 1]")
        self._dtype = space.dtype
        shape = space.shape
        self.action_space = gym.spaces.Box(
            np.full(shape, -1.0, np.float32), np.full(shape, 1.0, np.float32), dtype=np.float32
        )

    def action(self, action):
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action shape {a.shape} != {self.action_space.shape}")
        return self.to_env(a)


class RectifiedAction(_UnitBoxAction):
    """Actions in [-1, 1] whose positive part is the env's [0, 1] action: u = max(a, 0).

    Under the affine map the centre of the action box, where a maximum-entropy policy (SAC)
    puts the mean of every dimension that barely matters, is a half-on muscle: co-contraction
    of antagonists.  Under this map the centre and the whole lower half are a relaxed muscle
    (the excitation of a bang-bang optimum is 0 or 1), and full excitation is still a = 1.
    """

    def to_env(self, a: np.ndarray) -> np.ndarray:
        return rectified_excitation(a, self._dtype)


class SaturatingAction(_UnitBoxAction):
    """The affine map widened so that excitations 0 and 1 are reached at a = -+0.9
    (``SATURATION_REACH``) and held beyond: u = clip(1/2 + a / 1.8, 0, 1).

    A tanh-squashed policy (SAC, TQC, CrossQ) reaches the affine map's bounds only as its mean
    goes to infinity, and the squash's vanishing slope stalls the actor short of them: the
    random-start rod's SAC pushed at 0.94-0.999 where the optimum's excitation is 1
    (``scripts/action_gain.py``).  Under this map the bounds are inside the squash's range.
    """

    def to_env(self, a: np.ndarray) -> np.ndarray:
        return saturating_excitation(a, self._dtype)


def rescale_action(env: gym.Env) -> gym.Env:
    """The env's [0, 1] actions seen as [-1, 1] (float32 bounds, no precision warning)."""
    shape = env.action_space.shape
    lo, hi = np.full(shape, -1.0, np.float32), np.full(shape, 1.0, np.float32)
    return gym.wrappers.RescaleAction(env, lo, hi)
