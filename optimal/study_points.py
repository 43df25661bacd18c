"""The points of the studies and what one point computes (``python -m optimal.study``).

* ``sensitivity`` (Zajac 1993, abstract; planned by Pandy et al. 1990): the squat optimum of
  the model with one parameter (``optimal.scaling``) scaled by a factor.  Each point is a
  full solve (``optimal.solver``) to the shipped reference's convergence: one cold start (CMA-ES
  from a random schedule, as every start of the reference) and a warm start from the shipped
  nominal optimum, both polished by Powell rounds until a round gains < 1e-4, then needle
  flips.  The point's optimum is the better of the two; both heights are kept, so a warm
  start trapped in the nominal optimum's basin shows as a cold start above it.
* ``depth`` (Domire & Challis 2007): the optimum from each static start posture of a family
  from shallow to the deepest the model holds (``optimal.depth``), solved as a sensitivity
  point, warm-started from the best of the three shipped optima at that posture.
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


def depth_points(
    count: int = 7, solver: dict[str, int] | None = None, knee_flexions=None
) -> list[Point]:
    """Static start postures from shallow to the deepest held (``optimal.depth``), or the
    family's postures at the given knee flexions (deg), each checked to be holdable."""
    from optimal.depth import balanced_posture, depth_family, holds_statically

    extra = {"solver": dict(solver)} if solver else {}
    if knee_flexions:
        for k in knee_flexions:
            q = balanced_posture(k) if 0.0 < k < 180.0 else None
            if q is None or not holds_statically(q):
                raise ValueError(
                    f"the start posture at knee flexion {k!r} deg {q} cannot be held statically"
                )
    return [
        Point(
            "depth",
            f"knee-{k:g}",
            {"knee_flexion_deg": float(k), "posture_deg": list(balanced_posture(k)), **extra},
            seed=i,
        )
        for i, k in enumerate(knee_flexions or depth_family(count))
    ]


def solve_sensitivity_point(point: Point, checkpoint_dir: str) -> dict[str, Any]:
    """The squat optimum of one scaled model (see the module docstring)."""
    p = point.params
    scaling = {} if p["parameter"] is None else {p["parameter"]: p["factor"]}
    return _solve(point, checkpoint_dir, "squat", scaling, ("squat",))


def solve_depth_point(point: Point, checkpoint_dir: str) -> dict[str, Any]:
    """The optimum from one static start posture of the depth family, warm-started from the
    best of the shipped optima (squat, preferred, deep) at this posture."""
    return _solve(
        point, checkpoint_dir, point.params["posture_deg"], {}, ("squat", "preferred", "deep")
    )


def _solve(point: Point, checkpoint_dir: str, posture, scaling, warm_from) -> dict[str, Any]:
    """One point's solve: a cold start and a warm start from the best shipped optimum of
    ``warm_from``, both polished; it checkpoints to ``checkpoint_dir``, so a retried or
    resumed point continues where it stopped."""
    from optimal.engine import SerialEngine
    from optimal.solver import SolverSettings, StartResult, solve
    from optimal.switch_times import objective, params_to_schedule, schedule_to_params

    t0 = time.time()
    settings = SolverSettings(
        posture=posture,
        starts=1,
        seed=point.seed,
        workers=1,
        scaling=scaling,
        **point.params.get("solver", {}),
    )
    warm = None
    for name in warm_from:
        x = schedule_to_params(load_reference("Jump-v0", name).schedule, 2)
        h = -objective((x, 2, posture, scaling))
        if warm is None or h > warm.jump_height:
            warm = StartResult(-1, [float(v) for v in x], h, 1, 0.0)
    ckpt = Path(checkpoint_dir) / f"{point.key}.ckpt"
    ckpt.parent.mkdir(parents=True, exist_ok=True)
    state = solve(
        settings, ckpt, resume=True, log=lambda s: None, warm_start=warm, engine=SerialEngine()
    )
    by_seed = {r.seed: r.jump_height for r in state.polished_all}
    schedule = params_to_schedule(np.asarray(state.polished.x), 2)
    tr = _run(schedule, scaling, posture)
    on_ground = ~tr.in_flight
    return {
        "height": float(tr.jump_height),
        "lift_off_time": float(tr.lift_off_time),
        "start_com_height": float(tr.com[0, 1]),
        "lowest_com": float(np.min(tr.com[on_ground, 1])),
        "warm_start_height": warm.jump_height,
        "warm_polished_height": by_seed.get(-1),
        "cold_polished_height": by_seed.get(state.done[0].seed) if state.done else None,
        "cold_start_height": state.done[0].jump_height if state.done else None,
        "evaluations": state.evaluations,
        "wall_time_s": time.time() - t0,
        "switches": _switch_lists(schedule),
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


def _run(schedule: SwitchSchedule, scaling: dict[str, float], posture="squat"):
    from optimal.switch_times import posture_of, worker_simulator

    return simulate(schedule, posture=posture_of(posture), sim=worker_simulator(scaling))
