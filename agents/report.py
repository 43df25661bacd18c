"""A Markdown report comparing a trained agent with the optimum: figures and an animation.

    python -m agents.evaluate RUN --report DIR

For Jump-v0: excitations against the bang-bang reference like Pandy's Fig. 8, segment angles
and ground reaction forces; for AnkleJump-v0: the excitation against the shipped optimum's;
for RodJump-v0: the torque against the exact optimum's; for all, a side-by-side stick-figure
animation (GIF) of the policy and the optimum.
"""

from __future__ import annotations

import platform
from pathlib import Path

import numpy as np

from agents.env_factory import evaluation_env
from agents.evaluate import load_agent, run_episode, start_angle_range


def write_report(
    model_dir: Path,
    out: Path,
    load: str = "best",
    checkpoint: Path | None = None,
    deterministic: bool = True,
) -> Path:
    """Markdown + PNG + GIF comparing the policy with the optimum; ``load``, ``checkpoint``
    and ``deterministic`` as in ``agents.evaluate.evaluate``."""
    import imageio.v2 as imageio
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    model, cfg, norm = load_agent(model_dir, load, checkpoint)
    out.mkdir(parents=True, exist_ok=True)
    env = evaluation_env(cfg, render_mode="rgb_array")
    # Random start angles: show the start where lowering first matters (0.8 rad).
    random_start = start_angle_range(cfg) is not None
    options = {"angle": 0.8} if random_start else None
    ep = run_episode(model, norm, env, 0, True, options, deterministic)
    env_id = cfg["env_id"]
    stem = f"{cfg.get('config_name', env_id)}-{cfg['algo']}"
    start = f", start angle {ep['start_angle']:.2f} rad" if random_start else ""
    t = np.array([r[0] for r in ep["rows"]])
    act = np.array([r[1] for r in ep["rows"]])
    grf = np.array([r[2] for r in ep["rows"]])
    lines = [
        f"# {cfg['algo'].upper()} on {cfg.get('config_name', env_id)} against the optimum",
        "",
        f"Model: `{model_dir}`; {'deterministic' if deterministic else 'stochastic'} episode, "
        f"seed 0{start}; "
        f"machine {platform.machine()}.",
        "",
        f"* height: {ep['height']:.4f} m; optimum {ep['optimal_height']:.4f} m; "
        f"fraction {ep['fraction_of_optimal']:.3f}; lift-off {_seconds(ep['lift_off_time'])}; "
        f"countermovement (fall of H below its start) {ep['countermovement_depth']:.4f} m",
        "",
    ]
    opt_frames: list = []
    if env_id == "Jump-v0":
        lines += _jump_figures(plt, env, ep, t, act, grf, out, stem, opt_frames)
    elif env_id == "JumpLand-v0":
        lines += _landing_figures(plt, env, ep, out, stem, opt_frames)
    elif env_id == "AnkleJump-v0":
        lines += _ankle_figures(plt, env, t, act, out, stem, opt_frames)
    else:
        lines += _rod_figures(plt, env, ep, t, act, out, stem, opt_frames)
    frames = ep["frames"]
    n = max(len(frames), len(opt_frames))
    side = [
        np.concatenate(
            [frames[min(k, len(frames) - 1)], opt_frames[min(k, len(opt_frames) - 1)]], axis=1
        )
        for k in range(n)
    ]
    imageio.mimsave(out / f"{stem}.gif", side, duration=20, loop=0)
    lines += [f"![policy (left) and optimum (right)]({stem}.gif)", ""]
    env.close()
    path = out / f"{stem}.md"
    path.write_text("\n".join(lines))
    return path


def _landing_figures(plt, env, ep, out: Path, stem: str, opt_frames: list) -> list[str]:
    """JumpLand-v0: the policy's excitations over the multiphase optimum's, phases shaded,
    and the mean excitation of each muscle in each phase; the optimum's frames (one per
    policy step) go to ``opt_frames``.  Returns the report's lines."""
    import gymnasium as gym

    from envs.jumper.muscle_params import MUSCLES
    from optimal import landing
    from optimal.landing_figures import excitation_figure
    from optimal.landing_reference import load_landing_reference

    dt = env.unwrapped.dt
    policy = [{"time": r[0] - dt, "excitation": r[1], "phase": r[4]} for r in ep["rows"]]
    opt_env = gym.make("JumpLand-v0", control_dt=landing.CONTROL_DT_S, max_episode_steps=-1,
                       render_mode="rgb_array")  # fmt: skip
    optimum: list = []
    landing.episode(load_landing_reference().x, optimum, opt_env)
    every = max(1, round(dt / landing.CONTROL_DT_S))
    opt_frames += [s.pop("frame") for s in optimum][::every]
    excitation_figure(plt, optimum, out / f"{stem}_excitations.png", {"policy": policy})
    header = "| phase | " + " | ".join(MUSCLES) + " |"
    lines = [f"![excitations]({stem}_excitations.png)", "",
             "Mean excitation by phase, policy / optimum:", "",
             header, "|---" * (len(MUSCLES) + 1) + "|"]  # fmt: skip
    for phase in ("propulsion", "flight", "landing"):
        means = [_phase_mean(tr, phase) for tr in (policy, optimum)]
        cells = [f"{a:.2f} / {b:.2f}" for a, b in zip(*means, strict=True)]
        lines.append(f"| {phase} | " + " | ".join(cells) + " |")
    return [*lines, ""]


def _phase_mean(trace: list, phase: str) -> np.ndarray:
    """Mean excitations (8,) over a trace's steps in ``phase`` (NaN if none)."""
    rows = [s["excitation"] for s in trace if s["phase"] == phase]
    from envs.jumper.muscle_params import N_MUSCLES

    return np.mean(rows, axis=0) if rows else np.full(N_MUSCLES, np.nan)


