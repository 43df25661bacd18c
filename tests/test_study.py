"""The studies of the optimum (``optimal.study``): scaled models, points, records, Ray."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from envs.jumper.body import PANDY_BODY
from envs.jumper.muscle_params import PANDY_MUSCLES
from envs.jumper.sim import simulate
from envs.jumper.simulator import DEFAULT_PHYSICS_DT_S
from optimal.reference import load_reference
from optimal.scaling import Scaling
from optimal.study import main, read_records, run_study, write_record
from optimal.study_points import (
    depth_points,
    sensitivity_points,
    solve_sensitivity_point,
    timing_point,
    timing_points,
)

QUICK_SOLVER = {  # a solve small enough for a test (the study uses the reference's budgets)
    "cma_evals_1": 40,
    "cma_evals_2": 40,
    "powell_evals": 30,
    "polish_evals": 40,
    "polish_rounds": 1,
    "needle_rounds": 0,
}


def test_scaled_parameters_scale_what_they_name_and_nothing_else():
    m = PANDY_MUSCLES.scaled(strength=1.2, speed=0.5, compliance=2.0)
    np.testing.assert_allclose(m.F0_N, 1.2 * PANDY_MUSCLES.F0_N)
    np.testing.assert_allclose(m.vmax_m_s, 0.5 * PANDY_MUSCLES.vmax_m_s)
    np.testing.assert_allclose(m.eps0, 2.0 * PANDY_MUSCLES.eps0)
    np.testing.assert_array_equal(m.lsT_m, PANDY_MUSCLES.lsT_m)  # the same tendon, softer
    kT = m.kernel_table()["kT"] / PANDY_MUSCLES.kernel_table()["kT"]
    np.testing.assert_allclose(kT, 1.2 / 2.0)
    b = PANDY_BODY.scaled(mass=0.9)
    np.testing.assert_allclose(b.mass_kg, 0.9 * np.array(PANDY_BODY.mass_kg))
    np.testing.assert_allclose(b.inertia_kgm2, 0.9 * np.array(PANDY_BODY.inertia_kgm2))
    assert b.length_m == PANDY_BODY.length_m


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: Scaling(strength=0.0), "strength factor .* got 0.0"),
        (lambda: Scaling(mass=float("nan")), "mass factor"),
        (lambda: Scaling.of({"stiffness": 1.1}), "unknown model parameter 'stiffness'"),
        (lambda: sensitivity_points(("speed",), (-0.5,)), "speed factor .* got -0.5"),
        (lambda: timing_points(("QUAD",)), "unknown muscle 'QUAD'"),
        (lambda: timing_points(("SOL",), (1.5,)), "shift .* got 1.5"),
        (lambda: depth_points(knee_flexions=(150.0,)), "knee flexion 150.0 deg .* cannot be held"),
        (lambda: depth_points(1), "at least 2 depths, got 1"),
    ],
)
def test_bad_study_input_is_a_clear_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_cli_names_an_unknown_study(capsys):
    assert main(["jumpiness"]) == 2
    assert "unknown study 'jumpiness'" in capsys.readouterr().err


def test_nominal_scaling_is_the_model_bit_for_bit():
    ref = load_reference("Jump-v0", "squat")
    a = simulate(ref.schedule, record=False)
    b = simulate(ref.schedule, record=False, sim=Scaling().simulator(DEFAULT_PHYSICS_DT_S))
    assert a.jump_height == b.jump_height and a.lift_off_time == b.lift_off_time


def test_stronger_muscles_jump_higher_on_the_same_schedule():
    ref = load_reference("Jump-v0", "squat")
    sims = [Scaling(strength=f).simulator(DEFAULT_PHYSICS_DT_S) for f in (0.9, 1.0, 1.1)]
    h = [simulate(ref.schedule, record=False, sim=sim).jump_height for sim in sims]
    assert h[0] < h[1] < h[2]


def test_a_sensitivity_point_is_deterministic_and_resumes_from_its_checkpoint(tmp_path):
    point = sensitivity_points(("strength",), (1.1,), solver=QUICK_SOLVER)[1]
    first = solve_sensitivity_point(point, str(tmp_path / "a"))
    assert first["height"] >= first["warm_start_height"] - 1e-12  # polishing never loses
    assert first["height"] == max(first["warm_polished_height"], first["cold_polished_height"])
    again = solve_sensitivity_point(point, str(tmp_path / "a"))  # finished checkpoint
    fresh = solve_sensitivity_point(point, str(tmp_path / "b"))
    for rec in (again, fresh):
        assert rec["height"] == first["height"] and rec["switches"] == first["switches"]


def test_a_corrupt_or_foreign_record_is_set_aside_and_rerun(tmp_path, capsys):
    points = timing_points(("SOL",), (0.02,))
    for p in points:
        write_record(tmp_path, p, timing_point(p, ""), "test")
    (tmp_path / "points" / "optimum.json").write_text("{not json")
    foreign = json.loads((tmp_path / "points" / "SOL+2%.json").read_text())
    foreign["params"]["shift"] = 0.05
    (tmp_path / "points" / "SOL+2%.json").write_text(json.dumps(foreign))
    assert read_records(tmp_path, points) == {}
    err = capsys.readouterr().err
    assert "corrupt record" in err and "optimum.json" in err and "SOL+2%.json" in err
    assert len(list((tmp_path / "corrupt").iterdir())) == 2


def test_timing_study_on_embedded_ray_writes_each_point_once_and_resumes(tmp_path):
    pytest.importorskip("ray")
    points = timing_points(("SOL", "VAS"), (-0.05,))
    records = run_study("timing", points, tmp_path, workers=2, progress=False)
    assert sorted(records) == sorted(p.key for p in points)
    ref = load_reference("Jump-v0", "squat")
    assert records["optimum"]["height"] == pytest.approx(ref.jump_height, rel=1e-9)
    direct = timing_point(points[1], "")
    assert records[points[1].key]["height"] == direct["height"]
    for rec in records.values():
        assert rec["git_revision"] and rec["seed"] == 0 and math.isfinite(rec["height"])
    stamp = {p: p.stat().st_mtime_ns for p in (tmp_path / "points").iterdir()}
    (tmp_path / "points" / f"{points[2].key}.json").unlink()
    again = run_study("timing", points, tmp_path, workers=1, progress=False)
    assert again[points[2].key]["height"] == records[points[2].key]["height"]
    for path, t in stamp.items():
        if path.name != f"{points[2].key}.json":
            assert path.stat().st_mtime_ns == t  # the other records were not rewritten
    assert sorted(Path(p).name for p in (tmp_path / "points").iterdir()) == sorted(
        f"{p.key}.json" for p in points
    )


def test_the_depth_family_runs_from_shallow_to_the_deepest_held_posture():
    from envs.jumper.body import PANDY_BODY, segment_directions
    from envs.jumper.posture import com_position
    from optimal.depth import balanced_posture, deepest_knee_flexion, holds_statically

    deepest = deepest_knee_flexion()
    assert holds_statically(balanced_posture(deepest))
    assert not holds_statically(balanced_posture(deepest + 1.0))
    for k in (30.0, 70.0, deepest):
        q = np.radians(balanced_posture(k))
        phi = segment_directions(*q, PANDY_BODY.foot_flat_phi0_rad)
        mid_foot = -0.5 * PANDY_BODY.length_m[0] * np.cos(PANDY_BODY.foot_flat_theta1_rad)
        assert com_position(phi)[0] == pytest.approx(mid_foot, abs=1e-6)


def test_a_depth_point_starts_from_its_posture_and_reports_its_push(tmp_path):
    from optimal.study_points import depth_points, solve_depth_point

    point = depth_points(2, solver=QUICK_SOLVER)[0]
    rec = solve_depth_point(point, str(tmp_path))
    assert rec["height"] > 0.1 and rec["lift_off_time"] > 0.1
    assert rec["lowest_com"] <= rec["start_com_height"] + 1e-9
    assert rec["height"] >= rec["warm_start_height"] - 1e-12


def test_the_ray_engine_evaluates_as_this_process_does():
    pytest.importorskip("ray")
    from optimal.engine import RayEngine, SerialEngine, ray_session
    from optimal.switch_times import objective, schedule_to_params

    x = schedule_to_params(load_reference("Jump-v0", "squat").schedule, 2)
    rng = np.random.default_rng(0)
    items = [(np.clip(x + rng.normal(0, 0.01, x.size), 0, 1), 2, "squat") for _ in range(5)]
    with ray_session(None, 2) as cpus:
        got = RayEngine(cpus).map(objective, items)
        one = RayEngine(cpus).apply(objective, (items[0],))
    assert got == SerialEngine().map(objective, items) and one == got[0]


def test_a_polish_killed_between_candidates_resumes_with_the_ones_done(tmp_path, monkeypatch):
    """With one worker the final polish saves each candidate's result as it finishes, so a
    solve killed after the first candidate redoes only the second, and ends as an unbroken
    solve does."""
    import optimal.solver as solver
    from optimal.engine import SerialEngine
    from optimal.solver import SolverSettings, StartResult, load_checkpoint, solve
    from optimal.switch_times import objective, schedule_to_params

    x = schedule_to_params(load_reference("Jump-v0", "squat").schedule, 2)
    warm = StartResult(-1, [float(v) for v in x], -objective((x, 2, "squat")), 1, 0.0)
    settings = SolverSettings(starts=1, workers=1, **QUICK_SOLVER)
    quiet = {"log": lambda s: None, "warm_start": warm, "engine": SerialEngine()}
    whole = solve(settings, tmp_path / "whole.ckpt", **quiet)
    real, calls = solver._polish_job, []

    def dies_on_the_second(job):
        calls.append(job)
        if len(calls) == 2:
            raise KeyboardInterrupt("killed")
        return real(job)

    monkeypatch.setattr(solver, "_polish_job", dies_on_the_second)
    with pytest.raises(KeyboardInterrupt):
        solve(SolverSettings(starts=1, workers=1, **QUICK_SOLVER), tmp_path / "k.ckpt", **quiet)
    assert list(load_checkpoint(tmp_path / "k.ckpt").polish_partial) == [0]
    monkeypatch.setattr(solver, "_polish_job", lambda job: calls.append(job) or real(job))
    again = solve(settings, tmp_path / "k.ckpt", resume=True, **quiet)
    assert len(calls) == 3  # the first candidate was not polished again
    assert again.polished.jump_height == whole.polished.jump_height
    assert again.polished.x == whole.polished.x
