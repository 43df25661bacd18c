"""The search for the multiphase optimum of JumpLand-v0: the propulsion's switch times and a
feedback law for flight and landing, whose excitations are the node solution.

    python -m optimal.landing_search [--seed 0] [--evals 2500] [--workers 2] [--resume]

Why a law and not the nodes themselves: the landing is unstable open loop.  Every node of a
landing that comes to rest moved by noise of standard deviation 0.002 (a 500th of the
excitation range) makes it fall (6 of 6 draws, in flight or in landing), so CMA-ES over the
512 nodes samples almost only falls: from low co-contraction it found no landing in 10.7k
evaluations, and from a landing it kept its start (docs/landing.md).  A law with 23
parameters lands and stays landed when its parameters move.  It is sampled once per node, so
the excitations it asks for *are* a node solution, which :func:`optimal.landing.episode`
replays bit for bit.

The law (from lift-off on), per joint j of ankle, knee and hip, an extension drive

    d_j = kp_j (q*_j - q_j) - kd_j dq_j            (+ kc (x_c - x*) + kv v_c at the ankle)

toward a target posture q* (one for flight, one for landing), with x_c, v_c the COM's
horizontal position over the foot's centre of mass and its speed; each muscle's excitation
is its bias plus the drives of the joints it extends, less those it flexes (the actions of
Pandy et al. 1990, Fig. 1: GAS also flexes the knee, RF flexes the hip, HAMS flexes the
knee), clipped to [0, 1].

The stages, each CMA-ES checkpointed every generation (``--resume`` continues any):

1. **drop**: the law alone until it lands JumpLand-v0's drop from 0.3 m;
2. **broad**: the propulsion (from the shipped squat optimum) and the law together, in steps
   of 45 ms of switch time and 15 % of each law range;
3. **polish**: the same from the broad stage's best in steps of 5 ms and 2 %.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from optimal import landing
from optimal.landing import RUNS

#           ankle knee hip: +1 extends the joint, -1 flexes it (Pandy et al. 1990, Fig. 1)
ACTIONS = np.array([
    [1, 0, 0],  # SOL
    [1, -1, 0],  # GAS
    [1, 0, 0],  # OPF
    [-1, 0, 0],  # TA
    [0, 1, 0],  # VAS
    [0, 1, -1],  # RF
    [0, -1, 1],  # HAMS
    [0, 0, 1],  # GMAX
], dtype=float)  # fmt: skip
# Each parameter's range (the search works in [0, 1] and maps to these): gains wide enough to
# saturate a muscle at 0.1 rad (kp 10) or 0.5 rad/s (kd 2); postures within the joint ranges.
RANGES = (
    [(0.0, 1.0)] * 8  # bias of each muscle
    + [(0.0, 10.0)] * 3  # kp (1/rad)
    + [(0.0, 2.0)] * 3  # kd (s/rad)
    + [(np.radians(80), np.radians(150)), (np.radians(60), np.radians(180)),
       (np.radians(60), np.radians(200))] * 2  # q* in flight, then in landing (rad)
    + [(-20.0, 20.0), (-5.0, 5.0), (-0.1, 0.1)]  # kc (1/m), kv (s/m), x* (m)
)  # fmt: skip
N_LAW = len(RANGES)


def law_parameters(z) -> dict:
    """The feedback law's parameters from the search's ``z`` in [0, 1]^N_LAW."""
    z = np.asarray(z, dtype=float)
    if z.shape != (N_LAW,):
        raise ValueError(f"expected {N_LAW} law parameters, got shape {z.shape}")
    lo, hi = np.array(RANGES).T
    p = lo + np.clip(z, 0.0, 1.0) * (hi - lo)
    return {"bias": p[:8], "kp": p[8:11], "kd": p[11:14], "q_flight": p[14:17],
            "q_landing": p[17:20], "kc": p[20], "kv": p[21], "x_target": p[22]}  # fmt: skip


def excitation(law: dict, phase: str, sim) -> np.ndarray:
    """The law's excitations (8,) at the simulator's present state."""
    q, dq = sim.joint_angles, sim.joint_velocities
    drive = law["kp"] * (law[f"q_{phase}"] - q) - law["kd"] * dq
    x_c = sim.com[0] - sim.pos[0, 0]
    drive[0] += law["kc"] * (x_c - law["x_target"]) + law["kv"] * sim.com_velocity[0]
    return np.clip(law["bias"] + ACTIONS @ drive, 0.0, 1.0)


DROP_HEIGHT_M = 0.3  # the law's first task: land JumpLand-v0's default drop
# The stages' steps (propulsion switch-time parameter, law parameter; both in [0, 1]):
# broad 0.03 (45 ms) and 0.15 of a range, polish 0.0033 (5 ms) and 0.02.
STAGE_STDS = {"broad": (0.03, 0.15), "polish": (0.0033, 0.02)}


def episode(z) -> dict:
    """The JumpLand-v0 jump under ``z``: the propulsion parameters, then the law (``"x"``:
    the episode as parameters of the node problem)."""
    p, law = z[: landing.PROPULSION_PARAMS], law_parameters(z[landing.PROPULSION_PARAMS :])
    return landing.rollout(p, lambda phase, i, sim: excitation(law, phase, sim))


def objective(z, effort_weight: float = 0.0) -> float:
    """-score of ``z`` (CMA-ES minimises), less ``effort_weight`` (m/s) x the effort."""
    out = episode(np.asarray(z))
    return -out["score"] + effort_weight * out.get("effort", 0.0)


def drop(z) -> dict:
    """The law of ``z`` landing a drop from DROP_HEIGHT_M, sampled once per node as in the
    jump; scored as the jump's landing is (0 at rest)."""
    env, law = landing.process_env(), law_parameters(z)
    env.reset(seed=0, options={"start": "drop", "drop_height": DROP_HEIGHT_M})
    sim, k, up, per_node = env.sim, 0, 0.0, round(landing.NODE_S / landing.CONTROL_DT_S)
    while True:
        if k % per_node == 0:
            u = excitation(law, "flight" if sim.touch_down_time is None else "landing", sim)
        *_, term, trunc, info = env.step(u)
        k += 1
        if sim.touch_down_time is not None:
            up += landing.standing_measure(sim) * landing.CONTROL_DT_S
        if term or trunc:
            break
    score = 0.0 if info["landed"] else -1.0 + 0.5 * min(up / landing.STAY_UP_S, 1.0)
    return {"score": score, "end": info["end"], "time": info["time"]}


