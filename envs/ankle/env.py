"""AnkleJump-v0: the ankle-only jumper of Zajac, Wicke & Levine (1984)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from envs._common import (
    check_action,
    check_dt_multiple,
    check_options,
    check_time_limit,
    real_number,
)
from envs.ankle.params import MODELS, ZWL_ACTUATOR, AnkleActuator
from envs.ankle.simulator import DEFAULT_PHYSICS_DT_S, AnkleSimulator

DEFAULT_CONTROL_DT_S = 0.01
TIME_LIMIT_S = 2.0  # the fall from a 1 deg lean to the balance point alone takes about 1 s
DEFAULT_LEAN_DEG = 1.0
ANGULAR_VELOCITY_SCALE = 10.0
TORQUE_SCALE_NM = 340.0  # ZWL's saturation torque (L532)

# phi (2) | phi_dot / 10 (2) | torque / 340 (1) | actuator state (1) | toe, heel (2) |
# COM height above standing (1) | COM velocity (2)
_LOW = np.array([-2 * math.pi] * 2 + [-30.0] * 2 + [0.0, -5.0, 0, 0, -2.0, -10, -10], np.float32)
_HIGH = np.array([3 * math.pi] * 2 + [30.0] * 2 + [2.0, 2.0, 1, 1, 3.0, 10, 10], np.float32)


class AnkleJumpEnv(gym.Env):
    """## Description

    The two-segment jumper of Zajac, Wicke & Levine (1984): the feet, and the rest of the body
    with knees and hips locked, joined at the ankle and driven by one equivalent plantarflexor
    (all calf muscles lumped, a constant 0.05 m moment arm).  Three ankle-torque models of
    rising realism (``envs.ankle.actuator``): ``"A"`` activation lag then the isometric
    torque-angle curve, ``"B"`` the curve then a torque lag, ``"C"`` (default) a Hill muscle
    with a series elastic element.  pymunk does the dynamics, with the ground contact of
    Jump-v0 (``envs.ground``): the toes pinned while the vertical ground reaction is positive,
    the heel a unilateral stop at theta1 = 34.31 deg (it may lift and come down again), lift-off
    once the reaction would turn negative.  The jumper must jump as high as it can.

    ## Action Space

    ``Box(0, 1, (1,), float32)``: the excitation u of the plantarflexor, held for the control
    step.  Values outside [0, 1] are clipped; NaN/inf or a wrong shape raise ``ValueError``.

    ## Observation Space

    ``Box(float32, (11,))``, values clipped to the bounds:

    | idx | observation                                        | unit / scaling | bounds      |
    |-----|----------------------------------------------------|----------------|-------------|
    | 0-1 | segment directions phi (foot toe->ankle, body)     | rad            | [-2pi, 3pi] |
    | 2-3 | their angular velocities                           | rad/s / 10     | [-30, 30]   |
    | 4   | ankle torque / 340 N m                             | -              | [0, 2]      |
    | 5   | torque model state: A activation; B torque / 340;  | -              | [-5, 2]     |
    |     | C tendon stretch / its stretch at 340 N m          |                |             |
    | 6   | toe on the ground                                  | 0/1            | [0, 1]      |
    | 7   | heel on the ground (foot flat)                     | 0/1            | [0, 1]      |
    | 8   | COM height above standing COM height               | m              | [-2, 3]     |
    | 9-10| COM velocity (x forward, y)                        | m/s            | [-10, 10]   |

    ``phi`` is counter-clockwise from the forward horizontal: the foot's is pi - theta1, the
    body's theta2 (ZWL's angles; ``envs.ankle.simulator``).

    ## Rewards

    Height, as in Jump-v0: with ``H = y_com + max(v_y, 0)^2 / (2 g)`` the undiscounted return
    is ``H(end) - H(start)`` in m, paid per step (``reward_mode="dense"``, default) or all at
    the last step (``"sparse"``).  ``info["jump_height"]`` is ZWL's P' (eq. 18): the apex COM
    height minus the COM height standing at rest, feet flat, upright.

    ## Starting State

    At rest, feet flat, the body leaning forward ``lean_deg`` (default 1 deg) from vertical,
    held there by the plantarflexor in isometric equilibrium: ``env.unwrapped.static_excitation``
    is the constant u that holds it (0.06 at 1 deg).  From exactly upright no plantarflexor
    torque can start the forward fall of ZWL's optimal phase I (T >= 0 only rotates the body
    backward there), hence the lean.  ``reset(options={"lean_deg": x})`` sets it (0 <= x < 7.6,
    the balance point); ``reset_noise_scale`` (deg, default 0) adds uniform noise to it from the
    env's seeded generator, clipped to that range.

    ## Episode End

    Terminated at the flight apex; on a fall (the body more than 45 deg from vertical on the
    ground); or when the simulation fails (non-finite state, a joint gap above 5 mm, an
    angular velocity above 300 rad/s) with ``info["failure"]`` saying why.  Truncated at
    ``time_limit`` (2 s; ``gym.make`` registers ``max_episode_steps=200``: with another
    ``time_limit`` or ``control_dt`` pass ``max_episode_steps=round(time_limit / control_dt)``,
    or -1).  At the end ``info["end"]`` says why: "apex", "fall", "failure" or "time_limit".

    ## Info

    Every step: ``"phase"`` ("flat", "heel_off", "flight"), ``"time"`` (s, control steps x dt),
    ``"end"`` (None until the last step), ``"grf"`` (N, [Fx, Fy], last physics step), ``"com"``
    (m), ``"com_velocity"`` (m/s), ``"torque"`` (N m), ``"height_function"`` (m),
    ``"failure"``.  At the end also ``"jump_height"`` (m, ZWL's P'), ``"apex_height"`` (m),
    ``"lift_off_time"`` (s), ``"heel_off_time"`` (s).  At reset ``"lean_deg"``.

    ## Arguments

    | keyword           | default | unit | meaning                                          |
    |-------------------|---------|------|--------------------------------------------------|
    | model             | "C"     | -    | torque model "A", "B" or "C"                     |
    | actuator          | ZWL     | -    | ``envs.ankle.params.AnkleActuator`` (variants)   |
    | control_dt        | 0.01    | s    | control step, ``env.unwrapped.dt``               |
    | physics_dt        | 2.5e-4  | s    | pymunk step; control_dt must be a multiple       |
    | lean_deg          | 1.0     | deg  | default forward lean at reset                    |
    | reward_mode       | "dense" | -    | "dense" or "sparse"                              |
    | reset_noise_scale | 0.0     | deg  | uniform lean noise at reset                      |
    | render_mode       | None    | -    | None, "rgb_array" or "human" (pygame)            |
    | time_limit        | 2.0     | s    | truncation time                                  |

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 100}

    def __init__(
        self,
        model: str = "C",
        actuator: AnkleActuator = ZWL_ACTUATOR,
        control_dt: float = DEFAULT_CONTROL_DT_S,
        physics_dt: float = DEFAULT_PHYSICS_DT_S,
        lean_deg: float = DEFAULT_LEAN_DEG,
        reward_mode: str = "dense",
        reset_noise_scale: float = 0.0,
        render_mode: str | None = None,
        time_limit: float = TIME_LIMIT_S,
    ) -> None:
        if model not in MODELS:
            raise ValueError(f"model must be one of {MODELS}, got {model!r}")
        if not isinstance(actuator, AnkleActuator):
            raise ValueError(f"actuator must be an AnkleActuator, got {actuator!r}")
        if reward_mode not in ("dense", "sparse"):
            raise ValueError(f"reward_mode must be 'dense' or 'sparse', got {reward_mode!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}")
        noise = real_number("reset_noise_scale", reset_noise_scale)
        if noise < 0:
            raise ValueError(f"reset_noise_scale must be >= 0, got {reset_noise_scale!r}")
        self.n_substeps = check_dt_multiple(control_dt, physics_dt)
        self.physics_dt = float(physics_dt)
        self.dt = self.n_substeps * self.physics_dt
        self.max_steps = check_time_limit(time_limit, self.dt)
        self.time_limit = self.max_steps * self.dt
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        self.model, self.actuator = model, actuator
        self.reward_mode, self.reset_noise_scale = reward_mode, noise
        self.render_mode = render_mode
        self.action_space = spaces.Box(0.0, 1.0, (1,), dtype=np.float32)
        self.observation_space = spaces.Box(_LOW, _HIGH, dtype=np.float32)
        self.sim = AnkleSimulator(model, self.physics_dt, actuator=actuator)
        self.lean_deg = self._check_lean(lean_deg)
        self.sim.reset(self.lean_deg)
        self.sim.record_log = False  # the env pickles by replaying its own action log
        self._stretch_340 = math.log1p(340.0 / actuator.stiffness_offset_Nm) / (
            actuator.stiffness_per_m
        )
        self.static_excitation = self.sim.static_excitation
        self._renderer = None
        self._done = True
        self._reset_lean: float | None = None
        self._actions: list[float] = []
        self._h_start = self._h_prev = 0.0
        self._steps = 0

    def _check_lean(self, lean: Any) -> float:
        limit = 90.0 - self.sim.body_params.balance_theta2_deg
        v = real_number("lean_deg", lean)
        if not 0.0 <= v < limit:
            raise ValueError(f"lean_deg must be in [0, {limit:.2f}) deg, got {lean!r}")
        return v

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._done = True
        opts = check_options(options, {"lean_deg": self.lean_deg})
        lean = self._check_lean(opts["lean_deg"])
        if self.reset_noise_scale > 0:  # kept inside [0, balance point): the COM over the foot
            noisy = lean + self.np_random.uniform(-1, 1) * self.reset_noise_scale
            limit = 90.0 - self.sim.body_params.balance_theta2_deg
            lean = float(np.clip(noisy, 0.0, np.nextafter(limit, 0.0)))
        self.static_excitation = self.sim.reset(lean)
        self._reset_lean, self._actions, self._steps = lean, [], 0
        self._h_start = self._h_prev = self.sim.height_function()
        self._done = False
        if self.render_mode == "human":
            self.render()
        info = self._info()
        info["lean_deg"] = lean
        return self._obs(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        u = self._control(action)
        self.sim.run(u, n_steps=self.n_substeps)
        return self._conclude_step(u)

    # The two halves of a step around its physics, which the vector env (envs.ankle.vector)
    # runs for all its jumpers in one call.
    def _control(self, action: Any) -> float:
        """The checked, clipped excitation of a step (no side effects)."""
        if self._done:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        return float(self._controls_of(check_action(action, self.action_space.shape)[None])[0])

    @staticmethod
    def _controls_of(actions: np.ndarray) -> np.ndarray:
        """The excitations (n,) of checked actions (n, 1): clipped to [0, 1]."""
        return np.clip(actions[:, 0], 0.0, 1.0)

    def _conclude_step(self, u: float) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The step's observation, reward, ends and info, once its physics has run under the
        excitation ``u`` (logged for pickling)."""
        self._actions.append(u)
        sim = self.sim
        end = self._episode_end()
        self._steps += 1
        terminated = end is not None
        truncated = (not terminated) and self._steps >= self.max_steps
        if truncated:
            end = "time_limit"
        h = sim.height_function() if sim.failure is None else self._h_prev
        done = terminated or truncated
        if self.reward_mode == "dense":
            reward = h - self._h_prev
        else:
            reward = h - self._h_start if done else 0.0
        self._h_prev, self._done = h, done
        info = self._info()
        info["end"] = end
        if done:
            in_flight = not sim.on_ground and sim.failure is None
            info["apex_height"] = h if in_flight else None
            info["jump_height"] = h - sim.standing_com_height if in_flight else None
            info["lift_off_time"] = sim.lift_off_time
            info["heel_off_time"] = sim.heel_off_time
        if self.render_mode == "human":
            self.render()
        return self._obs(), float(reward), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode")
            return None
        if self._renderer is None:
            from envs.ankle.render import AnkleRenderer

            self._renderer = AnkleRenderer(
                human=self.render_mode == "human", fps=self.metadata["render_fps"]
            )
        frame = self._renderer.draw(self.sim)
        return None if self.render_mode == "human" else frame

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ helpers
    def _obs(self) -> np.ndarray:
        s = self.sim
        rec = s.body_records
        x = s.actuator_state
        state = {"A": x, "B": x / TORQUE_SCALE_NM, "C": x / self._stretch_340}[self.model]
        obs = np.array(
            [
                rec[0, 0],
                rec[1, 0],
                rec[0, 5] / ANGULAR_VELOCITY_SCALE,
                rec[1, 5] / ANGULAR_VELOCITY_SCALE,
                s.torque / TORQUE_SCALE_NM,
                state,
                float(s.on_ground),
                float(s.phase == "flat"),
                s.com[1] - s.standing_com_height,
                s.com_velocity[0],
                s.com_velocity[1],
            ]
        )
        obs[~np.isfinite(obs)] = 0.0
        return np.clip(obs, _LOW, _HIGH).astype(np.float32)

    def _info(self) -> dict[str, Any]:
        s = self.sim
        return {
            "phase": s.phase,
            "time": self._steps * self.dt,
            "grf": s.grf.copy(),
            "com": s.com.copy(),
            "com_velocity": s.com_velocity.copy(),
            "torque": s.torque,
            "height_function": s.height_function() if s.failure is None else self._h_prev,
            "failure": s.failure,
        }

    def __getstate__(self) -> dict[str, Any]:
        # pymunk does not pickle its solver's warm-start impulses: pickle the recipe (start
        # lean + actions) and replay it.
        state = self.__dict__.copy()
        state["_renderer"] = None
        del state["sim"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.sim = AnkleSimulator(self.model, self.physics_dt, actuator=self.actuator)
        self.sim.record_log = False
        if self._reset_lean is not None:
            self.sim.reset(self._reset_lean)
            for u in self._actions:
                self.sim.run(u, n_steps=self.n_substeps)

    def _episode_end(self) -> str | None:
        """Why the episode ended with the physics of this step, or None."""
        sim = self.sim
        if sim.failure is not None:
            return "failure"
        if sim.at_apex():
            return "apex"
        if sim.fallen():
            return "fall"
        return None


__all__ = ["AnkleJumpEnv"]
