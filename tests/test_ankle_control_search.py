"""The control-step search of AnkleJump-v0 (optimal.ankle_control_search): scored as the env
steps, and never worse than the shipped per-control-step excitation it starts from."""

from __future__ import annotations

import json

import numpy as np
import pytest

from envs.ankle.simulator import AnkleSimulator
from optimal.ankle import env_replay
from optimal.ankle_control_search import evaluate, main
from optimal.reference import load_reference


@pytest.mark.parametrize("model", ["A", "B"])
def test_the_search_scores_held_levels_as_the_env_does(model):
    ref = load_reference("AnkleJump-v0", model)
    sim = AnkleSimulator(model, ref.physics_dt)
    rng = np.random.default_rng(0)
    levels = np.clip(ref.excitation_control + rng.normal(0.0, 0.1, len(ref.excitation_control)),
                     0.0, 1.0)  # fmt: skip
    for u in (ref.excitation_control, levels):
        h = evaluate(sim, u, ref.lean_deg)
        assert h == pytest.approx(env_replay(model, u, ref.physics_dt), rel=1e-9)
    assert evaluate(sim, ref.excitation_control, ref.lean_deg) == pytest.approx(
        ref.control_jump_height, rel=1e-9
    )


def test_a_short_search_keeps_its_start_and_resumes(tmp_path, capsys):
    assert main(["--models", "B", "--starts", "narrow", "--max-evals", "20",
                 "--out", str(tmp_path)]) == 0  # fmt: skip
    rec = json.loads((tmp_path / "B-narrow.json").read_text())
    assert rec["jump_height"] >= rec["start_jump_height"]
    ref = load_reference("AnkleJump-v0", "B")
    assert rec["start_jump_height"] == pytest.approx(ref.control_jump_height, rel=1e-9)
    best = env_replay("B", np.asarray(rec["excitation_control"]), ref.physics_dt)
    assert best == pytest.approx(rec["jump_height"], rel=1e-9)
    main(["--models", "B", "--starts", "narrow", "--out", str(tmp_path)])
    assert "skipped" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["--max-evals", "0", "--out", str(tmp_path)])


def test_the_schedule_start_is_the_search_record_the_reference_held_and_set_aside():
    from optimal.ankle_control_search import start_point

    ref = load_reference("AnkleJump-v0", "B")
    x0, to_levels = start_point("B", "schedule", ref)
    h = evaluate(AnkleSimulator("B", ref.physics_dt), to_levels(x0), ref.lean_deg)
    held = {r["start"]: r for r in ref.solver["rejected_for_the_ode"]}
    # optimal.ankle held the same record per control step and set it aside for the ODE check
    assert h == pytest.approx(held["warm, held per control step"]["jump_height"], rel=1e-9)
    assert len(to_levels(x0)) == len(ref.excitation_control)
