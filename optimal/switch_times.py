"""The bang-bang problem of Jump-v0: switch times as parameters in [0, 1], and its objective.

Every muscle has up to two on-intervals, ``[t1, t2)`` and ``[t3, t4)``, with
``0 <= t1 <= t2 <= t3 <= t4 <= T_MAX`` (an initial off period, on, off, on, off).  The optimiser
works on four numbers in [0, 1] per muscle whose sorted values, times ``T_MAX``, are the switch
times; sorting is continuous, and the simulator places every switch exactly inside its physics
step, so the objective is continuous in the parameters.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from envs.jumper.muscle_params import MUSCLES, N_MUSCLES
from envs.jumper.schedule import SwitchSchedule
from envs.jumper.sim import simulate
from envs.jumper.simulator import DEFAULT_PHYSICS_DT_S
from optimal.scaling import Scaling

# Latest switch time considered.  The optimum is a countermovement from the squat whose
# lift-off moved later as the solver converged (0.54 -> 0.80 s): with 0.8 s the switches ran
# into this bound.  1.5 s leaves Jump-v0's 2 s episode room for the flight.
T_MAX_S = 1.5
NO_LIFT_OFF_PENALTY_M = 1.0


def params_to_schedule(x: np.ndarray, intervals: int) -> SwitchSchedule:
    """Map parameters in [0, 1] (``2 * intervals`` per muscle) to a :class:`SwitchSchedule`."""
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0).reshape(N_MUSCLES, 2 * intervals)
    times = np.sort(x, axis=1) * T_MAX_S
    return SwitchSchedule(
        {
            name: [
                (float(times[m, 2 * i]), float(times[m, 2 * i + 1]))
                for i in range(intervals)
                if times[m, 2 * i + 1] > times[m, 2 * i]
            ]
            for m, name in enumerate(MUSCLES)
        }
    )


def schedule_to_params(schedule: SwitchSchedule, intervals: int) -> np.ndarray:
    """Inverse of :func:`params_to_schedule` (missing intervals become empty ones at T_MAX)."""
    x = np.ones((N_MUSCLES, 2 * intervals))
    for m, name in enumerate(MUSCLES):
        flat = [t for iv in schedule.intervals.get(name, ())[:intervals] for t in iv]
        x[m, : len(flat)] = np.asarray(flat) / T_MAX_S
    return np.clip(x, 0.0, 1.0).ravel()


_WORKER_SIM: dict[tuple, Any] = {}

Posture = str | tuple[float, ...] | list[float]  # a named posture or joint angles in degrees


def worker_simulator(
    scaling: dict[str, float] | Scaling | None = None, physics_dt: float = DEFAULT_PHYSICS_DT_S
):
    """This process's simulator of the (scaled) model, made on first use and reused."""
    scale = Scaling.of(scaling)
    key = (float(physics_dt), scale)
    sim = _WORKER_SIM.get(key)
    if sim is None:
        sim = _WORKER_SIM[key] = scale.simulator(physics_dt)
    return sim


def jump_height(
    schedule: SwitchSchedule,
    posture: Posture = "squat",
    physics_dt: float = DEFAULT_PHYSICS_DT_S,
    scaling: dict[str, float] | Scaling | None = None,
) -> float:
    """Jump height (m) of a schedule on the (scaled) model; failed jumps get a finite,
    penalised value."""
    sim = worker_simulator(scaling, physics_dt)
    tr = simulate(schedule, posture=posture_of(posture), record=False, sim=sim)
    if math.isfinite(tr.jump_height):
        return float(tr.jump_height)
    return float(tr.max_ground_height - tr.standing_com_height - NO_LIFT_OFF_PENALTY_M)


def posture_of(posture: Posture) -> str | tuple[float, ...]:
    """A posture name as it is, joint angles (e.g. a JSON list) as a tuple of floats."""
    return posture if isinstance(posture, str) else tuple(map(float, posture))


def objective(args: tuple) -> float:
    """Negative jump height of parameters ``x``: ``args`` = (x, intervals, posture) or
    (x, intervals, posture, scaling), scaling a dict of factors (``optimal.scaling``)."""
    x, intervals, posture, *rest = args
    scaling = rest[0] if rest else None
    return -jump_height(params_to_schedule(x, intervals), posture, scaling=scaling)
