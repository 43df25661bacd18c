"""Wrappers used in training only: its episodes, and its evaluation env that picks the best
model.  Never used by ``agents.evaluate`` or the benchmark's scoring."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from envs.jumper.env import JumpEnv
from optimal.rod import free_fall_speed


class ExploringStarts(gym.Wrapper):
    """RodJump-v0 episodes that may start already falling ("exploring starts").

    At each reset the start angle ``theta`` is drawn from the env's ``start_angle_range``.  With
    probability ``fraction`` the rod is then given the angular velocity it would have at
    ``theta`` after falling without torque from rest at a higher angle ``theta_1`` in
    ``[theta, max(theta, release_angle_max)]``: ``theta'^2 = 2 w0^2 (sin theta_1 - sin theta)``,
    ``w0^2 = 3 g / (2 L)`` (``optimal.rod``).  ``draw="release_angle"`` takes ``theta_1``
    uniform (slow falls are rare); ``draw="speed"`` takes the speed uniform between 0 and that
    of a release at ``release_angle_max`` (slow falls, the states where lowering begins, are
    common).  The others start at rest, as in the task.
    Such states are exactly those a rod lowering itself from rest passes through, and with
    ``theta_1 < pi / 2`` its ground reaction stays positive (a freely falling rod released at
    ``pi / 2`` just touches N = 0 at ``sin theta = 1/3``), so the foot stays on the ground.
    Scoring is unaffected: :class:`agents.scoring.ScoreWrapper` takes the optimum from the
    actual start state.

    Why: from rest, "push now" is a local optimum of the rod task.  Lowering first pays only
    if the torque stays below the gravitational moment, so small changes around "push now"
    only make the push weaker.  A rod that starts *falling* has no such valley: the less it
    brakes, the lower it reverses and the higher it flies (``optimal.rod``, point 2).

    The draws come from a generator seeded from the ``seed`` given to ``reset`` (a separate
    stream from the env's), so seeded runs stay deterministic.
    """

    def __init__(
        self,
        env: gym.Env,
        fraction: float = 0.5,
        release_angle_max: float = 1.4,
        draw: str = "release_angle",
    ) -> None:
        super().__init__(env)
        if draw not in ("speed", "release_angle"):
            raise ValueError(f"draw must be 'speed' or 'release_angle', got {draw!r}")
        self.draw = draw
        if not 0.0 <= float(fraction) <= 1.0:
            raise ValueError(f"fraction must lie in [0, 1], got {fraction!r}")
        if not 0.0 <= float(release_angle_max) < math.pi / 2:
            raise ValueError(f"release_angle_max must lie in [0, pi/2), got {release_angle_max!r}")
        if not hasattr(env.unwrapped, "start_angle_range"):
            raise TypeError("ExploringStarts needs a RodJump-v0 env")
        self.fraction = float(fraction)
        self.release_angle_max = float(release_angle_max)
        self._rng = np.random.default_rng()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            self._rng = np.random.default_rng([int(seed), 0x5EED])
        opts = dict(options or {})
        if "angle" not in opts and "angular_velocity" not in opts:
            u = self.env.unwrapped
            lo, hi = u.start_angle_range or (0.0, 0.0)
            theta = float(self._rng.uniform(lo, hi))
            opts["angle"], opts["angular_velocity"] = theta, 0.0
            if self._rng.random() < self.fraction:

                def speed(theta_1: float) -> float:  # torque-free fall from rest at theta_1
                    return free_fall_speed(u.params, theta_1, theta)

                top = max(theta, self.release_angle_max)
                if self.draw == "speed":
                    w = float(self._rng.uniform(0.0, speed(top)))
                else:
                    w = speed(float(self._rng.uniform(theta, top)))
                opts["angular_velocity"] = -w
        return self.env.reset(seed=seed, options=opts or None)


class PrefixStarts(gym.Wrapper):
    """Training episodes that may start after a prefix of control steps (the base of
    :class:`PassiveStarts` and :class:`ReferenceStarts`).

    With probability ``fraction`` a reset is followed by the actions of :meth:`prefix`, and the
    agent's episode begins in the state reached; its info is the reset's (the start: posture,
    lean, ...) overlaid with the last step's, with ``KEY`` the number of prefix steps.  A prefix
    that ends the episode is discarded and the episode starts afresh.  Draws come from a
    generator seeded from the ``seed`` given to ``reset`` (a stream apart from the env's, salted
    by ``SALT``), so seeded runs stay deterministic.
    """

    KEY = "prefix_steps"
    SALT = 0

    def __init__(self, env: gym.Env, fraction: float) -> None:
        super().__init__(env)
        if not 0.0 <= float(fraction) <= 1.0:
            raise ValueError(f"fraction must lie in [0, 1], got {fraction!r}")
        self.fraction = float(fraction)
        self._rng = np.random.default_rng()

    def prefix(self, info: dict[str, Any]) -> list:
        """The actions to step before the agent's episode (``info``: the reset's)."""
        raise NotImplementedError

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            self._rng = np.random.default_rng([int(seed), self.SALT])
        obs, info = self.env.reset(seed=seed, options=options)
        if self._rng.random() >= self.fraction:
            return obs, info
        actions, start = self.prefix(info), info
        for action in actions:
            obs, _, term, trunc, info = self.env.step(action)
            if term or trunc:
                return self.env.reset(options=options)
        return obs, {**start, **info, self.KEY: len(actions)}


def relaxed_steps(env: gym.Env, max_time: float) -> int:
    """The longest relaxed stretch in control steps, ``round(max_time / dt)``, ``max_time`` in
    [dt, 1] s (a stretch should stop short of the collapse or the fall it starts)."""
    dt = float(env.unwrapped.dt)
    if not dt <= float(max_time) <= 1.0:
        raise ValueError(f"max_time must lie in [{dt}, 1] s, got {max_time!r}")
    return round(float(max_time) / dt)


class PassiveStarts(PrefixStarts):
    """Jump-v0 (or AnkleJump-v0) episodes that may start part-way into a passive sink from the
    squat (a relaxed fall from the lean).

    With probability ``fraction`` a reset is followed by ``k`` control steps with every
    excitation at zero, ``k`` uniform in ``1 .. round(max_time / dt)``; the agent's episode
    begins in the state reached (the jumper relaxed and sinking, its muscles deactivating).
    The other episodes start in the static squat, as in the task.  The prefix steps are
    simulator calls, not agent steps: SB3 never sees them and does not count them.

    This is the jumper's counterpart of :class:`ExploringStarts` (a torque-free release of the
    rod): a counter-movement begins by letting go, and the first step of letting go from the
    squat is punished at once (H falls) while its pay-off comes a few hundred ms later, so
    small changes around "push at once" do not find it.  From a state that is already sinking
    the question is only when and how hard to brake and push.  The ankle-only jumper's optimum
    likewise begins relaxed (Zajac, Wicke & Levine 1984).  A prefix that ends the episode
    (a collapse) is discarded and the episode starts in the squat.

    Scoring is unaffected: Pandy's jump height does not depend on the start, and evaluation
    envs never have this wrapper.  Draws come from a generator seeded from the ``seed`` given
    to ``reset`` (a separate stream from the env's), so seeded runs stay deterministic.
    """

    KEY, SALT = "passive_steps", 0x5EED

    def __init__(self, env: gym.Env, fraction: float = 0.5, max_time: float = 0.2) -> None:
        from envs.ankle.env import AnkleJumpEnv

        if not isinstance(env.unwrapped, (JumpEnv, AnkleJumpEnv)):
            raise TypeError("PassiveStarts needs a Jump-v0 or AnkleJump-v0 env")
        super().__init__(env, fraction)
        self.max_steps = relaxed_steps(env, max_time)
        self._relax = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)

    def prefix(self, info: dict[str, Any]) -> list:
        return [self._relax] * int(self._rng.integers(1, self.max_steps + 1))


class ReferenceStarts(PrefixStarts):
    """Episodes that may start part-way along the shipped optimum: RL with demonstrations.

    A reverse curriculum from one demonstration (Florensa et al. 2017, "Reverse curriculum
    generation"; Salimans & Chen 2018, "Learning Montezuma's Revenge from a single
    demonstration"): with probability ``fraction`` a reset is followed by ``k`` control steps
    of the optimum's own excitations (``held_excitation`` of the shipped reference of the env's
    posture or torque model, as ``optimal.env_replay`` replays it), and the agent's episode
    begins in the state reached.  ``k`` is uniform in ``0 .. k_max``; ``k_max`` starts at the
    optimum's last control step before lift-off and falls linearly to 0 over the first
    ``anneal_steps`` agent steps of this env (``steps_done`` of them already taken, for a
    resumed run), so late in training every episode starts at the true start.  The other
    episodes start at the true start throughout.  Prefix steps are simulator calls, not agent
    steps.  A prefix that ends the episode is discarded and the episode starts afresh.

    Uses the optimum, so a run with it is not comparable with plain RL: the benchmark lists
    its config as RL with demonstrations.  Scoring is unaffected (evaluation envs never have
    this wrapper); draws are seeded from ``reset``'s seed, as :class:`PassiveStarts`.
    """

    KEY, SALT = "reference_steps", 0xDE30

    def __init__(
        self, env: gym.Env, fraction: float = 0.5, anneal_steps: int = 100_000, steps_done: int = 0
    ) -> None:
        self.ref = reference_of(env.unwrapped)
        super().__init__(env, fraction)
        if int(anneal_steps) < 1:
            raise ValueError(
                f"anneal_steps must be a positive number of steps, got {anneal_steps!r}"
            )
        self.anneal_steps, self.steps = int(anneal_steps), int(steps_done)
        dt = float(env.unwrapped.dt)
        n = math.floor(self.ref.lift_off_time / dt + 1e-9)  # control steps before lift-off
        shape, dtype = env.action_space.shape, env.action_space.dtype
        self.actions = [
            np.asarray(self.ref.held_excitation(i * dt, dt), dtype=dtype).reshape(shape)
            for i in range(n)
        ]

    def max_prefix(self) -> int:
        """The longest prefix (control steps) drawn at this point of training."""
        left = max(0.0, 1.0 - self.steps / self.anneal_steps)
        return round(len(self.actions) * left)

    def step(self, action):
        self.steps += 1
        return self.env.step(action)

    def prefix(self, info: dict[str, Any]) -> list:
        # The demonstration holds only from its own start: Jump-v0's posture, the ankle's lean.
        start = {
            "posture": getattr(self.ref, "posture", None),
            "lean_deg": getattr(self.ref, "lean_deg", None),
        }
        for key, value in start.items():
            if value is not None and info.get(key) != value:
                raise ValueError(
                    f"ReferenceStarts: the episode starts at {key}={info.get(key)!r}, "
                    f"its optimum at {value!r}"
                )
        return self.actions[: int(self._rng.integers(0, self.max_prefix() + 1))]


def reference_of(env: gym.Env):
    """The shipped optimum of an unwrapped Jump-v0 (its posture) or AnkleJump-v0 (its model).

    Raises ValueError if the env's physics step (or the ankle's plantarflexor) is not the one
    the optimum was solved for: its excitations would replay another model's optimum."""
    from envs.ankle.env import AnkleJumpEnv
    from envs.ankle.params import ZWL_ACTUATOR
    from optimal.reference import load_reference

    if isinstance(env, AnkleJumpEnv):
        ref = load_reference("AnkleJump-v0", env.model)
        if env.actuator != ZWL_ACTUATOR:
            raise ValueError(
                f"ReferenceStarts: the optimum is solved for the default plantarflexor, "
                f"the env has actuator={env.actuator!r}"
            )
    elif isinstance(env, JumpEnv) and not env.LANDING:
        ref = load_reference("Jump-v0", env.posture)
    else:
        raise TypeError(f"ReferenceStarts needs a Jump-v0 or AnkleJump-v0 env, got {env!r}")
    if env.physics_dt != ref.physics_dt:
        raise ValueError(
            f"ReferenceStarts: the optimum is solved at physics_dt={ref.physics_dt!r}, "
            f"the env has physics_dt={env.physics_dt!r}"
        )
    return ref


