"""Where the solver's objective evaluations and a study's points run: in this process, on a
local process pool, or as Ray tasks (the ``ray`` extra: ``pip install -e ".[ray]"``).

Every engine has the two calls the solver uses, ``map(fn, items)`` (results in order) and
``apply(fn, args)``.  :func:`ray_session` starts an embedded local Ray on this machine's cores
(``address=None``) or connects to a running cluster (``address="auto"`` or ``"host:port"``, a
cluster made by ``ray start --head`` and ``ray start --address=...``).  Ray's workers get
``OMP_NUM_THREADS=1``, so N tasks use N cores.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import sys
from collections.abc import Callable, Iterable, Iterator
from typing import Any

WORKER_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


class SerialEngine:
    """Everything in this process (a study point's own solve runs so, one core per point)."""

    workers = 1

    def map(self, fn: Callable, items: Iterable, chunksize: int | None = None) -> list:
        return [fn(x) for x in items]

    def apply(self, fn: Callable, args: tuple) -> Any:
        return fn(*args)


class RayEngine:
    """Evaluations as Ray tasks, the items split into one chunk per worker (a CMA-ES
    generation of 14 evaluations of ~20 ms is two tasks on two cores, not 14)."""

    def __init__(self, workers: int) -> None:
        self.workers = max(1, int(workers))

    def map(self, fn: Callable, items: Iterable, chunksize: int | None = None) -> list:
        import ray

        items = list(items)
        size = chunksize or max(1, -(-len(items) // self.workers))
        chunks = [items[i : i + size] for i in range(0, len(items), size)]
        task = _ray_chunk_task()
        return [y for part in ray.get([task.remote(fn, c) for c in chunks]) for y in part]

    def apply(self, fn: Callable, args: tuple) -> Any:
        return self.map(_call, [(fn, args)])[0]


def _call(job: tuple) -> Any:
    fn, args = job
    return fn(*args)


def _run_chunk(fn: Callable, chunk: list) -> list:
    return [fn(x) for x in chunk]


_RAY_TASK: list = []


def _ray_chunk_task():
    import ray

    if not _RAY_TASK:
        _RAY_TASK.append(ray.remote(num_cpus=1, max_retries=3)(_run_chunk))
    return _RAY_TASK[0]


def import_ray():
    """The ray module, or an ImportError saying how to install it."""
    try:
        import ray
    except ImportError as exc:
        raise ImportError(
            'Ray is not installed: pip install -e ".[ray]" (the README set-up installs it)'
        ) from exc
    return ray


@contextlib.contextmanager
def ray_session(address: str | None, workers: int | None = None) -> Iterator[int]:
    """Ray started (embedded, ``workers`` cores, default all) or connected (``address``) for
    the block; yields the number of CPUs the cluster offers."""
    ray = import_ray()
    if ray.is_initialized():
        yield int(ray.cluster_resources().get("CPU", 1))
        return
    runtime_env = {"env_vars": dict(WORKER_ENV)}
    if address is None:
        cpus = workers or os.cpu_count() or 1
        ray.init(
            num_cpus=cpus,
            include_dashboard=False,
            runtime_env=runtime_env,
            log_to_driver=False,
            configure_logging=False,
        )
    else:
        ray.init(address=address, runtime_env=runtime_env, log_to_driver=False)
    try:
        yield int(ray.cluster_resources().get("CPU", 1))
    finally:
        ray.shutdown()


@contextlib.contextmanager
def process_pool(workers: int) -> Iterator[Any]:
    """A local process pool of ``workers`` (forked where possible), or this process for 1."""
    if workers <= 1:
        yield SerialEngine()
        return
    ctx = mp.get_context("fork" if sys.platform != "win32" else "spawn")
    with ctx.Pool(workers) as pool:
        yield pool
