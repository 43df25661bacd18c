"""``Jump-v0`` and ``JumpLand-v0`` as native vector envs: N jumpers whose physics steps run in
one compiled call.

    envs = gymnasium.make_vec("Jump-v0", num_envs=16, vectorization_mode="vector_entry_point")

Each sub-env is a :class:`envs.jumper.env.JumpEnv` with the keywords given; the physics of a
step runs for all of them in ``envs.jumper.batch.JumperBatch`` (semantics: ``envs._vector``).
"""

from __future__ import annotations

from envs._vector import BatchedVectorEnv
from envs.jumper.batch import JumperBatch
from envs.jumper.env import JumpEnv
from envs.jumper.land_env import JumpLandEnv
from envs.jumper.muscle_params import N_MUSCLES


class JumpVectorEnv(BatchedVectorEnv):
    """N ``Jump-v0`` jumpers (keywords as :class:`JumpEnv`'s, the same for all)."""

    env_class = JumpEnv
    batch_class = JumperBatch
    control_shape = (N_MUSCLES,)  # the excitations


class JumpLandVectorEnv(JumpVectorEnv):
    """N ``JumpLand-v0`` jumpers (keywords as :class:`JumpLandEnv`'s, the same for all)."""

    env_class = JumpLandEnv


__all__ = ["JumpLandVectorEnv", "JumpVectorEnv"]
