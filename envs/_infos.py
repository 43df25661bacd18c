"""Sub-env infos batched key by key, as Gymnasium's vector envs batch them.

``gymnasium.vector.VectorEnv._add_info`` adds one sub-env's info at a time: per key and
sub-env it looks up, creates or updates an array and its ``"_key"`` mask.  On N sub-envs
with a dozen keys that costs about as much as the jumpers' batched physics.  ``batch_infos``
gives the same dict (same arrays, dtypes, masks and values) from all the infos of one step
at once: the infos are grouped by their keys, transposed, and each key's array filled in one
assignment.  ``final_obs`` and nested dicts are left to Gymnasium's own ``_add_info``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

Entries = list[tuple[int, dict[str, Any]]]  # (sub-env, its info), in the order added


def batch_infos(n: int, entries: Entries, add_info: Callable[..., dict[str, Any]]) -> dict:
    """The infos of ``entries`` over ``n`` sub-envs; ``add_info``: the vector env's
    ``_add_info``, which does one or two entries faster itself and what is not a plain
    value."""
    infos: dict[str, Any] = {}
    if len(entries) <= 2:
        for i, info in entries:
            infos = add_info(infos, info, i)
        return infos
    columns, nested = _columns(entries)
    for key, (rows, values) in columns.items():
        infos[key], infos[f"_{key}"] = _info_array(n, rows, values)
    for i, info in nested:
        infos = add_info(infos, info, i)
    return infos


def _columns(entries: Entries) -> tuple[dict[str, tuple[list[int], list[Any]]], Entries]:
    """Per key, the sub-envs that have it and their values, the first value the one Gymnasium
    adds first (it sets the dtype: the groups are in the order of their first entry); and the
    entries of ``final_obs`` and dict values, one key each."""
    if len({i for i, _ in entries}) < len(entries):  # a sub-env twice: one entry at a time
        groups = [([i], [info]) for i, info in entries]
    else:  # the infos with the same keys together
        by_keys: dict[tuple[str, ...], tuple[list[int], list[dict[str, Any]]]] = {}
        for i, info in entries:
            rows, infos = by_keys.setdefault(tuple(info), ([], []))
            rows.append(i)
            infos.append(info)
        groups = list(by_keys.values())
    columns: dict[str, tuple[list[int], list[Any]]] = {}
    nested: Entries = []
    for rows, infos in groups:
        columns_of_group = zip(*(info.values() for info in infos), strict=True)
        for key, column in zip(infos[0], columns_of_group, strict=True):
            if key == "final_obs" or any(isinstance(v, dict) for v in column):
                nested.extend((i, {key: v}) for i, v in zip(rows, column, strict=True))
            else:
                key_rows, values = columns.setdefault(key, ([], []))
                key_rows.extend(rows)
                values.extend(column)
    return columns, nested


def _info_array(n: int, rows: list[int], values: list[Any]) -> tuple[np.ndarray, np.ndarray]:
    """One key's array over ``n`` sub-envs and its mask, with the dtype ``_add_info`` gives it
    (from the first value: a Python or numpy number's own type, an array's shape and dtype,
    else object), the values assigned in order."""
    first = values[0]
    kind = type(first)
    if kind in (int, float, bool) or issubclass(kind, np.number):
        array = np.zeros(n, dtype=kind)
    elif isinstance(first, np.ndarray):
        array = np.zeros((n, *first.shape), dtype=first.dtype)
    else:
        array = np.full(n, fill_value=None, dtype=object)
    same = array.dtype != object and len(set(rows)) == len(rows)
    same = same and all(type(v) is kind for v in values)
    if same and isinstance(first, np.ndarray):
        same = all(v.shape == first.shape and v.dtype == first.dtype for v in values)
    if same:
        array[rows] = values
    else:  # objects, mixed types (a None after a float reads NaN), a sub-env twice
        for i, v in zip(rows, values, strict=True):
            array[i] = v
    mask = np.zeros(n, dtype=np.bool_)
    mask[rows] = True
    return array, mask
