"""The start posture optimised together with the excitations (the posture study).

Domire & Challis (2007) ran their optimisation a second time with the start angles free, the
first node a static balance.  Here a start posture has three coordinates, each in [0, 1] of a
box (``POSTURE_BOX``): the knee flexion, the ankle dorsiflexion and where the COM lies over
the foot (toe to heel); the hip angle follows from the COM (``optimal.depth.balanced_posture``),
so every posture searched stands over its foot.  One that the muscles cannot hold (the static
optimization fails) scores ``INFEASIBLE`` (worse than any jump).

The search from a start (posture and switch parameters): CMA-ES (``cma``) over the switch
parameters and the posture coordinates together, then Powell over the posture coordinates
alone.  It checkpoints every CMA generation; the study point then solves the bang-bang
problem at the posture found as a depth point is solved (``optimal.study_points``).
"""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np

from optimal.switch_times import jump_height, params_to_schedule

# (low, high) of each posture coordinate; knee and ankle in deg of flexion from upright.
POSTURE_BOX = {
    "knee_flexion_deg": (10.0, 140.0),  # beyond the family's deepest held (113 deg)
    "ankle_dorsiflexion_deg": (0.0, 50.0),  # beyond Domire & Challis's 40 deg optimum
    "com_fraction": (0.0, 1.0),  # the whole foot, toe (0) to heel (1)
}
INFEASIBLE = 1.0  # objective of a posture that cannot be held: 1 m worse than no jump
INTERVALS = 2  # on-intervals per muscle, as the shipped optima
POWELL_EVALS = 200  # the posture-only Powell of a search and of the posture check


def posture_from_unit(u) -> dict[str, float]:
    """Posture coordinates from their unit-box values ``u`` (3,)."""
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    box = POSTURE_BOX.items()
    return {k: lo + float(v) * (hi - lo) for v, (k, (lo, hi)) in zip(u, box, strict=True)}


def unit_from_posture(coords: dict[str, float]) -> np.ndarray:
    """Inverse of :func:`posture_from_unit`."""
    return np.array([(coords[k] - lo) / (hi - lo) for k, (lo, hi) in POSTURE_BOX.items()])


def coords_of(angles_deg) -> dict[str, float]:
    """Posture coordinates of joint angles (ankle, knee, hip) in deg standing over the foot."""
    from envs.jumper.body import PANDY_BODY, segment_directions
    from envs.jumper.posture import STANDING_DEG, com_position

    q = np.radians(angles_deg)
    phi = segment_directions(q[0], q[1], q[2], PANDY_BODY.foot_flat_phi0_rad)
    foot = PANDY_BODY.length_m[0] * np.cos(PANDY_BODY.foot_flat_theta1_rad)
    return {
        "knee_flexion_deg": STANDING_DEG[1] - float(angles_deg[1]),
        "ankle_dorsiflexion_deg": STANDING_DEG[0] - float(angles_deg[0]),
        "com_fraction": -float(com_position(phi, PANDY_BODY)[0]) / foot,
    }


def angles_of(coords: dict[str, float]) -> tuple[float, float, float] | None:
    """Joint angles (deg) of posture coordinates, or None where no hip angle balances."""
    from optimal.depth import balanced_posture

    try:
        return balanced_posture(
            coords["knee_flexion_deg"], coords["ankle_dorsiflexion_deg"], coords["com_fraction"]
        )
    except ValueError:
        return None


def joint_objective(args: tuple) -> float:
    """Negative jump height of z = (switch parameters, posture unit coordinates (3,)) for
    ``args`` = (z, scaling); ``INFEASIBLE`` where the posture cannot be held."""
    from optimal.depth import holds_statically

    z, scaling = args
    z = np.asarray(z, dtype=float)
    angles = angles_of(posture_from_unit(z[-3:]))
    if angles is None or not holds_statically(angles, scaling):
        return INFEASIBLE
    return -jump_height(params_to_schedule(z[:-3], INTERVALS), angles, scaling=scaling)


def search_posture(
    x0,
    angles0,
    checkpoint: Path,
    scaling: dict[str, float] | None = None,
    cma_evals: int = 8000,
    powell_evals: int = POWELL_EVALS,
    seed: int = 0,
) -> dict:
    """The joint search from switch parameters ``x0`` at the posture ``angles0`` (deg).
    Returns x, angles, coordinates, height and evaluations; resumes from ``checkpoint``."""
    import cma

    state = _load(checkpoint)
    if state is None:
        z0 = np.concatenate([np.asarray(x0, float), unit_from_posture(coords_of(angles0))])
        if joint_objective((z0, scaling)) >= INFEASIBLE:
            raise ValueError(f"the start posture {list(angles0)} cannot be held statically")
        stds = np.r_[np.full(len(z0) - 3, 0.05), np.full(3, 0.1)]  # posture moves further
        opts = {"bounds": [0.0, 1.0], "seed": seed + 1, "maxfevals": cma_evals, "verbose": -9}
        state = {"es": cma.CMAEvolutionStrategy(list(z0), 1.0, {**opts, "CMA_stds": stds})}
        state.update(evaluations=0, z0=z0)
    es = state.get("es")
    while es is not None and not es.stop():
        zs = es.ask()
        es.tell(zs, [joint_objective((z, scaling)) for z in zs])
        state["evaluations"] += len(zs)
        _save(state, checkpoint)
    if es is not None:
        state.update(es=None, z=np.asarray(es.result.xbest), f=float(es.result.fbest))
        _save(state, checkpoint)
    if "powell" not in state:
        f0 = joint_objective((state["z0"], scaling))
        if f0 < state["f"]:  # CMA-ES samples around its start but never scores it
            state.update(z=state["z0"], f=f0)
        u, f, evals = posture_powell(state["z"], scaling, powell_evals)
        if f < state["f"]:
            state.update(z=np.r_[state["z"][:-3], u], f=f)
        state.update(powell=True, evaluations=state["evaluations"] + evals + 1)
        _save(state, checkpoint)
    z = state["z"]
    coords = posture_from_unit(z[-3:])
    return {
        "x": [float(v) for v in z[:-3]],
        "angles_deg": list(angles_of(coords)),
        "coords": coords,
        "height": -state["f"],
        "evaluations": state["evaluations"],
    }


def posture_powell(z, scaling, evals: int) -> tuple[np.ndarray, float, int]:
    """Powell over the posture coordinates of z with its switch parameters fixed: the
    coordinates, objective and evaluations."""
    from scipy.optimize import minimize

    z = np.asarray(z, dtype=float)

    def f(u):
        return joint_objective((np.r_[z[:-3], np.clip(u, 0.0, 1.0)], scaling))

    res = minimize(f, z[-3:], method="Powell", options={"maxfev": evals, "xtol": 1e-4})
    return np.clip(res.x, 0.0, 1.0), float(res.fun), int(res.nfev)


def _load(path: Path) -> dict | None:
    if not path.exists():
        return None
    try:
        with open(path, "rb") as fh:
            return pickle.load(fh)
    except (OSError, pickle.UnpicklingError, EOFError) as exc:
        raise ValueError(f"cannot read posture search checkpoint {path}: {exc}") from exc


def _save(state: dict, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as fh:
        pickle.dump(state, fh)
    tmp.replace(path)
