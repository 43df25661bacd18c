"""A first-order check of the shipped AnkleJump-v0 optimum: needle variations of u(t).

Pontryagin's principle in its needle form: on an optimal trajectory, replacing u(t) by any
admissible value over a short window [t, t + w] cannot raise the objective to first order in
w.  Each needle here sets u to 0 or to 1 (the bounds; a bang arc can only be varied toward
the other bound) over ``WINDOW_S`` at times spread over the whole jump, on the reference's
excitation per physics step replayed through the pymunk jumper; the result is the largest
relative gain in P' over all needles (a true optimum gives <= 0 up to the window's second
order; the phase-II arc, riding the state constraint, may gain nothing from either side).
The Hamiltonian check ZWL made (L377-386) needs the costates; this is its equivalent that
needs only the simulator.
"""

from __future__ import annotations

import numpy as np

from envs.ankle.simulator import AnkleSimulator

WINDOW_S = 5e-3
N_TIMES = 40


def height_of(sim: AnkleSimulator, u: np.ndarray, lean_deg: float) -> float:
    sim.reset(lean_deg)
    sim.record_log = False
    sim.run(u, n_steps=len(u))
    return sim.height_function() - sim.standing_com_height if sim.at_apex() else -np.inf


def needle_gains(ref, n_times: int = N_TIMES, window_s: float = WINDOW_S) -> list[dict]:
    """Every needle's (time, value, relative gain) on the reference of a model."""
    sim = AnkleSimulator(ref.model, ref.physics_dt)
    u0 = np.asarray(ref.excitation_physics, dtype=float)
    base = height_of(sim, u0, ref.lean_deg)
    w = max(1, round(window_s / ref.physics_dt))
    steps = round(ref.lift_off_time / ref.physics_dt)
    out = []
    for k in np.linspace(0, steps - w, n_times).astype(int):
        for value in (0.0, 1.0):
            if np.all(u0[k : k + w] == value):
                continue  # the needle would change nothing
            u = u0.copy()
            u[k : k + w] = value
            h = height_of(sim, u, ref.lean_deg)
            out.append({"time": k * ref.physics_dt, "value": value, "gain": h / base - 1.0})
    return out
