"""The study engine measured: parallel efficiency, a two-node cluster, and faults.

    python scripts/study_engine.py efficiency   # the same study on 1 and on 2 workers
    python scripts/study_engine.py cluster      # a head and a worker `ray start` on loopback
    python scripts/study_engine.py faults       # SIGKILL of the driver, then of one worker

Each runs ``python -m optimal.study sensitivity --quick`` (9 points: the four parameters at
0.9 and 1.1 and the nominal model, small solver budgets) in its own folder under
``runs/study_engine/`` and prints what it measured.  ``cluster`` and ``faults`` compare their
records with those of ``efficiency``'s 2-worker run: same points, same heights, bit for bit.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "runs" / "study_engine"
STUDY = ["sensitivity", "--quick", "--factors", "0.9", "1.1", "--no-progress"]
POINTS = 9
PORT = "6391"


def _study(out: Path, *extra: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "optimal.study", *STUDY, "--out", str(out), *extra]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    return subprocess.Popen(
        cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )


def _fresh(name: str) -> Path:
    out = OUT / name
    shutil.rmtree(out, ignore_errors=True)
    return out


def _records(out: Path) -> dict[str, dict]:
    folder = out / "sensitivity" / "points"
    return {p.stem: json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))}


def _same(a: dict[str, dict], b: dict[str, dict]) -> bool:
    keys = ("height", "switches", "evaluations", "lift_off_time")
    return a.keys() == b.keys() and all(a[k][f] == b[k][f] for k in a for f in keys)


def _timed(out: Path, *extra: str) -> float:
    t0 = time.time()
    proc = _study(out, *extra)
    _, err = proc.communicate()
    if proc.returncode:
        raise RuntimeError(f"the study failed: {err[-2000:]}")
    return time.time() - t0


def efficiency() -> None:
    walls = {n: _timed(_fresh(f"workers{n}"), "--workers", str(n)) for n in (1, 2)}
    same = _same(_records(OUT / "workers1"), _records(OUT / "workers2"))
    print(f"1 worker {walls[1]:.0f} s, 2 workers {walls[2]:.0f} s: speed-up "
          f"{walls[1] / walls[2]:.2f}, efficiency {walls[1] / walls[2] / 2:.2f}; "
          f"records equal: {same}")  # fmt: skip


def _ray(*args: str) -> None:
    subprocess.run(["ray", *args], cwd=ROOT, check=True, capture_output=True, text=True)


def cluster() -> None:
    out = _fresh("cluster")
    env_note = "head (1 CPU) and worker (1 CPU) on 127.0.0.1"
    _ray("start", "--head", "--port", PORT, "--num-cpus", "1", "--include-dashboard=false")
    try:
        _ray("start", "--address", f"127.0.0.1:{PORT}", "--num-cpus", "1")
        wall = _timed(out, "--address", f"127.0.0.1:{PORT}")
    finally:
        _ray("stop", "--force")
    same = _same(_records(out), _records(OUT / "workers2"))
    print(f"two-node cluster, {env_note}: {wall:.0f} s, {len(_records(out))} records, "
          f"equal to the 2-worker run: {same}")  # fmt: skip


def _wait_for_records(out: Path, count: int, timeout: float = 900.0) -> None:
    t0 = time.time()
    while len(_records(out)) < count:
        if time.time() - t0 > timeout:
            raise RuntimeError(f"fewer than {count} records after {timeout} s")
        time.sleep(0.5)


def _worker_pids() -> list[int]:
    out = subprocess.run(["pgrep", "-f", "ray::solve_sensitivity_point"], capture_output=True)
    return [int(p) for p in out.stdout.split()]


def faults() -> None:
    out = _fresh("faults_driver")
    proc = _study(out, "--workers", "2")
    _wait_for_records(out, 3)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = len(_records(out))
    time.sleep(2.0)
    subprocess.run(["ray", "stop", "--force"], capture_output=True)  # the orphaned local Ray
    _timed(out, "--workers", "2")
    recs = _records(out)
    files = list((out / "sensitivity" / "points").iterdir())
    print(f"driver SIGKILLed with {before} of {POINTS} records; the rerun ended with "
          f"{len(recs)} records in {len(files)} files, equal to the 2-worker run: "
          f"{_same(recs, _records(OUT / 'workers2'))}")  # fmt: skip
    out = _fresh("faults_worker")
    proc = _study(out, "--workers", "2")
    _wait_for_records(out, 2)
    while not _worker_pids():
        time.sleep(0.2)
    victim = _worker_pids()[0]
    os.kill(victim, signal.SIGKILL)
    proc.communicate()
    recs = _records(out)
    files = list((out / "sensitivity" / "points").iterdir())
    print(f"worker {victim} SIGKILLed after 2 records: the run exited {proc.returncode} with "
          f"{len(recs)} records in {len(files)} files, equal to the 2-worker run: "
          f"{_same(recs, _records(OUT / 'workers2'))}")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["efficiency", "cluster", "faults"])
    {"efficiency": efficiency, "cluster": cluster, "faults": faults}[ap.parse_args().what]()


if __name__ == "__main__":
    main()
