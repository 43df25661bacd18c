"""The shipped AnkleJump-v0 optima: replayed, checked against the paper's calibration and the
independent integration (optimal.ankle, optimal/reference/AnkleJump-v0-*.json)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from envs.ankle.params import MODELS
from envs.ankle.simulator import AnkleSimulator
from optimal.ankle import CALIBRATION_TARGETS, ODE_TOLERANCE, env_replay
from optimal.ankle_ode import replay as ode_replay
from optimal.ankle_optimum import plant_for, three_phase_answers
from optimal.reference import ReferenceNotFoundError, load_reference


@pytest.mark.parametrize("model", MODELS)
def test_the_reference_replays_to_its_height(model):
    ref = load_reference("AnkleJump-v0", model)
    sim = AnkleSimulator(model, ref.physics_dt)
    sim.reset(ref.lean_deg)
    u = ref.excitation_physics
    sim.run(u, n_steps=len(u))
    assert sim.at_apex()
    height = sim.height_function() - sim.standing_com_height
    assert height == pytest.approx(ref.jump_height, rel=1e-3)
    assert sim.lift_off_time == pytest.approx(ref.lift_off_time, abs=2 * ref.physics_dt)
    # What an agent acting every control step can do: the per-control-step excitation.
    env_h = env_replay(model, ref.excitation_control, ref.physics_dt)
    assert env_h == pytest.approx(ref.control_jump_height, rel=1e-9)
    # held per control step it may score above the optimum by a physics-step artefact, no more
    assert ref.control_jump_height <= ref.jump_height * (1 + ODE_TOLERANCE)


@pytest.mark.parametrize("model", MODELS)
def test_the_shipped_optimum_is_the_best_known(model):
    ref = load_reference("AnkleJump-v0", model)
    zwl = ref.solver["three_phase_zwl"]["jump_height"]
    # From the env's start (a 1 deg lean, a 2 s limit) the separatrix is approached, not
    # reached: the three-phase jump is within 1 % of ZWL's answer, or beaten.
    assert ref.jump_height >= 0.99 * zwl
    # Every direct-search result is below the shipped one, or was rejected because the
    # independent integration did not confirm its height (a physics-step artefact).
    rejected = {r["start"] for r in ref.solver["rejected_for_the_ode"]}
    for rec in ref.solver["direct_search"]:
        if rec["start"] not in rejected:
            # (the search switches inside physics steps; the reference holds their mean)
            assert rec["jump_height"] <= ref.jump_height * (1 + 1e-4), rec["start"]
    for rec in ref.solver["rejected_for_the_ode"]:
        assert abs(rec["jump_height"] / rec["ode_jump_height"] - 1) >= ODE_TOLERANCE
    assert abs(ref.solver["ode_replay"]["relative_difference"]) < ODE_TOLERANCE


def test_the_independent_integration_agrees_within_a_tenth_of_a_percent():
    ref = load_reference("AnkleJump-v0", "C")
    ode = ode_replay(plant_for("C"), ref.excitation_physics, ref.physics_dt, ref.lean_deg)
    assert ode.jump_height == pytest.approx(ref.jump_height, rel=1e-3)


@pytest.mark.parametrize("model", sorted(CALIBRATION_TARGETS))
def test_the_shipped_torque_angle_curve_gives_zwl_nominal_heights(model):
    # The only fit: T0's two constants on A's and B's nominal P' (ZWL Figs 5 and 6).
    h = three_phase_answers(model).jump_height
    assert h == pytest.approx(CALIBRATION_TARGETS[model], rel=2e-4)


def test_a_missing_or_corrupt_reference_is_named(tmp_path):
    with pytest.raises(ReferenceNotFoundError, match="model 'D'"):
        load_reference("AnkleJump-v0", "D")
    ref_path = load_reference("AnkleJump-v0", "A").path
    data = json.loads(ref_path.read_text())
    data["excitation_physics"][3] = 1.5
    bad = tmp_path / "AnkleJump-v0-A.json"
    bad.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="excitation_physics"):
        load_reference(path=bad)
    data["excitation_physics"][3] = 0.0
    data["model"] = "B"
    bad.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="file name"):
        load_reference(path=bad)


def test_the_three_phase_boundary_keeps_the_heel_loaded_at_the_toes():
    """Along phase II the centre of pressure is at the toes (R = 0) with 0 <= u <= 1."""
    from optimal.ankle_phases import boundary_excitation, separatrix

    plant = plant_for("C")
    sol = separatrix(plant, True)
    for t in np.linspace(0.0, sol.t[-1] * 0.9, 25):
        th2, w2 = sol.sol(t)
        t_star = plant.boundary_torque(th2, w2)
        assert plant.heel_down(th2, w2, t_star)[1] == pytest.approx(0.0, abs=1e-9)
        if th2 > math.radians(75.0):
            assert 0.0 <= boundary_excitation(plant, th2, w2) <= 1.0
