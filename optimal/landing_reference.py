"""The shipped multiphase optimum of JumpLand-v0 (``optimal/reference/JumpLand-v0-squat.json``):
its checks, Spägele's three findings measured on it, and the file.

    python -m optimal.landing_reference --write   # from the searches' results in runs/landing
    python -m optimal.landing_reference           # replay and print the shipped figures

The checks, in the style of the Jump-v0 references (``optimal.verify``):

* **multi-start agreement**: the searches of other CMA-ES seeds
  (``python -m optimal.landing_search --seed N``) and how far their scores fall from the best;
* **perturbations** of the search's variables: every propulsion switch time before lift-off
  moved by +-2, +-5, +-10 ms and every law parameter by +-0.02 of its range, the law
  re-sampled (closed loop): how many raise the score and the best perturbed score;
* **open-loop sensitivity**: the nodes replayed with noise of standard deviation 0.002
  (``OPEN_LOOP_NOISE``) added: how many of ``OPEN_LOOP_DRAWS`` still land;
* **replay**: the file's parameters replayed in JumpLand-v0 give its figures bit for bit.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from envs.jumper.muscle_params import MUSCLES
from optimal import landing, landing_search
from optimal.reference import REFERENCE_DIR
from optimal.switch_times import T_MAX_S
from optimal.verify import PERTURBATIONS_S as SWITCH_SHIFTS_S  # +-2, 5, 10 ms, as Jump-v0's

PATH = REFERENCE_DIR / "JumpLand-v0-squat.json"
FIGURES = ("score", "return", "jump_height", "jump_height_kept", "landing_grf_peak_bw",
           "time_to_rest", "effort", "touch_down_time", "lift_off_time", "end")  # fmt: skip
LAW_SHIFT = 0.02  # of a law parameter's range: the polish stage's step
OPEN_LOOP_NOISE, OPEN_LOOP_DRAWS = 0.002, 20
# Spägele et al. (1999), Results and Fig. 6: "Even preactivation can be observed in the
# plantar flexors in the short time interval before landing"; RF and VAS intensely active at
# the start of landing, "reduced in the deceleration phase as compared with the amplitudes
# calculated for the vertical acceleration"; "During flight phase only few muscles show
# considerable activation amplitudes".  Our measures of each:
PRE_WINDOW_S = 0.05  # "the short time interval before landing": the last two nodes
ACTIVE = 0.2  # "considerable": four times the minimum activation a_min = 0.05 (Pandy App. 2)
FEW = 3  # "few" of eight muscles
PLANTARFLEXORS, KNEE_EXTENSORS = ("SOL", "GAS", "OPF"), ("VAS", "RF")


@dataclass(frozen=True)
class LandingReference:
    x: np.ndarray  # the node problem's parameters (optimal.landing)
    z: np.ndarray  # the search's: propulsion and feedback law (optimal.landing_search)
    figures: dict
    findings: dict
    checks: dict
    solver: dict


def load_landing_reference(path: Path = PATH) -> LandingReference:
    """The shipped multiphase optimum (a missing or malformed file raises ValueError)."""
    try:
        d = json.loads(path.read_text())
        x, z = np.asarray(d["x"], dtype=float), np.asarray(d["z"], dtype=float)
        ref = LandingReference(x, z, d["figures"], d["findings"], d["checks"], d["solver"])
    except (OSError, KeyError, TypeError, json.JSONDecodeError) as e:
        raise ValueError(f"cannot read the landing reference {path}: {e!r}") from e
    if x.shape != (landing.N_PARAMS,):
        raise ValueError(f"{path}: expected {landing.N_PARAMS} parameters, got {x.shape}")
    return ref


def findings(x) -> dict:
    """Spägele's three findings measured on the episode of ``x``."""
    trace: list = []
    out = landing.episode(x, trace)
    t = np.array([s["time"] for s in trace])
    u = np.array([s["excitation"] for s in trace])
    a = np.array([s["activation"] for s in trace])
    lift, td = out["lift_off_time"], out["touch_down_time"]
    idx = {m: MUSCLES.index(m) for m in MUSCLES}
    flight = (t >= lift) & (t < td - PRE_WINDOW_S)
    pre = (t >= td - PRE_WINDOW_S) & (t < td)
    propulsion, first = t < lift, (t >= td) & (t < td + PRE_WINDOW_S)
    pf = [idx[m] for m in PLANTARFLEXORS]
    ke = [idx[m] for m in KNEE_EXTENSORS]
    flight_u = u[flight].mean(axis=0)
    pre_u = u[pre][:, pf].mean()
    active_in_flight = [m for m in MUSCLES if flight_u[idx[m]] > ACTIVE]
    knee = {m: [float(a[first, idx[m]].max()), float(a[propulsion, idx[m]].max())]
            for m in KNEE_EXTENSORS}  # fmt: skip
    return {
        "plantarflexor_excitation_before_touch_down": float(pre_u),
        "plantarflexor_excitation_in_flight": float(u[flight][:, pf].mean()),
        "plantarflexor_activation_at_touch_down": float(a[pre][-1, pf].mean()),
        "preactivation": bool(pre_u > ACTIVE and pre_u > u[flight][:, pf].mean()),
        "knee_extensor_activation_landing_vs_propulsion": knee,
        "knee_extensors_active_below_propulsion": bool(
            all(land > ACTIVE and land < prop for land, prop in knee.values())
            and a[first][:, ke].mean() > ACTIVE
        ),
        "flight_excitation": {m: float(flight_u[idx[m]]) for m in MUSCLES},
        "muscles_active_in_flight": active_in_flight,
        "few_in_flight": len(active_in_flight) <= FEW,
    }


