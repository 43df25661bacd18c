"""The multiphase optimum of JumpLand-v0: the shipped propulsion, then flight and landing nodes.

    python -m optimal.landing --evals 20000 [--workers 2] [--resume]
    python -m optimal.landing --constant 0.1 0.5 1.0   # co-contraction held from lift-off

The problem of Spägele, Kistner & Gollhofer (1999) on our jumper, phase by phase:

* **propulsion**: the shipped squat optimum (``optimal/reference/Jump-v0-squat.json``) as
  JumpLand-v0 sees it, each control step holding the schedule's mean excitation;
* **flight**: from lift-off, ``FLIGHT_NODES`` piecewise-constant excitations of the eight
  muscles, ``NODE_S`` each;
* **landing**: from the first control step after touch-down, ``LANDING_NODES`` more; the
  touch-down time is free (the flight decides it), and the landing nodes start there.

The score is JumpLand-v0's return with its default penalty (the height kept only if the
jumper comes to rest standing).  A failed landing scores below any landing that comes to
rest: its return (the height forfeited) less 1 m, plus up to 0.5 m for how high the hip
stayed over the first ``STAY_UP_S`` after touch-down (0 at the collapse height, 1 standing),
a continuous measure the search can climb towards standing (the time it stayed up alone
was flat: CMA-ES stopped on equal scores after 2.5k evaluations).  Sep-CMA-ES (``cma``, diagonal
covariance: 512 parameters) checkpoints every generation to ``--checkpoint``.
"""

from __future__ import annotations

import argparse
import pickle
import time
from pathlib import Path

import numpy as np

from envs.jumper.muscle_params import N_MUSCLES

CONTROL_DT_S = 0.005  # the env's control step: nodes of NODE_S are whole steps
NODE_S = 0.025  # the issue's: nodes of at most 25 ms
FLIGHT_NODES = 24  # 0.6 s: the shipped optimum flies 0.55 s
LANDING_NODES = 40  # 1.0 s from touch-down
N_PARAMS = N_MUSCLES * (FLIGHT_NODES + LANDING_NODES)
STAY_UP_S = 2.0  # a failed landing's credit for standing is counted over this long
_ENV: dict = {}


def _env():
    """This process's JumpLand-v0 (made on first use)."""
    if "env" not in _ENV:
        import gymnasium as gym

        import envs  # noqa: F401

        _ENV["env"] = gym.make(
            "JumpLand-v0", control_dt=CONTROL_DT_S, max_episode_steps=-1
        ).unwrapped
    return _ENV["env"]


def _propulsion(k: int) -> np.ndarray:
    """The shipped squat optimum's excitation held over control step ``k`` (computed once per
    step and kept: every evaluation flies the same propulsion)."""
    held = _ENV.setdefault("propulsion", [])
    if "ref" not in _ENV:
        from optimal.reference import load_reference

        _ENV["ref"] = load_reference("Jump-v0", "squat")
    while len(held) <= k:
        held.append(_ENV["ref"].held_excitation(len(held) * CONTROL_DT_S, CONTROL_DT_S))
    return held[k]


def nodes(x) -> tuple[np.ndarray, np.ndarray]:
    """The flight (FLIGHT_NODES, 8) and landing (LANDING_NODES, 8) excitations of ``x``."""
    if np.size(x) != N_PARAMS:
        raise ValueError(f"expected {N_PARAMS} parameters, got {np.size(x)}")
    u = np.clip(np.asarray(x, dtype=float), 0.0, 1.0).reshape(-1, N_MUSCLES)
    return u[:FLIGHT_NODES], u[FLIGHT_NODES:]


