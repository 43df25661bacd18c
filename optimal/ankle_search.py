"""A direct search that checks the three-phase optimum of AnkleJump-v0 independently.

CMA-ES (the ``cma`` package) over piecewise-constant excitations: ``NODES`` levels in [0, 1]
with free durations (log-parametrised), the switch times placed exactly inside the physics
steps, simulated by the pymunk jumper from the env's start to the apex.  It knows nothing of
the phases: a schedule may lift the heel and let it come back down (one start does just
that), or never reach the balance point.  Several starts per model: cold ones from random
means, one from a heel-lift-and-drop schedule, one warm from the three-phase excitation.

``python -m optimal.ankle_search --models A B C`` writes one record per start under
``runs/ankle_search/`` (resumed: finished starts are skipped) that ``optimal.ankle --solve``
reads into the shipped reference.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from envs.ankle.params import MODELS
from envs.ankle.simulator import AnkleSimulator

NODES = 24
T_MAX_S = 2.0
OUT_DIR = Path("runs/ankle_search")
STARTS = ("cold-0", "cold-1", "heel-drop", "fall-push", "warm", "polish", "robust")
FAIL = 0.5  # a run without a flight apex scores (highest H on the ground - standing) - FAIL


def step_inputs(levels, ends, dt: float, n_steps: int):
    """(u_before, u_after, t_switch) per physics step of a piecewise-constant excitation:
    ``levels[i]`` until ``ends[i]`` (s), the last level after.  A step sees its first switch
    exactly and the level after its last one."""
    t0 = np.arange(n_steps) * dt
    idx = np.searchsorted(ends, t0, side="right").clip(max=len(levels) - 1)
    u0 = np.asarray(levels)[idx]
    u1 = np.append(u0[1:], u0[-1])
    ts = np.full(n_steps, dt)
    for e in ends[::-1]:
        k = math.floor(e / dt)
        if 0 <= k < n_steps and e - k * dt > 0.0:
            ts[k] = e - k * dt
    ts[u0 == u1] = dt
    return u0, u1, ts


def decode(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Levels (clipped to [0, 1]) and switch times from a CMA-ES point."""
    levels = np.clip(x[:NODES], 0.0, 1.0)
    ends = np.cumsum(T_MAX_S / NODES * np.exp(np.clip(x[NODES:], -6.0, 3.0)))
    return levels, ends


def evaluate(sim: AnkleSimulator, x: np.ndarray, lean_deg: float) -> float:
    """Jump height of a point (m), or the penalty ``highest ground H - standing - FAIL``."""
    levels, ends = decode(x)
    n = round(T_MAX_S / sim.physics_dt)
    sim.reset(lean_deg)
    sim.record_log = False
    sim.run(*step_inputs(levels, ends, sim.physics_dt, n), n_steps=n)
    if sim.at_apex() and sim.failure is None:
        return sim.height_function() - sim.standing_com_height
    return sim.max_ground_height - sim.standing_com_height - FAIL


def start_point(name: str, model: str, rng: np.random.Generator) -> np.ndarray:
    """The initial mean of a start (see the module docstring)."""
    durations = np.zeros(NODES)  # equal durations, T_MAX_S / NODES each
    if name.startswith("cold"):
        return np.concatenate([rng.uniform(0.0, 1.0, NODES), durations])
    t = (np.arange(NODES) + 0.5) * T_MAX_S / NODES
    if name == "heel-drop":  # up on the toes for 0.2 s, down, relax, then full
        levels = np.where(t < 0.2, 1.0, np.where(t < 1.0, 0.0, 1.0))
        return np.concatenate([levels, durations])
    if name == "fall-push":
        return np.concatenate([np.where(t < 0.95, 0.0, 1.0), durations])
    if name in ("polish", "robust"):
        done = [json.loads(p.read_text()) for p in OUT_DIR.glob(f"{model}-*.json")]
        earlier = STARTS[: STARTS.index(name)]
        best = max((r for r in done if r["start"] in earlier), key=lambda r: r["jump_height"])
        ends = np.asarray(best["ends_s"])
        widths = np.diff(np.concatenate([[0.0], ends])) / (T_MAX_S / NODES)
        return np.concatenate([best["levels"], np.log(np.maximum(widths, 1e-6))])
    from optimal.reference import load_reference

    ref = load_reference("AnkleJump-v0", model)
    dt = ref.physics_dt
    levels = [ref.excitation(min(s, len(ref.excitation_physics) * dt - dt)) for s in t]
    return np.concatenate([levels, durations])


