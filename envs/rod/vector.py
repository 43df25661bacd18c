"""``RodJump-v0`` as a native vector env: N rods whose physics steps run in one compiled call.

    envs = gymnasium.make_vec("RodJump-v0", num_envs=16, vectorization_mode="vector_entry_point")

Each sub-env is a :class:`envs.rod.env.RodJumpEnv` with the keywords given; the physics of a
step runs for all of them in ``envs.rod.batch.RodBatch`` (semantics: ``envs._vector``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from envs._vector import NativeVectorEnv, check_num_envs
from envs.rod.batch import RodBatch
from envs.rod.env import RodJumpEnv


class RodJumpVectorEnv(NativeVectorEnv):
    """N ``RodJump-v0`` rods (keywords as :class:`RodJumpEnv`'s, the same for all)."""

    def __init__(
        self,
        num_envs: int = 1,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        **env_kwargs: Any,
    ) -> None:
        envs = [RodJumpEnv(**env_kwargs) for _ in range(check_num_envs(num_envs))]
        super().__init__(envs, autoreset_mode, max_episode_steps)
        self._batch = RodBatch([env.sim for env in self.envs])
        self._torques = np.zeros(num_envs)

    def _physics(self, active: np.ndarray, controls: list[Any]) -> None:
        for i, torque in enumerate(controls):
            if torque is not None:
                self._torques[i] = torque
        self._batch.run(self._torques, active, self.envs[0].n_substeps)


__all__ = ["RodJumpVectorEnv"]