def episode(x) -> dict:
    """One JumpLand-v0 episode under the propulsion and the nodes of ``x``."""
    env = _env()
    flight, landing = nodes(x)
    per_node = round(NODE_S / CONTROL_DT_S)
    env.reset(seed=0)
    sim, ret, k, lift, touch, up = env.sim, 0.0, 0, None, None, 0.0
    while True:
        if sim.lift_off_time is None:
            u = _propulsion(k)
        elif sim.touch_down_time is None:
            lift = k if lift is None else lift
            u = flight[min((k - lift) // per_node, FLIGHT_NODES - 1)]
        else:
            touch = k if touch is None else touch
            u = landing[min((k - touch) // per_node, LANDING_NODES - 1)]
        _, r, term, trunc, info = env.step(u)
        ret += r
        k += 1
        if touch is not None and (k - touch) * CONTROL_DT_S <= STAY_UP_S:
            up += _standing(sim) * CONTROL_DT_S
        if term or trunc:
            break
    score = ret if info["landed"] else ret - 1.0 + 0.5 * up / STAY_UP_S
    return {"score": score, "return": ret, "end": info["end"], "time": info["time"],
            "touch_down_time": info["touch_down_time"], "time_to_rest": info["time_to_rest"],
            "landing_grf_peak_bw": info["landing_grf_peak_bw"],
            "jump_height": info["jump_height"]}  # fmt: skip


def _standing(sim) -> float:
    """How far up the hip is, 0 at the collapse height to 1 standing upright."""
    from envs.jumper.simulator import COLLAPSE_HIP_HEIGHT_M

    rec, bp = sim.body_records, sim.body_params
    hip = rec[3, 2] - bp.com_from_distal_m[3] * np.sin(rec[3, 0])
    top = sum(bp.length_m[:3]) - bp.length_m[0] * (1 - np.sin(bp.foot_flat_theta1_rad))
    return float(np.clip((hip - COLLAPSE_HIP_HEIGHT_M) / (top - COLLAPSE_HIP_HEIGHT_M), 0, 1))


def objective(x) -> float:
    """-score of ``x`` (CMA-ES minimises)."""
    return -episode(x)["score"]


def solve(checkpoint: Path, evals: int, workers: int, seed: int = 0, log=print) -> dict:
    """Sep-CMA-ES from low co-contraction, resumed from ``checkpoint`` if it exists."""
    import cma

    from optimal.engine import process_pool

    if checkpoint.exists():
        with open(checkpoint, "rb") as fh:
            state = pickle.load(fh)
    else:
        opts = {"bounds": [0.0, 1.0], "seed": seed + 1, "CMA_diagonal": True, "verbose": -9,
                "tolflatfitness": 50}  # fmt: skip
        state = {"es": cma.CMAEvolutionStrategy(np.full(N_PARAMS, 0.2), 0.2, opts), "evals": 0}
    es = state["es"]
    t0 = time.time()
    with process_pool(workers) as engine:
        while state["evals"] < evals and not es.stop():
            xs = es.ask()
            es.tell(xs, engine.map(objective, xs))
            state["evals"] += len(xs)
            tmp = checkpoint.with_suffix(".tmp")
            with open(tmp, "wb") as fh:
                pickle.dump(state, fh)
            tmp.replace(checkpoint)
            if es.countiter % 10 == 0:
                log(f"evals {state['evals']:6d}  best score {-es.result.fbest:+.4f}  "
                    f"{time.time() - t0:6.0f} s")  # fmt: skip
    best = episode(es.result.xbest)
    return {"x": [float(v) for v in es.result.xbest], "evaluations": state["evals"], **best}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="The multiphase optimum of JumpLand-v0.")
    ap.add_argument("--evals", type=int, default=20000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--checkpoint", type=Path, default=Path("runs/landing/cma.ckpt"))
    ap.add_argument("--resume", action="store_true", help="continue the checkpoint")
    ap.add_argument(
        "--constant", nargs="+", type=float, help="only score every node at these levels"
    )
    args = ap.parse_args(argv)
    if args.constant:
        for level in args.constant:
            out = episode(np.full(N_PARAMS, level))
            print(f"all nodes {level:g}: " + ", ".join(f"{k} {v}" for k, v in out.items()))
        return 0
    if args.checkpoint.exists() and not args.resume:
        print(f"error: {args.checkpoint} exists; pass --resume to continue it")
        return 2
    args.checkpoint.parent.mkdir(parents=True, exist_ok=True)
    best = solve(args.checkpoint, args.evals, args.workers, args.seed)
    print({k: v for k, v in best.items() if k != "x"})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
