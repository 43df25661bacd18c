"""Jump-v0: the four-segment, eight-muscle squat jumper of Pandy, Zajac, Sim & Levine (1990)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numba import njit

from envs._common import (
    check_action,
    check_dt_multiple,
    check_options,
    check_time_limit,
)
from envs.jumper.muscle_params import N_MUSCLES
from envs.jumper.posture import POSTURES_DEG, posture_angles
from envs.jumper.simulator import DEFAULT_PHYSICS_DT_S, JumperSimulator

DEFAULT_CONTROL_DT_S = 0.01
TIME_LIMIT_S = 2.0
ANGULAR_VELOCITY_SCALE = 10.0  # observation = rad/s / 10

# phi (4) | phi_dot / 10 (4) | activation (8) | tendon force / F0 (8) | toe, heel contact (2) |
# COM height above standing (1) | COM velocity (2)
_LOW = np.concatenate(
    [
        np.full(4, -2 * math.pi),
        np.full(4, -10.0),
        np.zeros(N_MUSCLES),
        np.zeros(N_MUSCLES),
        np.zeros(2),
        [-2.0],
        [-10.0, -10.0],
    ]
).astype(np.float32)
_HIGH = np.concatenate(
    [
        np.full(4, 3 * math.pi),
        np.full(4, 10.0),
        np.ones(N_MUSCLES),
        np.full(N_MUSCLES, 3.0),
        np.ones(2),
        [3.0],
        [10.0, 10.0],
    ]
).astype(np.float32)


@njit(cache=True)
def _observation(rec, activation, tendon_force, f0, toe, flat, com_height, com_v, low, high, out):
    """The observation vector (table in JumpEnv's docstring); non-finite entries become 0."""
    n = activation.shape[0]
    for i in range(4):
        out[i] = rec[i, 0]
        out[4 + i] = rec[i, 5] / ANGULAR_VELOCITY_SCALE
    for m in range(n):
        out[8 + m] = activation[m]
        out[8 + n + m] = tendon_force[m] / f0[m]
    out[8 + 2 * n] = 1.0 if toe else 0.0
    out[9 + 2 * n] = 1.0 if flat else 0.0
    out[10 + 2 * n] = com_height
    out[11 + 2 * n] = com_v[0]
    out[12 + 2 * n] = com_v[1]
    for i in range(out.shape[0]):
        if not math.isfinite(out[i]):
            out[i] = 0.0
        out[i] = min(max(out[i], low[i]), high[i])


class JumpEnv(gym.Env):
    """## Description

    The planar musculoskeletal jumper of Pandy, Zajac, Sim & Levine (1990): foot, shank, thigh
    and HAT (head-arms-trunk) joined by frictionless revolutes, both legs lumped into one,
    driven by eight Hill-type musculotendon actuators (SOL, GAS, OPF, TA, VAS, RF, HAMS, GMAX;
    ``envs.jumper``).  It starts in a static squat and must jump as high as it can.  pymunk does
    the rigid-body dynamics: the toe is pinned while the vertical ground reaction is positive,
    the heel is a unilateral rotary stop (foot flat), and the body flies once the reaction would
    turn negative (``envs.jumper.simulator``, ``envs.ground.lift_off``).

    ## Action Space

    ``Box(0, 1, (8,), float32)``: neural excitations in ``envs.jumper.MUSCLES`` order, held
    for the control step.  Values outside [0, 1] are clipped; NaN/inf or a wrong shape raise
    ``ValueError``.

    ## Observation Space

    ``Box(float32, (29,))``, values clipped to the bounds:

    | idx   | observation                                           | unit / scaling | bounds      |
    |-------|-------------------------------------------------------|----------------|-------------|
    | 0-3   | segment directions phi (foot, shank, thigh, HAT)      | rad            | [-2pi, 3pi] |
    | 4-7   | segment angular velocities                            | rad/s / 10     | [-10, 10]   |
    | 8-15  | muscle activations                                    | -              | [0, 1]      |
    | 16-23 | tendon forces / F0                                    | -              | [0, 3]      |
    | 24    | toe on the ground                                     | 0/1            | [0, 1]      |
    | 25    | heel on the ground (foot flat)                        | 0/1            | [0, 1]      |
    | 26    | COM height above standing COM height                  | m              | [-2, 3]     |
    | 27-28 | COM velocity (x, y)                                   | m/s            | [-10, 10]   |

    ``phi`` is the direction of each segment's distal->proximal vector, counter-clockwise from
    the forward horizontal (``envs.jumper.body``); Pandy's theta1 = pi - phi0.

    ## Rewards

    Height.  With ``H = y_com + max(v_y, 0)^2 / (2 g)``, the undiscounted return is
    ``H(end) - H(start)`` in metres: at the apex, the rise of the COM from the squat to the
    apex.  ``reward_mode="dense"`` (default) pays the per-step increase of H, ``"sparse"`` all
    of it at the last step.  ``info["jump_height"]`` is Pandy's measure: apex COM height minus
    the COM height standing upright with the feet flat.

    ## Starting State

    A static squat: muscle forces from the static optimization (min sum (F/F0)^2), activations
    in isometric equilibrium and ``env.unwrapped.static_excitation`` (8,) the constant
    excitations that hold it.  Postures (joint angles ankle/knee/hip, deg, 124/180/180 =
    upright): ``"squat"`` (default) 94/90/85; ``"preferred"`` 97.5/105.3/106.6 and ``"deep"``
    96.5/86.2/78.5 (Domire & Challis 2007).  ``reset(options={"posture": name})`` or
    ``{"joint_angles_deg": (ankle, knee, hip)}``.  A posture can be held if its COM lies over
    the foot and the muscles, with the passive joint moments, can hold it statically (upright
    124/180/180 can, with TA at 0.61).  ``reset_noise_scale`` (deg, default 0) adds
    uniform noise to the joint angles, drawn from the env's seeded generator.

    ## Episode End

    Terminated at the flight apex; when the jumper collapses (hip below 0.30 m or trunk past
    horizontal while on the ground); or when the simulation fails (non-finite state, a joint
    gap above 5 mm, or an angular velocity above 100 rad/s), with ``info["failure"]`` saying
    why.  Truncated at ``time_limit`` (2 s by default; ``gym.make`` registers
    ``max_episode_steps=200`` control steps: with another ``time_limit`` or ``control_dt`` pass
    ``max_episode_steps=round(time_limit / control_dt)``, or -1 to leave truncation to the
    env).  At the end ``info["end"]`` says why: "apex", "collapse", "failure" or "time_limit".

    ## Info

    Every step: ``"phase"`` ("flat", "heel_off", "flight"), ``"time"`` (s, control steps x
    dt), ``"end"`` (None until the last step), ``"grf"`` (N,
    [Fx, Fy], at the last physics step), ``"com"`` (m), ``"com_velocity"`` (m/s),
    ``"muscle_force"`` (N, 8), ``"height_function"`` (m), ``"failure"`` (None or a reason).
    At the end also ``"jump_height"`` (m), ``"apex_height"`` (m), ``"lift_off_time"`` (s).
    At reset ``"posture"``: the start posture's name, or None for ``joint_angles_deg``.

    ## Arguments

    | keyword           | default  | unit | meaning                                    |
    |-------------------|----------|------|--------------------------------------------|
    | control_dt        | 0.01     | s    | control step, ``env.unwrapped.dt``         |
    | physics_dt        | 1e-3     | s    | pymunk step; control_dt must be a multiple |
    | posture           | "squat"  | -    | default start posture                      |
    | reward_mode       | "dense"  | -    | "dense" or "sparse"                        |
    | reset_noise_scale | 0.0      | deg  | uniform joint-angle noise at reset         |
    | render_mode       | None     | -    | None, "rgb_array" or "human" (pygame)      |
    | time_limit        | 2.0      | s    | truncation time                            |

    ## Version History

    * v0: initial version.  Changed before any release (the issues name v0): the toe pin's
      pull after the interpolated lift-off is given back to the bodies (jump heights +3e-4
      relative, ``info["lift_off_time"]`` interpolated between physics steps); the
      blow-up checks run every physics step instead of every control step.  The shipped
      references and pretrained evaluations were regenerated on this version.  Later, with
      the dynamics unchanged bit for bit: a ``time_limit`` keyword, ``info["end"]``,
      ``info["time"]`` counted in control steps, ``info["posture"]`` at reset, reset options
      checked separately, ``render_fps`` the control rate.  Then the muscle geometry and the
      joints (docs/muscle-geometry.md): moment arms from Grieve et al. (1978), Visser et al.
      (1990) and the Delp (1990) paths held where their planar projection fails, tendon
      slack lengths re-calibrated against Pandy's Fig. 4, and passive joint moments with a
      range of motion (Anderson 1999, AAOS hip flexion end stop).  The optimum from the
      squat changed from a 29.45 cm countermovement jump lifting off at 0.79 s to a
      37.69 cm one lifting off at 0.67 s (preferred 29.38 -> 32.28 cm, deep 29.33 ->
      38.53 cm); the shipped references, reports, behaviour fixture, reward_threshold
      (0.522 -> 0.601) and pretrained agents' scores were regenerated on it.  Then the
      physics step 0.5 ms -> 1 ms and the solver iterations 60 -> 30 (docs/speed.md: the
      squat optimum moves by -0.04 %, a third of the cost per control step); the references
      were solved again: squat 37.69 cm (unchanged), preferred 32.28 -> 37.92 cm and deep
      38.53 -> 39.04 cm (better optima found by the solve, not made by the step).
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 50}
    LANDING = False  # the simulator flies on past the apex and lands (JumpLand-v0)

    def __init__(
        self,
        control_dt: float = DEFAULT_CONTROL_DT_S,
        physics_dt: float = DEFAULT_PHYSICS_DT_S,
        posture: str = "squat",
        reward_mode: str = "dense",
        reset_noise_scale: float = 0.0,
        render_mode: str | None = None,
        time_limit: float = TIME_LIMIT_S,
    ) -> None:
        if reward_mode not in ("dense", "sparse"):
            raise ValueError(f"reward_mode must be 'dense' or 'sparse', got {reward_mode!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}")
        if not (math.isfinite(reset_noise_scale) and reset_noise_scale >= 0):
            raise ValueError(f"reset_noise_scale must be >= 0, got {reset_noise_scale!r}")
        _check_posture_name(posture)
        self.n_substeps = check_dt_multiple(control_dt, physics_dt)
        self.physics_dt = float(physics_dt)
        self.dt = self.n_substeps * self.physics_dt
        self.max_steps = check_time_limit(time_limit, self.dt)
        self.time_limit = self.max_steps * self.dt  # s, truncation time
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}  # real time
        self.posture = posture
        self.reward_mode = reward_mode
        self.reset_noise_scale = float(reset_noise_scale)
        self.render_mode = render_mode
        self.action_space = spaces.Box(0.0, 1.0, (N_MUSCLES,), dtype=np.float32)
        self.observation_space = spaces.Box(_LOW, _HIGH, dtype=np.float32)
        self.sim = JumperSimulator(self.physics_dt, landing=self.LANDING)
        self.sim.record_log = False  # the env pickles by replaying its own action log
        self._actions: list[np.ndarray] = []
        self._reset_q = None
        self._start_options: dict[str, Any] = {}
        self._f0 = np.asarray(self.sim.muscles.params.F0_N, dtype=float)
        self.static_excitation = self.sim.static_excitation.copy()
        self._renderer = None
        self._done = True
        self._u = self.static_excitation.copy()
        self._h_start = self._h_prev = 0.0
        self._steps = 0
        self.start_posture: str | None = posture

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._done = True  # until this reset has succeeded
        opts = check_options(options, self._reset_defaults())
        if opts["joint_angles_deg"] is not None:
            q = _joint_angles_option(opts["joint_angles_deg"])
            self.start_posture = None  # a custom start: no shipped optimum
        else:
            q = posture_angles(_check_posture_name(opts["posture"]))
            self.start_posture = opts["posture"]
        if self.reset_noise_scale > 0:
            q = q + np.radians(self.np_random.uniform(-1, 1, 3) * self.reset_noise_scale)
        self._reset_q = q
        self._start_options = {k: opts[k] for k in opts if k not in ("posture", "joint_angles_deg")}
        self.static_excitation = self._start_sim()
        self._actions = []
        self._u = self.static_excitation.copy()
        self._h_start = self._h_prev = self._height()
        self._steps = 0
        self._done = False
        if self.render_mode == "human":
            self.render()
        info = self._info()
        info["posture"] = self.start_posture
        return self._obs(), info

    def _reset_defaults(self) -> dict[str, Any]:
        """The reset options and their defaults."""
        return {"posture": self.posture, "joint_angles_deg": None}

    def _start_sim(self) -> np.ndarray:
        """Start the simulator at ``_reset_q`` (and ``_start_options``); its excitations."""
        return self.sim.reset(self._reset_q)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        u = self._control(action)
        self.sim.run(u, n_steps=self.n_substeps)  # stops early at the apex, a collapse, a failure
        return self._conclude_step(u)

    # The two halves of a step around its physics, which the vector env (envs.jumper.vector)
    # runs for all its jumpers in one call.
    def _control(self, action: Any) -> np.ndarray:
        """The checked, clipped excitations (8,) of a step (no side effects)."""
        if self._done:
            raise RuntimeError("step() called on a finished episode; call reset() first")
        return self._controls_of(check_action(action, self.action_space.shape)[None])[0]

    @staticmethod
    def _controls_of(actions: np.ndarray) -> np.ndarray:
        """The excitations (n, 8) of checked actions (n, 8): clipped to [0, 1]."""
        return np.clip(actions, 0.0, 1.0)

    def _conclude_step(self, u: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The step's observation, reward, ends and info, once its physics has run under the
        excitations ``u`` (logged for pickling)."""
        self._u = u
        self._actions.append(u)
        sim = self.sim
        end = self._episode_end()
        self._steps += 1
        terminated = end is not None
        truncated = (not terminated) and self._steps >= self.max_steps
        if truncated:
            end = "time_limit"
        h = self._height() if sim.failure is None else self._h_prev
        done = terminated or truncated
        if self.reward_mode == "dense":
            reward = h - self._h_prev
        else:
            reward = h - self._h_start if done else 0.0
        self._h_prev = h
        self._done = done
        info = self._info()
        info["end"] = end
        if done:
            in_flight = not sim.on_ground and sim.failure is None
            info["apex_height"] = h if in_flight else None
            info["jump_height"] = h - sim.standing_com_height if in_flight else None
            info["lift_off_time"] = sim.lift_off_time
        if self.render_mode == "human":
            self.render()
        return self._obs(), float(reward), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode")
            return None
        if self._renderer is None:
            from envs.jumper.render import JumperRenderer

            self._renderer = JumperRenderer(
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
        obs = np.empty(_LOW.shape, dtype=np.float32)
        _observation(
            s.body_records,
            s.muscles.state[0],
            s.muscles.tendon_force,
            self._f0,
            s.on_ground,
            s.phase == "flat",
            s.com[1] - s.standing_com_height,
            s.com_velocity,
            _LOW,
            _HIGH,
            obs,
        )
        return obs

    def _info(self) -> dict[str, Any]:
        s = self.sim
        return {
            "phase": s.phase,
            "time": self._steps * self.dt,  # counted, so an exact multiple of dt
            "grf": s.grf.copy(),
            "com": s.com.copy(),
            "com_velocity": s.com_velocity.copy(),
            "muscle_force": s.muscles.tendon_force.copy(),
            "height_function": self._height() if s.failure is None else self._h_prev,
            "failure": s.failure,
        }

    def __getstate__(self) -> dict[str, Any]:
        # pymunk does not pickle its solver's warm-start impulses, so a pickled Space would
        # continue slightly differently: pickle the recipe (start posture + actions) instead.
        state = self.__dict__.copy()
        state["_renderer"] = None
        del state["sim"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.sim = JumperSimulator(self.physics_dt, landing=self.LANDING)
        self.sim.record_log = False
        if self._reset_q is not None:
            self._start_sim()
            for u in self._actions:
                self.sim.run(u, n_steps=self.n_substeps)

    def _height(self) -> float:
        """H, the height the reward is the rise of (``JumperSimulator.height_function``)."""
        return self.sim.height_function()

    def _episode_end(self) -> str | None:
        """Why the episode ended with the physics of this step, or None."""
        sim = self.sim
        if sim.failure is not None:
            return "failure"
        if sim.at_apex():
            return "apex"
        if sim.on_ground and sim.collapsed():
            return "collapse"
        return None


def _check_posture_name(posture: Any) -> str:
    if not isinstance(posture, str) or posture not in POSTURES_DEG:
        raise ValueError(f"posture must be one of {sorted(POSTURES_DEG)}, got {posture!r}")
    return posture


def _joint_angles_option(angles: Any) -> np.ndarray:
    """``joint_angles_deg``: three finite numbers (ankle, knee, hip), deg -> rad."""
    if isinstance(angles, str) or np.ndim(angles) != 1 or len(angles) != 3:
        raise ValueError(f"joint_angles_deg must be 3 finite numbers in degrees, got {angles!r}")
    return posture_angles(angles)


__all__ = ["JumpEnv"]
