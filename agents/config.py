"""Training configs: the hyperparameter files, command-line overrides, and their checks.

A config is one entry of ``agents/hyperparams/<algo>.yml`` (rl-baselines3-zoo layout), keyed
by its name (the env id, or e.g. ``RodJump-v0-random-start`` with a ``base_env``).  Every
value is checked before a run folder is made (:func:`check_config`), so a bad value is a
usage error that names it, not a traceback and a half-made run.
"""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import Any

import yaml

HYPERPARAMS = Path(__file__).parent / "hyperparams"
ALGOS = ("ppo", "sac", "tqc", "crossq")  # SB3's PPO, SAC; sb3-contrib's TQC, CrossQ
OFF_POLICY = ("sac", "tqc", "crossq")  # replay-buffer algorithms
# Config keys that are not keywords of the SB3 algorithm (agents.train reads them).
NON_ALGO_KEYS = (
    "n_timesteps",
    "n_envs",
    "normalize",
    "env_kwargs",
    "policy",
    "base_env",
    "exploring_starts",
    "passive_starts",
    "reference_starts",
    "ent_coef_anneal_timesteps",
    "ent_coef_hold_timesteps",
    "time_feature",
    "eval_start_angles",
    "action_map",
    "best_model_metric",
    "save_replay_buffer",
    "vec_env",
    "pink_noise",
    "action_mean_init",
    "passive_lead_in",
    "rest_option",
)
# Algorithm keywords that must be plain numbers (SB3 would fail on them only while training).
_REAL_KEYS = ("gamma", "gae_lambda", "tau", "vf_coef", "max_grad_norm")
# Algorithm keywords that agents.train sets itself.
_SET_BY_TRAIN = ("env", "seed", "verbose", "tensorboard_log", "device", "_init_setup_model")


class UsageError(ValueError):
    """Bad input to a command: it names the bad value (and the valid ones)."""


def algo_class(algo: str):
    """The SB3 algorithm class of ``algo``."""
    from sb3_contrib import TQC, CrossQ
    from stable_baselines3 import PPO, SAC

    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; known: {ALGOS}")
    return {"ppo": PPO, "sac": SAC, "tqc": TQC, "crossq": CrossQ}[algo]


BETA_POLICY = "BetaMlpPolicy"  # agents.beta_policy: PPO's Beta policy on the action box


def policy_class(algo: str, name: str):
    """What a config's ``policy`` names: an SB3 alias (e.g. ``MlpPolicy``) is passed on as
    the string; ``BetaMlpPolicy`` (PPO only) becomes its class."""
    aliases = set(algo_class(algo).policy_aliases)
    if name in aliases:
        return name
    if name == BETA_POLICY:
        if algo != "ppo":
            raise ValueError(f"policy {name!r} is for ppo; the algo is {algo!r}")
        from agents.beta_policy import BetaMlpPolicy

        return BetaMlpPolicy
    known = sorted(aliases | {BETA_POLICY})
    raise ValueError(f"unknown policy {name!r} for {algo}; known: {known}")


def load_config(algo: str, name: str) -> dict[str, Any]:
    """The hyperparameters of ``name`` in ``agents/hyperparams/<algo>.yml``."""
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; known: {ALGOS}")
    table = yaml.safe_load((HYPERPARAMS / f"{algo}.yml").read_text())
    if name not in table:
        raise ValueError(f"no {algo} hyperparameters for {name!r}; known: {sorted(table)}")
    cfg = dict(table[name])
    cfg.setdefault("base_env", name)
    cfg.setdefault("env_kwargs", {})
    return cfg


def normalize_kwargs(cfg: dict[str, Any]) -> dict[str, bool] | None:
    """VecNormalize's keywords from a config's ``normalize`` (zoo style): false/absent (no
    VecNormalize), true (observations and rewards) or a mapping with norm_obs/norm_reward."""
    norm = cfg.get("normalize", False)
    if norm is False or norm is None:
        return None
    if norm is True:
        return {"norm_obs": True, "norm_reward": True}
    if isinstance(norm, dict) and set(norm) <= {"norm_obs", "norm_reward"}:
        return {
            "norm_obs": bool(norm.get("norm_obs", True)),
            "norm_reward": bool(norm.get("norm_reward", True)),
        }
    raise ValueError(f"normalize must be true, false or {{norm_obs, norm_reward}}; got {norm!r}")


