"""The multi-start solver of the bang-bang problem, with checkpoints.

Per start (seeded): CMA-ES (``cma``) with one interval per muscle (16 parameters), then CMA-ES
with two intervals (32) started from that result, then a Powell polish
(``scipy.optimize.minimize``).  Finally the best starts are polished in parallel by Powell
rounds, each restarted from the last result, until a round gains less than ``polish_tol``:
the per-start budgets stop short of convergence, and the final rounds raised the height by
1-4 %.  Powell moves only the switches that exist, so then the best needle variation
(``optimal.needles``: one muscle flipped in one 5 ms window) is applied and polished, while
one raises the height by more than ``polish_tol``.  Objective evaluations run on a process
pool.  A checkpoint is written after every CMA generation and every finished phase, so a
resumed solve continues where it stopped.  The result is deterministic for a seed.
"""

from __future__ import annotations

import contextlib
import pickle
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from envs.jumper.muscle_params import N_MUSCLES
from envs.jumper.schedule import SwitchSchedule
from envs.jumper.simulator import DEFAULT_PHYSICS_DT_S
from optimal.engine import process_pool
from optimal.needles import before_lift_off, needle_cases
from optimal.switch_times import (
    T_MAX_S,
    objective,
    params_to_schedule,
    posture_of,
    schedule_to_params,
    worker_simulator,
)


@dataclass
class SolverSettings:
    """Settings of one solve (stored in the reference file)."""

    posture: str | list[float] = "squat"  # a named posture or joint angles (deg)
    starts: int = 8
    seed: int = 0
    workers: int = 2
    cma_evals_1: int = 1200  # per start, CMA-ES with one interval per muscle
    cma_evals_2: int = 1200  # per start, CMA-ES with two intervals
    sigma0: float = 0.2
    powell_evals: int = 300  # per start, the Powell polish
    polish_evals: int = 6000  # per final Powell round of the best starts
    physics_dt: float = DEFAULT_PHYSICS_DT_S
    polish_top: int = 2  # polish this many of the best starts (in parallel)
    polish_rounds: int = 6  # Powell rounds per polished start, until a round gains < tol
    polish_tol: float = 1e-4  # relative gain of a round below which a polish has converged
    needle_rounds: int = 2  # at most this many needle flips, each followed by a polish
    scaling: dict[str, float] | None = None  # model parameter factors (optimal.scaling)

    @property
    def problem(self) -> tuple:
        """(posture, scaling): what the objective needs besides the parameters."""
        return (self.posture, self.scaling)


@dataclass
class StartResult:
    seed: int
    x: list[float]
    jump_height: float
    evaluations: int
    wall_time_s: float


@dataclass
class SolveState:
    settings: SolverSettings
    done: list[StartResult] = field(default_factory=list)
    current: dict[str, Any] | None = None
    evaluations: int = 0
    polished: StartResult | None = None
    polished_all: list[StartResult] = field(default_factory=list)  # every polished candidate
    # polish results finished so far, by candidate index, when candidates run one at a time
    polish_partial: dict[int, tuple] = field(default_factory=dict)
    needles_done: bool = False  # the needle rounds after the polish are finished


def _initial_guess(rng: np.random.Generator) -> np.ndarray:
    """A random proximal-to-distal-ish start: every muscle on from a random time to late."""
    on = rng.uniform(0.0, 0.5, N_MUSCLES) / T_MAX_S
    off = rng.uniform(0.5, 1.0, N_MUSCLES) / T_MAX_S
    return np.column_stack([on, off]).ravel()


def _save(state: SolveState, path: Path) -> None:
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as fh:
        pickle.dump(state, fh)
    tmp.replace(path)


