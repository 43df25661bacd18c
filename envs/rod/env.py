"""RodJump-v0: a rod thrown upward by a bounded ground torque, whose optimum is known exactly."""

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
from envs.constants import GRAVITY
from envs.rod.params import RodParameters
from envs.rod.sim import RodSimulator

# Human-scale defaults: a 75 kg, 1.8 m "body" whose torque generator can produce three times the
# gravitational moment of the horizontal rod (tau_max = 3.02), the case of Zajac 1993 Fig. 7
# where lying down before pushing is optimal.  From lying flat it rises ~0.3 m above standing.
DEFAULT_MASS_KG = 75.0
DEFAULT_LENGTH_M = 1.8
DEFAULT_MAX_TORQUE_NM = 2000.0
DEFAULT_CONTROL_DT_S = 0.01
# Chosen by the convergence study in tests/test_rod.py: apex error < 0.03 % of the exact value,
# and halving the step changes the apex by < 0.02 %.
DEFAULT_PHYSICS_DT_S = 2.5e-4
DEFAULT_TIME_LIMIT_S = 3.0

_OBS_HIGH = np.array([4 * math.pi, 100.0, 20.0, 50.0, 1.0], dtype=np.float32)
_OBS_LOW = np.array([-4 * math.pi, -100.0, -20.0, -50.0, 0.0], dtype=np.float32)


