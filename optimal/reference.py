"""The shipped optimal-control references of Jump-v0: reading, checking and their figures.

A reference (``optimal/reference/Jump-v0-<posture>.json``, written by ``python -m
optimal.bangbang``) holds the bang-bang switch times of the optimum from one start posture
and the figures the paper compares (jump height, lift-off time, peak ground reactions).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from envs.constants import GRAVITY
from envs.jumper.body import PANDY_BODY
from envs.jumper.muscle_params import MUSCLES
from envs.jumper.schedule import SwitchSchedule
from envs.jumper.sim import Trajectory

ENV_ID = "Jump-v0"
ENV_VERSION = int(ENV_ID.rsplit("-v", 1)[1])
REFERENCE_DIR = Path(__file__).parent / "reference"
MAX_JUMP_HEIGHT_M = 1.5  # no human squat jump comes near it (Pandy et al. 1990: 33 cm)


class ReferenceNotFoundError(ValueError):
    """No reference is shipped for this env and posture (a file that exists but cannot be
    read raises a plain ValueError instead)."""


@dataclass
class Reference:
    """A shipped optimal schedule and its stated figures."""

    env_id: str
    env_version: int
    posture: str
    switches: dict[str, list[list[float]]]
    jump_height: float
    lift_off_time: float
    peak_vertical_grf_bw: float
    physics_dt: float
    solver: dict[str, Any]
    path: Path | None = None

    @property
    def schedule(self) -> SwitchSchedule:
        return SwitchSchedule.from_lists(self.switches)

    def excitation(self, t: float) -> np.ndarray:
        """Excitations (8,) in MUSCLES order at time ``t`` (s)."""
        return self.schedule.excitation(t)

    def held_excitation(self, t: float, dt: float, n_sub: int = 20) -> np.ndarray:
        """The excitations to hold over the control step ``[t, t + dt]``: their mean over the
        step (a switch inside the step gives the fraction of the step the muscle is on)."""
        schedule = self.schedule
        sub = [schedule.excitation(t + (i + 0.5) * dt / n_sub) for i in range(n_sub)]
        return np.mean(sub, axis=0)


def reference_path(env_id: str = ENV_ID, posture: str = "squat") -> Path:
    return REFERENCE_DIR / f"{env_id}-{posture}.json"


def load_reference(env_id: str = ENV_ID, posture: str = "squat", path: Path | None = None):
    """Load the shipped reference for ``env_id`` and ``posture`` (or the file ``path``).

    For ``AnkleJump-v0`` the second argument is the torque model ("A", "B" or "C") and the
    result an ``optimal.ankle_reference.AnkleReference``.

    Raises:
        ReferenceNotFoundError: no reference is shipped for that env and posture.
        ValueError: the file exists but is corrupt or fails a check (:func:`check_reference`).
    """
    if path is not None and not Path(path).exists():
        raise ReferenceNotFoundError(f"no reference file {path}")
    if env_id == "AnkleJump-v0" or (path is not None and Path(path).name.startswith("Ankle")):
        from optimal.ankle_reference import read_reference

        path = Path(path) if path is not None else reference_path(env_id, posture)
        if not path.exists():
            raise ReferenceNotFoundError(f"no reference for {env_id!r}, model {posture!r}")
        return read_reference(path)
    path = Path(path) if path is not None else reference_path(env_id, posture)
    if not path.exists():
        known = sorted(p.stem for p in REFERENCE_DIR.glob("*.json"))
        raise ReferenceNotFoundError(
            f"no reference for {env_id!r}, posture {posture!r}; shipped: {known}"
        )
    try:
        data = json.loads(path.read_text())
        ref = Reference(
            env_id=data["env_id"],
            env_version=int(data["env_version"]),
            posture=data["posture"],
            switches=data["switches"],
            jump_height=float(data["jump_height"]),
            lift_off_time=float(data["lift_off_time"]),
            peak_vertical_grf_bw=float(data["peak_vertical_grf_bw"]),
            physics_dt=float(data["physics_dt"]),
            solver=data["solver"],
            path=path,
        )
        if list(data["muscles"]) != list(MUSCLES):
            raise ValueError(f"muscle order {data['muscles']} differs from {list(MUSCLES)}")
        check_reference(ref)
    except (KeyError, TypeError, ValueError, json.JSONDecodeError) as exc:
        raise ValueError(f"corrupt reference file {path}: {exc}") from exc
    return ref


def check_reference(ref: Reference) -> None:
    """Raise ValueError naming the first thing wrong with a reference's contents: env id and
    version, posture against the file name (for shipped .json files; a new one is checked as
    ``<name>.json.tmp`` first), figures out of their range, a muscle
    missing or unknown, negative, empty or overlapping switch intervals."""
    if ref.env_id != ENV_ID or ref.env_version != ENV_VERSION:
        raise ValueError(f"written for {ref.env_id} v{ref.env_version}, not {ENV_ID}")
    shipped = ref.path is not None and ref.path.parent.resolve() == REFERENCE_DIR.resolve()
    if shipped and ref.path.suffix == ".json" and ref.path.stem != f"{ENV_ID}-{ref.posture}":
        raise ValueError(f"posture {ref.posture!r} does not match the file name {ref.path.name}")
    _check_range("jump_height", ref.jump_height, 0.0, MAX_JUMP_HEIGHT_M)
    _check_range("lift_off_time", ref.lift_off_time, 0.0, 10.0)
    _check_range("peak_vertical_grf_bw", ref.peak_vertical_grf_bw, 0.0, 20.0)
    _check_range("physics_dt", ref.physics_dt, 0.0, 0.01)
    if set(ref.switches) != set(MUSCLES):
        missing, unknown = set(MUSCLES) - set(ref.switches), set(ref.switches) - set(MUSCLES)
        raise ValueError(f"switches: missing {sorted(missing)}, unknown {sorted(unknown)}")
    for name, intervals in ref.switches.items():
        end = 0.0
        for interval in intervals:
            t_on, t_off = (float(t) for t in interval)
            if not (math.isfinite(t_on) and math.isfinite(t_off) and end <= t_on < t_off):
                raise ValueError(
                    f"{name}: interval {list(interval)} is negative, empty or overlaps the one "
                    "before"
                )
            end = t_off


def _check_range(name: str, value: float, lo: float, hi: float) -> None:
    if not (math.isfinite(value) and lo < value < hi):
        raise ValueError(f"{name} {value!r} outside ({lo}, {hi})")


GRF_WINDOW_S = 0.010  # the control step; force plates are low-passed on this scale


def grf_window(physics_dt: float) -> int:
    """Samples (one per physics step) in a ``GRF_WINDOW_S`` mean of the ground reaction."""
    return max(1, round(GRF_WINDOW_S / physics_dt))


def window_mean(values: np.ndarray, samples: int) -> np.ndarray:
    """Means of ``values`` over every run of ``samples`` consecutive samples."""
    if values.size < samples:
        return values.copy()
    return np.convolve(values, np.ones(samples) / samples, mode="valid")


def trajectory_figures(tr: Trajectory) -> dict[str, float]:
    """Figures of a jump that the reference states.  The ground-reaction peaks are 10 ms
    means: a heel re-contact is an impulse on the rigid heel stop, whose one-step force
    scales as 1/physics_dt (docs/jump-optimum.md)."""
    weight = sum(PANDY_BODY.mass_kg) * GRAVITY
    stance = ~tr.in_flight
    window = grf_window(float(tr.time[1] - tr.time[0]))
    return {
        "jump_height": float(tr.jump_height),
        "lift_off_time": float(tr.lift_off_time) if tr.lift_off_time else math.nan,
        "peak_vertical_grf_bw": float(window_mean(tr.grf[stance, 1], window).max() / weight),
        "peak_horizontal_grf_bw": float(
            np.abs(window_mean(tr.grf[stance, 0], window)).max() / weight
        ),
    }


def trimmed_switches(schedule: SwitchSchedule, lift_off_time: float) -> dict[str, list]:
    """Intervals with the parts after lift-off (which cannot matter) cut at lift-off."""
    out = {}
    for name in MUSCLES:
        ivs = []
        for t_on, t_off in schedule.intervals.get(name, ()):
            on, off = round(t_on, 6), round(min(t_off, lift_off_time), 6)
            if on < off:  # an interval that rounds to nothing cannot matter either
                ivs.append([on, off])
        out[name] = ivs
    return out