def load_checkpoint(path: Path) -> SolveState:
    """The solver state of a checkpoint file (settings added since get their defaults)."""
    try:
        with open(path, "rb") as fh:
            state = pickle.load(fh)
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError) as exc:
        raise ValueError(f"cannot read checkpoint {path}: {exc}") from exc
    if not isinstance(state, SolveState):
        raise ValueError(f"{path} is not a bang-bang solver checkpoint")
    # checkpoints written before a field existed get its default
    state.__dict__.setdefault("polished_all", [])
    state.__dict__.setdefault("polish_partial", {})
    state.__dict__.setdefault("needles_done", False)
    for name, f in SolverSettings.__dataclass_fields__.items():
        state.settings.__dict__.setdefault(name, f.default)
    return state


def _run_cma(pool, state: SolveState, ckpt: Path, x0, intervals, budget, seed, problem, log):
    import cma

    cur = state.current
    if cur.get("es") is not None:
        es = pickle.loads(cur["es"])
    else:
        opts = {
            "bounds": [0.0, 1.0],
            "seed": seed + 1,
            "maxfevals": budget,
            "verbose": -9,
            "tolfun": 1e-7,
        }
        sigma = state.settings.sigma0 if intervals == 1 else state.settings.sigma0 / 4
        es = cma.CMAEvolutionStrategy(list(x0), sigma, opts)
    while not es.stop():
        xs = es.ask()
        fs = pool.map(objective, [(np.asarray(x), intervals, *problem) for x in xs])
        es.tell(xs, fs)
        state.evaluations += len(xs)
        cur["es"] = pickle.dumps(es)
        _save(state, ckpt)
        if es.countiter % 10 == 0:
            log(
                f"    cma{intervals} it {es.countiter:4d} evals {es.countevals:5d} "
                f"best {-es.result.fbest * 100:7.3f} cm"
            )
    cur["es"] = None
    return np.asarray(es.result.xbest), -es.result.fbest


def _run_powell(state: SolveState, x0, intervals, budget, problem, xtol=1e-4):
    """Powell polish of the switch times that exist (empty intervals stay empty)."""
    x, h, evals = _powell(x0, intervals, budget, problem, xtol)
    state.evaluations += evals
    return x, h


def _polish_job(args: tuple) -> tuple[np.ndarray, float, int, list[float]]:
    """Powell rounds from ``x0`` until a round gains less than ``tol`` (relative) or
    ``rounds`` are done (Powell restarted from its result with fresh directions).  Runs in
    a pool worker.  Returns x, height, evaluations and the height after every round."""
    x0, h0, intervals, budget, problem, rounds, tol = args
    x, h, total, history = np.asarray(x0, float), h0, 0, []
    for _ in range(rounds):
        x_new, h_new, evals = _powell(x, intervals, budget, problem, xtol=1e-6)
        total += evals
        gain = h_new - h
        if h_new > h:
            x, h = x_new, h_new
        history.append(float(h))
        if gain < tol * abs(h):
            break
    return x, float(h), total, history


def _powell(x0, intervals, budget, problem, xtol=1e-4) -> tuple[np.ndarray, float, int]:
    from scipy.optimize import minimize

    x0 = np.asarray(x0, dtype=float)
    times = np.sort(x0.reshape(N_MUSCLES, 2 * intervals), axis=1)
    active = np.zeros_like(times, dtype=bool)
    for i in range(intervals):
        has = times[:, 2 * i + 1] > times[:, 2 * i]
        active[:, 2 * i] = active[:, 2 * i + 1] = has
    active = active.ravel()
    base = times.ravel().copy()
    count = [0]

    def full(z):
        x = base.copy()
        x[active] = np.clip(z, 0.0, 1.0)
        return x

    def f(z):
        count[0] += 1
        return objective((full(z), intervals, *problem))

    z0 = base[active]
    res = minimize(f, z0, method="Powell", options={"maxfev": budget, "xtol": xtol, "ftol": 1e-10})
    return full(res.x), -float(res.fun), count[0]