class RodJumpEnv(gym.Env):
    """## Description

    A uniform rigid rod (mass ``m``, length ``L``) whose lower end touches the ground is pushed
    up by a torque generator between the ground and the rod (extensor only,
    ``0 <= T <= max_torque``).  While the vertical ground reaction is positive the end is pinned
    (no slip); when it would turn negative the rod leaves the ground and flies ballistically with
    no torque.  The task is to throw the rod's centre of mass as high as possible: the "baton"
    of Levine et al. (1983) and Zajac (1993, Fig. 7), whose optimal feedback control is known
    in closed form (``optimal.rod``).  Physics: pymunk (``envs.rod.sim``).

    ## Action Space

    ``Box(0, 1, (1,), float32)``: the torque as a fraction of ``max_torque``.  Values outside
    [0, 1] are clipped; NaN/inf or a wrong shape raise ``ValueError``.  The torque acts only
    while the rod touches the ground.

    ## Observation Space

    ``Box(float32, (5,))``, values clipped to the bounds:

    | idx | observation                          | unit  | bounds        |
    |-----|--------------------------------------|-------|---------------|
    | 0   | rod angle from the horizontal         | rad   | [-4 pi, 4 pi] |
    | 1   | angular velocity                      | rad/s | [-100, 100]   |
    | 2   | centre-of-mass height                 | m     | [-20, 20]     |
    | 3   | centre-of-mass vertical velocity      | m/s   | [-50, 50]     |
    | 4   | ground contact (1 pinned, 0 flight)   | -     | {0, 1}        |

    ## Rewards

    Height.  With ``H = y_com + max(v_y, 0)^2 / (2 g)`` (the apex the COM would reach if it
    flew now), the undiscounted return of an episode is ``H(end) - H(start)`` in metres: at the
    apex, the rise of the COM apex above the starting value of H.  ``reward_mode="dense"``
    (default) pays the per-step increase of H; ``"sparse"`` pays it all at the last step.

    ## Starting State

    Pinned, at ``options["angle"]`` (rad from the horizontal, default 0: lying flat; range
    [0, pi/2]) with ``options["angular_velocity"]`` (rad/s, default 0; at most the speed the
    full torque and gravity give over a quarter turn, ``params.max_start_speed``).  With
    ``start_angle_range=(lo, hi)`` the default angle is drawn uniformly from that range with
    the env's seeded generator; otherwise there is no randomness.

    ## Episode End

    Terminated at the apex of the flight (the first step whose COM vertical velocity is <= 0
    after lift-off), or when the simulation fails (a state not finite, or an angular velocity
    above 100 rad/s: ``info["failure"]`` says why).  Truncated at ``time_limit`` (3 s by
    default; ``gym.make`` registers ``max_episode_steps=300`` control steps: with another
    ``time_limit`` or ``control_dt`` pass ``max_episode_steps=round(time_limit / control_dt)``,
    or -1 to leave truncation to the env).  At the end ``info["end"]`` is
    "apex", "failure" or "time_limit".

    ## Info

    Every step: ``"phase"`` ("ground" or "flight"), ``"time"`` (s, control steps x dt),
    ``"end"`` (None until the last step), ``"failure"`` (None or a reason), ``"grf"`` (N,
    [Fx, Fy], mean over the control step), ``"height_function"`` (m, H).  At the end also
    ``"apex_height"`` (m, absolute COM height at the apex), ``"lift_off_time"`` (s) and
    ``"lift_off_angle"`` (rad) (None if the rod never left the ground).

    ## Arguments

    | keyword       | default | unit | meaning                                   |
    |---------------|---------|------|-------------------------------------------|
    | mass          | 75.0    | kg   | rod mass                                  |
    | length        | 1.8     | m    | rod length                                |
    | max_torque    | 2000.0  | N m  | largest torque (3.02 m g L / 2)           |
    | control_dt    | 0.01    | s    | control step, ``env.unwrapped.dt``        |
    | physics_dt    | 2.5e-4  | s    | pymunk step; control_dt must be a multiple|
    | time_limit    | 3.0     | s    | truncation time                           |
    | reward_mode   | "dense" | -    | "dense" or "sparse"                       |
    | render_mode   | None    | -    | None, "rgb_array" or "human" (pygame)     |
    | start_angle_range | None | rad | draw the start angle from (lo, hi)         |

    ## Version History

    * v0: initial version.  Changed before any release (the issues name v0): a rod that
      drops flat onto the ground no longer reads as a lift-off after the impact (it had ended
      every lie-down-first episode with a zero-height "flight").  A reset with a non-zero
      ``angular_velocity`` starts on the integrator's steady state, so the first step's
      ground reaction is right (it missed half the centripetal term and a falling start with
      a small reaction read as a lift-off at t = 0).  Later: the start speed is bounded
      (``max_start_speed``), a blow-up ends the episode with ``info["failure"]``, a pickled
      env replays its torques (it now continues bit for bit), ``info["end"]``, counted
      ``info["time"]``, ``render_fps`` the control rate.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 50}

    def __init__(
        self,
        mass: float = DEFAULT_MASS_KG,
        length: float = DEFAULT_LENGTH_M,
        max_torque: float = DEFAULT_MAX_TORQUE_NM,
        control_dt: float = DEFAULT_CONTROL_DT_S,
        physics_dt: float = DEFAULT_PHYSICS_DT_S,
        time_limit: float = DEFAULT_TIME_LIMIT_S,
        reward_mode: str = "dense",
        render_mode: str | None = None,
        start_angle_range: tuple[float, float] | None = None,
    ) -> None:
        if reward_mode not in ("dense", "sparse"):
            raise ValueError(f"reward_mode must be 'dense' or 'sparse', got {reward_mode!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}")
        self.params = RodParameters(float(mass), float(length), float(max_torque), GRAVITY)
        if start_angle_range is not None:
            lo, hi = (float(v) for v in start_angle_range)
            if not (0.0 <= lo <= hi <= math.pi / 2):
                raise ValueError(
                    f"start_angle_range must lie in [0, pi/2], got {start_angle_range}"
                )
            start_angle_range = (lo, hi)
        self.start_angle_range = start_angle_range
        self.n_substeps = check_dt_multiple(control_dt, physics_dt)
        self.physics_dt = float(physics_dt)
        self.dt = self.n_substeps * self.physics_dt
        self.max_steps = check_time_limit(time_limit, self.dt)
        self.time_limit = self.max_steps * self.dt  # s, truncation time
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}  # real time
        self.reward_mode = reward_mode
        self.render_mode = render_mode
        self.action_space = spaces.Box(0.0, 1.0, (1,), dtype=np.float32)
        self.observation_space = spaces.Box(_OBS_LOW, _OBS_HIGH, dtype=np.float32)
        self.sim = RodSimulator(self.params, self.physics_dt)
        self._renderer = None
        self._h_start = 0.0
        self._h_prev = 0.0
        self._last_torque = 0.0
        self._done = True
        self._steps = 0
        self._failure: str | None = None
        self._start: tuple[float, float] | None = None  # reset state, for pickling by replay
        self._torques: list[float] = []

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._done = True  # until this reset has succeeded
        opts = check_options(options, {"angle": None, "angular_velocity": 0.0})
        if opts["angle"] is None:
            rng = self.start_angle_range
            opts["angle"] = 0.0 if rng is None else float(self.np_random.uniform(*rng))
        angle = real_number("options['angle']", opts["angle"])
        omega = real_number("options['angular_velocity']", opts["angular_velocity"])
        if not 0.0 <= angle <= math.pi / 2:
            raise ValueError(f"options['angle'] must lie in [0, pi/2] rad, got {angle!r}")
        w_max = self.params.max_start_speed
        if not abs(omega) <= w_max:
            raise ValueError(
                f"options['angular_velocity'] must lie in [-{w_max:.3f}, {w_max:.3f}] rad/s "
                f"(the speed full torque and gravity give over a quarter turn), got {omega!r}"
            )
        self.sim.reset(angle, omega)
        self._start, self._torques = (angle, omega), []
        self._steps = 0
        self._failure = None
        self._h_start = self._h_prev = self._height()
        self._last_torque = 0.0
        self._done = False
        if self.render_mode == "human":
            self.render()
        info = self._info(0.0, 0.0)
        info["start_angle"] = angle
        info["start_angular_velocity"] = omega
        return self._obs(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        torque = self._control(action)
        self.sim.run(torque, self.n_substeps)  # stops after the step that reaches the apex
        return self._conclude_step(torque)

    # The two halves of a step around its physics, which the vector env (envs.rod.vector)
    # runs for all its rods in one call.
    def _control(self, action: Any) -> float:
        """The checked generator torque (N m) of a step (no side effects)."""
        if self._done:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        return float(self._controls_of(check_action(action, self.action_space.shape)[None])[0])

    def _controls_of(self, actions: np.ndarray) -> np.ndarray:
        """The generator torques (n,) in N m of checked actions (n, 1): the action clipped to
        [0, 1] times the maximum torque."""
        return np.clip(actions[:, 0], 0.0, 1.0) * self.params.max_torque

    def _conclude_step(self, torque: float) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The step's observation, reward, ends and info, once its physics has run under
        ``torque`` (logged for pickling)."""
        self._torques.append(torque)
        sim = self.sim
        terminated = sim.apex  # apex passed: H stays at its flight value
        fx_sum, fy_sum = float(sim.grf_sum[0]), float(sim.grf_sum[1])
        self._last_torque = torque if sim.on_ground else 0.0
        self._steps += 1
        end = "apex" if terminated else None
        self._failure = _blow_up(sim)
        if self._failure is not None:
            terminated, end = True, "failure"
        h = self._height() if self._failure is None else self._h_prev
        truncated = (not terminated) and self._steps >= self.max_steps
        if truncated:
            end = "time_limit"
        done = terminated or truncated
        if self.reward_mode == "dense":
            reward = h - self._h_prev
        else:
            reward = h - self._h_start if done else 0.0
        self._h_prev = h
        self._done = done
        info = self._info(fx_sum / self.n_substeps, fy_sum / self.n_substeps)
        info["end"] = end
        if done:
            info["apex_height"] = h if not sim.on_ground else None
            info["lift_off_time"] = sim.lift_off_time
            info["lift_off_angle"] = sim.lift_off_angle
        if self.render_mode == "human":
            self.render()
        return self._obs(), float(reward), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode")
            return None
        if self._renderer is None:
            from envs.rod.render import RodRenderer

            self._renderer = RodRenderer(
                self.params, human=self.render_mode == "human", fps=self.metadata["render_fps"]
            )
        frame = self._renderer.draw(
            self.sim.state(), self._last_torque, self.sim.on_ground, self._height()
        )
        return None if self.render_mode == "human" else frame

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ helpers
    def _height(self) -> float:
        if not self.sim.on_ground and self.sim.flight_height is not None:
            return self.sim.flight_height
        return self.sim.height_function()

    def _obs(self) -> np.ndarray:
        s = self.sim.state()
        obs = np.array(
            [s.theta, s.theta_dot, s.y, s.vy, 1.0 if self.sim.on_ground else 0.0], dtype=np.float32
        )
        return np.clip(obs, _OBS_LOW, _OBS_HIGH)

    def _info(self, fx: float, fy: float) -> dict[str, Any]:
        return {
            "phase": "ground" if self.sim.on_ground else "flight",
            "time": self._steps * self.dt,  # counted, so an exact multiple of dt
            "grf": np.array([fx, fy]),
            "height_function": self._height() if self._failure is None else self._h_prev,
            "failure": self._failure,
        }

    def __getstate__(self) -> dict[str, Any]:
        # pymunk does not pickle its solver's warm-start impulses, so a pickled Space would
        # continue slightly differently: pickle the recipe (start state + torques) instead.
        state = self.__dict__.copy()
        state["_renderer"] = None
        del state["sim"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.sim = RodSimulator(self.params, self.physics_dt)
        if self._start is not None:
            self.sim.reset(*self._start)
            for torque in self._torques:
                self.sim.run(torque, self.n_substeps)


MAX_ANGULAR_VELOCITY = 100.0  # rad/s: ten times the fastest start (RodParameters)


def _blow_up(sim: RodSimulator) -> str | None:
    """Why the simulation has failed (a state not finite, a spin), or None."""
    st = sim.state()
    values = (st.theta, st.theta_dot, st.y, st.vy)
    if not all(math.isfinite(v) for v in values):
        return "state not finite"
    if abs(st.theta_dot) > MAX_ANGULAR_VELOCITY:
        return f"angular velocity above {MAX_ANGULAR_VELOCITY} rad/s"
    return None
