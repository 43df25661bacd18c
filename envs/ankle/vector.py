"""``AnkleJump-v0`` as a native vector env: N ankle jumpers whose physics steps run in one
compiled call.

    envs = gymnasium.make_vec("AnkleJump-v0", num_envs=16, vectorization_mode="vector_entry_point",
                              model="A")

Each sub-env is a :class:`envs.ankle.env.AnkleJumpEnv` with the keywords given; the physics of
a step runs for all of them in ``envs.ankle.batch.AnkleBatch`` (semantics: ``envs._vector``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from envs._vector import NativeVectorEnv, check_num_envs
from envs.ankle.batch import AnkleBatch
from envs.ankle.env import AnkleJumpEnv


class AnkleJumpVectorEnv(NativeVectorEnv):
    """N ``AnkleJump-v0`` jumpers (keywords as :class:`AnkleJumpEnv`'s, the same for all)."""

    def __init__(
        self,
        num_envs: int = 1,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        **env_kwargs: Any,
    ) -> None:
        envs = [AnkleJumpEnv(**env_kwargs) for _ in range(check_num_envs(num_envs))]
        super().__init__(envs, autoreset_mode, max_episode_steps)
        self._batch = AnkleBatch([env.sim for env in self.envs])
        self._excitations = np.zeros(num_envs)

    def _physics(self, active: np.ndarray, controls: list[Any]) -> None:
        for i, u in enumerate(controls):
            if u is not None:
                self._excitations[i] = u
        self._batch.run(self._excitations, active, self.envs[0].n_substeps)


__all__ = ["AnkleJumpVectorEnv"]
