"""The git revision a run records: dirty for a changed or new file, not for the records
under runs/ that runs themselves write."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from optimal.revision import git_revision

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="needs git")


def _git(repo, *args):
    subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True)


def test_records_under_runs_do_not_make_a_checkout_dirty(tmp_path):
    (tmp_path / "runs").mkdir()
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "mod.py").write_text("")
    (tmp_path / "code.py").write_text("x = 1\n")
    (tmp_path / "runs" / "results.md").write_text("| a |\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", ".")
    _git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c")
    clean = git_revision(tmp_path)
    assert len(clean) == 40 and "dirty" not in clean
    (tmp_path / "runs" / "results.md").write_text("| b |\n")
    (tmp_path / "runs" / "new_record.json").write_text("{}")
    assert git_revision(tmp_path) == clean
    (tmp_path / "code.py").write_text("x = 2\n")
    assert git_revision(tmp_path) == clean + " (dirty)"
    assert git_revision(tmp_path / "pkg") == clean + " (dirty)"  # asked from a subfolder
    _git(tmp_path, "checkout", "code.py")
    (tmp_path / "new_module.py").write_text("")
    assert git_revision(tmp_path) == clean + " (dirty)"
    assert git_revision(tmp_path.parent / "no_such_folder") == "unknown"
