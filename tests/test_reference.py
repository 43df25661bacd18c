"""The shipped bang-bang references still hold on the current simulator."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from envs.jumper.muscle_params import MUSCLES
from envs.jumper.sim import simulate
from envs.jumper.simulator import DEFAULT_PHYSICS_DT_S
from optimal.env_replay import replay
from optimal.reference import REFERENCE_DIR, load_reference
from optimal.switch_times import params_to_schedule, schedule_to_params

SHIPPED = sorted(p.stem.split("-", 2)[-1] for p in REFERENCE_DIR.glob("Jump-v0-*.json"))


def test_a_squat_reference_is_shipped():
    assert "squat" in SHIPPED


@pytest.mark.parametrize("posture", SHIPPED)
def test_reference_reproduces_its_stated_height(posture):
    """Fails when a physics change leaves a stale optimum behind (0.1 %)."""
    ref = load_reference("Jump-v0", posture)
    tr = simulate(ref.schedule, posture=ref.posture, physics_dt=ref.physics_dt)
    assert tr.failure is None
    assert tr.jump_height == pytest.approx(ref.jump_height, rel=1e-3)
    assert tr.lift_off_time == pytest.approx(ref.lift_off_time, abs=2 * ref.physics_dt)
    assert ref.env_id == "Jump-v0" and ref.env_version == 0
    assert ref.physics_dt == DEFAULT_PHYSICS_DT_S, "solved at another physics step than the env's"


def test_a_reference_warm_starts_a_solve_with_its_height_on_the_current_model():
    from optimal.bangbang import _warm_start

    ref = load_reference("Jump-v0", "squat")
    start = _warm_start(ref.path, "squat")
    assert start.seed == -1 and start.jump_height == pytest.approx(ref.jump_height, rel=1e-9)
    np.testing.assert_allclose(start.x, schedule_to_params(ref.schedule, 2))


def test_excitation_is_bang_bang_in_muscle_order():
    ref = load_reference("Jump-v0", "squat")
    for t in np.linspace(0, ref.lift_off_time, 37):
        u = ref.excitation(float(t))
        assert u.shape == (len(MUSCLES),) and set(np.unique(u)) <= {0.0, 1.0}


def test_replay_through_env_and_core_agree():
    ref = load_reference("Jump-v0", "squat")
    out = replay(ref, control_dt=0.005)
    assert out["core_jump_height"] == pytest.approx(ref.jump_height, rel=1e-3)
    # The env holds excitations for a control step: a few per cent is the price of 5 ms.
    assert out["env_jump_height"] == pytest.approx(ref.jump_height, rel=0.05)


def test_replay_cli_prints_the_height_kept_per_control_step(capsys):
    from optimal.env_replay import main

    main(["--control-dt", "0.01", "0.04"])
    rows = [line.split("|") for line in capsys.readouterr().out.splitlines()[2:]]
    kept = [float(r[3]) for r in rows]
    assert len(kept) == 2
    # Holding the optimum's excitations for longer steps loses height, a little (99.9 / 98.6 %).
    assert 99.5 < kept[0] <= 100.0 and 97.0 < kept[1] < kept[0]


def test_parametrisation_round_trip():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 1, 32)
    s = params_to_schedule(x, 2)
    s2 = params_to_schedule(schedule_to_params(s, 2), 2)
    for name in MUSCLES:
        a, b = s.intervals.get(name, []), s2.intervals.get(name, [])
        assert len(a) == len(b)
        assert all(
            math.isclose(p, q, abs_tol=1e-12)
            for u, v in zip(a, b, strict=True)
            for p, q in zip(u, v, strict=True)
        )


def test_bad_reference_requests_raise(tmp_path):
    with pytest.raises(ValueError, match="no reference"):
        load_reference("Jump-v0", "handstand")
    bad = tmp_path / "x.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="corrupt"):
        load_reference(path=bad)
    good = json.loads((REFERENCE_DIR / "Jump-v0-squat.json").read_text())
    good["muscles"] = list(reversed(good["muscles"]))
    bad.write_text(json.dumps(good))
    with pytest.raises(ValueError, match="muscle order"):
        load_reference(path=bad)


def _broken(data: dict, what: str) -> dict:
    """The squat reference with one thing wrong."""
    data = json.loads(json.dumps(data))
    sw = data["switches"]
    if what.startswith("jump_height="):
        data["jump_height"] = float(what.split("=")[1])
    elif what == "foreign env":
        data["env_id"] = "Hopper-v5"
    elif what == "other version":
        data["env_version"] = 1
    elif what == "posture not the file's":
        data["posture"] = "deep"
    elif what == "negative interval":
        sw["VAS"][0] = [-0.1, sw["VAS"][0][1]]
    elif what == "overlapping intervals":
        sw["VAS"] = [[0.2, 0.5], [0.4, 0.6]]
    elif what == "missing muscle":
        del sw["SOL"]
    return data


@pytest.mark.parametrize(
    "what",
    [
        "jump_height=-0.1",
        "jump_height=0",
        "jump_height=nan",
        "jump_height=1e9",
        "foreign env",
        "other version",
        "posture not the file's",
        "negative interval",
        "overlapping intervals",
        "missing muscle",
    ],
)
def test_a_wrong_reference_file_is_refused(tmp_path, monkeypatch, what):
    from optimal import reference

    good = json.loads((REFERENCE_DIR / "Jump-v0-squat.json").read_text())
    monkeypatch.setattr(reference, "REFERENCE_DIR", tmp_path)  # as if it were shipped
    path = tmp_path / "Jump-v0-squat.json"
    path.write_text(json.dumps(_broken(good, what)))
    with pytest.raises(ValueError, match="corrupt reference file"):
        load_reference(path=path)


def test_a_corrupt_shipped_reference_is_an_error_for_scoring_not_a_missing_optimum(
    tmp_path, monkeypatch
):
    import gymnasium as gym

    import envs  # noqa: F401
    from agents.scoring import ScoreWrapper, jump_reference_height
    from optimal import reference

    (tmp_path / "Jump-v0-squat.json").write_text("{not json")
    monkeypatch.setattr(reference, "REFERENCE_DIR", tmp_path)
    jump_reference_height.cache_clear()
    try:
        with pytest.raises(ValueError, match="corrupt reference file"):
            ScoreWrapper(gym.make("Jump-v0")).reset(seed=0)
        assert jump_reference_height("preferred") is None  # not shipped there: no optimum
    finally:
        jump_reference_height.cache_clear()


def test_a_reference_outside_the_shipped_folder_may_have_any_name(tmp_path):
    path = tmp_path / "candidate.json"
    path.write_text((REFERENCE_DIR / "Jump-v0-squat.json").read_text())
    assert load_reference(path=path).posture == "squat"


def test_trimming_drops_intervals_that_round_to_nothing():
    from envs.jumper.schedule import SwitchSchedule
    from optimal.reference import trimmed_switches

    schedule = SwitchSchedule({"VAS": [(0.1, 0.1000001), (0.2, 0.5)], "SOL": [(0.4999998, 0.6)]})
    assert trimmed_switches(schedule, 0.5)["VAS"] == [[0.2, 0.5]]
    assert trimmed_switches(schedule, 0.5)["SOL"] == []


def test_the_temp_file_a_new_reference_is_checked_in_passes_the_shipped_name_check():
    """bangbang.write_reference checks ``<name>.json.tmp`` in the shipped folder before it
    replaces the old file; the name check is for the shipped .json files only."""
    import dataclasses

    from optimal.reference import check_reference

    ref = load_reference("Jump-v0", "squat")
    check_reference(dataclasses.replace(ref, path=REFERENCE_DIR / "Jump-v0-squat.json.tmp"))
    with pytest.raises(ValueError, match="does not match the file name"):
        check_reference(dataclasses.replace(ref, path=REFERENCE_DIR / "Jump-v0-deep.json"))
