"""The rods of ``RodJump-v0``'s vector env, stepped by one compiled call
(``envs.ground.batch``; the kernel is ``envs.rod.kernel.run_batch``)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from envs.ground.batch import SimulatorBatch, check_same_constants
from envs.rod import kernel
from envs.rod.kernel import STATE_DTYPE
from envs.rod.sim import RodSimulator


class RodBatch(SimulatorBatch):
    """N rods sharing their parameters and physics step."""

    def __init__(self, sims: Sequence[RodSimulator]) -> None:
        check_same_constants(sims, {"the rod and its physics step": lambda s: s._model})
        super().__init__(sims, STATE_DTYPE)

    def _kernel(self, controls: np.ndarray, active: np.ndarray, n_steps: int) -> None:
        for i in np.flatnonzero(active):
            self.sims[i].start_run()
        kernel.run_batch(
            n_steps, active, controls, self._on_ground, self._chips, self._addresses,
            self._rows, self._counts, self.sims[0]._model, self.states, self.taken, self.events,
        )  # fmt: skip

    def _finish(self, controls: np.ndarray, active: np.ndarray, n_steps: int) -> None:
        for i in np.flatnonzero(active):
            taken, event = int(self.taken[i]), int(self.events[i])
            self.sims[i].finish_run(float(controls[i]), n_steps, taken, event)
