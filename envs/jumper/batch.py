"""The jumpers of ``Jump-v0``'s vector env, stepped by one compiled call
(``envs.ground.batch``; the kernel is ``envs.jumper.kernel.run_batch``)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from envs.ground.batch import SimulatorBatch, check_same_constants
from envs.jumper import kernel
from envs.jumper.layout import BODY_STATE_DTYPE, SAMPLE_DTYPE
from envs.jumper.muscle_params import N_MUSCLES
from envs.jumper.muscles import MUSCLE_OUTPUT_DTYPE
from envs.jumper.simulator import JumperSimulator

_NO_SAMPLES = np.zeros(0, dtype=SAMPLE_DTYPE)


class JumperBatch(SimulatorBatch):
    """N jumper simulators sharing the physics step, body, muscle and passive-joint
    parameters; the muscles' state and outputs are stacked too."""

    def __init__(self, sims: Sequence[JumperSimulator]) -> None:
        check_same_constants(
            sims,
            {
                "the physics step and body (model record)": lambda s: s._model,
                "the passive joint parameters": lambda s: s._passive,
                "the muscle parameters": lambda s: s.muscles.table,
                "the muscle scalars": lambda s: s.muscles.scalars,
                "the muscle geometry": lambda s: s.muscles.geometry,
            },
        )
        n = len(sims)
        self.muscle_states = np.zeros((n, 2, N_MUSCLES))
        self.muscle_outputs = np.zeros(n, dtype=MUSCLE_OUTPUT_DTYPE)
        super().__init__(
            sims,
            BODY_STATE_DTYPE,
            lambda i: (self.muscle_states[i], self.muscle_outputs[i : i + 1]),
        )
        self._no_switch = np.full((1, N_MUSCLES), sims[0].physics_dt)

    def _log_entry(self, control: np.ndarray, n_steps: int) -> tuple:
        u = np.array(control, dtype=float).reshape(1, N_MUSCLES)
        return u, u.copy(), self._no_switch.copy(), n_steps

    def _kernel(self, controls: np.ndarray, active: np.ndarray, n_steps: int) -> None:
        first = self.sims[0]
        ms = first.muscles
        kernel.run_batch(
            n_steps, active, controls, self._no_switch, self._on_ground, self._chips,
            self._addresses, self._rows, self._counts, first._model, self.states,
            self.muscle_states, ms.table, ms.scalars, ms.geometry, self.muscle_outputs,
            first._passive, _NO_SAMPLES, self.taken, self.events,
        )  # fmt: skip
