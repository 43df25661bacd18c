"""The points of the studies and what one point computes (``python -m optimal.study``).

* ``sensitivity`` (Zajac 1993, abstract; planned by Pandy et al. 1990): the squat optimum of
  the model with one parameter (``optimal.scaling``) scaled by a factor.  Each point is a
  full solve (``optimal.solver``) to the shipped reference's convergence: one cold start (CMA-ES
  from a random schedule, as every start of the reference) and a warm start from the shipped
  nominal optimum, both polished by Powell rounds until a round gains < 1e-4, then needle
  flips.  The point's optimum is the better of the two; both heights are kept, so a warm
  start trapped in the nominal optimum's basin shows as a cold start above it.
* ``timing``: the shipped squat optimum with one muscle's switch times all moved by a
  fraction of the contact time (the lift-off time): a robustness map of the optimum.

A point's function runs in a Ray task and returns its record; the driver writes it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from envs.jumper.muscle_params import MUSCLES
from envs.jumper.schedule import SwitchSchedule
from envs.jumper.sim import simulate
from optimal.reference import load_reference
from optimal.scaling import PARAMETERS, Scaling

SENSITIVITY_FACTORS = (0.8, 0.9, 1.1, 1.2)  # the default list
COMPLIANCE_EXTRA = (0.5, 2.0)  # compliance also halved and doubled
TIMING_SHIFTS = (-0.10, -0.05, -0.02, 0.02, 0.05, 0.10)  # fractions of the contact time


@dataclass(frozen=True)
class Point:
    """One point of a study: its key (the record's file name), what it varies, its seed."""

    study: str
    key: str
    params: dict[str, Any] = field(hash=False)
    seed: int = 0


def sensitivity_points(
    parameters: tuple[str, ...] = PARAMETERS,
    factors: tuple[float, ...] = SENSITIVITY_FACTORS,
    solver: dict[str, int] | None = None,
) -> list[Point]:
    """The nominal model and each parameter at each factor (compliance also at 0.5 and 2).
    ``solver``: SolverSettings budgets replacing the reference's (a quick test study)."""
    extra_params = {"solver": dict(solver)} if solver else {}
    points = [Point("sensitivity", "nominal", {"parameter": None, "factor": 1.0})]
    for p in parameters:
        Scaling.of({p: 1.0})  # names the unknown parameter
        extra = COMPLIANCE_EXTRA if p == "compliance" and factors == SENSITIVITY_FACTORS else ()
        for f in sorted({*factors, *extra}):
            Scaling.of({p: f})  # names a factor <= 0
            if f != 1.0:
                points.append(Point("sensitivity", f"{p}-{f:g}", {"parameter": p, "factor": f}))
    return [
        Point(q.study, q.key, {**q.params, **extra_params}, seed=k) for k, q in enumerate(points)
    ]


def timing_points(
    muscles: tuple[str, ...] = MUSCLES, shifts: tuple[float, ...] = TIMING_SHIFTS
) -> list[Point]:
    """The optimum, and each muscle's switches moved by each shift (fraction of contact)."""
    for m in muscles:
        if m not in MUSCLES:
            raise ValueError(f"unknown muscle {m!r}; known: {MUSCLES}")
    points = [Point("timing", "optimum", {"muscle": None, "shift": 0.0})]
    for m in muscles:
        for s in shifts:
            if not (math.isfinite(s) and -1.0 < s < 1.0):
                raise ValueError(f"a timing shift must be a fraction in (-1, 1), got {s!r}")
            points.append(Point("timing", f"{m}{s * 100:+g}%", {"muscle": m, "shift": s}))
    return points


def solve_sensitivity_point(point: Point, checkpoint_dir: str) -> dict[str, Any]:
    """The optimum of one scaled model (see the module docstring); its solve checkpoints to
    ``checkpoint_dir``, so a retried or resumed point continues where it stopped."""
    from optimal.engine import SerialEngine
    from optimal.solver import SolverSettings, StartResult, solve
    from optimal.switch_times import objective, params_to_schedule, schedule_to_params

    t0 = time.time()
    p = point.params
    scaling = {} if p["parameter"] is None else {p["parameter"]: p["factor"]}
    budgets = p.get("solver", {})
    settings = SolverSettings(
        posture="squat", starts=1, seed=point.seed, workers=1, scaling=scaling, **budgets
    )
    nominal = load_reference("Jump-v0", "squat")
    x = schedule_to_params(nominal.schedule, 2)
    warm = StartResult(-1, [float(v) for v in x], -objective((x, 2, "squat", scaling)), 1, 0.0)
    ckpt = Path(checkpoint_dir) / f"{point.key}.ckpt"
    ckpt.parent.mkdir(parents=True, exist_ok=True)
    state = solve(
        settings, ckpt, resume=True, log=lambda s: None, warm_start=warm, engine=SerialEngine()
    )
    by_seed = {r.seed: r.jump_height for r in state.polished_all}
    best = state.polished
    tr = _run(params_to_schedule(np.asarray(best.x), 2), scaling)
    return {
        "height": float(tr.jump_height),
        "lift_off_time": tr.lift_off_time,
        "lowest_com": float(np.min(tr.com[:, 1])),
        "warm_start_height": warm.jump_height,
        "warm_polished_height": by_seed.get(-1),
        "cold_polished_height": by_seed.get(state.done[0].seed) if state.done else None,
        "cold_start_height": state.done[0].jump_height if state.done else None,
        "evaluations": state.evaluations,
        "wall_time_s": time.time() - t0,
        "switches": _switch_lists(params_to_schedule(np.asarray(best.x), 2)),
    }


def timing_point(point: Point, checkpoint_dir: str) -> dict[str, Any]:
    """The shipped squat optimum with one muscle's switch times moved (a simulation)."""
    t0 = time.time()
    ref = load_reference("Jump-v0", "squat")
    contact = ref.lift_off_time
    m, s = point.params["muscle"], point.params["shift"]
    switches = {
        name: [[max(0.0, a + (s * contact if name == m else 0.0)) for a in iv] for iv in ivs]
        for name, ivs in ref.switches.items()
    }
    tr = _run(SwitchSchedule.from_lists(switches), {})
    return {
        "height": float(tr.jump_height),
        "lift_off_time": tr.lift_off_time,
        "contact_time": contact,
        "shift_s": s * contact,
        "evaluations": 1,
        "wall_time_s": time.time() - t0,
    }


def _switch_lists(schedule: SwitchSchedule) -> dict[str, list[list[float]]]:
    return {name: [list(map(float, iv)) for iv in ivs] for name, ivs in schedule.intervals.items()}


def _run(schedule: SwitchSchedule, scaling: dict[str, float]):
    from optimal.switch_times import worker_simulator

    return simulate(schedule, posture="squat", sim=worker_simulator(scaling))
