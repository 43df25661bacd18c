"""Figures of the shipped JumpLand-v0 optimum: its excitations by phase and an animation.

    python -m optimal.landing_figures [--out runs/reports]

writes ``jumpland-optimum.png`` (the eight excitations and activations against time, the
phases shaded, cf. Spägele et al. 1999, Fig. 6) and ``jumpland-optimum.gif`` (the whole jump:
propulsion, flight, landing, with the contact and the ground reaction drawn).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from envs.jumper.muscle_params import MUSCLES
from optimal import landing
from optimal.landing_reference import load_landing_reference

PHASE_COLOURS = {"propulsion": "0.93", "flight": "#dbe9f6", "landing": "#f6e3d5"}


def phase_spans(trace: list) -> list[tuple[str, float, float]]:
    """(phase, start, end) of each run of equal phase in a trace."""
    spans: list[tuple[str, float, float]] = []
    for k, step in enumerate(trace):
        end = trace[k + 1]["time"] if k + 1 < len(trace) else step["time"] + landing.CONTROL_DT_S
        if spans and spans[-1][0] == step["phase"]:
            spans[-1] = (step["phase"], spans[-1][1], end)
        else:
            spans.append((step["phase"], step["time"], end))
    return spans


def excitation_figure(plt, trace: list, path: Path, others: dict | None = None) -> None:
    """The excitations (steps) and activations (lines) of ``trace``, the phases shaded;
    ``others`` maps a label to another trace drawn over it (e.g. a policy's)."""
    t = np.array([s["time"] for s in trace])
    fig, ax = plt.subplots(len(MUSCLES), 1, figsize=(8, 10), sharex=True)
    for m, name in enumerate(MUSCLES):
        for phase, a, b in phase_spans(trace):
            ax[m].axvspan(a, b, color=PHASE_COLOURS[phase], lw=0)
        u = [s["excitation"][m] for s in trace]
        ax[m].step(t, u, where="post", color="k", lw=1, label="optimum: excitation")
        ax[m].plot(t, [s["activation"][m] for s in trace], color="C0", label="activation")
        for k, (label, tr) in enumerate((others or {}).items()):
            tt = [s["time"] for s in tr]
            ax[m].step(tt, [s["excitation"][m] for s in tr], where="post", color=f"C{k + 3}",
                       label=label)  # fmt: skip
        ax[m].set_ylim(-0.05, 1.05)
        ax[m].set_ylabel(name, rotation=0, ha="right")
    ax[0].legend(fontsize=7, ncol=3, loc="upper left")
    ax[-1].set_xlabel("time (s); shaded: propulsion (grey), flight (blue), landing (orange)")
    fig.suptitle("JumpLand-v0 multiphase optimum: excitations by phase (cf. Spägele 1999 Fig. 6)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    import gymnasium as gym
    import imageio.v2 as imageio
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import envs  # noqa: F401

    ap = argparse.ArgumentParser(description="Figures of the shipped JumpLand-v0 optimum.")
    ap.add_argument("--out", type=Path, default=Path("runs/reports"))
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    ref = load_landing_reference()
    env = gym.make("JumpLand-v0", control_dt=landing.CONTROL_DT_S, max_episode_steps=-1,
                   render_mode="rgb_array")  # fmt: skip
    trace: list = []
    landing.episode(ref.x, trace, env)
    excitation_figure(plt, trace, args.out / "jumpland-optimum.png")
    frames = [s["frame"] for s in trace[::4]]  # 20 ms a frame
    imageio.mimsave(args.out / "jumpland-optimum.gif", frames, duration=20, loop=0)
    print(f"wrote {args.out / 'jumpland-optimum.png'} and {args.out / 'jumpland-optimum.gif'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