def drop_objective(z) -> float:
    return -drop(np.asarray(z))["score"]


def solve(runs: Path, evals: int, workers: int, seed: int = 0, log=print) -> dict:
    """The three stages (``evals`` evaluations each at most), resumed from their checkpoints
    ``runs/search-SEED-<stage>.ckpt``."""
    import cma

    opts = {"bounds": [0.0, 1.0], "seed": seed + 1, "verbose": -9, "tolflatfitness": 50}
    ckpt = lambda stage: runs / f"search-{seed}-{stage}.ckpt"  # noqa: E731
    es = landing.cma_search(
        ckpt("drop"),
        lambda: cma.CMAEvolutionStrategy(np.full(N_LAW, 0.5), 0.25, {**opts, "ftarget": -0.0}),
        drop_objective, evals, workers, log,
    )  # fmt: skip
    log(f"the drop: {drop(es.result.xbest)} after {es.evaluations} evaluations")
    z, total = np.r_[landing.shipped_propulsion(), es.result.xbest], es.evaluations
    for stage, (p_std, law_std) in STAGE_STDS.items():
        stds = np.r_[np.full(landing.PROPULSION_PARAMS, p_std), np.full(N_LAW, law_std)]
        es = landing.cma_search(
            ckpt(stage),
            lambda z=z, stds=stds: cma.CMAEvolutionStrategy(z, 1.0, {**opts, "CMA_stds": stds}),
            objective, evals, workers, log,
        )  # fmt: skip
        better = es.result.fbest < objective(z)
        z, total = (es.result.xbest if better else z), total + es.evaluations
        log(f"{stage}: score {-objective(z):+.4f} after {es.evaluations} evaluations")
    best = episode(z)
    return {**best, "z": z, "evaluations": total, "seed": seed}


def solve_with_effort(runs: Path, start: Path, weight: float, evals: int, workers: int,
                      seed: int = 0) -> dict:  # fmt: skip
    """The polish stage from the search result ``start`` with Spägele et al.'s effort term
    (their Lagrange term, the integral of u^2) added at ``weight`` m of score a unit."""
    import functools
    import json

    import cma

    z0 = np.asarray(json.loads(start.read_text())["z"], dtype=float)
    p_std, law_std = STAGE_STDS["polish"]
    stds = np.r_[np.full(landing.PROPULSION_PARAMS, p_std), np.full(N_LAW, law_std)]
    opts = {"bounds": [0.0, 1.0], "seed": seed + 1, "verbose": -9, "tolflatfitness": 50,
            "CMA_stds": stds}  # fmt: skip
    es = landing.cma_search(
        runs / f"effort-{seed}.ckpt", lambda: cma.CMAEvolutionStrategy(z0, 1.0, opts),
        functools.partial(objective, effort_weight=weight), evals, workers,
    )  # fmt: skip
    best = episode(es.result.xbest)
    return {**best, "z": es.result.xbest, "evaluations": es.evaluations, "seed": seed,
            "effort_weight": weight}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Search for the multiphase optimum of JumpLand-v0.")
    ap.add_argument("--evals", type=int, default=2500, help="budget of each stage")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--runs", type=Path, default=RUNS, help="checkpoints and results")
    ap.add_argument("--resume", action="store_true", help="continue the checkpoints")
    ap.add_argument("--effort", type=float, help="polish search-SEED.json with this weight "
                    "(m per s) on Spägele's effort term instead")  # fmt: skip
    args = ap.parse_args(argv)
    if args.effort is not None:
        best = solve_with_effort(args.runs, args.runs / f"search-{args.seed}.json",
                                 args.effort, args.evals, args.workers, args.seed)  # fmt: skip
        landing.write_result(args.runs / f"effort-{args.seed}.json", best)
        print({k: v for k, v in best.items() if k not in ("x", "z")})
        return 0
    if any(args.runs.glob(f"search-{args.seed}-*.ckpt")) and not args.resume:
        print(f"error: checkpoints of seed {args.seed} exist in {args.runs}; pass --resume")
        return 2
    args.runs.mkdir(parents=True, exist_ok=True)
    best = solve(args.runs, args.evals, args.workers, args.seed)
    landing.write_result(args.runs / f"search-{args.seed}.json", best)
    print({k: v for k, v in best.items() if k not in ("x", "z")})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
