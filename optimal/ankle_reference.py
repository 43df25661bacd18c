"""The shipped optima of AnkleJump-v0 (``optimal/reference/AnkleJump-v0-<model>.json``).

Written by ``python -m optimal.ankle --solve``; read by ``optimal.reference.load_reference``
("AnkleJump-v0", model).  A reference holds the excitation of the best jump known from the
env's default start (at rest, leaning ``lean_deg``), per physics step (the optimum) and per
control step (what the env, holding each action for a control step, can do), the figures it
reaches, and the solver record: ZWL's three-phase answer, the feedback policy's parameters,
the direct search that checks it and the independent integration that agrees with it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from envs.ankle.params import MODELS

ENV_ID = "AnkleJump-v0"
ENV_VERSION = 0
REFERENCE_DIR = Path(__file__).parent / "reference"


@dataclass
class AnkleReference:
    env_id: str
    env_version: int
    model: str
    lean_deg: float
    jump_height: float  # m, ZWL's P'
    lift_off_time: float
    heel_off_time: float
    physics_dt: float
    control_dt: float
    excitation_physics: np.ndarray  # u per physics step from reset
    excitation_control: np.ndarray  # u per control step from reset
    control_jump_height: float  # what the per-control-step excitation reaches in the env
    solver: dict[str, Any]
    path: Path | None = None

    def excitation(self, t: float) -> float:
        """The excitation at time ``t`` (s), per physics step (1 after the last one)."""
        k = math.floor(t / self.physics_dt + 1e-9)
        return float(self.excitation_physics[k]) if k < len(self.excitation_physics) else 1.0

    def held_excitation(self, t: float, dt: float) -> float:
        """The excitation to hold over the control step starting at ``t``."""
        if abs(dt - self.control_dt) < 1e-12:
            k = round(t / dt)
            return float(self.excitation_control[k]) if k < len(self.excitation_control) else 1.0
        n = max(1, round(dt / self.physics_dt))
        return float(np.mean([self.excitation(t + (i + 0.5) * self.physics_dt) for i in range(n)]))


def reference_path(model: str) -> Path:
    return REFERENCE_DIR / f"{ENV_ID}-{model}.json"


def write_reference(ref: AnkleReference, path: Path | None = None) -> Path:
    """Write ``ref`` atomically (``.tmp`` then rename) after reading the draft back."""
    path = Path(path) if path is not None else reference_path(ref.model)
    data = {
        "env_id": ref.env_id,
        "env_version": ref.env_version,
        "model": ref.model,
        "lean_deg": ref.lean_deg,
        "jump_height": ref.jump_height,
        "lift_off_time": ref.lift_off_time,
        "heel_off_time": ref.heel_off_time,
        "physics_dt": ref.physics_dt,
        "control_dt": ref.control_dt,
        "control_jump_height": ref.control_jump_height,
        "excitation_control": [round(float(u), 12) for u in ref.excitation_control],
        "excitation_physics": [round(float(u), 12) for u in ref.excitation_physics],
        "solver": ref.solver,
    }
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    read_reference(tmp)
    tmp.replace(path)
    return path


def read_reference(path: Path) -> AnkleReference:
    """Read and check one file; ValueError naming what is wrong."""
    try:
        data = json.loads(Path(path).read_text())
        ref = AnkleReference(
            env_id=data["env_id"],
            env_version=int(data["env_version"]),
            model=data["model"],
            lean_deg=float(data["lean_deg"]),
            jump_height=float(data["jump_height"]),
            lift_off_time=float(data["lift_off_time"]),
            heel_off_time=float(data["heel_off_time"]),
            physics_dt=float(data["physics_dt"]),
            control_dt=float(data["control_dt"]),
            excitation_physics=np.asarray(data["excitation_physics"], dtype=float),
            excitation_control=np.asarray(data["excitation_control"], dtype=float),
            control_jump_height=float(data["control_jump_height"]),
            solver=data["solver"],
            path=Path(path),
        )
        check_reference(ref)
    except (KeyError, TypeError, ValueError, json.JSONDecodeError) as exc:
        raise ValueError(f"corrupt reference file {path}: {exc}") from exc
    return ref


def check_reference(ref: AnkleReference) -> None:
    """ValueError naming the first thing wrong: env id, model (and file name), figures out of
    range, excitations outside [0, 1] or not one per step up to lift-off."""
    if ref.env_id != ENV_ID or ref.env_version != ENV_VERSION:
        raise ValueError(f"written for {ref.env_id} v{ref.env_version}, not {ENV_ID}")
    if ref.model not in MODELS:
        raise ValueError(f"model {ref.model!r} not one of {MODELS}")
    name = ref.path.name if ref.path is not None else ""
    if name.endswith(".json") and name != f"{ENV_ID}-{ref.model}.json":
        raise ValueError(f"model {ref.model!r} does not match the file name {name}")
    for key, lo, hi in (("jump_height", 0.0, 0.5), ("lift_off_time", 0.0, 10.0),
                        ("heel_off_time", 0.0, 10.0), ("physics_dt", 0.0, 0.01),
                        ("control_dt", 0.0, 0.1), ("control_jump_height", 0.0, 0.5)):  # fmt: skip
        value = getattr(ref, key)
        if not (math.isfinite(value) and lo < value < hi):
            raise ValueError(f"{key} {value!r} outside ({lo}, {hi})")
    for key in ("excitation_physics", "excitation_control"):
        u = getattr(ref, key)
        if u.ndim != 1 or not np.all((u >= 0.0) & (u <= 1.0)):
            raise ValueError(f"{key} must be a list of numbers in [0, 1]")
    if len(ref.excitation_physics) * ref.physics_dt < ref.lift_off_time:
        raise ValueError("excitation_physics ends before lift-off")
