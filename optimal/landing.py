"""The multiphase problem of JumpLand-v0: propulsion, flight and landing as one.

    python -m optimal.landing --constant 0.1 0.5 1.0  # co-contraction held from lift-off

(the search is :mod:`optimal.landing_search`, the shipped optimum
:mod:`optimal.landing_reference`).

The problem of Spägele, Kistner & Gollhofer (1999) on our jumper, phase by phase:

* **propulsion**: a bang-bang schedule in the parameters of the Jump-v0 solver
  (:mod:`optimal.switch_times`, two on-intervals a muscle: ``PROPULSION_PARAMS``), started at
  the shipped squat optimum (``optimal/reference/Jump-v0-squat.json``).  Each control step holds
  the fraction of the step each muscle is on.  The propulsion is free, as in Spägele's problem,
  because the shipped optimum cannot be landed: it lifts off with 17 kg m^2/s of backward
  angular momentum about the COM, which turns the trunk 54 deg back in flight (82 -> 136 deg
  from the horizontal), and with it held fixed no search found a landing (docs/landing.md);
* **flight**: from lift-off, ``FLIGHT_NODES`` piecewise-constant excitations of the eight
  muscles, ``NODE_S`` each;
* **landing**: from the first control step after touch-down, ``LANDING_NODES`` more; the
  touch-down time is free (the flight decides it), and the landing nodes start there.

The score is JumpLand-v0's return with its default penalty (the height kept only if the
jumper comes to rest standing).  A failed landing scores below any landing that comes to
rest: -1 m, plus up to 0.5 m for how high the hip stayed over the first ``STAY_UP_S`` after
touch-down (0 at the collapse height, 1 standing) and half the jump's rise, continuous
measures the search can climb (the time it stayed up alone was flat: CMA-ES stopped on equal
scores after 2.5k evaluations).
"""

from __future__ import annotations

import argparse
import pickle
import time
from pathlib import Path

import numpy as np

from envs.jumper.muscle_params import MUSCLES, N_MUSCLES
from optimal.switch_times import T_MAX_S, params_to_schedule

CONTROL_DT_S = 0.005  # the env's control step: nodes of NODE_S are whole steps
NODE_S = 0.025  # the issue's: nodes of at most 25 ms
FLIGHT_NODES = 24  # 0.6 s: the shipped optimum flies 0.55 s
LANDING_NODES = 40  # 1.0 s from touch-down
INTERVALS = 2  # on-intervals a muscle in the propulsion, as the Jump-v0 solver's
PROPULSION_PARAMS = 2 * INTERVALS * N_MUSCLES
N_NODE_PARAMS = N_MUSCLES * (FLIGHT_NODES + LANDING_NODES)
N_PARAMS = PROPULSION_PARAMS + N_NODE_PARAMS
RUNS = Path("runs/landing")  # the searches' checkpoints and results
STAY_UP_S = 2.0  # a failed landing's credit for standing is counted over this long
NO_LIFT_OFF_SCORE = -2.0  # below every failed landing
_ENV: dict = {}


def process_env():
    """This process's JumpLand-v0 (made on first use)."""
    if "env" not in _ENV:
        import gymnasium as gym

        import envs  # noqa: F401

        _ENV["env"] = gym.make(
            "JumpLand-v0", control_dt=CONTROL_DT_S, max_episode_steps=-1
        ).unwrapped
    return _ENV["env"]


def shipped_propulsion() -> np.ndarray:
    """The shipped squat optimum as propulsion parameters (PROPULSION_PARAMS,)."""
    from optimal.reference import load_reference
    from optimal.switch_times import schedule_to_params

    return schedule_to_params(load_reference("Jump-v0", "squat").schedule, INTERVALS)