def algo_kwargs(cfg: dict[str, Any]) -> dict[str, Any]:
    """The config's keywords for the SB3 algorithm (a replay buffer class named in the YAML
    becomes the class)."""
    kwargs = {k: v for k, v in cfg.items() if k not in NON_ALGO_KEYS}
    if "replay_buffer_class" in kwargs:  # named in the YAML, e.g. NStepReplayBuffer
        from stable_baselines3.common import buffers

        name = kwargs["replay_buffer_class"]
        if not (isinstance(name, str) and isinstance(getattr(buffers, name, None), type)):
            raise ValueError(f"unknown replay_buffer_class {name!r} (stable_baselines3 buffers)")
        kwargs["replay_buffer_class"] = getattr(buffers, name)
        if name == "NStepReplayBuffer":
            # SB3 discounts n-step returns with the *buffer's* gamma (default 0.99) and ignores
            # the algorithm's; give it the configured one (or use the algorithm's `n_steps`).
            rb_kwargs = dict(kwargs.get("replay_buffer_kwargs") or {})
            rb_kwargs.setdefault("gamma", cfg.get("gamma", 0.99))
            kwargs["replay_buffer_kwargs"] = rb_kwargs
    return kwargs


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["gamma=1.0", "policy_kwargs={net_arch: [64, 64]}"]`` -> a dict (values read as YAML)."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"--hyperparams takes KEY=VALUE, got {item!r}")
        try:
            out[key.strip()] = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            raise UsageError(f"--hyperparams {item!r}: value is not YAML ({exc})") from exc
    return out


def check_config(algo: str, cfg: dict[str, Any], timesteps: int) -> None:
    """Raise ValueError naming the first bad value of a resolved config.

    Checks every key (an algorithm keyword or one of ``NON_ALGO_KEYS``), ``n_envs``,
    ``timesteps``, ``normalize``, ``best_model_metric``, ``action_map`` and that the env
    can be made with ``env_kwargs``.
    """
    from agents.callbacks import BEST_MODEL_METRICS
    from agents.passive_lead_in import check_passive_lead_in
    from agents.pink_noise import check_pink_noise
    from agents.rest_option import check_rest_option
    from agents.scoring import ACTION_MAPS

    params = set(inspect.signature(algo_class(algo).__init__).parameters) - {"self", "policy"}
    known = (params - set(_SET_BY_TRAIN)) | set(NON_ALGO_KEYS)
    for key in cfg:
        if key in _SET_BY_TRAIN:
            raise ValueError(f"{key!r} is set by agents.train (e.g. --seed), not by the config")
        if key not in known:
            raise ValueError(f"unknown hyperparameter {key!r} for {algo}; known: {sorted(known)}")
    for key in _REAL_KEYS:
        value = cfg.get(key, 0.0)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{key} must be a number, got {value!r}")
    _check_count("n_envs", cfg.get("n_envs"))
    _check_count("timesteps", timesteps)
    policy = cfg.get("policy", "MlpPolicy")
    policy_class(algo, policy)  # an unknown name, or one for another algo, is refused here
    if policy == BETA_POLICY and cfg.get("use_sde"):
        raise ValueError(f"policy {policy!r} has no gSDE; set use_sde: false")
    normalize_kwargs(cfg)
    algo_kwargs(cfg)
    metric = cfg.get("best_model_metric", "mean_return")
    if metric not in BEST_MODEL_METRICS:
        raise ValueError(f"unknown best_model_metric {metric!r}; known: {BEST_MODEL_METRICS}")
    if cfg.get("action_map", "affine") not in ACTION_MAPS:
        raise ValueError(f"unknown action_map {cfg['action_map']!r}; known: {ACTION_MAPS}")
    _check_reference_starts(cfg.get("reference_starts"))
    _check_ent_coef_anneal(algo, cfg)
    check_pink_noise(cfg)
    check_passive_lead_in(algo, cfg)
    check_rest_option(algo, cfg)
    _check_action_mean_init(cfg)
    from agents.env_factory import START_WRAPPERS

    starts = [k for k in START_WRAPPERS if cfg.get(k)]
    if cfg.get("vec_env") == "native" and starts:
        raise ValueError(f"vec_env 'native' takes no start wrappers; the config sets {starts}")
    _check_env(cfg["base_env"], cfg.get("env_kwargs") or {})


