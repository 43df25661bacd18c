"""Many simulators of one kind stepped by one compiled call (the vector envs' physics).

A :class:`SimulatorBatch` keeps the mutable state of N simulators in stacked arrays (each
simulator keeps views of its rows, ``use_storage``) and advances all of them with one call of
a compiled loop that runs the single simulator's kernel on each row, so every simulator steps
bit for bit as it would alone (tests/test_vector_env.py).  Each simulator's batch reader is
passed by address (``envs.ground.chipmunk.batch_view``).  The rare events that need pymunk's
Python objects (lift-off) return to Python for that simulator only; it then finishes its steps
through its own ``run``.  Subclasses: ``envs.jumper.batch``, ``envs.ankle.batch``,
``envs.rod.batch``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


class SimulatorBatch:
    """N simulators with the same constants, stepped together.

    Args:
        sims: the simulators (each with ``_chip``, ``_batch``, ``on_ground``, ``failure``,
            ``record_log``, ``use_storage``, and for :meth:`_finish` ``after_kernel`` and
            ``run`` as the footed simulators have them).
        state_dtype: their state record's dtype; each gets a row of :attr:`states`.
        storage: per simulator, the further arrays its ``use_storage`` takes after its state
            row (none by default).
    """

    RAN = 0  # the kernels' Event.RAN: all steps taken

    def __init__(self, sims: Sequence[Any], state_dtype: np.dtype, storage=None) -> None:
        if not sims:
            raise ValueError("a SimulatorBatch needs at least one simulator")
        n = len(sims)
        self.sims = list(sims)
        self.states = np.zeros(n, dtype=state_dtype)
        for i, sim in enumerate(sims):
            sim.use_storage(self.states[i : i + 1], *(storage(i) if storage else ()))
        self._chips = np.concatenate([sim._chip for sim in sims])
        self._addresses = np.zeros(n, dtype=np.uint64)
        self._rows = np.zeros(n, dtype=np.int64)
        self._counts = np.zeros(n, dtype=np.uint64)
        self._on_ground = np.zeros(n, dtype=np.bool_)
        self.taken = np.zeros(n, dtype=np.int64)
        self.events = np.zeros(n, dtype=np.int64)

    def _kernel(self, controls: np.ndarray, active: np.ndarray, n_steps: int) -> None:
        """The compiled batch call: fills :attr:`taken` and :attr:`events`."""
        raise NotImplementedError

    def _log_entry(self, control: np.ndarray, n_steps: int) -> tuple:
        """What the simulator's ``run`` logs for a call with ``control`` held for ``n_steps``."""
        raise NotImplementedError

    def run(self, controls: np.ndarray, active: np.ndarray, n_steps: int) -> None:
        """Advance each simulator with ``active[i]`` by ``n_steps`` physics steps (or until its
        apex, fall or failure, as its ``run``) under ``controls[i]``, held for all the steps."""
        for i in np.flatnonzero(active):
            sim = self.sims[i]
            if sim.failure is not None:
                raise RuntimeError(f"simulator {i} has failed ({sim.failure}); reset it")
            self._addresses[i], self._rows[i], self._counts[i] = sim._batch.addresses()
            self._chips[i] = sim._chip[0]  # a simulator may rebuild its Space at reset
            self._on_ground[i] = sim.on_ground
            if sim.record_log:
                sim._log.append(self._log_entry(controls[i], n_steps))
        self.taken[:] = 0
        self.events[:] = self.RAN
        self._kernel(controls, active, n_steps)
        self._finish(controls, active, n_steps)

    def _finish(self, controls: np.ndarray, active: np.ndarray, n_steps: int) -> None:
        """After the batch call: each simulator whose call ended in an event acts on it and
        finishes its steps alone."""
        for i in np.flatnonzero(active & (self.events != self.RAN)):
            sim = self.sims[i]
            left = n_steps - int(self.taken[i])
            if sim.after_kernel(int(self.events[i])) and left > 0:
                record, sim.record_log = sim.record_log, False  # logged above, as one call
                try:
                    sim.run(controls[i], n_steps=left)
                finally:
                    sim.record_log = record


def check_same_constants(sims: Sequence[Any], constants: dict[str, Any]) -> None:
    """Raise unless every simulator has the same bytes in each named constant, which the
    batch passes once: ``constants`` maps a description to a function of a simulator."""
    for what, get in constants.items():
        first = get(sims[0]).tobytes()
        if any(get(sim).tobytes() != first for sim in sims[1:]):
            raise ValueError(f"the simulators of a SimulatorBatch must share {what}")


def adopt(current: np.ndarray, storage: np.ndarray) -> np.ndarray:
    """``storage`` holding ``current``'s values, for a simulator's ``use_storage`` to keep from
    now on; ValueError unless it has the same shape and dtype."""
    if storage.shape != current.shape or storage.dtype != current.dtype:
        raise ValueError(
            f"use_storage needs a {current.shape} array of the simulator's dtype, got "
            f"{storage.shape} of {storage.dtype}"
        )
    storage[...] = current
    return storage
