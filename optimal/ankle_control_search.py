"""The best excitation per control step of AnkleJump-v0: a direct search in the env's own terms.

The env holds each action for a control step (10 ms, 40 physics steps), so an agent can only
realise a piecewise-constant excitation on that grid.  The shipped reference's
``excitation_control`` is the better of the three-phase policy run at that hold and the
physics-step search records averaged over each control step; model B's reaches 96.1 % of its
physics-step optimum.  This search asks how much of the rest the grid itself costs: CMA-ES
(the ``cma`` package) over the ``N_CONTROL`` held levels in [0, 1] (1 after them, as the
reference), warm-started from the shipped ``excitation_control``, scored by the pymunk jumper
exactly as the env steps it (``tests/test_ankle_control_search.py`` checks that).

``python -m optimal.ankle_control_search --models B`` writes one record per model and start
under ``runs/ankle_control_search/`` (resumed: finished ones are skipped).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from envs.ankle.simulator import AnkleSimulator
from optimal.ankle_search import FAIL

CONTROL_DT_S = 0.01  # the env's default control step (envs.ankle.env)
N_CONTROL = 200  # 2 s of control steps, the shipped excitation_control's length
OUT_DIR = Path("runs/ankle_control_search")
SIGMAS = {"warm": 0.1, "narrow": 0.03}  # CMA-ES's initial step per start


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


def search(model: str, start: str, seed: int, max_evals: int) -> dict:
    """CMA-ES from the shipped reference's per-control-step excitation."""
    import cma

    from optimal.reference import load_reference

    ref = load_reference("AnkleJump-v0", model)
    sim = AnkleSimulator(model, ref.physics_dt)
    x0 = np.asarray(ref.excitation_control[:N_CONTROL], float)
    x0 = np.concatenate([x0, np.ones(N_CONTROL - len(x0))])
    opts = {"seed": seed + 1, "maxfevals": max_evals, "verbose": -9, "tolfun": 1e-12,
            "tolflatfitness": 10**6, "tolstagnation": 10**6}  # fmt: skip
    es = cma.CMAEvolutionStrategy(x0, SIGMAS[start], opts)
    t0 = time.time()
    while not es.stop():
        xs = es.ask()
        es.tell(xs, [-evaluate(sim, np.asarray(x), ref.lean_deg) for x in xs])
    best = np.clip(np.asarray(es.result.xbest), 0.0, 1.0)
    start_h = evaluate(sim, x0, ref.lean_deg)
    if start_h > evaluate(sim, best, ref.lean_deg):  # CMA-ES never evaluates its mean
        best = x0
    height = evaluate(sim, best, ref.lean_deg)
    return {
        "model": model,
        "start": start,
        "seed": seed,
        "jump_height": height,
        "start_jump_height": start_h,
        "optimum_jump_height": ref.jump_height,
        "fraction_of_optimum": height / ref.jump_height,
        "lift_off_time": sim.lift_off_time,
        "evaluations": int(es.result.evaluations),
        "wall_s": time.time() - t0,
        "control_dt": CONTROL_DT_S,
        "excitation_control": best.tolist(),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--models", nargs="+", default=["B"])
    ap.add_argument("--starts", nargs="+", default=list(SIGMAS), choices=list(SIGMAS))
    ap.add_argument("--max-evals", type=int, default=20000)
    ap.add_argument("--out", type=Path, default=OUT_DIR)
    args = ap.parse_args(argv)
    if args.max_evals < 1:
        ap.error(f"--max-evals must be >= 1, got {args.max_evals}")
    args.out.mkdir(parents=True, exist_ok=True)
    for model in args.models:
        for k, start in enumerate(args.starts):
            path = args.out / f"{model}-{start}.json"
            if path.exists():
                print(f"{path} done; skipped")
                continue
            rec = search(model, start, seed=k, max_evals=args.max_evals)
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps(rec, indent=1) + "\n")
            tmp.replace(path)
            print(f"{model} {start}: {rec['jump_height']:.5f} m "
                  f"({100 * rec['fraction_of_optimum']:.2f} % of the optimum; start "
                  f"{100 * rec['start_jump_height'] / rec['optimum_jump_height']:.2f} %), "
                  f"{rec['evaluations']} evals, {rec['wall_s']:.0f} s")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
