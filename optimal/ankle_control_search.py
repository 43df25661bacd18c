"""The best excitation per control step of AnkleJump-v0: a direct search in the env's own terms.

The env holds each action for a control step (10 ms, 40 physics steps), so an agent can only
realise a piecewise-constant excitation on that grid.  The shipped reference's
``excitation_control`` is the better of the three-phase policy run at that hold and the
physics-step search records averaged over each control step; model B's reaches 96.1 % of its
physics-step optimum.  This search asks how much of the rest the grid itself costs: CMA-ES
(the ``cma`` package) scored by the pymunk jumper exactly as the env steps it
(``tests/test_ankle_control_search.py`` checks that), from these starts:

* ``warm``, ``narrow``: over the ``N_CONTROL`` held levels in [0, 1] (1 after them, as the
  reference), from the shipped ``excitation_control``;
* ``schedule``: over the direct search's piecewise-constant schedules (``optimal.ankle_search``:
  levels and free switch times), each held level the schedule's mean over its control step,
  from the search record the shipped optimum came from (48 numbers, not 200);
* ``polish``: over the held levels again, from the ``schedule`` start's held levels.

``python -m optimal.ankle_control_search --models B`` writes one record per model and start
under ``runs/ankle_control_search/`` (resumed: finished ones are skipped).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from envs.ankle.simulator import AnkleSimulator
from optimal.ankle import CONTROL_DT_S, per_step_mean, search_records
from optimal.ankle_search import FAIL, NODES, T_MAX_S, decode, search_cli

N_CONTROL = 200  # 2 s of control steps, the shipped excitation_control's length
OUT_DIR = Path("runs/ankle_control_search")
# CMA-ES's initial step per start
SIGMAS = {"warm": 0.1, "narrow": 0.03, "schedule": 0.05, "polish": 0.02}


def evaluate(sim: AnkleSimulator, levels: np.ndarray, lean_deg: float) -> float:
    """Jump height (m) of the held levels, or the penalty ``highest ground H - standing - FAIL``
    for a run without a flight apex."""
    n_sub = round(CONTROL_DT_S / sim.physics_dt)
    u = np.repeat(np.clip(levels, 0.0, 1.0), n_sub)
    u = np.concatenate([u, np.ones(round(1.0 / sim.physics_dt))])  # then full, as the env's 1
    sim.reset(lean_deg)
    sim.record_log = False
    sim.run(u, n_steps=len(u))
    if sim.at_apex() and sim.failure is None:
        return sim.height_function() - sim.standing_com_height
    return sim.max_ground_height - sim.standing_com_height - FAIL


def start_point(model: str, start: str, ref) -> tuple[np.ndarray, Callable]:
    """A start's initial CMA-ES mean and its map from a point to the held levels."""
    if start in ("warm", "narrow"):
        x0 = np.asarray(ref.excitation_control[:N_CONTROL], float)
        return np.concatenate([x0, np.ones(N_CONTROL - len(x0))]), np.asarray
    best = max(search_records(model), key=lambda r: r["jump_height"])
    widths = np.diff(np.concatenate([[0.0], best["ends_s"]])) / (T_MAX_S / NODES)
    x0 = np.concatenate([best["levels"], np.log(np.maximum(widths, 1e-6))])

    def held(x):
        return per_step_mean(*decode(np.asarray(x)), CONTROL_DT_S, N_CONTROL)

    return (x0, held) if start == "schedule" else (held(x0), np.asarray)


def search(model: str, start: str, seed: int, max_evals: int) -> dict:
    """CMA-ES from one start (see the module docstring)."""
    import cma

    from optimal.reference import load_reference

    ref = load_reference("AnkleJump-v0", model)
    sim = AnkleSimulator(model, ref.physics_dt)
    x0, to_levels = start_point(model, start, ref)

    def height(x) -> float:
        return evaluate(sim, to_levels(x), ref.lean_deg)

    opts = {"seed": seed + 1, "maxfevals": max_evals, "verbose": -9, "tolfun": 1e-12,
            "tolflatfitness": 10**6, "tolstagnation": 10**6}  # fmt: skip
    es = cma.CMAEvolutionStrategy(x0, SIGMAS[start], opts)
    t0 = time.time()
    while not es.stop():
        xs = es.ask()
        es.tell(xs, [-height(x) for x in xs])
    best = np.asarray(es.result.xbest)
    start_h = height(x0)
    if start_h > height(best):  # CMA-ES never evaluates its mean
        best = x0
    levels = np.clip(to_levels(best), 0.0, 1.0)
    h = evaluate(sim, levels, ref.lean_deg)
    return {
        "model": model,
        "start": start,
        "seed": seed,
        "jump_height": h,
        "start_jump_height": start_h,
        "optimum_jump_height": ref.jump_height,
        "fraction_of_optimum": h / ref.jump_height,
        "lift_off_time": sim.lift_off_time,
        "evaluations": int(es.result.evaluations),
        "wall_s": time.time() - t0,
        "control_dt": CONTROL_DT_S,
        "excitation_control": levels.tolist(),
    }


def summary(rec: dict) -> str:
    """One line on a finished start."""
    return (f"{rec['model']} {rec['start']}: {rec['jump_height']:.5f} m "
            f"({100 * rec['fraction_of_optimum']:.2f} % of the optimum; start "
            f"{100 * rec['start_jump_height'] / rec['optimum_jump_height']:.2f} %), "
            f"{rec['evaluations']} evals, {rec['wall_s']:.0f} s")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    starts = ("warm", "schedule", "polish")  # narrow: by hand (--starts narrow)
    return search_cli(argv, __doc__, search, summary, "B", starts, 20000, OUT_DIR, SIGMAS)


if __name__ == "__main__":
    raise SystemExit(main())