def held_propulsion(p) -> np.ndarray:
    """The excitations (steps, 8) each control step up to T_MAX_S holds under the schedule of
    the propulsion parameters ``p``: the fraction of the step each muscle is on."""
    schedule = params_to_schedule(p, INTERVALS)
    edges = np.arange(round(T_MAX_S / CONTROL_DT_S) + 1) * CONTROL_DT_S
    held = np.zeros((len(edges) - 1, N_MUSCLES))
    for m, name in enumerate(MUSCLES):
        for t_on, t_off in schedule.intervals.get(name, ()):
            overlap = np.minimum(edges[1:], t_off) - np.maximum(edges[:-1], t_on)
            held[:, m] += np.clip(overlap, 0.0, None) / CONTROL_DT_S
    return np.clip(held, 0.0, 1.0)


def split(x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The propulsion parameters, flight (FLIGHT_NODES, 8) and landing (LANDING_NODES, 8)
    excitations of ``x``."""
    if np.size(x) != N_PARAMS:
        raise ValueError(f"expected {N_PARAMS} parameters, got {np.size(x)}")
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    u = x[PROPULSION_PARAMS:].reshape(-1, N_MUSCLES)
    return x[:PROPULSION_PARAMS], u[:FLIGHT_NODES], u[FLIGHT_NODES:]


def episode(x, trace: list | None = None, env=None) -> dict:
    """One JumpLand-v0 episode under the propulsion and the nodes of ``x`` (``trace`` and
    ``env``: see :func:`rollout`)."""
    p, flight, landing = split(x)
    choose = lambda phase, i, sim: (flight if phase == "flight" else landing)[i]  # noqa: E731
    return rollout(p, choose, trace, env)


def rollout(p, node, trace: list | None = None, env=None) -> dict:
    """One JumpLand-v0 episode: the propulsion of parameters ``p``, then ``node(phase, i,
    sim)``'s excitation (8,) held over node ``i`` of ``phase`` ("flight" from lift-off,
    "landing" from touch-down), asked once per node at its first step; past the last node of a
    phase its last is held.  The parameters are returned as ``"x"``, so ``episode(out["x"])``
    replays the same episode bit for bit.
    ``"effort"`` is the integral of the summed squared excitations from lift-off on (s), the
    Lagrange term of Spägele et al.'s cost.  ``trace``, if given, gets one dict a control step:
    its start time, phase, excitations held and the activations at its end (and the frame,
    if ``env``, a JumpLand-v0 of ``CONTROL_DT_S`` to use instead of this process's, renders
    ``rgb_array``)."""
    env = process_env() if env is None else env.unwrapped
    held = held_propulsion(p)
    per_node = round(NODE_S / CONTROL_DT_S)
    counts = {"flight": FLIGHT_NODES, "landing": LANDING_NODES}
    asked = {"flight": [], "landing": []}
    env.reset(seed=0)
    sim, ret, k, start, up, effort = env.sim, 0.0, 0, {}, 0.0, 0.0
    while True:
        if sim.lift_off_time is None:
            if k >= len(held):
                return {"score": NO_LIFT_OFF_SCORE, "end": "no lift-off", "x": _params(p, asked)}
            u = held[k]
        else:
            phase = "flight" if sim.touch_down_time is None else "landing"
            i = min((k - start.setdefault(phase, k)) // per_node, counts[phase] - 1)
            if len(asked[phase]) <= i:
                asked[phase].append(np.clip(np.asarray(node(phase, i, sim), float), 0, 1))
            u = asked[phase][i]
            effort += float(u @ u) * CONTROL_DT_S
        t = sim.time
        obs, r, term, trunc, info = env.step(u)
        if trace is not None:
            trace.append({"time": t, "phase": info["phase"], "excitation": np.array(u),
                          "activation": obs[8:16].copy()})  # fmt: skip
            if env.render_mode == "rgb_array":
                trace[-1]["frame"] = env.render()
        ret += r
        k += 1
        if "landing" in start and (k - start["landing"]) * CONTROL_DT_S <= STAY_UP_S:
            up += standing_measure(sim) * CONTROL_DT_S
        if term or trunc:
            break
    rise = sim.flights[0][1] - sim.initial_com[1] if sim.flights else 0.0
    score = ret if info["landed"] else -1.0 + 0.5 * up / STAY_UP_S + 0.5 * rise
    return {"score": score, "return": ret, "end": info["end"], "time": info["time"],
            "touch_down_time": info["touch_down_time"], "time_to_rest": info["time_to_rest"],
            "landing_grf_peak_bw": info["landing_grf_peak_bw"],
            "jump_height": info["jump_height"], "jump_height_kept": info["jump_height_kept"],
            "lift_off_time": sim.lift_off_time,
            "effort": effort, "x": _params(p, asked)}  # fmt: skip


def _params(p, asked: dict) -> np.ndarray:
    """A rollout's propulsion and the nodes it asked for as parameters (a node never reached
    holds the last asked, or 0 in a phase never reached)."""
    rows = [np.clip(np.asarray(p, dtype=float), 0.0, 1.0)]
    for phase, count in (("flight", FLIGHT_NODES), ("landing", LANDING_NODES)):
        got = asked[phase] or [np.zeros(N_MUSCLES)]
        rows += got + [got[-1]] * (count - len(got))
    return np.concatenate(rows)


def standing_measure(sim) -> float:
    """How far up the hip is, 0 at the collapse height to 1 standing upright."""
    from envs.jumper.simulator import COLLAPSE_HIP_HEIGHT_M

    rec, bp = sim.body_records, sim.body_params
    hip = rec[3, 2] - bp.com_from_distal_m[3] * np.sin(rec[3, 0])
    top = sum(bp.length_m[:3]) - bp.length_m[0] * (1 - np.sin(bp.foot_flat_theta1_rad))
    return float(np.clip((hip - COLLAPSE_HIP_HEIGHT_M) / (top - COLLAPSE_HIP_HEIGHT_M), 0, 1))


def save_checkpoint(path: Path, state: dict) -> None:
    """Write ``state`` to ``path`` through a temporary file (a kill leaves the last whole)."""
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as fh:
        pickle.dump(state, fh)
    tmp.replace(path)


def cma_search(checkpoint: Path, new_es, objective, evals: int, workers: int, log=print):
    """Run the CMA-ES ``new_es()`` on ``objective`` (minimised) to ``evals`` evaluations on a
    process pool, resumed from ``checkpoint`` if it exists and saved there every generation;
    returns the strategy."""
    from optimal.engine import process_pool

    if checkpoint.exists():
        with open(checkpoint, "rb") as fh:
            state = pickle.load(fh)
    else:
        state = {"es": new_es(), "evals": 0}
    es = state["es"]
    t0 = time.time()
    with process_pool(workers) as engine:
        while state["evals"] < evals and not es.stop():
            xs = es.ask()
            es.tell(xs, engine.map(objective, xs))
            state["evals"] += len(xs)
            save_checkpoint(checkpoint, state)
            if es.countiter % 10 == 0:
                log(f"evals {state['evals']:6d}  best score {-es.result.fbest:+.4f}  "
                    f"{time.time() - t0:6.0f} s")  # fmt: skip
    es.evaluations = state["evals"]
    return es


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="The multiphase problem of JumpLand-v0.")
    ap.add_argument(
        "--constant", nargs="+", type=float, required=True,
        help="score the shipped propulsion with every node held at these levels",
    )  # fmt: skip
    args = ap.parse_args(argv)
    for level in args.constant:
        out = episode(np.r_[shipped_propulsion(), np.full(N_NODE_PARAMS, level)])
        out.pop("x")
        print(f"all nodes {level:g}: " + ", ".join(f"{k} {v}" for k, v in out.items()))
    return 0


def write_result(path: Path, result: dict) -> None:
    """A search's best as JSON (its parameters as ``"x"``)."""
    import json

    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({k: (list(map(float, v)) if k in ("x", "z") else v)
                                for k, v in result.items()}, indent=1))  # fmt: skip


if __name__ == "__main__":
    raise SystemExit(main())
