"""The ankle jumpers of ``AnkleJump-v0``'s vector env, stepped by one compiled call
(``envs.ground.batch``; the kernel is ``envs.ankle.kernel.run_batch``)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from envs.ankle import kernel
from envs.ankle.kernel import SAMPLE_DTYPE, STATE_DTYPE
from envs.ankle.simulator import AnkleSimulator
from envs.ground.batch import SimulatorBatch, check_same_constants

_NO_SAMPLES = np.zeros(0, dtype=SAMPLE_DTYPE)


class AnkleBatch(SimulatorBatch):
    """N ankle simulators sharing the torque model, its parameters, the body and the step."""

    def __init__(self, sims: Sequence[AnkleSimulator]) -> None:
        check_same_constants(
            sims,
            {
                "the physics step and body (model record)": lambda s: s._model,
                "the torque model and its parameters": lambda s: s._act,
            },
        )
        super().__init__(sims, STATE_DTYPE)
        self._no_switch = np.full(1, sims[0].physics_dt)

    def _log_entry(self, control: float, n_steps: int) -> tuple:
        u = np.full(1, float(control))
        return u, u.copy(), self._no_switch.copy(), n_steps

    def _kernel(self, controls: np.ndarray, active: np.ndarray, n_steps: int) -> None:
        first = self.sims[0]
        kernel.run_batch(
            n_steps, active, controls, self._no_switch, self._on_ground, self._chips,
            self._addresses, self._rows, self._counts, first._model, self.states, first._act,
            _NO_SAMPLES, self.taken, self.events,
        )  # fmt: skip
