"""``AnkleJump-v0`` as a native vector env: N ankle jumpers whose physics steps run in one
compiled call.

    envs = gymnasium.make_vec("AnkleJump-v0", num_envs=16, vectorization_mode="vector_entry_point",
                              model="A")

Each sub-env is a :class:`envs.ankle.env.AnkleJumpEnv` with the keywords given; the physics of
a step runs for all of them in ``envs.ankle.batch.AnkleBatch`` (semantics: ``envs._vector``).
"""

from __future__ import annotations

from envs._vector import BatchedVectorEnv
from envs.ankle.batch import AnkleBatch
from envs.ankle.env import AnkleJumpEnv


class AnkleJumpVectorEnv(BatchedVectorEnv):
    """N ``AnkleJump-v0`` jumpers (keywords as :class:`AnkleJumpEnv`'s, the same for all);
    the control is the excitation."""

    env_class = AnkleJumpEnv
    batch_class = AnkleBatch


__all__ = ["AnkleJumpVectorEnv"]
