"""The git revision of the code that ran, for the records of runs and studies."""

from __future__ import annotations

import subprocess
from pathlib import Path


def git_revision(checkout: Path | None = None) -> str:
    """The commit of this checkout, with " (dirty)" if it has changes; "unknown" outside git.

    Changes under ``runs/`` do not count: that folder holds the records runs and studies write
    (``agents.benchmark --record`` rewrites the tracked results table), not code that runs.
    ``checkout``: a folder in the repository (default: this package's).
    """
    where = Path(__file__).parent if checkout is None else Path(checkout)
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
            cwd=where,
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", ":(top)", ":(top,exclude)runs"],
            capture_output=True,
            text=True,
            cwd=where,
        ).stdout.strip()
        return out.stdout.strip() + (" (dirty)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