def solve(
    settings: SolverSettings,
    checkpoint: Path,
    resume: bool = False,
    log=print,
    repolish: bool = False,
    needle_rounds: int | None = None,
    warm_start: StartResult | None = None,
    engine: Any = None,
) -> SolveState:
    """Multi-start solve; returns the state with every start's result.

    ``repolish`` (with ``resume``) polishes the previously polished optimum once more;
    ``needle_rounds`` replaces the settings' (also a resumed checkpoint's) when given;
    ``warm_start`` (e.g. the optimum of the model before a change) joins the final polish as
    one more candidate.  ``engine`` runs the evaluations (``optimal.engine``: its
    ``map`` and ``apply``); by default a local process pool of ``settings.workers``.
    """
    state = load_checkpoint(checkpoint) if resume and checkpoint.exists() else SolveState(settings)
    if needle_rounds is not None:
        state.settings.needle_rounds = needle_rounds
    prior = state.polished if repolish else None
    if repolish:
        state.polished = None
        for key in ("polish_evals", "polish_top", "polish_rounds", "polish_tol"):
            setattr(state.settings, key, getattr(settings, key))
    settings = state.settings
    with contextlib.nullcontext(engine) if engine else process_pool(settings.workers) as pool:
        for k in range(len(state.done), settings.starts):
            _solve_start(pool, state, k, checkpoint, log)
        if state.polished is None and settings.polish_evals > 0:
            _polish_best(pool, state, prior, checkpoint, log, warm_start)
            state.needles_done = False
        if state.polished is not None and not state.needles_done:
            _needle_rounds(pool, state, checkpoint, log)
    return state


def _solve_start(pool, state: SolveState, k: int, checkpoint: Path, log) -> None:
    """Start ``k``: CMA-ES with one interval, CMA-ES with two, Powell; checkpointed after
    every CMA generation and phase, and continued from there on resume."""
    settings = state.settings
    seed = settings.seed * 1000 + k
    t0 = time.time()
    if state.current is None or state.current.get("start") != k:
        rng = np.random.default_rng(seed)
        state.current = {
            "start": k,
            "phase": 1,
            "x": _initial_guess(rng),
            "es": None,
            "evals0": state.evaluations,
            "t_spent": 0.0,
        }
    cur = state.current
    log(f"start {k + 1}/{settings.starts} (seed {seed})")
    if cur["phase"] == 1:
        x, h = _run_cma(
            pool, state, checkpoint, cur["x"], 1, settings.cma_evals_1, seed, settings.problem, log
        )
        cur.update(phase=2, x=schedule_to_params(params_to_schedule(x, 1), 2), h=h)
        log(f"  phase 1 (CMA-ES, 1 interval): {h * 100:.3f} cm")
        _save(state, checkpoint)
    if cur["phase"] == 2:
        x, h = _run_cma(
            pool,
            state,
            checkpoint,
            cur["x"],
            2,
            settings.cma_evals_2,
            seed + 500,
            settings.problem,
            log,
        )
        log(f"  phase 2 (CMA-ES, 2 intervals): {h * 100:.3f} cm")
        if h < cur["h"]:  # CMA-ES never evaluates its mean: keep the better point
            x, h = cur["x"], cur["h"]
        cur.update(phase=3, x=x, h=h)
        _save(state, checkpoint)
    x, h = _run_powell(state, cur["x"], 2, settings.powell_evals, settings.problem)
    log(f"  phase 3 (Powell): {h * 100:.3f} cm")
    if h < cur["h"]:
        x, h = cur["x"], cur["h"]
    wall = cur["t_spent"] + time.time() - t0
    evaluations = state.evaluations - cur["evals0"]
    state.done.append(StartResult(seed, [float(v) for v in x], float(h), evaluations, wall))
    state.current = None
    _save(state, checkpoint)


