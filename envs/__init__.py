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


# id: (env module:class, vector env module:class, max_episode_steps, reward_threshold).
# max_episode_steps: each env's default time_limit in control steps (3 s and 2 s at 10 ms);
# with another time_limit or control_dt, pass max_episode_steps=round(time_limit /
# control_dt), or -1 to leave the truncation to the env (agents.env_factory does).
# reward_threshold: 95 % of the optimum's return from the default start, to the mm
# (optimal.rod's exact apex; the shipped squat, multiphase and model-C references);
# tests/test_env_inputs.py checks.
ENVS = {
    "RodJump-v0": ("rod.env:RodJumpEnv", "rod.vector:RodJumpVectorEnv", 300, 1.150),
    "Jump-v0": ("jumper.env:JumpEnv", "jumper.vector:JumpVectorEnv", 200, 0.601),
    "JumpLand-v0": ("jumper.land_env:JumpLandEnv", "jumper.vector:JumpLandVectorEnv", 300, 0.558),
    # the threshold of the default model C
    "AnkleJump-v0": ("ankle.env:AnkleJumpEnv", "ankle.vector:AnkleJumpVectorEnv", 200, 0.081),
}


def register_envs() -> None:
    """Register the environments with gymnasium (idempotent)."""
    for env_id, (entry, vector, steps, threshold) in ENVS.items():
        if env_id not in registry:
            register(
                id=env_id,
                entry_point=f"envs.{entry}",
                vector_entry_point=f"envs.{vector}",
                max_episode_steps=steps,
                reward_threshold=threshold,
            )


register_envs()