def search(model: str, name: str, seed: int, max_evals: int, lean_deg: float = 1.0) -> dict:
    import cma

    rng = np.random.default_rng(seed)
    sim = AnkleSimulator(model)
    fine = AnkleSimulator(model, sim.physics_dt / 2) if name == "robust" else None

    def score(x):
        h = evaluate(sim, x, lean_deg)
        return h if fine is None else min(h, evaluate(fine, x, lean_deg))

    x0 = start_point(name, model, rng)
    sigma = {"warm": 0.1, "polish": 0.05, "robust": 0.03}.get(name, 0.3)
    max_evals = {"polish": 2 * max_evals, "robust": max_evals // 2}.get(name, max_evals)
    # No flat-fitness or stagnation stop (plateaus of clipped levels); CMA-ES's other stop rules
    # still end a start early once it has converged.
    opts = {
        "seed": seed + 1,
        "maxfevals": max_evals,
        "verbose": -9,
        "tolfun": 1e-12,
        "tolflatfitness": 10**6,
        "tolstagnation": 10**6,
    }
    es = cma.CMAEvolutionStrategy(x0, sigma, opts)
    t0 = time.time()
    while not es.stop():
        xs = es.ask()
        es.tell(xs, [-score(np.asarray(x)) for x in xs])
    best = np.asarray(es.result.xbest)
    if score(x0) > score(best):  # CMA-ES never evaluates its mean: a polish keeps its start
        best = x0
    height = evaluate(sim, best, lean_deg)
    levels, ends = decode(best)
    return {
        "model": model,
        "start": name,
        "seed": seed,
        "jump_height": height,
        "lift_off_time": sim.lift_off_time,
        "heel_off_time": sim.heel_off_time,
        "heel_returns": heel_returns(sim, best, lean_deg),
        "evaluations": int(es.result.evaluations),
        "wall_s": time.time() - t0,
        "levels": levels.tolist(),
        "ends_s": ends.tolist(),
    }


def heel_returns(sim: AnkleSimulator, x: np.ndarray, lean_deg: float) -> int:
    """How often the heel of a schedule's run comes back down after lifting."""
    from envs.ankle.kernel import SAMPLE_DTYPE

    levels, ends = decode(x)
    n = round(T_MAX_S / sim.physics_dt)
    out = np.zeros(n, SAMPLE_DTYPE)
    sim.reset(lean_deg)
    done = sim.run(*step_inputs(levels, ends, sim.physics_dt, n), n_steps=n, out=out)
    flat = out["bodies"][:done, 0, 0] >= math.pi - math.radians(34.31) - 1e-4
    return int(np.sum(flat[1:] & ~flat[:-1]))


def search_each(models, starts, out: Path, run, describe) -> None:
    """``run(model, start, k)`` for each model and the k-th start, each record written
    atomically to ``out/<model>-<start>.json`` and described by ``describe(record)``; a start
    whose record exists is skipped, so a killed search resumes where it stopped."""
    out.mkdir(parents=True, exist_ok=True)
    for model in models:
        for k, start in enumerate(starts):
            path = out / f"{model}-{start}.json"
            if path.exists():
                print(f"{path} done; skipped")
                continue
            rec = run(model, start, k)
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps(rec, indent=1) + "\n")
            tmp.replace(path)
            print(describe(rec))


def summary(rec: dict) -> str:
    """One line on a finished start."""
    return (f"{rec['model']} {rec['start']}: {rec['jump_height']:.5f} m, "
            f"{rec['evaluations']} evals, {rec['wall_s']:.0f} s, heel returns "
            f"{rec['heel_returns']}")  # fmt: skip


def search_cli(argv, doc: str, search, summary, models, starts, max_evals: int, out: Path,
               known=None) -> int:  # fmt: skip
    """The command line of a search over models and named starts: ``search(model, start,
    seed, max_evals)`` per start (``search_each``), with ``--models``, ``--starts`` (among
    ``known``, default ``starts``), ``--max-evals`` and ``--out`` defaulting to the given
    values."""
    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    ap.add_argument("--models", nargs="+", default=list(models), choices=list(MODELS))
    ap.add_argument("--starts", nargs="+", default=list(starts), choices=list(known or starts))
    ap.add_argument("--max-evals", type=int, default=max_evals)
    ap.add_argument("--out", type=Path, default=out)
    args = ap.parse_args(argv)
    if args.max_evals < 1:
        ap.error(f"--max-evals must be >= 1, got {args.max_evals}")

    def run(model, start, k):
        return search(model, start, seed=k, max_evals=args.max_evals)

    search_each(args.models, args.starts, args.out, run, summary)
    return 0


def main(argv: list[str] | None = None) -> int:
    return search_cli(argv, __doc__, search, summary, "ABC", STARTS, 5000, OUT_DIR)


if __name__ == "__main__":
    raise SystemExit(main())
