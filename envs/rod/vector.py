"""``RodJump-v0`` as a native vector env: N rods whose physics steps run in one compiled call.

    envs = gymnasium.make_vec("RodJump-v0", num_envs=16, vectorization_mode="vector_entry_point")

Each sub-env is a :class:`envs.rod.env.RodJumpEnv` with the keywords given; the physics of a
step runs for all of them in ``envs.rod.batch.RodBatch`` (semantics: ``envs._vector``).
"""

from __future__ import annotations

from envs._vector import BatchedVectorEnv
from envs.rod.batch import RodBatch
from envs.rod.env import RodJumpEnv


class RodJumpVectorEnv(BatchedVectorEnv):
    """N ``RodJump-v0`` rods (keywords as :class:`RodJumpEnv`'s, the same for all); the
    control is the generator torque."""

    env_class = RodJumpEnv
    batch_class = RodBatch


__all__ = ["RodJumpVectorEnv"]
