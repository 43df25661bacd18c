"""The env stacks of training and evaluation: the env, the training-only start wrappers, the
agent's view (scoring, time feature, action map), SB3's Monitor, and the vector env."""

from __future__ import annotations

from typing import Any


def make_env(
    env_id: str,
    env_kwargs: dict[str, Any],
    seed: int,
    rank: int,
    exploring_starts: dict[str, Any] | None = None,
    passive_starts: dict[str, Any] | None = None,
    reference_starts: dict[str, Any] | None = None,
    use_time_feature: bool = False,
    start_angle_cycle: list[float] | None = None,
    action_map: str = "affine",
):
    def _init():
        import gymnasium as gym
        from stable_baselines3.common.monitor import Monitor

        import envs  # noqa: F401
        from agents.scoring import MONITOR_KEYWORDS, agent_view
        from agents.wrappers import (
            ExploringStarts,
            PassiveStarts,
            ReferenceStarts,
            StartAngleCycle,
        )

        # The env truncates itself at its time_limit, whatever control_dt the config sets.
        env = gym.make(env_id, max_episode_steps=-1, **env_kwargs)
        if exploring_starts:  # training envs only (agents.wrappers)
            env = ExploringStarts(env, **exploring_starts)
        if passive_starts:  # training envs only (agents.wrappers)
            env = PassiveStarts(env, **passive_starts)
        if reference_starts:  # training envs only: RL with demonstrations (agents.wrappers)
            env = ReferenceStarts(env, **reference_starts)
        if start_angle_cycle:  # the evaluation env that picks the best model
            env = StartAngleCycle(env, start_angle_cycle)
        # Scored, optionally with the time feature; policies act in [-1, 1] (SB3's Gaussian/tanh
        # policies are centred on 0), the env's [0, 1] excitations/torques being the affine
        # image, so a fresh policy pushes at 50 %.
        env = agent_view(env, use_time_feature, action_map)
        env = Monitor(env, info_keywords=MONITOR_KEYWORDS)
        env.reset(seed=seed + rank)
        env.action_space.seed(seed + rank)
        return env

    return _init


VEC_ENVS = ("dummy", "native")
# make_env's keywords that wrap a single env (so not a native vector env's sub-envs).
START_WRAPPERS = ("exploring_starts", "passive_starts", "reference_starts", "start_angle_cycle")


def make_vec_env(
    env_id: str, env_kwargs: dict, n_envs: int, seed: int, vec_env: str = "dummy", **wrappers
):
    """``n_envs`` of :func:`make_env` (ranks 0 .. n_envs - 1) in SB3's DummyVecEnv, or with
    ``vec_env="native"`` the env's native vector env (``agents.native_vec``: the same
    trajectories, the physics of all sub-envs in one call); ``wrappers`` are make_env's
    keywords (the start wrappers exist for single envs only)."""
    if vec_env not in VEC_ENVS:
        raise ValueError(f"vec_env must be one of {VEC_ENVS}, got {vec_env!r}")
    if vec_env == "native":
        from agents.native_vec import NativeVecEnv, has_native_vector_env

        if not has_native_vector_env(env_id):
            raise ValueError(f"vec_env 'native': {env_id} has no native vector env")
        starts = [k for k in START_WRAPPERS if wrappers.get(k)]
        if starts:
            raise ValueError(f"vec_env 'native' takes no start wrappers; the config sets {starts}")
        return NativeVecEnv(
            env_id,
            env_kwargs,
            n_envs,
            seed,
            use_time_feature=wrappers.get("use_time_feature", False),
            action_map=wrappers.get("action_map", "affine"),
        )
    from stable_baselines3.common.vec_env import DummyVecEnv

    return DummyVecEnv([make_env(env_id, env_kwargs, seed, i, **wrappers) for i in range(n_envs)])


def evaluation_env(cfg: dict, **extra):
    """A run's env as its policy sees it (``cfg``: the run's ``config.yml``), without the
    training-only start wrappers; ``extra`` overrides env keywords (e.g. ``render_mode``)."""
    import gymnasium as gym

    import envs  # noqa: F401
    from agents.scoring import agent_view

    kwargs = dict(cfg["hyperparams"].get("env_kwargs") or {})
    kwargs.update(extra)
    # The same observation and action wrappers as in training (make_env).
    use_time_feature = bool(cfg["hyperparams"].get("time_feature"))
    action_map = cfg["hyperparams"].get("action_map", "affine")
    env = gym.make(cfg["env_id"], max_episode_steps=-1, **kwargs)  # truncation: the env's own
    return agent_view(env, use_time_feature, action_map)