def _jump_figures(plt, env, ep, t, act, grf, out: Path, stem: str, opt_frames: list) -> list[str]:
    """Jump-v0: excitations against the bang-bang reference (cf. Pandy 1990 Fig. 8), segment
    angles and ground reaction; the reference's frames through the env go to ``opt_frames``.
    Returns the report's lines."""
    from envs.constants import GRAVITY
    from envs.jumper.muscle_params import MUSCLES
    from envs.jumper.sim import simulate
    from optimal.reference import load_reference

    ref = load_reference("Jump-v0", env.unwrapped.posture)
    tr = simulate(ref.schedule, posture=ref.posture, physics_dt=ref.physics_dt)
    fig, ax = plt.subplots(8, 1, figsize=(7, 10), sharex=True)
    for m, name in enumerate(MUSCLES):
        ax[m].fill_between(
            tr.time,
            0,
            tr.excitation[:, m],
            step="pre",
            color="0.8",
            label="bang-bang reference",
        )
        ax[m].step(t, act[:, m], where="post", color="C3", label="policy")
        ax[m].set_ylabel(name, rotation=0, ha="right")
    ax[0].legend(fontsize=7, ncol=2)
    ax[-1].set_xlabel("time (s)")
    fig.suptitle("Excitations: policy vs bang-bang optimum (cf. Pandy 1990 Fig. 8)")
    fig.tight_layout()
    fig.savefig(out / f"{stem}_excitations.png", dpi=90)
    plt.close(fig)
    phis = np.degrees(np.array([r[3] for r in ep["rows"]]))
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for i, lab in enumerate(("foot", "shank", "thigh", "HAT")):
        ax[0].plot(t, phis[:, i], color=f"C{i}", label=f"{lab} policy")
        ax[0].plot(tr.time, np.degrees(tr.phi[:, i]), color=f"C{i}", ls=":")
    ax[0].set_ylabel("segment direction (deg); dotted: optimum")
    ax[0].legend(fontsize=7, ncol=2)
    weight = env.unwrapped.sim.total_mass * GRAVITY
    ax[1].plot(t, grf[:, 1] / weight, label="policy vertical")
    ax[1].plot(tr.time, tr.grf[:, 1] / weight, ls=":", label="optimum vertical")
    ax[1].set_ylabel("GRF (BW)")
    ax[1].set_xlabel("time (s)")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"{stem}_kinematics.png", dpi=90)
    plt.close(fig)
    lines = [
        f"![excitations]({stem}_excitations.png)",
        "",
        f"![kinematics]({stem}_kinematics.png)",
        "",
    ]
    from envs.jumper.env import JumpEnv

    oenv = JumpEnv(posture=ref.posture, render_mode="rgb_array")
    oenv.reset(seed=0)
    tt = 0.0
    while True:
        _, _, te, trc, _ = oenv.step(ref.held_excitation(tt, oenv.dt))
        opt_frames.append(oenv.render())
        tt += oenv.dt
        if te or trc:
            break
    oenv.close()
    return lines


def _ankle_figures(plt, env, t, act, out: Path, stem: str, opt_frames: list) -> list[str]:
    """AnkleJump-v0: the excitation against the shipped optimum's per control step; the
    optimum's frames through the env go to ``opt_frames``.  Returns the report's lines."""
    from envs.ankle.env import AnkleJumpEnv
    from optimal.reference import load_reference

    u = env.unwrapped
    ref = load_reference("AnkleJump-v0", u.model)
    oenv = AnkleJumpEnv(model=u.model, physics_dt=ref.physics_dt, render_mode="rgb_array")
    oenv.reset(seed=0)
    for a in ref.excitation_control:
        _, _, te, trc, _ = oenv.step([a])
        opt_frames.append(oenv.render())
        if te or trc:
            break
    oenv.close()
    fig, ax = plt.subplots(figsize=(7, 3))
    k = len(opt_frames)
    ax.step(np.arange(k) * ref.control_dt, ref.excitation_control[:k], where="post",
            color="0.6", label="optimum")  # fmt: skip
    ax.step(t, act[:, 0], where="post", color="C3", label="policy")
    return _saved_against_time(plt, fig, ax, "excitation u", out, stem, "excitation")


def _rod_figures(plt, env, ep, t, act, out: Path, stem: str, opt_frames: list) -> list[str]:
    """RodJump-v0: the torque against the exact optimum's from the same start; the optimum's
    frames go to ``opt_frames``.  Returns the report's lines."""
    from optimal.rod import OptimalRodPolicy, rollout

    renv = env.unwrapped
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.step(t, act[:, 0], where="post", label="policy")
    data, _ = rollout(renv, OptimalRodPolicy(renv.params), ep["start_angle"] or 0.0, opt_frames)
    ax.step(data[:, 0], data[:, 2], where="pre", ls=":", label="exact optimum")
    return _saved_against_time(plt, fig, ax, "torque / T_max", out, stem, "torque")


def _saved_against_time(plt, fig, ax, ylabel: str, out: Path, stem: str, name: str) -> list[str]:
    """Label a policy-against-optimum plot over time, save it as ``<stem>_<name>.png`` in
    ``out`` and return the report's lines for it."""
    ax.set_ylabel(ylabel)
    ax.set_xlabel("time (s)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / f"{stem}_{name}.png", dpi=90)
    plt.close(fig)
    return [f"![{name}]({stem}_{name}.png)", ""]


def _seconds(t: float | None) -> str:
    """A time as the report prints it: to the millisecond (more digits are float noise that
    would change the committed reports on every run)."""
    return "none" if t is None else f"{t:.3f} s"
