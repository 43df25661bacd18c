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
* ``posture`` (Domire & Challis 2007, their second run): the start posture optimised with
  the excitations (``optimal.posture_search``) from each shipped start posture, then solved
  at the posture found as a depth point.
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
SHIPPED_POSTURES = ("squat", "preferred", "deep")  # the start postures of optimal/reference
QUICK_SEARCH = {"cma_evals": 200, "powell_evals": 20}  # --quick posture search budgets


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
    return _solve(point, checkpoint_dir, "squat", scaling, _shipped_params(("squat",)))


def solve_depth_point(point: Point, checkpoint_dir: str) -> dict[str, Any]:
    """The optimum from one static start posture of the depth family, warm-started from the
    best of the shipped optima (squat, preferred, deep) at this posture."""
    warm = _shipped_params(SHIPPED_POSTURES)
    return _solve(point, checkpoint_dir, point.params["posture_deg"], {}, warm)


def posture_points(
    starts: tuple[str, ...] = SHIPPED_POSTURES, solver: dict[str, int] | None = None
) -> list[Point]:
    """One joint search of posture and excitations from each shipped start posture."""
    for s in starts:
        if s not in SHIPPED_POSTURES:
            raise ValueError(f"unknown start posture {s!r}; known: {SHIPPED_POSTURES}")
    extra = {"solver": dict(solver), "search": QUICK_SEARCH} if solver else {}
    return [
        Point("posture", f"from-{s}", {"start": s, **extra}, seed=i) for i, s in enumerate(starts)
    ]


def solve_posture_point(point: Point, checkpoint_dir: str) -> dict[str, Any]:
    """The start posture optimised with the excitations from one shipped start
    (``optimal.posture_search``), then the bang-bang problem solved at the posture found as a
    depth point, warm-started from the search's switches and the shipped optima."""
    from envs.jumper.posture import POSTURES_DEG
    from optimal.posture_search import (
        POWELL_EVALS,
        angles_of,
        posture_from_unit,
        posture_powell,
        search_posture,
        unit_from_posture,
    )

    t0 = time.time()
    start = point.params["start"]
    x0 = _shipped_params((start,))[0]
    ckpt = Path(checkpoint_dir) / f"{point.key}.search.ckpt"
    found = search_posture(
        x0, POSTURES_DEG[start], ckpt, seed=point.seed, **point.params.get("search", {})
    )
    warm = [np.asarray(found["x"]), *_shipped_params(SHIPPED_POSTURES)]
    rec = _solve(point, checkpoint_dir, found["angles_deg"], {}, warm)
    z = np.r_[_switch_params(rec["switches"]), unit_from_posture(found["coords"])]
    u, f, check_evals = posture_powell(
        z, None, point.params.get("search", {}).get("powell_evals", POWELL_EVALS)
    )
    return {
        **rec,
        "start_posture_deg": list(POSTURES_DEG[start]),
        "posture_deg": found["angles_deg"],
        "posture_coords": {k: float(v) for k, v in found["coords"].items()},
        "search_height": found["height"],
        # the posture alone re-optimised with the final switches: how far from stationary
        "posture_check": {"height": -f, "posture_deg": list(angles_of(posture_from_unit(u)))},
        "evaluations": rec["evaluations"] + found["evaluations"] + check_evals,
        "wall_time_s": time.time() - t0,
    }


def _switch_params(switches: dict[str, list[list[float]]]) -> np.ndarray:
    from optimal.switch_times import schedule_to_params

    return schedule_to_params(SwitchSchedule.from_lists(switches), 2)


def _shipped_params(names: tuple[str, ...]) -> list[np.ndarray]:
    """The switch parameters of the shipped Jump-v0 optima of these names."""
    from optimal.switch_times import schedule_to_params

    return [schedule_to_params(load_reference("Jump-v0", n).schedule, 2) for n in names]


def _solve(point: Point, checkpoint_dir: str, posture, scaling, warm_xs) -> dict[str, Any]:
    """One point's solve: a cold start and a warm start from the best of the switch
    parameters ``warm_xs`` at this posture, both polished; it checkpoints to
    ``checkpoint_dir``, so a retried or resumed point continues where it stopped."""
    from optimal.engine import SerialEngine
    from optimal.solver import SolverSettings, StartResult, solve
    from optimal.switch_times import objective, params_to_schedule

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
    for x in warm_xs:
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
