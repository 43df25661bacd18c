"""Input checks shared by the environments (no physics here)."""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np


def check_action(action: Any, shape: tuple[int, ...]) -> np.ndarray:
    """Return ``action`` as a float64 array of ``shape``; raise ValueError naming the problem.

    NaN/inf and wrong shapes are errors; out-of-range values are left to the caller to clip.
    """
    try:
        raw = np.asarray(action)
    except ValueError:  # ragged sequences
        raw = np.asarray(None)
    if raw.dtype.kind not in "biuf":  # None, strings, objects, complex numbers
        raise ValueError(f"action must be real numbers with shape {shape}, got {action!r}")
    a = raw.astype(np.float64)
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
    """Number of physics steps per control step; raise unless it is a whole number (to 1e-6,
    so a float32 0.01 is 20 steps of 0.5 ms; the env's dt is then that multiple exactly)."""
    for name, v in (("control_dt", control_dt), ("physics_dt", physics_dt)):
        check_positive(name, v, "a positive number of seconds")
    ratio = float(control_dt) / float(physics_dt)
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-6 * max(1.0, ratio):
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


def check_positive(name: str, value: Any, what: str = "a finite number > 0") -> float:
    """``value`` as a float if it is a real, finite number > 0; else ValueError naming it."""
    if not (_is_real(value) and value > 0):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return float(value)


def check_time_limit(time_limit: Any, dt: float) -> int:
    """The number of control steps in ``time_limit`` s (at least one step of ``dt``)."""
    t = check_positive("time_limit", time_limit, "a finite number of seconds > 0")
    steps = round(t / dt)
    if steps < 1:
        raise ValueError(f"time_limit ({t} s) is shorter than one control step ({dt} s)")
    return steps


def real_number(name: str, value: Any) -> float:
    """``value`` as a float if it is a real, finite number (not a string or a sequence)."""
    if not _is_real(value):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    return float(value)


def _is_real(value: Any) -> bool:
    """A real, finite number (bools, strings, sequences and complex numbers are not)."""
    return (
        not isinstance(value, (bool, np.bool_))
        and isinstance(value, numbers.Real)
        and math.isfinite(value)
    )


def check_factor(name: str, factor: Any) -> float:
    """``factor`` as a float if it is a finite real number > 0; else ValueError naming it."""
    real = isinstance(factor, numbers.Real) and not isinstance(factor, bool)
    if not (real and math.isfinite(factor) and factor > 0):
        raise ValueError(f"the {name} factor must be a finite number > 0, got {factor!r}")
    return float(factor)
