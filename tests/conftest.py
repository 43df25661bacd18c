"""Shared fixtures of the test suite, and the per-env table of the contract battery.

``ENV_IDS`` is every environment this package registers (entry point in ``envs.``), read from
gymnasium's registry, so tests/test_env_contract.py covers a new environment without a change.
What the battery needs to know about one environment (how to make it jump, its seeded
randomness, a reset option, its frame size, its extra info keys) lives in ``ENV_CASES``; an
environment missing from it gets the defaults of ``EnvCase``.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import registry

import envs  # noqa: F401  (registers the environments)

#: Keys of the info dict at reset and at every step, in every environment.
INFO_KEYS = frozenset({"phase", "time", "grf", "height_function"})
#: Keys added to the info dict of the last step of an episode, in every environment.
FINAL_INFO_KEYS = frozenset({"apex_height", "lift_off_time"})


def script(name: str):
    """``scripts/<name>.py`` loaded as a module (the scripts are not a package)."""
    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location(name, root / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def train_and_resume(tmp_path: Path, config: str, algo: str) -> Path:
    """300 steps of ``agents.train.train`` (seed 0), resumed to 600: the run folder, its
    train_log checked to hold both segments."""
    import yaml

    from agents.train import train

    common = {"seed": 0, "run_root": tmp_path, "eval_freq": 200, "eval_episodes": 1}
    run = train(config, algo, timesteps=300, progress=False, **common)
    train(config, algo, timesteps=600, progress=False, resume=run, **common)
    log = yaml.safe_load((run / "train_log.yml").read_text())
    assert [seg["timesteps"] for seg in log] == [300, 600]
    return run


def registered_env_ids() -> list[str]:
    """Ids of the gymnasium registry whose entry point is in this package (``envs.``)."""
    return sorted(
        env_id
        for env_id, spec in registry.items()
        if isinstance(spec.entry_point, str) and spec.entry_point.startswith("envs.")
    )


ENV_IDS = registered_env_ids()


@dataclass(frozen=True)
class EnvCase:
    """What the contract battery needs to know about one environment."""

    env_id: str
    #: Action at time t (s) of a policy that jumps (ends at the apex with a positive return);
    #: None: the top of the action space throughout.
    jump_action: Callable[[float], np.ndarray] | None = None
    #: Constructor keywords that make reset draw from the seeded generator ({}: none).
    random_start: dict[str, Any] = field(default_factory=dict)
    #: A valid reset option that changes the start (None: the env takes none).
    reset_options: dict[str, Any] | None = None
    #: Expected (H, W, 3) of an rgb_array frame (None: any H, W).
    frame_shape: tuple[int, int, int] | None = None
    #: The values info["phase"] takes (None: not checked).
    phases: frozenset[str] | None = None
    #: Info keys beyond INFO_KEYS at every step, and beyond FINAL_INFO_KEYS at the end.
    extra_info_keys: frozenset[str] = frozenset()
    extra_final_info_keys: frozenset[str] = frozenset()
    #: Whether a pickled or deep-copied env continues bit for bit in rewards and info["grf"]
    #: too (observations must in any case); if not, why (the test is a strict xfail).
    #: The episode goes on past the apex and lands; its return has a landing term
    #: (tests/test_jumpland.py checks it instead of the apex-return test).
    lands: bool = False
    pickle_exact: bool = True
    pickle_exact_reason: str = ""

    @property
    def info_keys(self) -> frozenset[str]:
        """Keys of info at reset and every step: the shared ones and this env's own."""
        return INFO_KEYS | self.extra_info_keys

    @property
    def final_info_keys(self) -> frozenset[str]:
        """Keys info gains at the end of an episode: the shared ones and this env's own."""
        return FINAL_INFO_KEYS | self.extra_final_info_keys

    def jump_actions(self, env: gym.Env) -> np.ndarray:
        """The jumping policy's actions, one per control step up to the time limit."""
        space = env.action_space
        steps = max_steps(env)
        if self.jump_action is None:
            return np.broadcast_to(space.high, (steps, *space.shape)).astype(space.dtype)
        dt = env.unwrapped.dt
        return np.array([self.jump_action(k * dt) for k in range(steps)], dtype=space.dtype)


def _jumper_jump(t: float) -> np.ndarray:
    """Hip and knee extensors at once, plantarflexors 150 ms later (tests/test_jumper.py)."""
    from envs.jumper import MUSCLES

    on = {"GMAX", "HAMS", "VAS", "RF"} | ({"SOL", "OPF", "GAS"} if t >= 0.15 else set())
    return np.array([1.0 if m in on else 0.0 for m in MUSCLES], dtype=np.float32)


def _ankle_jump(t: float) -> np.ndarray:
    """Relax and fall forward for 1 s, then full excitation (model C jumps 7.4 cm; braking
    earlier, at 0.8-0.95 s, stops the fall and it never leaves the ground)."""
    return np.array([0.0 if t < 1.0 else 1.0], dtype=np.float32)


