"""Input checks shared by the environments (no physics here)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def check_action(action: Any, shape: tuple[int, ...]) -> np.ndarray:
    """Return ``action`` as a float64 array of ``shape``; raise ValueError naming the problem.

    NaN/inf and wrong shapes are errors; out-of-range values are left to the caller to clip.
    """
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"action must be numeric with shape {shape}, got {action!r}") from exc
    if a.shape != shape:
        if a.size == int(np.prod(shape)) and a.ndim <= 1:
            a = a.reshape(shape)
        else:
            raise ValueError(f"action has shape {a.shape}, expected {shape}")
    if not np.all(np.isfinite(a)):
        bad = np.flatnonzero(~np.isfinite(a.ravel())).tolist()
        raise ValueError(f"action contains NaN or inf at index {bad}: {a.tolist()}")
    return a


def check_dt_multiple(control_dt: float, physics_dt: float) -> int:
    """Number of physics steps per control step; raise unless it is a whole number."""
    for name, v in (("control_dt", control_dt), ("physics_dt", physics_dt)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive number of seconds, got {v!r}")
    ratio = control_dt / physics_dt
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9 * max(1.0, ratio):
        raise ValueError(
            f"control_dt ({control_dt} s) must be a whole multiple of physics_dt ({physics_dt} s)"
        )
    return int(n)


def check_options(options: dict[str, Any] | None, defaults: dict[str, Any]) -> dict[str, Any]:
    """Merge reset ``options`` into ``defaults``; unknown keys raise ValueError."""
    merged = dict(defaults)
    if options is None:
        return merged
    if not isinstance(options, dict):
        raise ValueError(f"options must be a dict, got {type(options).__name__}")
    unknown = sorted(set(options) - set(defaults))
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; known: {sorted(defaults)}")
    merged.update(options)
    return merged
