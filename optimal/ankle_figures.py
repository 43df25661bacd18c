"""Figures of the AnkleJump-v0 optima like ZWL's Figs 5-15 (``python -m optimal.ankle --figures``).

For each torque model, the shipped optimum replayed through the pymunk jumper: theta1, theta2
and the ankle angle, the vertical ground reaction Fv, the ankle torque and the excitation u
against time, heel-off and lift-off marked.  ``runs/reports/ankle-optimum-<model>.png`` and one
figure of the three models' Fv together (ZWL plot Fv as their primary variable, L410).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from envs.ankle.kernel import SAMPLE_DTYPE
from envs.ankle.params import MODELS
from envs.ankle.simulator import AnkleSimulator
from optimal.reference import load_reference


def replay_samples(model: str) -> tuple[dict, object]:
    """The shipped optimum of ``model`` replayed per physics step: its time series."""
    ref = load_reference("AnkleJump-v0", model)
    sim = AnkleSimulator(model, ref.physics_dt)
    sim.reset(ref.lean_deg)
    u = ref.excitation_physics
    out = np.zeros(len(u), SAMPLE_DTYPE)
    done = sim.run(u, n_steps=len(u), out=out)
    out = out[:done]
    phi = out["bodies"][:, :, 0]
    theta1, theta2 = np.degrees(math.pi - phi[:, 0]), np.degrees(phi[:, 1])
    return {
        "time": np.arange(1, done + 1) * ref.physics_dt,
        "theta1": theta1,
        "theta2": theta2,
        "ankle": theta1 + theta2,
        "fv": out["grf"][:, 1],
        "torque": out["torque"],
        "u": out["excitation"],
    }, ref


def draw_model(model: str, out_dir: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s, ref = replay_samples(model)
    keep = s["time"] >= ref.heel_off_time - 0.6  # the last 0.6 s before heel-off and after
    t = s["time"][keep]
    fig, axes = plt.subplots(4, 1, figsize=(6, 8), sharex=True)
    axes[0].plot(t, s["theta1"][keep], label="theta1 (foot)")
    axes[0].plot(t, s["theta2"][keep], label="theta2 (body)")
    axes[0].plot(t, s["ankle"][keep], label="ankle theta1 + theta2")
    axes[0].set_ylabel("deg")
    axes[1].plot(t, s["fv"][keep])
    axes[1].set_ylabel("Fv (N)")
    axes[2].plot(t, s["torque"][keep])
    axes[2].set_ylabel("ankle torque (N m)")
    axes[3].plot(t, s["u"][keep])
    axes[3].set_ylabel("excitation u")
    axes[3].set_xlabel("time from reset (s)")
    for ax in axes:
        ax.axvline(ref.heel_off_time, color="0.6", ls=":")
        ax.axvline(ref.lift_off_time, color="0.3", ls="--")
    axes[0].legend(fontsize=8)
    axes[0].set_title(f"AnkleJump-v0 model {model}: P' = {ref.jump_height:.4f} m "
                      "(dotted: heel-off, dashed: lift-off)", fontsize=9)  # fmt: skip
    fig.tight_layout()
    path = out_dir / f"ankle-optimum-{model}.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def draw_all(out_dir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [draw_model(m, out_dir) for m in MODELS]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for m in MODELS:
        s, ref = replay_samples(m)
        ax.plot(s["time"] - ref.lift_off_time, s["fv"], label=f"model {m}")
    ax.set_xlim(-0.4, 0.02)
    ax.set_xlabel("time to lift-off (s)")
    ax.set_ylabel("Fv (N)")
    ax.legend()
    fig.tight_layout()
    path = out_dir / "ankle-optimum-fv.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return [*paths, path]