class StartAngleCycle(gym.Wrapper):
    """RodJump-v0 validation episodes from a fixed list of start angles, in turn.

    Episode ``k`` after a seeded reset starts at rest at ``angles[k % len(angles)]``.  Given to
    the training's evaluation env (config key ``eval_start_angles``: the midpoints of N equal
    bins of the start-angle range, or N evenly spaced angles with its ends, see
    :meth:`from_config`; not the scoring grid of ``agents.evaluate --start-angles``), every
    evaluation covers the whole range, its ends included, instead of a few random starts.
    """

    def __init__(self, env: gym.Env, angles: list[float]) -> None:
        super().__init__(env)
        if not hasattr(env.unwrapped, "start_angle_range"):
            raise TypeError("StartAngleCycle needs a RodJump-v0 env")
        if len(angles) == 0:
            raise ValueError("need at least one start angle")
        self.angles = [float(a) for a in angles]
        self._k = 0

    @staticmethod
    def bin_midpoints(lo: float, hi: float, n: int) -> list[float]:
        if n < 1:
            raise ValueError(f"need at least one start angle, got {n}")
        return [lo + (hi - lo) * (i + 0.5) / n for i in range(n)]

    @staticmethod
    def from_config(lo: float, hi: float, spec: Any) -> list[float]:
        """The validation angles of config key ``eval_start_angles``: ``N`` (the midpoints of N
        equal bins) or ``{n: N, include_ends: true}`` (N evenly spaced angles from ``lo`` to
        ``hi``, both included: the ends of the range are the starts a policy sees least)."""
        if isinstance(spec, bool):
            raise ValueError(
                f"eval_start_angles must be N or {{n: N, include_ends: ...}}, got {spec!r}"
            )
        if isinstance(spec, int):
            return StartAngleCycle.bin_midpoints(lo, hi, spec)
        if isinstance(spec, dict) and set(spec) <= {"n", "include_ends"} and "n" in spec:
            n = int(spec["n"])
            if not spec.get("include_ends", False):
                return StartAngleCycle.bin_midpoints(lo, hi, n)
            if n < 2:
                raise ValueError(f"include_ends needs at least 2 start angles, got {n}")
            return [float(a) for a in np.linspace(lo, hi, n)]
        raise ValueError(
            f"eval_start_angles must be N or {{n: N, include_ends: ...}}, got {spec!r}"
        )

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            self._k = 0
        opts = dict(options or {})
        if "angle" not in opts:
            opts["angle"] = self.angles[self._k % len(self.angles)]
            self._k += 1
        return self.env.reset(seed=seed, options=opts)
