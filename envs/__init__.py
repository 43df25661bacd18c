"""Gymnasium environments of maximum-height jumping.

Importing this package registers:

* ``RodJump-v0``: a rod thrown up by a bounded ground torque (exact optimum in ``optimal.rod``).
* ``Jump-v0``: the four-segment, eight-muscle jumper of Pandy et al. (1990).
* ``JumpLand-v0``: Jump-v0's jumper through propulsion, flight and landing (Spägele et al.
  1999).
* ``AnkleJump-v0``: the ankle-only jumper of Zajac, Wicke & Levine (1984), torque models A, B
  and C (``model=``; optimum in ``optimal.ankle``).

``gymnasium.make("envs:RodJump-v0")`` imports the package itself.
"""

from gymnasium.envs.registration import register, registry

__all__ = ["register_envs"]


def register_envs() -> None:
    """Register the environments with gymnasium (idempotent)."""
    # max_episode_steps: each env's default time_limit in control steps (3 s and 2 s at 10 ms);
    # with another time_limit or control_dt, pass max_episode_steps=round(time_limit /
    # control_dt), or -1 to leave the truncation to the env (agents.env_factory does).
    # reward_threshold: 95 % of the optimum's return from the default start, to the mm
    # (optimal.rod's exact apex; the shipped squat and model-C references);
    # tests/test_env_inputs.py checks.
    if "RodJump-v0" not in registry:
        register(
            id="RodJump-v0",
            entry_point="envs.rod.env:RodJumpEnv",
            vector_entry_point="envs.rod.vector:RodJumpVectorEnv",
            max_episode_steps=300,
            reward_threshold=1.150,
        )
    if "Jump-v0" not in registry:
        register(
            id="Jump-v0",
            entry_point="envs.jumper.env:JumpEnv",
            vector_entry_point="envs.jumper.vector:JumpVectorEnv",
            max_episode_steps=200,
            reward_threshold=0.601,
        )
    if "JumpLand-v0" not in registry:
        register(
            id="JumpLand-v0",
            entry_point="envs.jumper.land_env:JumpLandEnv",
            vector_entry_point="envs.jumper.vector:JumpLandVectorEnv",
            max_episode_steps=300,
        )
    if "AnkleJump-v0" not in registry:
        register(
            id="AnkleJump-v0",
            entry_point="envs.ankle.env:AnkleJumpEnv",
            vector_entry_point="envs.ankle.vector:AnkleJumpVectorEnv",
            max_episode_steps=200,
            reward_threshold=0.081,  # of the default model C
        )


register_envs()
