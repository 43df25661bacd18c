"""JumpLand-v0: Jump-v0's jumper through propulsion, flight and landing (Spägele et al. 1999)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from envs._common import check_positive
from envs.constants import GRAVITY
from envs.jumper.env import JumpEnv
from envs.jumper.joint_passive import joint_passive_moments
from envs.jumper.landing import DROP_POSTURE_DEG
from envs.jumper.moment_angle import FIG4_NORMALIZERS_NM

# Our choice, the issue leaving both open: 1 cm of height per body weight of peak reaction
# above 4 BW (documented kwargs; the shipped optimum is for these).
IMPACT_PENALTY, GRF_THRESHOLD_BW = 0.01, 4.0
TIME_LIMIT_S = 3.0  # the optimum's push (0.67 s) and flight (0.55 s), a landing and 0.2 s still
# At rest: the COM slower than this (m/s) and every joint slower than REST_JOINT_SPEED (rad/s)
# for REST_DURATION_S.  Our choices: 5 cm/s and 0.3 rad/s (17 deg/s) are below what the eye
# sees as movement in a standing subject; Spägele et al. give no criterion.
REST_COM_SPEED = 0.05
REST_JOINT_SPEED = 0.3
REST_DURATION_S = 0.2  # the issue's
# A joint has left its range of motion when one leg's passive stop moment
# (envs.jumper.joint_passive) exceeds the joint's peak isometric muscle moment, Pandy et al.
# (1990) Fig. 4's single-leg normalisers: the ligaments would bear more than the muscles can.
# The shipped Jump-v0 optima reach 55 / 85 / 137 N m (ankle / knee / hip).
JOINT_RANGE_LIMIT_NM = tuple(FIG4_NORMALIZERS_NM[j] for j in ("ankle", "knee", "hip"))


class JumpLandEnv(JumpEnv):
    """## Description

    Jump-v0's four-segment, eight-muscle jumper (``envs.jumper.env.JumpEnv``: the same
    actions, observations, start postures and physics) whose episode does not end at the
    flight apex: it flies on under its muscles and lands (``envs.jumper.landing``): the foot
    point that reaches the ground first, toe or heel, stops by a perfectly inelastic impact,
    the toe is pinned where it landed and the heel stop re-engaged, and it may bounce off
    again.  Spägele, Kistner & Gollhofer (1999) solve the jump in these three phases.

    ## Rewards

    The jump height as in Jump-v0 (the rise of ``H = y_com + max(v_y, 0)^2 / 2g`` from the
    start, dense or sparse), with ``H`` held at the first flight's apex from lift-off on, and
    a landing term:

    * a failed landing (a collapse, a fall, a joint beyond its range of motion, a failed
      simulation) forfeits the height: its last reward takes the height back;
    * ``impact_penalty`` (m per body weight) times the landing's peak vertical ground
      reaction above ``grf_threshold_bw`` body weights, paid as the peak rises.  The peak is
      over the physics steps after touch-down; the impacts' impulses are not forces over a
      step and are reported apart (``info["impacts"]``).

    ## Starting State

    Jump-v0's static squat (``reset(options={"posture": ..., "joint_angles_deg": ...})``),
    or with ``options={"start": "drop", "drop_height": h}`` at rest in the air, the foot flat
    ``h`` m above the ground (default 0.3 m; the posture by default ``DROP_POSTURE_DEG``, the
    knee flexed 40 deg: the squat cannot be held in the air), the muscles at the excitations
    that hold the posture in the air (``JumperSimulator.reset_drop``): landing alone.

    ## Episode End

    Terminated when the jumper has come to rest standing after a landing (the COM slower
    than 5 cm/s and every joint slower than 0.3 rad/s for 0.2 s: ``info["end"] = "rest"``),
    when it collapses or falls ("collapse": hip below 0.30 m or trunk past horizontal),
    when a joint leaves its range of motion ("joint_range": one leg's passive stop moment
    above the joint's peak muscle moment, 220 / 173 / 228 N m at ankle / knee / hip, Pandy et
    al. 1990 Fig. 4), or when the simulation fails ("failure"); truncated at
    ``time_limit`` (3 s; ``max_episode_steps=300``).

    ## Info

    Jump-v0's, with ``"phase"`` now "propulsion", "flight" or "landing" (and the foot's
    ``"contact"``: "flat", "heel_off", "flight").  At the end also ``"landed"`` (came to
    rest), ``"touch_down_time"`` (s, the end of the physics step it fell in),
    ``"landing_grf_peak_bw"``, ``"time_to_rest"`` (s from touch-down, or None),
    ``"impacts"`` (time, point, impulse N s, energy lost J), ``"episode_return"`` (m, the
    sum of the rewards: the rise from the start kept, less the impact penalty) and
    ``"jump_height_kept"`` (m: the jump height above standing, 0 for a failed landing, less
    the impact penalty; None for a drop), the score of :mod:`agents.scoring`.

    ## Arguments

    Jump-v0's (``time_limit`` default 3 s), and:

    | keyword          | default | unit  | meaning                                          |
    |------------------|---------|-------|--------------------------------------------------|
    | impact_penalty   | 0.01    | m/BW  | weight of the peak landing reaction above ...     |
    | grf_threshold_bw | 4.0     | BW    | ... this many body weights                       |

    ## Version History

    * v0: initial version.  Changed before any release (the issues name v0): a flight that
      ends with the COM still rising keeps the height it reached, not the apex predicted at
      lift-off (the reward changes only for such flights); the last step's info gains
      ``"episode_return"`` and ``"jump_height_kept"``.  The shipped optimum and PPO runs were
      made on this version.
    """

    LANDING = True

    def __init__(
        self,
        *args: Any,
        impact_penalty: float = IMPACT_PENALTY,
        grf_threshold_bw: float = GRF_THRESHOLD_BW,
        time_limit: float = TIME_LIMIT_S,
        **kwargs: Any,
    ) -> None:
        if not (math.isfinite(impact_penalty) and impact_penalty >= 0.0):
            raise ValueError(f"impact_penalty must be >= 0, got {impact_penalty!r}")
        self.impact_penalty = float(impact_penalty)
        self.grf_threshold_bw = check_positive("grf_threshold_bw", grf_threshold_bw)
        super().__init__(*args, time_limit=time_limit, **kwargs)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if (
            options
            and options.get("start") == "drop"
            and not {"posture", "joint_angles_deg"} & set(options)
        ):
            options = {**options, "joint_angles_deg": DROP_POSTURE_DEG}
        return super().reset(seed=seed, options=options)

    def _reset_defaults(self) -> dict[str, Any]:
        return {**super()._reset_defaults(), "start": "jump", "drop_height": 0.3}

    def _start_sim(self) -> np.ndarray:
        opts = self._start_options
        if opts["start"] not in ("jump", "drop"):
            raise ValueError(f"start must be 'jump' or 'drop', got {opts['start']!r}")
        self._still_since: float | None = None  # start of the current still period (s)
        self._rested = False
        self._penalty = 0.0
        if opts["start"] == "drop":
            return self.sim.reset_drop(self._reset_q, opts["drop_height"])
        return self.sim.reset(self._reset_q)

    # ------------------------------------------------------------------ the landing term
    def _conclude_step(self, u: np.ndarray):
        obs, reward, terminated, truncated, info = super()._conclude_step(u)
        sim = self.sim
        peak_bw = sim.landing_grf_peak / (sim.total_mass * GRAVITY)
        penalty = self.impact_penalty * max(0.0, peak_bw - self.grf_threshold_bw)
        if self.reward_mode == "dense":
            reward -= penalty - self._penalty
        self._penalty = penalty
        done = terminated or truncated
        if done:
            failed = info["end"] in ("collapse", "joint_range", "failure")
            height = self._h_prev - self._h_start  # the jump's rise, held from lift-off
            if self.reward_mode == "sparse":
                reward -= penalty
            if failed:
                reward -= height
            info.update(self._landing_info(peak_bw))
            info["episode_return"] = (0.0 if failed else height) - penalty
            jump = info["jump_height"]
            info["jump_height_kept"] = None if jump is None else (0.0 if failed else jump) - penalty
        return obs, float(reward), terminated, truncated, info

    def _landing_info(self, peak_bw: float) -> dict[str, Any]:
        sim = self.sim
        rest = self._rested
        td = sim.touch_down_time
        apex = sim.flights[0][1] if sim.flights and sim.drop_height is None else None
        return {
            "apex_height": apex,
            "jump_height": None if apex is None else apex - sim.standing_com_height,
            "landed": rest,
            "touch_down_time": td,
            "landing_grf_peak_bw": peak_bw if td is not None else None,
            "time_to_rest": self._still_since - td if rest else None,
            "impacts": list(sim.impacts),
        }

    def _height(self) -> float:
        """H, held at the first flight's apex from lift-off on (bounces do not count); a
        drop has no jump, its H stays the start's."""
        sim = self.sim
        if sim.drop_height is not None:
            return float(sim.initial_com[1])
        return sim.flights[0][1] if sim.flights else sim.height_function()

    def _episode_end(self) -> str | None:
        sim = self.sim
        if sim.failure is not None:
            return "failure"
        if sim.on_ground and sim.collapsed():
            return "collapse"
        stops = np.abs(joint_passive_moments(sim.joint_angles, None, sim.joint_passive))
        if np.any(stops > JOINT_RANGE_LIMIT_NM):
            return "joint_range"
        still = (
            sim.on_ground
            and sim.touch_down_time is not None
            and math.hypot(*sim.com_velocity) < REST_COM_SPEED
            and np.max(np.abs(sim.joint_velocities)) < REST_JOINT_SPEED
        )
        now = (self._steps + 1) * self.dt  # the end of this step
        if not still:
            self._still_since = None
        elif self._still_since is None:
            self._still_since = now
        self._rested = still and now - self._still_since >= REST_DURATION_S - 1e-9
        return "rest" if self._rested else None

    def _info(self) -> dict[str, Any]:
        info = super()._info()
        sim = self.sim
        info["contact"] = info["phase"]
        if not sim.on_ground:
            info["phase"] = "flight"
        else:
            info["phase"] = "landing" if sim.touch_down_time is not None else "propulsion"
        return info


__all__ = ["JumpLandEnv"]