def _perturbed(z: np.ndarray, lift_off: float):
    """(label, z) for every switch time before lift-off shifted and every law parameter."""
    n_p = landing.PROPULSION_PARAMS
    for k in range(n_p):
        if z[k] * T_MAX_S >= lift_off:  # a switch after lift-off changes nothing
            continue
        for dt in SWITCH_SHIFTS_S:
            y = z.copy()
            y[k] = np.clip(y[k] + dt / T_MAX_S, 0.0, 1.0)
            yield f"switch {k} {dt * 1e3:+.0f} ms", y
    for k in range(n_p, len(z)):
        for dz in (-LAW_SHIFT, LAW_SHIFT):
            y = z.copy()
            y[k] = np.clip(y[k] + dz, 0.0, 1.0)
            yield f"law {k - n_p} {dz:+.2f}", y


def _law_score(z) -> float:
    return landing_search.episode(np.asarray(z))["score"]


def _open_loop(args) -> bool:
    x, seed = args
    rng = np.random.default_rng(seed)
    y = np.array(x, dtype=float)
    y[landing.PROPULSION_PARAMS :] += rng.normal(0.0, OPEN_LOOP_NOISE, landing.N_NODE_PARAMS)
    return landing.episode(y)["end"] == "rest"


def checks(z, others: list[dict], workers: int = 2) -> dict:
    """The perturbation, open-loop and multi-start checks of the optimum of search
    variables ``z``."""
    from optimal.engine import process_pool

    z = np.asarray(z, dtype=float)
    best = landing_search.episode(z)
    cases = list(_perturbed(z, best["lift_off_time"]))
    with process_pool(workers) as engine:
        scores = engine.map(_law_score, [y for _, y in cases])
        landed = engine.map(_open_loop, [(best["x"], s) for s in range(OPEN_LOOP_DRAWS)])
    top = int(np.argmax(scores))
    keys = ("seed", "score", "jump_height", "evaluations")
    return {
        "perturbations": len(cases),
        "raising": int(sum(s > best["score"] for s in scores)),
        "falling": int(sum(s < 0.0 for s in scores)),
        "best_perturbation": [cases[top][0], float(scores[top])],
        "open_loop_noise": OPEN_LOOP_NOISE,
        "open_loop_landed": f"{sum(landed)} of {OPEN_LOOP_DRAWS}",
        "multi_start": [{k: o[k] for k in keys} for o in others],
    }


def write(best: dict, others: list[dict], solver: dict, path: Path = PATH) -> dict:
    """Check ``best`` (a search result) and write the reference file; returns what was
    written."""
    x = np.asarray(best["x"], dtype=float)
    out = landing.episode(x)
    d = {"env_id": "JumpLand-v0", "posture": "squat",
         "figures": {k: out[k] for k in FIGURES}, "findings": findings(x),
         "checks": checks(best["z"], others), "solver": solver,
         "z": [float(v) for v in best["z"]], "x": [float(v) for v in x]}  # fmt: skip
    path.write_text(json.dumps(d, indent=1) + "\n")
    return d


def replay(ref: LandingReference) -> dict:
    """The reference's parameters replayed: its figures as measured now."""
    out = landing.episode(ref.x)
    return {k: out[k] for k in FIGURES}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="The shipped multiphase optimum of JumpLand-v0.")
    ap.add_argument("--write", action="store_true", help="check and write from runs/landing")
    ap.add_argument("--runs", type=Path, default=Path("runs/landing"))
    args = ap.parse_args(argv)
    if args.write:
        results = [json.loads(p.read_text()) for p in sorted(args.runs.glob("search-*.json"))]
        if not results:
            print(f"error: no search results {args.runs}/search-<seed>.json")
            return 2
        best = max(results, key=lambda r: r["score"])
        solver = {"search": "optimal.landing_search", "seed": best["seed"],
                  "stds": landing_search.STAGE_STDS,
                  "evaluations": sum(r["evaluations"] for r in results)}  # fmt: skip
        write(best, [r for r in results if r is not best], solver)
    ref = load_landing_reference()
    print(json.dumps({"figures": replay(ref), "findings": ref.findings,
                      "checks": ref.checks}, indent=1))  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
