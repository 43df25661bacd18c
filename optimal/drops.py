"""Drop tests of the landing against an independent model (``python -m optimal.drops``).

The jumper starts at rest in the air, the foot flat ``h`` above the ground, its muscles
holding the posture in the air (``JumperSimulator.reset_drop``), and from touch-down at the
excitations that hold it standing.  pymunk's run (``envs.jumper.landing``) is set beside the
reduced-coordinate model of ``optimal.chain_ode`` driven by the same segment torques:
touch-down time, the impact's impulse, and the joint angles and COM through the first 0.2 s
of stance.  Prints the table and writes the figure ``runs/reports/landing-drops.png``.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from envs.jumper.body import joint_angles
from envs.jumper.landing import DROP_POSTURE_DEG
from envs.jumper.simulator import JumperSimulator
from optimal.chain_ode import M_SEG, Torques, positions, run

HEIGHTS_M = (0.1, 0.2, 0.3, 0.4, 0.5)
STANCE_S = 0.2  # the issue's: through the impact and the first 0.2 s of stance


@dataclass
class Drop:
    """One pymunk drop: its simulator at the end and every physics step's state."""

    height: float
    sim: JumperSimulator
    q0: np.ndarray  # the model's start: toe position and segment angles
    times: np.ndarray
    phi: np.ndarray  # (n, 4)
    com: np.ndarray  # (n, 2)
    grf: np.ndarray  # (n, 2)
    torques: np.ndarray  # (n - 1, 4), each over the step that ends at times[k + 1]


def drop(height: float, physics_dt: float = 1e-3, stance_s: float = STANCE_S) -> Drop:
    """A pymunk drop from ``height`` (m) to ``stance_s`` after touch-down."""
    angles = np.radians(DROP_POSTURE_DEG)
    sim = JumperSimulator(physics_dt, landing=True)
    standing = sim.reset(angles)
    air = sim.reset_drop(angles, height)
    rec = sim.body_records
    toe = rec[0, 1:3] - sim.body_params.com_from_distal_m[0] * np.array(
        [math.cos(rec[0, 0]), math.sin(rec[0, 0])]
    )
    rows = [(0.0, sim.phi.copy(), sim.com.copy(), sim.grf.copy())]
    torques = []
    while sim.touch_down_time is None or sim.time < sim.touch_down_time + stance_s - 1e-9:
        sim.step(air if sim.touch_down_time is None else standing)
        if sim.failure is not None:
            raise RuntimeError(f"the drop from {height} m failed: {sim.failure}")
        torques.append(sim._state["torques"][0].copy())
        rows.append((sim.time, sim.phi.copy(), sim.com.copy(), sim.grf.copy()))
    t, phi, com, grf = (np.array(c) for c in zip(*rows, strict=True))
    return Drop(height, sim, np.r_[toe, phi[0]], t, phi, com, grf, np.array(torques))


def against_model(d: Drop) -> dict:
    """The model's run under the drop's torques and how far pymunk's is from it."""
    mt, my, log = run(d.q0, np.zeros(6), Torques(d.times[:-1], d.torques), d.times[-1], d.times)
    if len(mt) != len(d.times):
        raise RuntimeError("the model stopped early")
    q_sim = np.degrees([joint_angles(p) for p in d.phi])
    q_model = np.degrees([joint_angles(y[2:6]) for y in my])
    com_model = np.array([M_SEG @ positions(y[:6]) / M_SEG.sum() for y in my])
    t_touch, _, impulse, _ = log[0]
    return {
        "model_times": mt,
        "model_angles": q_model,
        "model_touch_down": float(t_touch),
        "model_impulse": impulse[:2],
        "joint_error_deg": float(np.abs(q_sim - q_model).max()),
        "com_error_m": float(np.abs(d.com - com_model).max()),
        "events": [(float(t), name) for t, name, _, _ in log],
    }


def table(drops: list[Drop], models: list[dict]) -> list[str]:
    lines = [
        "| drop (m) | touch-down, model / pymunk (s) | vertical impulse, model / pymunk (N s) | "
        "energy lost (J) | joint angles, max difference (deg) | COM, max difference (mm) |",
        "|---|---|---|---|---|---|",
    ]
    for d, m in zip(drops, models, strict=True):
        hit = d.sim.impacts[0]
        lines.append(
            f"| {d.height:.1f} | {m['model_touch_down']:.4f} / {d.sim.touch_down_time:.4f} | "
            f"{m['model_impulse'][1]:.2f} / {hit['impulse'][1]:.2f} | {hit['energy_lost']:.1f} | "
            f"{m['joint_error_deg']:.2f} | {m['com_error_m'] * 1e3:.2f} |"
        )
    return lines


def figure(d: Drop, m: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    q_sim = np.degrees([joint_angles(p) for p in d.phi])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    for j, name in enumerate(("ankle", "knee", "hip")):
        (line,) = ax.plot(d.times, q_sim[:, j], label=f"{name}, pymunk")
        ax.plot(m["model_times"], m["model_angles"][:, j], "--", color=line.get_color(),
                label=f"{name}, reduced-coordinate model")  # fmt: skip
    ax.axvline(d.sim.touch_down_time, color="gray", lw=0.8)
    ax.set(xlabel="time (s)", ylabel="joint angle (deg)", title=f"drop from {d.height} m")
    ax.legend(fontsize=7)
    bw = d.sim.total_mass * 9.81
    bx.plot(d.times, d.grf[:, 1] / bw, label="vertical ground reaction (BW)")
    bx.set(xlabel="time (s)", ylabel="body weights", title="pymunk: reaction after the impact")
    bx.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--heights", nargs="+", type=float, default=list(HEIGHTS_M))
    ap.add_argument("--physics-dt", type=float, default=1e-3)
    ap.add_argument("--figure", type=Path, default=Path("runs/reports/landing-drops.png"))
    args = ap.parse_args(argv)
    drops = [drop(h, args.physics_dt) for h in args.heights]
    models = [against_model(d) for d in drops]
    print("\n".join(table(drops, models)))
    k = int(np.argmin([abs(h - 0.3) for h in args.heights]))
    figure(drops[k], models[k], args.figure)
    print(f"figure: {args.figure}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