ENV_CASES: dict[str, EnvCase] = {
    "AnkleJump-v0": EnvCase(
        "AnkleJump-v0",
        jump_action=_ankle_jump,
        random_start={"reset_noise_scale": 0.5},
        reset_options={"lean_deg": 3.0},
        frame_shape=(480, 360, 3),
        phases=frozenset({"flat", "heel_off", "flight"}),
        extra_info_keys=frozenset({"com", "com_velocity", "torque", "failure"}),
        extra_final_info_keys=frozenset({"jump_height", "heel_off_time"}),
    ),
    "Jump-v0": EnvCase(
        "Jump-v0",
        jump_action=_jumper_jump,
        random_start={"reset_noise_scale": 2.0},
        reset_options={"posture": "deep"},
        frame_shape=(480, 400, 3),
        phases=frozenset({"flat", "heel_off", "flight"}),
        extra_info_keys=frozenset({"com", "com_velocity", "muscle_force", "failure"}),
        extra_final_info_keys=frozenset({"jump_height"}),
    ),
    "JumpLand-v0": EnvCase(
        "JumpLand-v0",
        jump_action=_jumper_jump,  # it jumps, lands and collapses (its muscles stay on)
        lands=True,
        random_start={"reset_noise_scale": 2.0},
        reset_options={"start": "drop", "drop_height": 0.2, "joint_angles_deg": (112, 140, 115)},
        frame_shape=(480, 400, 3),
        phases=frozenset({"propulsion", "flight", "landing"}),
        extra_info_keys=frozenset({"com", "com_velocity", "muscle_force", "failure", "contact"}),
        extra_final_info_keys=frozenset(
            {
                "jump_height",
                "landed",
                "touch_down_time",
                "landing_grf_peak_bw",
                "time_to_rest",
                "impacts",
            }
        ),
    ),
    "RodJump-v0": EnvCase(
        "RodJump-v0",
        jump_action=None,  # full torque
        random_start={"start_angle_range": (0.0, 0.8)},
        reset_options={"angle": 0.3, "angular_velocity": -1.0},
        frame_shape=(480, 480, 3),
        phases=frozenset({"ground", "flight"}),
        extra_final_info_keys=frozenset({"lift_off_angle"}),
    ),
}


def max_steps(env: gym.Env) -> int:
    """Control steps in the env's time limit."""
    return round(env.unwrapped.time_limit / env.unwrapped.dt)


def rollout(
    env: gym.Env,
    actions: Any,
    seed: int | None = None,
    options: dict[str, Any] | None = None,
    reset: bool = True,
) -> np.ndarray:
    """Reset (unless ``reset=False``: go on from the current state), then step ``actions``
    until the episode ends.

    Returns the reset observation followed by, per step, observation, reward, info["grf"],
    terminated and truncated, concatenated as float64 (compare with ``tobytes()``).
    """
    out = [np.zeros(0)]
    if reset:
        obs, _ = env.reset(seed=seed, options=options)
        out.append(np.asarray(obs, dtype=np.float64))
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(np.concatenate([obs, [r], info["grf"], [term, trunc]]))
        if term or trunc:
            break
    return np.concatenate(out)


def random_actions(env: gym.Env, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    """``n`` (default: the time limit's worth) actions uniform in the action space."""
    space = env.action_space
    n = max_steps(env) if n is None else n
    return rng.uniform(space.low, space.high, (n, *space.shape)).astype(space.dtype)


# ---------------------------------------------------------------- fixtures
@pytest.fixture(scope="session")
def env_ids() -> list[str]:
    """Every registered env id of this package."""
    return list(ENV_IDS)


@pytest.fixture(params=ENV_IDS)
def env_id(request) -> str:
    """Each registered env id in turn (a test asking for it runs once per environment)."""
    return request.param


@pytest.fixture
def env_case(env_id) -> EnvCase:
    """The battery's table entry of ``env_id``."""
    return ENV_CASES.get(env_id, EnvCase(env_id))


@pytest.fixture
def make_env():
    """``make_env(env_id, **kwargs)``: ``gym.make``; every env made is closed at teardown."""
    made: list[gym.Env] = []

    def factory(env_id: str, **kwargs: Any) -> gym.Env:
        env = gym.make(env_id, **kwargs)
        made.append(env)
        return env

    yield factory
    for env in made:
        env.close()


@pytest.fixture
def rng() -> np.random.Generator:
    """A generator with a fixed seed."""
    return np.random.default_rng(12345)


@pytest.fixture(name="rollout")
def rollout_fixture():
    """The ``rollout(env, actions, seed=None, options=None, reset=True)`` helper."""
    return rollout


@pytest.fixture(name="max_steps")
def max_steps_fixture():
    """The ``max_steps(env)`` helper: control steps in the env's time limit."""
    return max_steps


@pytest.fixture(name="random_actions")
def random_actions_fixture(rng):
    """``random_actions(env, n=None)``: uniform actions drawn from the ``rng`` fixture."""
    return lambda env, n=None: random_actions(env, rng, n)
