"""Run the RL baselines over seeds and tabulate them against the optima.

    python -m agents.benchmark --configs RodJump-v0 --algos ppo sac --seeds 0 1 2 \
        [--timesteps N] [--out runs/benchmarks]

Trains every (config, algo, seed) with :mod:`agents.train`, one Ray task each (an embedded
local Ray on ``--workers`` CPUs, default all, or the cluster at ``--address``; each run has
its own folder under ``RUNS/benchmark_tasks/`` and TensorBoard log, and a task whose worker
dies is retried and resumes its run), evaluates the best model with
:mod:`agents.evaluate` (deterministic episodes), appends one record per run to
``results.json`` (env_id, config, algo, seed, timesteps, wall_time_s, jump_height,
fraction_of_optimal, and the learning curve: the evaluations' fraction of the optimum by env
steps, read from the run's TensorBoard), and rewrites ``results.md``, the table the README
includes, and ``learning_curves.png``.  A new run of a (config, algo, seed) replaces that
seed's record; ``--record RUN`` does the same for a run trained (or resumed) by hand;
``--plot`` redraws the figure from ``results.json``; ``--reevaluate`` scores every shipped
model again after a model change.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from pathlib import Path

import numpy as np
import yaml

from agents.evaluate import evaluate, start_angle_range
from agents.train import train

# The configurations whose best run of each algo is shipped in agents/pretrained/.
EXPORTED_CONFIGS = (
    "Jump-v0",
    "Jump-v0-preferred",  # other start postures: other tasks, each with its own optimum
    "Jump-v0-deep",
    "JumpLand-v0",
    "RodJump-v0",
    "RodJump-v0-random-start",
    "AnkleJump-v0-A",
    "AnkleJump-v0-B",
    "AnkleJump-v0-C",
)

# Runs with random start angles are scored from this many evenly spaced start angles (the
# target is a fraction of the optimum *from each start*).
START_ANGLE_GRID = 32

# The targets of the RL baselines (% of the optimum, mean over seeds; issue 21), drawn on the
# learning curves; a config's target is that of the longest name it begins with.
TARGETS = {
    "Jump-v0": 98.0,
    "RodJump-v0": 99.0,
    "RodJump-v0-random-start": 99.5,
    **{f"AnkleJump-v0-{m}": 99.0 for m in "ABC"},
}


def base_config(config: str, names) -> str | None:
    """The longest of ``names`` that ``config`` is or is a variant of (``Jump-v0-gsde``:
    ``Jump-v0``; ``RodJump-v0-random-start``: itself, not ``RodJump-v0``), or None."""
    keys = [k for k in names if config == k or config.startswith(k + "-")]
    return max(keys, key=len) if keys else None


def target_of(config: str) -> float | None:
    """The target of a config (e.g. ``Jump-v0-passive-starts``: Jump-v0's), or None."""
    base = base_config(config, TARGETS)
    return TARGETS[base] if base is not None else None


def replace_record(records: list[dict], rec: dict) -> list[dict]:
    """``records`` with ``rec`` in place of any record of the same run, or of the same config,
    algo and seed (a rerun of a seed, e.g. after a config change, supersedes the old run)."""
    key = (rec["config"], rec["algo"], rec["seed"])
    keep = [
        r
        for r in records
        if r["run_dir"] != rec["run_dir"] and (r["config"], r["algo"], r["seed"]) != key
    ]
    return [*keep, rec]


def evaluate_run(run_dir: Path, episodes: int) -> dict:
    """The benchmark's evaluation of a run's best model (seeded; a start-angle grid for runs
    with random start angles)."""
    meta = yaml.safe_load((Path(run_dir) / "config.yml").read_text())
    if start_angle_range(meta) is not None:
        return evaluate(run_dir, seed=1000, start_angles=START_ANGLE_GRID)
    return evaluate(run_dir, episodes, seed=1000)


def learning_curve(run_dir: Path) -> dict[str, list] | None:
    """The evaluations of a run by env steps, from its TensorBoard events: the mean fraction of
    the optimum (``eval/fraction_of_optimal``) and, where logged, the worst episode's
    (``eval/worst_fraction_of_optimal``).  A resumed run's later events replace earlier ones
    at the same step.  A run whose events hold no fraction (trained before its optimum was
    shipped) gets its saved checkpoints scored instead (:func:`checkpoint_curve`).  None
    without either."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    tags = {
        "fraction_of_optimal": "eval/fraction_of_optimal",
        "worst_fraction_of_optimal": "eval/worst_fraction_of_optimal",
    }

    series: dict[str, dict[int, float]] = {k: {} for k in tags}
    files = sorted(
        Path(run_dir).glob("tb/**/events.out.tfevents*"), key=lambda p: p.stat().st_mtime
    )
    for f in files:
        acc = EventAccumulator(str(f), size_guidance={"scalars": 0})
        acc.Reload()
        for key, tag in tags.items():
            if tag in acc.Tags()["scalars"]:
                series[key].update({int(e.step): float(e.value) for e in acc.Scalars(tag)})
    if not series["fraction_of_optimal"]:
        return checkpoint_curve(run_dir)
    steps = sorted(series["fraction_of_optimal"])
    curve: dict[str, list] = {
        "timesteps": steps,
        "fraction_of_optimal": [series["fraction_of_optimal"][t] for t in steps],
    }
    worst = series["worst_fraction_of_optimal"]
    if worst and set(worst) >= set(steps):
        curve["worst_fraction_of_optimal"] = [worst[t] for t in steps]
    return curve


def plot_learning_curves(records: list[dict], path: Path) -> Path | None:
    """One panel per config: every recorded run's evaluations (% of the optimum) by env steps,
    with the target.  Random-start runs show their worst validation start where logged (what
    picks their best model), else the mean."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = [r for r in records if r.get("learning_curve")]
    if not recs:
        return None
    demo = {r["config"] for r in recs if r.get("uses_optimum")}
    configs = sorted({r["config"] for r in recs})
    cols = min(4, len(configs))
    rows = -(-len(configs) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.0 * rows), squeeze=False)
    for ax in axes.flat[len(configs) :]:
        ax.set_visible(False)
    colours = {"ppo": "tab:blue", "sac": "tab:red", "tqc": "tab:green", "crossq": "tab:purple"}
    for ax, config in zip(axes.flat, configs, strict=False):
        for r in sorted(
            (r for r in recs if r["config"] == config), key=lambda r: (r["algo"], r["seed"])
        ):
            c = r["learning_curve"]
            # The worst validation start, where the evaluations had several starts.
            several = "worst_fraction_of_optimal" in c and c["worst_fraction_of_optimal"] != c.get(
                "fraction_of_optimal"
            )
            key = "worst_fraction_of_optimal" if several else "fraction_of_optimal"
            ls = ("-", "--", ":")[r["seed"] % 3]
            label = f"{r['algo']} seed {r['seed']}" + (
                " (worst start)" if key.startswith("worst") else ""
            )
            ax.plot(
                np.array(c["timesteps"]) / 1e3,
                100 * np.array(c[key]),
                ls=ls,
                color=colours.get(r["algo"], "k"),
                label=label,
                marker="." if len(c["timesteps"]) < 10 else None,
            )
        if target_of(config) is not None:
            ax.axhline(target_of(config), color="k", lw=0.8, ls="-.", label="target")
        ax.set_ylim(-10, 105)
        ax.set_xscale("log")  # off-policy budgets are 7-60x shorter than PPO's
        ax.set_title(config + (" (uses the optimum)" if config in demo else ""))
        ax.set_xlabel("env steps (thousands, log scale)")
        ax.set_ylabel("evaluation, % of optimum")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle(
        "Learning curves of the recorded runs (deterministic evaluations during "
        "training; agents.benchmark)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.98))  # room for the suptitle
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def make_record(
    run_dir: Path, episodes: int, machine: str, wall_time_s: float | None = None
) -> dict:
    """The benchmark record of a trained run: its best model's evaluation and its learning
    curve; the wall time is the sum over its train_log.yml unless given."""
    meta = yaml.safe_load((Path(run_dir) / "config.yml").read_text())
    log = yaml.safe_load((Path(run_dir) / "train_log.yml").read_text())
    ev = evaluate_run(run_dir, episodes)
    wall = sum(x["wall_time_s"] for x in log) if wall_time_s is None else wall_time_s
    return {
        "env_id": ev["env_id"],
        "config": meta["config_name"],
        "algo": meta["algo"],
        "seed": meta["seed"],
        "timesteps": int(log[-1]["timesteps"]),
        "wall_time_s": round(wall, 1),
        "jump_height": ev["height_mean"],
        "fraction_of_optimal": ev["fraction_of_optimal_mean"],
        "fraction_of_optimal_min": ev["fraction_of_optimal_min"],
        "run_dir": str(run_dir),
        # RL with demonstrations: training episodes started along the optimum (agents.wrappers).
        "uses_optimum": bool(meta["hyperparams"].get("reference_starts")),
        "machine": machine,
        "learning_curve": learning_curve(run_dir),
    }


CURVE_POINTS = 20  # checkpoints checkpoint_curve scores at most (one episode each)


def checkpoint_curve(run_dir: Path, points: int = CURVE_POINTS) -> dict[str, list] | None:
    """The fraction of the optimum of one deterministic evaluation episode of saved checkpoints
    ``checkpoints/model_<steps>_steps.zip``: at most ``points`` of them, evenly spaced, the
    last included; None if there are none or the env has no optimum."""
    saved = {int(p.stem.split("_")[1]): p for p in Path(run_dir).glob("checkpoints/model_*.zip")}
    every = max(1, math.ceil(len(saved) / points))
    steps = sorted(saved)[::-1][::every][::-1]
    fractions = [evaluate(run_dir, 1, seed=1000, checkpoint=saved[t])["fraction_of_optimal_mean"]
                 for t in steps]  # fmt: skip
    if not steps or any(f is None for f in fractions):
        return None
    return {"timesteps": steps, "fraction_of_optimal": fractions}


def write_outputs(records: list[dict], out: Path) -> None:
    (out / "results.json").write_text(json.dumps(records, indent=1))
    (out / "results.md").write_text(table(records))
    plot_learning_curves(records, out / "learning_curves.png")


def height_cell(heights: np.ndarray, seeds: list[int]) -> str:
    """The height column: mean +- std over the seeds, or over those that lifted off, naming
    the seeds whose best model never did (their height is -inf, their fraction 0)."""
    landed = np.isfinite(heights)
    if landed.all():
        return f"{heights.mean():.4f} +- {heights.std():.4f}"
    grounded = ", ".join(str(s) for s, ok in zip(seeds, landed, strict=True) if not ok)
    if not landed.any():
        return f"no lift-off (seed {grounded})"
    h = heights[landed]
    return f"{h.mean():.4f} +- {h.std():.4f} (seed {grounded}: no lift-off)"


def table(records: list[dict]) -> str:
    """Markdown table: one row per (algo, config), mean +- std over seeds."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in records:
        groups.setdefault((r["algo"], r["config"]), []).append(r)
    lines = [
        "| algo | env (config) | seeds | env steps | wall time per run | height (m) | "
        "% of optimum | by seed | worst episode % | machine |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (algo, config), rs in sorted(groups.items()):
        rs = sorted(rs, key=lambda r: r["seed"])
        h = np.array([r["jump_height"] for r in rs])
        f = np.array([r["fraction_of_optimal"] for r in rs]) * 100
        steps = sorted({r["timesteps"] for r in rs})
        worst = [r["fraction_of_optimal_min"] for r in rs if "fraction_of_optimal_min" in r]
        worst_s = f"{100 * min(worst):.1f}" if len(worst) == len(rs) else "-"
        name = config + (
            " (RL with demonstrations)" if any(r.get("uses_optimum") for r in rs) else ""
        )
        lines.append(
            f"| {algo} | {name} | {', '.join(str(r['seed']) for r in rs)} | "
            f"{', '.join(map(str, steps))} | {np.mean([r['wall_time_s'] for r in rs]) / 60:.1f}"
            f" min | {height_cell(h, [r['seed'] for r in rs])} | {f.mean():.1f} +- {f.std():.1f} | "
            f"{' / '.join(f'{x:.1f}' for x in f)} | {worst_s} | {rs[0]['machine']} |"
        )
    lines.append("")
    lines.append(
        "Heights: apex gain (RodJump-v0) or Pandy's jump height (Jump-v0), mean of "
        "the deterministic evaluation episodes of each run's best model; % of the "
        "exact optimum from the episode's start (optimal.rod) or of the shipped "
        "bang-bang reference (optimal/reference), mean +- std over seeds; worst "
        "episode: the lowest % of any evaluation episode of any seed. Random-start "
        f"runs are evaluated from {START_ANGLE_GRID} evenly spaced start angles. "
        "RL with demonstrations: training episodes also started along the optimum's "
        "trajectory (agents.wrappers.ReferenceStarts), so not plain RL. "
        "Generated by "
        "`python -m agents.benchmark`."
    )
    return "\n".join(lines) + "\n"


def export_name(record: dict) -> str | None:
    """The pretrained folder a record competes for: ``<config>-<algo>`` of the exported config
    its config is (or is a variant of), with ``-demonstrations`` if it used the optimum."""
    base = base_config(record["config"], EXPORTED_CONFIGS)
    if base is None:
        return None
    suffix = "-demonstrations" if record.get("uses_optimum") else ""
    return f"{base}-{record['algo']}{suffix}"


def shipped_fraction(model_dir: Path) -> float | None:
    """The fraction of the optimum a shipped model scores (its evaluation.json), or None."""
    path = Path(model_dir) / "evaluation.json"
    if not path.exists():
        return None
    return json.loads(path.read_text()).get("fraction_of_optimal_mean")


def export_pretrained(
    records: list[dict],
    out: Path = Path("agents/pretrained"),
    episodes: int = 5,
    configs: tuple[str, ...] = EXPORTED_CONFIGS,
) -> list[Path]:
    """Copy the best run of each (config, algo) of ``configs`` (those of EXPORTED_CONFIGS)
    into ``agents/pretrained/<config>-<algo>/``: the best of the config and of its variants
    (e.g. ``Jump-v0-passive-starts``), those that use the optimum (RL with demonstrations)
    apart, in ``<config>-<algo>-demonstrations/``.  A shipped model that scores at least as
    much as the best record (e.g. one trained longer by hand) is kept.

    The folder holds ``model.zip`` (the run's best model), ``vecnormalize.pkl``,
    ``config.yml`` and ``evaluation.json`` (the deterministic evaluation it reproduces).
    """
    import shutil

    best: dict[str, dict] = {}
    for r in records:
        name = export_name(r)
        if name is None or base_config(r["config"], EXPORTED_CONFIGS) not in configs:
            continue
        if name not in best or r["fraction_of_optimal"] > best[name]["fraction_of_optimal"]:
            best[name] = r
    written = []
    for name, r in sorted(best.items()):
        src, dst = Path(r["run_dir"]), out / name
        if not (src / "best_model.zip").exists():
            print(f"kept {dst}: the best record's run {src} is not here")
            continue
        shipped = shipped_fraction(dst)
        if shipped is not None and shipped >= r["fraction_of_optimal"]:
            print(f"kept {dst}: it scores {shipped:.4f} of the optimum, the best record {src} "
                  f"{r['fraction_of_optimal']:.4f}")  # fmt: skip
            continue
        dst.mkdir(parents=True, exist_ok=True)
        shutil.copy(src / "best_model.zip", dst / "model.zip")
        if (src / "vecnormalize.pkl").exists():
            shutil.copy(src / "vecnormalize.pkl", dst / "vecnormalize.pkl")
        shutil.copy(src / "config.yml", dst / "config.yml")
        ev = evaluate_run(dst, episodes)
        ev.update(eval_seed=1000, source_run=str(src), model_dir=str(dst))
        (dst / "evaluation.json").write_text(json.dumps(ev, indent=1))
        written.append(dst)
        print(f"exported {dst}: {ev['height_mean']:.4f} m, {ev['fraction_of_optimal_mean']}")
    return written


def reevaluate_pretrained(out: Path = Path("agents/pretrained"), episodes: int = 5) -> list[Path]:
    """Evaluate every shipped model again on the current simulator and optimum (after a model
    change) and rewrite its ``evaluation.json``, keeping where it came from."""
    written = []
    for dst in sorted(p for p in out.glob("*-*") if (p / "evaluation.json").exists()):
        old = json.loads((dst / "evaluation.json").read_text())
        ev = evaluate_run(dst, episodes)
        ev.update(eval_seed=1000, source_run=old.get("source_run"), model_dir=str(dst))
        (dst / "evaluation.json").write_text(json.dumps(ev, indent=1))
        written.append(dst)
        print(f"re-evaluated {dst}: {ev['height_mean']:.4f} m, {ev['fraction_of_optimal_mean']}")
    return written


def task_root(runs: Path, config: str, algo: str, seed: int) -> Path:
    """The run root of one sweep task: its run folder is made inside, so a retried task finds
    the run it had started."""
    return Path(runs) / "benchmark_tasks" / f"{config}-{algo}-{seed}"


def unfinished_run(root: Path) -> Path | None:
    """The newest run folder under ``root`` that was started and never finished (it has its
    config.yml but no train_log.yml), or None."""
    started = sorted(root.glob("*/*/*/config.yml"), key=lambda p: p.stat().st_mtime)
    left = [p.parent for p in started if not (p.parent / "train_log.yml").exists()]
    return left[-1] if left else None


def recorded(records: list[dict], config: str, algo: str, seed: int) -> bool:
    """Whether ``records`` hold a run of (config, algo, seed) whose folder is still here."""
    return any(
        (r["config"], r["algo"], r["seed"]) == (config, algo, seed)
        and (Path(r["run_dir"]) / "train_log.yml").exists()
        for r in records
    )


def run_task(config, algo, seed, timesteps, runs, episodes, machine) -> dict:
    """Train one (config, algo, seed) and return its benchmark record: one Ray task of the
    sweep.  A task retried after its worker died resumes the run it had started."""
    root = task_root(runs, config, algo, seed)
    resume = unfinished_run(root)
    t0 = time.time()
    run_dir = train(
        config, algo, seed, None if resume else timesteps, root, progress=False, resume=resume
    )
    return make_record(run_dir, episodes, machine, None if resume else time.time() - t0)


def sweep(jobs: list[tuple[str, str, int]], args: argparse.Namespace, machine: str):
    """Yield the record of every (config, algo, seed) in ``jobs`` as its Ray task finishes:
    one training run per task on an embedded local Ray (``--workers`` CPUs) or a cluster
    (``--address``)."""
    from optimal.engine import import_ray, ray_session

    ray = import_ray()
    with ray_session(args.address, args.workers):
        task = ray.remote(num_cpus=1, max_retries=2, retry_exceptions=False)(run_task)
        pending = [
            task.remote(c, a, s, args.timesteps, args.runs.resolve(), args.episodes, machine)
            for c, a, s in jobs
        ]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--configs", nargs="+", default=None, help="default: RodJump-v0 (with --export: all)"
    )
    ap.add_argument("--algos", nargs="+", default=["ppo", "sac"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--timesteps", type=int, default=None)
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--out", type=Path, default=Path("runs/benchmarks"))
    ap.add_argument("--runs", type=Path, default=Path("runs"))
    ap.add_argument("--address", default=None, help="a running Ray cluster (e.g. auto)")
    ap.add_argument(
        "--workers", type=int, default=None, help="embedded Ray's CPUs: trainings at once"
    )
    ap.add_argument(
        "--skip-recorded",
        action="store_true",
        help="skip every (config, algo, seed) already recorded whose run folder is here "
        "(a sweep started again after a kill trains only what it had not finished)",
    )
    ap.add_argument(
        "--record",
        type=Path,
        default=None,
        help="evaluate this existing run folder; it replaces the record of its config/algo/seed",
    )
    ap.add_argument(
        "--export",
        action="store_true",
        help="only copy the best recorded run of each env/algo to agents/pretrained",
    )
    ap.add_argument(
        "--reevaluate",
        action="store_true",
        help="only evaluate every model in agents/pretrained again and rewrite its "
        "evaluation.json (after a model change)",
    )
    ap.add_argument(
        "--plot",
        action="store_true",
        help="only redraw learning_curves.png from results.json (adding the "
        "curves of older records from their run folders, where present)",
    )
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    results = args.out / "results.json"
    records = json.loads(results.read_text()) if results.exists() else []
    machine = (
        f"{platform.machine()} {platform.processor() or ''}".strip() + f" {os.cpu_count()}-core"
    )
    if args.export:
        export_pretrained(records, configs=tuple(args.configs or EXPORTED_CONFIGS))
        return 0
    if args.reevaluate:
        reevaluate_pretrained()
        return 0
    if args.plot:
        for r in records:  # records made before curves were kept, whose run folder is here
            if "learning_curve" not in r and (Path(r["run_dir"]) / "tb").is_dir():
                r["learning_curve"] = learning_curve(Path(r["run_dir"]))
        write_outputs(records, args.out)
        print(args.out / "learning_curves.png")
        return 0
    if args.record:
        # An existing (e.g. resumed) run: evaluate it and replace its record.
        rec = make_record(args.record, args.episodes, machine)
        # Re-read after the evaluation: another benchmark may have recorded a run meanwhile.
        records = json.loads(results.read_text()) if results.exists() else []
        records = replace_record(records, rec)
        write_outputs(records, args.out)
        print(json.dumps({k: v for k, v in rec.items() if k != "learning_curve"}))
        return 0
    jobs = [
        (config, algo, seed)
        for config in args.configs or ["RodJump-v0"]
        for algo in args.algos
        for seed in args.seeds
        if not (args.skip_recorded and recorded(records, config, algo, seed))
    ]
    for rec in sweep(jobs, args, machine):
        # Re-read before writing: another benchmark may have added records meanwhile.
        records = json.loads(results.read_text()) if results.exists() else []
        records = replace_record(records, rec)
        write_outputs(records, args.out)
        print(json.dumps({k: v for k, v in rec.items() if k != "learning_curve"}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
