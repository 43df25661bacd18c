"""How much of a Jump-v0 policy's height its graded excitations carry: the policy's excitations
replayed open loop through the env, as they are, with every muscle's rounded to 0 or 1, and
with one muscle's at a time rounded.

    python scripts/graded_excitation.py RUN [RUN ...]

The shipped optimum (optimal/reference/Jump-v0-<posture>.json) is bang-bang: each muscle fully
on or off (Pandy et al. 1990).  A policy acting at the 10 ms control step may hold a muscle at
any level in [0, 1]; where rounding one muscle's excitations costs height, the policy's gain
over a bang-bang schedule lies in that muscle's graded levels.  Prints a Markdown table of jump
heights, each also as % of the run's shipped optimum.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")


def open_loop_height(excitations: np.ndarray, env_kwargs: dict) -> float:
    """Pandy's jump height (m) of the env driven by ``excitations`` (one row per control step;
    after the last row the last is held), from the deterministic start."""
    from envs.jumper.env import JumpEnv

    env = JumpEnv(**env_kwargs)
    env.reset(seed=0)
    k = 0
    while True:
        _, _, term, trunc, info = env.step(excitations[min(k, len(excitations) - 1)])
        k += 1
        if term or trunc:
            return float(info["jump_height"]) if info["end"] == "apex" else float("nan")


def rounded_heights(excitations: np.ndarray, env_kwargs: dict) -> dict[str, float]:
    """Jump heights open loop: as given, all rounded to 0 or 1, each muscle alone rounded."""
    from envs.jumper.muscle_params import MUSCLES

    out = {
        "as the policy": open_loop_height(excitations, env_kwargs),
        "all rounded": open_loop_height(np.round(excitations), env_kwargs),
    }
    for m, name in enumerate(MUSCLES):
        u = excitations.copy()
        u[:, m] = np.round(u[:, m])
        out[f"{name} rounded"] = open_loop_height(u, env_kwargs)
    return out


def main(argv: list[str] | None = None) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from seed_diagnosis import policy_trace

    from optimal.reference import load_reference

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    args = ap.parse_args(argv)
    columns, rows = [], {}
    for run in args.runs:
        trace = policy_trace(run)
        if trace["cfg"]["env_id"] != "Jump-v0":
            raise SystemExit(f"{run}: graded_excitation takes Jump-v0 runs")
        kwargs = trace["cfg"]["hyperparams"].get("env_kwargs") or {}
        optimum = load_reference("Jump-v0", kwargs.get("posture", "squat")).jump_height
        columns.append(run.name)
        for key, h in rounded_heights(trace["u"], kwargs).items():
            rows.setdefault(key, []).append(f"{h:.4f} m ({100 * h / optimum:.1f} %)")
    print("| excitations | " + " | ".join(columns) + " |")
    print("|---|" + "---|" * len(columns))
    for key, cells in rows.items():
        print(f"| {key} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