def _check_action_mean_init(cfg: dict[str, Any]) -> None:
    """``action_mean_init``: absent, or a number, for a Gaussian policy (PPO's unsquashed,
    the off-policy algorithms' before their tanh)."""
    if "action_mean_init" not in cfg:
        return
    value = cfg["action_mean_init"]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"action_mean_init must be a finite number, got {value!r}")
    if cfg.get("policy") == BETA_POLICY:
        raise ValueError(f"action_mean_init sets a Gaussian's mean; {BETA_POLICY!r} is a Beta")


def _check_reference_starts(spec: Any) -> None:
    """``reference_starts``: absent, or {fraction in [0, 1], anneal_timesteps >= 1}."""
    if spec is None:
        return
    if not isinstance(spec, dict) or set(spec) != {"fraction", "anneal_timesteps"}:
        raise ValueError(f"reference_starts must be {{fraction, anneal_timesteps}}, got {spec!r}")
    fraction = spec["fraction"]
    if (
        isinstance(fraction, bool)
        or not isinstance(fraction, (int, float))
        or not 0 <= fraction <= 1
    ):
        raise ValueError(f"reference_starts.fraction must lie in [0, 1], got {fraction!r}")
    _check_count("reference_starts.anneal_timesteps", spec["anneal_timesteps"])


def _check_ent_coef_anneal(algo: str, cfg: dict[str, Any]) -> None:
    """``ent_coef_anneal_timesteps``: absent, or a count >= 1 with PPO and a numeric
    ``ent_coef`` > 0 (the value the schedule starts from).  ``ent_coef_hold_timesteps``
    (how long that value is held before it falls): absent, or a count below the first."""
    steps = cfg.get("ent_coef_anneal_timesteps")
    hold = cfg.get("ent_coef_hold_timesteps")
    if steps is None:
        if hold is not None:
            raise ValueError(f"ent_coef_hold_timesteps={hold!r} needs ent_coef_anneal_timesteps")
        return
    _check_count("ent_coef_anneal_timesteps", steps)
    if hold is not None:
        _check_count("ent_coef_hold_timesteps", hold)
        if hold >= steps:
            raise ValueError(
                f"ent_coef_hold_timesteps={hold!r} must be below "
                f"ent_coef_anneal_timesteps={steps!r}"
            )
    if algo != "ppo":
        raise ValueError(f"ent_coef_anneal_timesteps is a PPO schedule; the algo is {algo!r}")
    start = cfg.get("ent_coef", 0.0)
    if isinstance(start, bool) or not isinstance(start, (int, float)) or start <= 0:
        raise ValueError(f"ent_coef_anneal_timesteps needs an ent_coef > 0, got {start!r}")


def _check_count(name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} must be a whole number >= 1, got {value!r}")


def _check_env(env_id: str, env_kwargs: Any) -> None:
    """The env can be made with these keywords (then closed)."""
    import gymnasium as gym

    import envs  # noqa: F401

    if not isinstance(env_kwargs, dict):
        raise ValueError(f"env_kwargs must be a mapping, got {env_kwargs!r}")
    try:
        gym.make(env_id, max_episode_steps=-1, **env_kwargs).close()
    except (TypeError, ValueError, gym.error.Error) as exc:
        raise ValueError(f"cannot make {env_id} with env_kwargs {env_kwargs!r}: {exc}") from exc


def resolve_config(
    env_name: str,
    algo: str,
    timesteps: int | None = None,
    n_envs: int | None = None,
    overrides: dict[str, Any] | None = None,
) -> tuple[dict[str, Any], int]:
    """(config, timesteps) of a new run, checked (:func:`agents.config.check_config`)."""
    cfg = load_config(algo, env_name)
    cfg.update(overrides or {})
    if n_envs is not None:
        cfg["n_envs"] = n_envs
    if timesteps is None:
        timesteps = cfg.get("n_timesteps")
        if isinstance(timesteps, str):  # YAML reads 2e5 as a string, 2.0e+5 as a number
            raise ValueError(f"n_timesteps must be a whole number >= 1, got {timesteps!r}")
        timesteps = int(timesteps) if isinstance(timesteps, float) else timesteps
    check_config(algo, cfg, timesteps)
    return cfg, timesteps
