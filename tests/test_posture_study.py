"""The posture study: start postures over the foot, the joint search and its checkpoint."""

from __future__ import annotations

import numpy as np
import pytest

import optimal.posture_search as search
from envs.jumper.posture import POSTURES_DEG
from optimal.posture_search import (
    INFEASIBLE,
    angles_of,
    coords_of,
    joint_objective,
    posture_from_unit,
    search_posture,
    unit_from_posture,
)
from optimal.reference import load_reference
from optimal.study import main
from optimal.study_points import posture_points, solve_posture_point
from optimal.switch_times import objective, schedule_to_params

SQUAT_X = schedule_to_params(load_reference("Jump-v0", "squat").schedule, 2)


@pytest.mark.parametrize("posture", sorted(POSTURES_DEG))
def test_posture_coordinates_are_the_joint_angles_over_the_foot(posture):
    """Each shipped posture maps to coordinates and back to the same angles."""
    coords = coords_of(POSTURES_DEG[posture])
    assert 0.0 <= coords["com_fraction"] <= 1.0
    np.testing.assert_allclose(angles_of(coords), POSTURES_DEG[posture], atol=1e-5)
    u = unit_from_posture(coords)
    assert posture_from_unit(u) == pytest.approx(coords)


def test_the_joint_objective_is_the_jump_height_where_the_posture_holds():
    z = np.r_[SQUAT_X, unit_from_posture(coords_of(POSTURES_DEG["squat"]))]
    assert joint_objective((z, None)) == pytest.approx(objective((SQUAT_X, 2, "squat")), abs=1e-9)
    deepest = {"knee_flexion_deg": 140.0, "ankle_dorsiflexion_deg": 41.0, "com_fraction": 0.5}
    assert joint_objective((np.r_[SQUAT_X, unit_from_posture(deepest)], None)) == INFEASIBLE


def test_bad_posture_study_input_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(ValueError, match="unknown start posture 'crouch'"):
        posture_points(("crouch",))
    assert main(["posture", "--starts", "crouch", "--out", str(tmp_path)]) == 2
    assert "crouch" in capsys.readouterr().err
    with pytest.raises(ValueError, match=r"start posture \[94.0, 40.0, 85.0\] cannot be held"):
        search_posture(SQUAT_X, (94.0, 40.0, 85.0), tmp_path / "s.ckpt", cma_evals=20)


def test_a_posture_search_killed_mid_way_resumes_to_the_same_result(tmp_path, monkeypatch):
    budget = {"cma_evals": 60, "powell_evals": 10}
    whole = search_posture(SQUAT_X, POSTURES_DEG["squat"], tmp_path / "whole.ckpt", **budget)
    real, saves = search._save, []

    def dies_on_the_third_save(state, path):
        saves.append(path)
        real(state, path)
        if len(saves) == 3:
            raise KeyboardInterrupt("killed")

    monkeypatch.setattr(search, "_save", dies_on_the_third_save)
    with pytest.raises(KeyboardInterrupt):
        search_posture(SQUAT_X, POSTURES_DEG["squat"], tmp_path / "k.ckpt", **budget)
    monkeypatch.setattr(search, "_save", real)
    resumed = search_posture(SQUAT_X, POSTURES_DEG["squat"], tmp_path / "k.ckpt", **budget)
    assert resumed == whole
    start = -objective((SQUAT_X, 2, "squat"))
    assert whole["height"] >= start  # the search keeps its start when nothing beats it


def test_a_posture_point_solves_at_the_posture_it_found(tmp_path):
    from optimal.study_points import _run, _switch_params
    from optimal.switch_times import params_to_schedule

    small = {"cma_evals_1": 30, "cma_evals_2": 30, "powell_evals": 20, "polish_evals": 30}
    point = posture_points(("squat",), solver={**small, "polish_rounds": 1, "needle_rounds": 0})[0]
    rec = solve_posture_point(point, str(tmp_path))
    schedule = params_to_schedule(_switch_params(rec["switches"]), 2)
    assert _run(schedule, {}, rec["posture_deg"]).jump_height == rec["height"]
    assert rec["height"] >= rec["search_height"] - 1e-12  # warm-started from the search
    assert rec["posture_check"]["height"] >= rec["height"] - 1e-6  # angles rounded to 1e-6 deg
