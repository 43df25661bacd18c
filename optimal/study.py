"""Studies of the Jump-v0 optimum, one point per Ray task, one JSON record per point.

    python -m optimal.study sensitivity [--parameters strength speed] [--factors 0.9 1.1]
    python -m optimal.study depth [--depths 7 | --knee-flexions 40 80]
    python -m optimal.study posture [--starts squat deep]
    python -m optimal.study timing [--muscles SOL VAS] [--shifts -0.05 0.05]
    python -m optimal.study NAME --report        # the table and figure from the records

Options: ``--workers N`` (embedded local Ray on N cores, default all), ``--address ADDR``
(a running Ray cluster: ``ray start --head`` on one machine, ``ray start --address=HEAD:6379``
on the others, then ``--address auto`` on the head), ``--out DIR`` (default runs/studies).

Records go to ``DIR/NAME/points/KEY.json`` as each point finishes (written by the driver only,
atomically, so a point is never counted twice); a run after a kill skips the points that have a
record and continues the others from their solver checkpoints (``DIR/NAME/checkpoints``).  A
point whose worker dies is retried by Ray (``max_retries``).  A record that cannot be read is
moved to ``DIR/NAME/corrupt/`` with a one-line warning and its point is run again.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

from optimal.revision import git_revision
from optimal.scaling import PARAMETERS
from optimal.study_points import (
    SENSITIVITY_FACTORS,
    SHIPPED_POSTURES,
    TIMING_SHIFTS,
    Point,
    depth_points,
    posture_points,
    sensitivity_points,
    solve_depth_point,
    solve_posture_point,
    solve_sensitivity_point,
    timing_point,
    timing_points,
)

# --quick: solver budgets for a demonstration of the engine (parallel efficiency, a cluster,
# fault tests), about 25 s a point instead of 4 min; its records are not the study's results.
QUICK_SOLVER = {
    "cma_evals_1": 300,
    "cma_evals_2": 300,
    "powell_evals": 100,
    "polish_evals": 300,
    "polish_rounds": 2,
    "needle_rounds": 0,
}


def _solver(args: argparse.Namespace) -> dict[str, int] | None:
    return QUICK_SOLVER if args.quick else None


STUDIES: dict[str, tuple[Callable[[argparse.Namespace], list[Point]], Callable]] = {
    "sensitivity": (
        lambda a: sensitivity_points(tuple(a.parameters), tuple(a.factors), _solver(a)),
        solve_sensitivity_point,
    ),
    "depth": (lambda a: depth_points(a.depths, _solver(a), a.knee_flexions), solve_depth_point),
    "posture": (lambda a: posture_points(tuple(a.starts), _solver(a)), solve_posture_point),
    "timing": (lambda a: timing_points(tuple(a.muscles), tuple(a.shifts)), timing_point),
}
RECORD_FIELDS = ("study", "key", "params", "height", "lift_off_time", "evaluations", "seed")


def read_records(folder: Path, points: list[Point]) -> dict[str, dict[str, Any]]:
    """The valid records of ``points`` in ``folder/points``; unreadable ones are moved to
    ``folder/corrupt`` (a warning names each) so that their points run again."""
    records = {}
    for p in points:
        path = folder / "points" / f"{p.key}.json"
        if not path.exists():
            continue
        try:
            rec = json.loads(path.read_text())
            missing = [f for f in RECORD_FIELDS if f not in rec]
            if missing:
                raise ValueError(f"fields {missing} missing")
            if rec["key"] != p.key or rec["params"] != p.params:
                raise ValueError(f"it is the record of {rec['key']!r} {rec['params']}")
        except (ValueError, TypeError, KeyError) as exc:  # JSONDecodeError is a ValueError
            bad = folder / "corrupt" / f"{p.key}.{int(time.time())}.json"
            bad.parent.mkdir(parents=True, exist_ok=True)
            path.replace(bad)
            print(f"corrupt record {path} ({exc}): moved to {bad}, point re-run", file=sys.stderr)
            continue
        records[p.key] = rec
    return records


def write_record(folder: Path, point: Point, result: dict[str, Any], revision: str) -> dict:
    rec = {
        **asdict(point),
        **result,
        "git_revision": revision,
        "machine": f"{platform.machine()} {os.cpu_count()}-core",
    }
    path = folder / "points" / f"{point.key}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(rec, indent=1) + "\n")
    tmp.replace(path)
    return rec


def run_study(
    name: str,
    points: list[Point],
    folder: Path,
    address: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> dict[str, dict[str, Any]]:
    """Run the points that have no record as Ray tasks; return every point's record."""
    from tqdm import tqdm

    from optimal.engine import import_ray, ray_session

    records = read_records(folder, points)
    todo = [p for p in points if p.key not in records]
    if not todo:
        return records
    ray = import_ray()
    revision = git_revision()
    fn = STUDIES[name][1]
    with ray_session(address, workers) as cpus:
        task = ray.remote(num_cpus=1, max_retries=3, retry_exceptions=False)(fn)
        ckpt = str((folder / "checkpoints").resolve())
        pending = {task.remote(p, ckpt): p for p in todo}
        bar = tqdm(
            total=len(points),
            initial=len(records),
            desc=f"{name} on {cpus} CPU(s)",
            unit="point",
            disable=not progress,
        )
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                point = pending.pop(ref)
                records[point.key] = write_record(folder, point, ray.get(ref), revision)
                bar.update(1)
        bar.close()
    return records


def _parser() -> argparse.ArgumentParser:
    from envs.jumper.muscle_params import MUSCLES

    ap = argparse.ArgumentParser(description="Studies of the Jump-v0 optimum on Ray.")
    ap.add_argument("study", help=f"one of {sorted(STUDIES)}")
    ap.add_argument("--parameters", nargs="+", default=list(PARAMETERS), help="sensitivity")
    ap.add_argument("--factors", nargs="+", type=float, default=list(SENSITIVITY_FACTORS))
    ap.add_argument("--depths", type=int, default=7, help="depth: postures in the family")
    ap.add_argument(
        "--knee-flexions", nargs="+", type=float, default=None, help="depth: these postures"
    )
    ap.add_argument("--starts", nargs="+", default=list(SHIPPED_POSTURES), help="posture")
    ap.add_argument("--muscles", nargs="+", default=list(MUSCLES), help="timing")
    ap.add_argument("--shifts", nargs="+", type=float, default=list(TIMING_SHIFTS))
    ap.add_argument("--address", default=None, help="a running Ray cluster (e.g. auto)")
    ap.add_argument("--workers", type=int, default=None, help="embedded Ray's CPUs")
    ap.add_argument("--out", type=Path, default=Path("runs/studies"))
    ap.add_argument("--report", action="store_true", help="only the table and figure")
    ap.add_argument(
        "--quick", action="store_true", help="small solver budgets (a demonstration run)"
    )
    ap.add_argument("--no-progress", dest="progress", action="store_false")
    return ap


def main(argv: list[str] | None = None) -> int:
    from optimal.study_report import report

    args = _parser().parse_args(argv)
    if args.study not in STUDIES:
        print(f"error: unknown study {args.study!r}; known: {sorted(STUDIES)}", file=sys.stderr)
        return 2
    if args.workers is not None and args.workers < 1:
        print(f"error: --workers must be >= 1, got {args.workers}", file=sys.stderr)
        return 2
    try:
        points = STUDIES[args.study][0](args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    folder = args.out / args.study
    if args.report:
        records = read_records(folder, points)
    else:
        records = run_study(
            args.study, points, folder, args.address, args.workers, progress=args.progress
        )
    print(report(args.study, points, records, folder))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
