"""Several trained Jump-v0 or AnkleJump-v0 runs against the shipped optimum, muscle by muscle:
the diagnosis figure for a target missed (issue 21: best and worst seed).

    python scripts/seed_diagnosis.py RUN [RUN ...] --labels best worst --out FIG.png

Each run's best model acts deterministically from the true start.  The figure has one panel
per muscle (the policy's excitation per control step over the optimum's, cf. Pandy et al.
1990 Fig. 8; AnkleJump-v0 has one, the plantarflexor's) and a last panel with the height
function H = y_com + max(v_y, 0)^2 / 2g, whose fall below its start value is the
countermovement.  The runs' returns under their own gamma against the optimum's:
``python scripts/discount_bias.py --runs RUN ...``.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")


def policy_trace(run: Path) -> dict:
    """Time, excitations and H of a run's best model from the true start."""
    from agents.env_factory import evaluation_env
    from agents.evaluate import agent_steps, load_agent

    model, cfg, norm = load_agent(run)
    env = evaluation_env(cfg)
    obs, info = env.reset(seed=0)
    t, u, h = [0.0], [], [info["height_function"]]
    for _, action, _, info in agent_steps(model, norm, env, obs):
        u.append(np.clip(env.action(action), 0.0, 1.0))
        t.append(info["time"])
        h.append(info["height_function"])
    return {"t": np.array(t), "u": np.array(u), "H": np.array(h), "info": info, "cfg": cfg}


def optimum_trace(cfg: dict) -> dict:
    """The same for the shipped optimum of a run's start (Jump-v0's posture, AnkleJump-v0's
    torque model) replayed through the env (optimal.env_replay)."""
    from envs.ankle.env import AnkleJumpEnv
    from envs.jumper.env import JumpEnv
    from optimal.reference import load_reference

    kwargs = cfg["hyperparams"].get("env_kwargs") or {}
    if cfg["env_id"] == "AnkleJump-v0":
        model = kwargs.get("model", "C")
        ref, env = load_reference("AnkleJump-v0", model), AnkleJumpEnv(model=model)
    else:
        posture = kwargs.get("posture", "squat")
        ref, env = load_reference("Jump-v0", posture), JumpEnv(posture=posture)
    _, info = env.reset(seed=0)
    t, u, h = [0.0], [], [info["height_function"]]
    while True:
        u.append(np.atleast_1d(ref.held_excitation(t[-1], env.dt)))
        _, _, term, trunc, info = env.step(u[-1])
        t.append(info["time"])
        h.append(info["height_function"])
        if term or trunc:
            break
    return {"t": np.array(t), "u": np.array(u), "H": np.array(h), "info": info}


def start_of(cfg: dict) -> tuple[str, str]:
    """A run's env and env keywords (posture, torque model): runs compared share both."""
    return cfg["env_id"], repr(sorted((cfg["hyperparams"].get("env_kwargs") or {}).items()))


def draw(traces: list[tuple[str, dict]], optimum: dict, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from envs.jumper.muscle_params import MUSCLES

    muscles = MUSCLES if optimum["u"].shape[1] == len(MUSCLES) else ("calf",)
    n = len(muscles)
    fig, ax = plt.subplots(n + 1, 1, figsize=(7.5, 1.33 * max(n + 1, 4) + 0.7), sharex=True)
    for m, name in enumerate(muscles):
        ax[m].fill_between(optimum["t"][:-1], 0, optimum["u"][:, m], step="post", color="0.8")
        for i, (_, tr) in enumerate(traces):
            ax[m].step(tr["t"][:-1], tr["u"][:, m], where="post", color=f"C{i + 1}", lw=1.2)
        ax[m].set_ylim(-0.05, 1.05)
        ax[m].set_ylabel(name, rotation=0, ha="right")
    ax[n].plot(optimum["t"], 100 * (optimum["H"] - optimum["H"][0]), "k:", lw=2, label="optimum")
    for i, (label, tr) in enumerate(traces):
        info = tr["info"]
        text = f"{label}: {100 * info['fraction_of_optimal']:.1f} %, lift-off "
        text += f"{info['lift_off_time']:.2f} s" if info.get("lift_off_time") else "-"
        ax[n].plot(tr["t"], 100 * (tr["H"] - tr["H"][0]), color=f"C{i + 1}", label=text)
    ax[n].set_ylabel("H - H0 (cm)")
    ax[n].legend(fontsize=7)
    ax[-1].set_xlabel("time (s)")
    fig.suptitle("Excitations against the optimum's (grey), by muscle; last: the height function")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=80)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--labels", nargs="+", default=None)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    labels = args.labels or [r.name for r in args.runs]
    if len(labels) != len(args.runs):
        raise SystemExit(f"--labels: {len(labels)} labels for {len(args.runs)} runs")
    traces = [(lab, policy_trace(run)) for lab, run in zip(labels, args.runs, strict=True)]
    starts = {start_of(tr["cfg"]) for _, tr in traces}
    env_id = traces[0][1]["cfg"]["env_id"]
    if len(starts) != 1 or env_id not in ("Jump-v0", "AnkleJump-v0"):
        raise SystemExit("seed_diagnosis compares Jump-v0 or AnkleJump-v0 runs of one env_kwargs")
    print(draw(traces, optimum_trace(traces[0][1]["cfg"]), args.out))


if __name__ == "__main__":
    main()