def _polish_best(pool, state: SolveState, prior, checkpoint: Path, log, warm=None) -> None:
    """Powell rounds of the best starts (and of ``prior`` and ``warm``), in parallel, to
    convergence."""
    settings = state.settings
    ranked = sorted(state.done, key=lambda r: -r.jump_height)
    candidates = [c for c in (prior, warm) if c] + ranked[: settings.polish_top]
    log(
        f"final polish of {len(candidates)} candidate(s) (Powell rounds of "
        f"{settings.polish_evals} evaluations, at most {settings.polish_rounds}, until "
        f"a round gains < {settings.polish_tol:.0e})"
    )
    jobs = [
        (
            c.x,
            c.jump_height,
            2,
            settings.polish_evals,
            settings.problem,
            settings.polish_rounds,
            settings.polish_tol,
        )
        for c in candidates
    ]
    t0 = time.time()
    if getattr(pool, "workers", None) == 1:  # one at a time: a kill loses one candidate only
        for k, job in enumerate(jobs):
            if k not in state.polish_partial:
                state.polish_partial[k] = pool.apply(_polish_job, (job,))
                _save(state, checkpoint)
        results = [state.polish_partial[k] for k in range(len(jobs))]
    else:
        results = pool.map(_polish_job, jobs, chunksize=1)
    state.polish_partial = {}
    state.polished_all = []
    for c, (x, h, evals, history) in zip(candidates, results, strict=True):
        state.evaluations += evals
        state.polished_all.append(
            StartResult(c.seed, [float(v) for v in x], h, evals, time.time() - t0)
        )
        rounds = " -> ".join(f"{v * 100:.3f}" for v in history)
        log(f"  seed {c.seed}: {c.jump_height * 100:.3f} -> {rounds} cm")
    state.polished = max(state.polished_all, key=lambda r: r.jump_height)
    log(f"  polished: {state.polished.jump_height * 100:.3f} cm")
    _save(state, checkpoint)


def _needle_height(args) -> float:
    intervals, problem = args
    return objective((schedule_to_params(SwitchSchedule.from_lists(intervals), 2), 2, *problem))


def _needle_rounds(pool, state: SolveState, checkpoint: Path, log) -> None:
    """Apply the best needle flip of the optimum and polish, while one gains > polish_tol.

    Flips that would need a third interval for a muscle are not tried (two per muscle)."""
    from envs.jumper.sim import simulate

    settings = state.settings
    for _ in range(settings.needle_rounds):
        best = state.polished
        schedule = params_to_schedule(np.asarray(best.x), 2)
        tr = simulate(
            schedule,
            posture=posture_of(settings.posture),
            record=False,
            sim=worker_simulator(settings.scaling, settings.physics_dt),
        )
        sw = before_lift_off(schedule, tr.lift_off_time)
        cases = [
            (label, c)
            for label, c in needle_cases(sw, tr.lift_off_time)
            if all(len(v) <= 2 for v in c.values())
        ]
        heights = -np.array(pool.map(_needle_height, [(c, settings.problem) for _, c in cases]))
        state.evaluations += len(cases)
        k = int(np.argmax(heights))
        if heights[k] < best.jump_height * (1.0 + settings.polish_tol):
            log(f"needles: no flip gains more than {settings.polish_tol:.0e} ({len(cases)} tried)")
            break
        x0 = schedule_to_params(SwitchSchedule.from_lists(cases[k][1]), 2)
        job = (x0, float(heights[k]), 2, settings.polish_evals, settings.problem,
               settings.polish_rounds, settings.polish_tol)  # fmt: skip
        x, h, evals, _ = pool.apply(_polish_job, (job,))
        state.evaluations += evals
        log(f"needles: {cases[k][0]} -> {heights[k] * 100:.3f} cm, polished {h * 100:.3f} cm")
        if h <= best.jump_height:
            break
        state.polished = StartResult(best.seed, [float(v) for v in x], h, evals, 0.0)
        _save(state, checkpoint)
    state.needles_done = True
    _save(state, checkpoint)
