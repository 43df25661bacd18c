"""Bang-bang excitations that maximise the jump height of Jump-v0 (Pandy et al. 1990).

Pandy et al. (1990) showed that the optimal excitations of their jumper are bang-bang (0 or 1)
and solved for the switch times.  This command does the same on our simulator, the simulation
core of Jump-v0 (:func:`envs.jumper.sim.simulate`), so the reference and the environment agree
by construction: the problem is in :mod:`optimal.switch_times`, the solver in
:mod:`optimal.solver`.

    python -m optimal.bangbang --posture squat [--starts 8] [--seed 0] [--workers 2]
        [--engine ray [--address auto] | --engine processes]

writes ``optimal/reference/Jump-v0-<posture>.json`` (one file per posture); ``--resume``
continues an interrupted solve from its checkpoint.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import platform
import time
from pathlib import Path

import numpy as np

from envs.jumper.muscle_params import MUSCLES
from envs.jumper.posture import POSTURES_DEG
from envs.jumper.schedule import SwitchSchedule
from envs.jumper.sim import simulate
from optimal.reference import (
    ENV_ID,
    ENV_VERSION,
    Reference,
    load_reference,
    reference_path,
    trajectory_figures,
    trimmed_switches,
)
from optimal.solver import SolverSettings, SolveState, StartResult, load_checkpoint, solve
from optimal.switch_times import objective, params_to_schedule, schedule_to_params

# Checkpoints pickled before the solver had its own module find these classes here.
PICKLED_HERE_BEFORE = (SolverSettings, SolveState, StartResult)


def write_reference(state: SolveState, path: Path | None = None) -> Reference:
    best = state.polished or max(state.done, key=lambda r: r.jump_height)
    schedule = params_to_schedule(np.asarray(best.x), 2)
    tr = simulate(schedule, posture=state.settings.posture, physics_dt=state.settings.physics_dt)
    figs = trajectory_figures(tr)
    switches = trimmed_switches(schedule, tr.lift_off_time)
    # Trimming must not change the jump (checked, not assumed).
    check = simulate(
        SwitchSchedule.from_lists(switches),
        posture=state.settings.posture,
        physics_dt=state.settings.physics_dt,
        record=False,
    )
    figs["jump_height"] = float(check.jump_height)
    data = {
        "env_id": ENV_ID,
        "env_version": ENV_VERSION,
        "posture": state.settings.posture,
        "muscles": list(MUSCLES),
        "switches": switches,
        "jump_height": figs["jump_height"],
        "lift_off_time": figs["lift_off_time"],
        "peak_vertical_grf_bw": figs["peak_vertical_grf_bw"],
        "peak_horizontal_grf_bw": figs["peak_horizontal_grf_bw"],
        "physics_dt": state.settings.physics_dt,
        "solver": {
            **state.settings.__dict__,
            "method": "CMA-ES (1 interval) -> CMA-ES (2 intervals) -> Powell, per start; "
            "Powell rounds of the best starts until converged",
            "evaluations": state.evaluations,
            "starts_jump_height_m": [r.jump_height for r in state.done],
            # each start's end point (optimal.switch_times parameters, 2 intervals), so that
            # the verification can show the local optima the starts found
            "starts_x": [list(map(float, r.x)) for r in state.done],
            "polished_jump_height_m": {str(r.seed): r.jump_height for r in state.polished_all},
            "starts_wall_time_s": [r.wall_time_s for r in state.done],
            "machine": f"{platform.machine()} {platform.processor()}".strip(),
        },
    }
    path = path or reference_path(ENV_ID, state.settings.posture)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")  # checked before it replaces the old file
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    load_reference(path=tmp)
    tmp.replace(path)
    return load_reference(path=path)


def _parser() -> argparse.ArgumentParser:
    d = SolverSettings()  # the defaults: the settings of the shipped references
    ap = argparse.ArgumentParser(description="Solve for the bang-bang optimum of Jump-v0.")
    ap.add_argument("--posture", default=d.posture, choices=sorted(POSTURES_DEG))
    ap.add_argument("--starts", type=int, default=d.starts)
    ap.add_argument("--seed", type=int, default=d.seed)
    ap.add_argument("--workers", type=int, default=d.workers)
    ap.add_argument("--cma-evals", type=int, default=d.cma_evals_1, help="per CMA-ES phase")
    ap.add_argument("--powell-evals", type=int, default=d.powell_evals)
    ap.add_argument(
        "--polish-evals", type=int, default=d.polish_evals, help="per final Powell round"
    )
    ap.add_argument(
        "--polish-top", type=int, default=d.polish_top, help="best starts polished at the end"
    )
    ap.add_argument(
        "--polish-rounds", type=int, default=d.polish_rounds, help="Powell rounds per polish"
    )
    ap.add_argument(
        "--polish-tol",
        type=float,
        default=d.polish_tol,
        help="a polish has converged when a round gains less (relative)",
    )
    ap.add_argument(
        "--needle-rounds",
        type=int,
        default=None,
        help=f"needle flips (each then polished) after the polish (default {d.needle_rounds}); "
        "with --resume it replaces the checkpoint's value",
    )
    ap.add_argument("--checkpoint", type=Path, default=None)
    ap.add_argument("--resume", action="store_true")
    ap.add_argument(
        "--repolish",
        action="store_true",
        help="with --resume: polish the previous optimum again (--polish-evals)",
    )
    ap.add_argument(
        "--warm-start",
        type=Path,
        default=None,
        help="a reference JSON (e.g. the optimum before a model change) whose schedule, "
        "simulated on the current model, joins the final polish as a candidate",
    )
    ap.add_argument("--out", type=Path, default=None, help="reference JSON to write")
    ap.add_argument(
        "--engine",
        choices=["ray", "processes"],
        default="ray",
        help="where the evaluations run: Ray tasks (embedded on --workers CPUs, or the "
        "cluster at --address) or a local process pool",
    )
    ap.add_argument("--address", default=None, help="with --engine ray: a running cluster")
    return ap


def _warm_start(path: Path | None, posture: str) -> StartResult | None:
    """The schedule of the reference at ``path`` as a polish candidate, with its height on the
    current model (seed -1: not one of the solve's starts)."""
    if path is None:
        return None
    ref = load_reference(ENV_ID, posture, path=path)
    x = schedule_to_params(ref.schedule, 2)
    h = -objective((x, 2, posture))  # the objective is the negative height
    print(f"warm start {path}: {ref.jump_height * 100:.3f} cm when made, {h * 100:.3f} cm now")
    return StartResult(-1, [float(v) for v in x], float(h), 1, 0.0)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    settings = SolverSettings(
        posture=args.posture,
        starts=args.starts,
        seed=args.seed,
        workers=args.workers,
        cma_evals_1=args.cma_evals,
        cma_evals_2=args.cma_evals,
        powell_evals=args.powell_evals,
        polish_evals=args.polish_evals,
        polish_top=args.polish_top,
        polish_rounds=args.polish_rounds,
        needle_rounds=(
            SolverSettings().needle_rounds if args.needle_rounds is None else args.needle_rounds
        ),
        polish_tol=args.polish_tol,
    )
    ckpt = args.checkpoint or Path("runs/bangbang") / f"{args.posture}.ckpt"
    ckpt.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    evals0 = load_checkpoint(ckpt).evaluations if args.resume and ckpt.exists() else 0
    if args.engine == "ray":
        from optimal.engine import RayEngine, ray_session

        session = ray_session(args.address, args.workers)
    else:
        session = contextlib.nullcontext(None)
    with session as cpus:
        state = solve(
            settings,
            ckpt,
            resume=args.resume,
            repolish=args.repolish,
            needle_rounds=args.needle_rounds,
            log=lambda s: print(f"[{time.time() - t0:7.1f} s] {s}", flush=True),
            warm_start=_warm_start(args.warm_start, args.posture),
            engine=RayEngine(cpus) if cpus else None,
        )
    wall = time.time() - t0
    ref = write_reference(state, args.out)
    print(
        f"evaluations {state.evaluations} in all, {state.evaluations - evals0} in {wall:.0f} s "
        f"this run ({(state.evaluations - evals0) / max(wall, 1e-9):.1f} per s, "
        f"{settings.workers} workers)"
    )
    print(
        f"best jump height {ref.jump_height * 100:.2f} cm, lift-off {ref.lift_off_time:.3f} s,"
        f" peak GRF {ref.peak_vertical_grf_bw:.2f} BW (10 ms mean) -> {ref.path}"
    )
    heights = sorted((r.jump_height for r in state.done), reverse=True)
    print("starts (cm):", " ".join(f"{h * 100:.2f}" for h in heights))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
