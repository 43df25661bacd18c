"""Landing: the impact by impulse theory, drops against an independent model, the simulator."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from envs.constants import GRAVITY
from envs.ground.impact import inelastic_impact
from envs.jumper import kernel, landing
from envs.jumper.body import PANDY_BODY
from envs.jumper.landing import heel_anchor
from envs.jumper.posture import posture_angles
from envs.jumper.simulator import JumperSimulator
from optimal.chain_ode import M_SEG, com_jacobians, positions
from optimal.depth import balanced_posture
from optimal.drops import against_model, drop

B = PANDY_BODY
TOE = landing.toe_anchor(B)
JOINTS = landing._chain_joints(B)
DROP_POSTURE = np.radians(landing.DROP_POSTURE_DEG)


def test_the_drop_posture_is_the_depth_familys_at_40_deg():
    np.testing.assert_allclose(landing.DROP_POSTURE_DEG, balanced_posture(40.0), atol=1e-6)


def _body_velocities(q, qd):
    """COM velocities (4, 2) and angular velocities (4,) of a joint-consistent motion."""
    return np.einsum("iak,k->ia", com_jacobians(q), qd), qd[2:]


def _energy(mass, inertia, v, w) -> float:
    return 0.5 * float(np.sum(mass[:, None] * v**2) + np.sum(inertia * w**2))


@pytest.mark.parametrize("point", ["toe", "heel", "flat"])
@pytest.mark.parametrize("seed", range(4))
def test_an_impact_keeps_what_impulse_theory_keeps(point, seed):
    """Momentum changes by the contact impulse alone, the angular momentum about a lone
    contact point is kept, the kinetic energy falls, the joints and the contact hold."""
    rng = np.random.default_rng(seed)
    q = np.r_[0.0, 0.0, rng.uniform(1.8, 2.8), rng.uniform(0.6, 1.6), rng.uniform(1.4, 2.6), 1.2]
    qd = rng.normal(0.0, 2.0, 6)
    v, w = _body_velocities(q, qd)
    mass, inertia = np.asarray(B.mass_kg), np.asarray(B.inertia_kgm2)
    anchor = heel_anchor(B) if point == "heel" else TOE
    hit = inelastic_impact(mass, inertia, q[2:], v, w, JOINTS, 0, anchor, point == "flat")
    dp = (mass[:, None] * (hit.velocity - v)).sum(0)
    np.testing.assert_allclose(dp, hit.impulse, atol=1e-9)
    e0, e1 = _energy(mass, inertia, v, w), _energy(mass, inertia, hit.velocity, hit.omega)
    assert e1 <= e0 and e0 - e1 == pytest.approx(hit.energy_lost, abs=1e-9)
    com = positions(q)
    c, s = math.cos(q[2]), math.sin(q[2])
    r = np.array([c * anchor[0] - s * anchor[1], s * anchor[0] + c * anchor[1]])
    contact = com[0] + r

    def angular_momentum(vel, om):
        arm = com - contact
        return float(np.sum(mass * (arm[:, 0] * vel[:, 1] - arm[:, 1] * vel[:, 0])) + inertia @ om)

    lost = angular_momentum(hit.velocity, hit.omega) - angular_momentum(v, w)
    assert lost == pytest.approx(hit.angular_impulse, abs=1e-9)  # 0 for a point contact
    foot_point = hit.velocity[0] + hit.omega[0] * np.array([-r[1], r[0]])
    np.testing.assert_allclose(foot_point, 0.0, atol=1e-12)
    if point == "flat":
        assert hit.omega[0] == pytest.approx(0.0, abs=1e-12)
    for i, j, ai, aj in JOINTS:  # each joint's two anchors move together
        vi = [hit.velocity[k] + hit.omega[k] * _perp(q[2 + k], a) for k, a in ((i, ai), (j, aj))]
        np.testing.assert_allclose(vi[0], vi[1], atol=1e-12)


def test_the_independent_model_is_lagranges_equations():
    """Its mass matrix gives the kinetic energy of its COM kinematics, and its forces are
    -dM/dt q' + dT/dq - dV/dq (finite differences of the Lagrangian)."""
    from optimal.chain_ode import I_SEG, forces, mass_matrix

    rng = np.random.default_rng(3)
    q, qd, eps = rng.normal(size=6), rng.normal(size=6), 1e-5
    v = (positions(q + eps * qd) - positions(q - eps * qd)) / (2 * eps)
    kinetic = 0.5 * float(np.sum(M_SEG[:, None] * v**2) + I_SEG @ qd[2:] ** 2)
    assert 0.5 * qd @ mass_matrix(q) @ qd == pytest.approx(kinetic, rel=1e-8)

    def diff(f, x, k):
        e = eps * np.eye(6)[k]
        return (f(x + e) - f(x - e)) / (2 * eps)

    def t_of(x):
        return 0.5 * qd @ mass_matrix(x) @ qd

    def v_of(x):
        return GRAVITY * float(M_SEG @ positions(x)[:, 1])

    m_dot = (mass_matrix(q + eps * qd) - mass_matrix(q - eps * qd)) / (2 * eps)
    expected = -m_dot @ qd + [diff(t_of, q, k) - diff(v_of, q, k) for k in range(6)]
    np.testing.assert_allclose(forces(q, qd, np.zeros(4)), expected, atol=1e-6)


def _perp(angle, a):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([-(s * a[0] + c * a[1]), c * a[0] - s * a[1]])


@pytest.mark.parametrize("height", [0.1, 0.3, 0.5])
def test_a_drop_lands_as_an_independent_reduced_coordinate_model(height):
    """Through the flight, the flat-foot impact and 0.2 s of stance, pymunk's landing follows
    Lagrange's equations integrated by scipy (tests/chain_model.py) under the same torques."""
    d = drop(height)
    m = against_model(d)
    t_touch = m["model_touch_down"]
    assert m["events"][0][1] == "touch"
    assert t_touch == pytest.approx(math.sqrt(2 * height / GRAVITY), abs=1e-6)
    assert 0.0 <= d.sim.touch_down_time - t_touch < d.sim.physics_dt  # the step it falls in
    assert d.sim.impacts[0]["point"] == "flat"
    np.testing.assert_allclose(d.sim.impacts[0]["impulse"], m["model_impulse"], rtol=1e-3)
    # 1 ms: pymunk's first-order steps (the next test refines them)
    assert m["joint_error_deg"] < 2.0 and m["com_error_m"] < 4e-3


@pytest.mark.slow
def test_the_drop_converges_to_the_independent_model_as_the_step_shrinks():
    errors = [against_model(drop(0.5, dt))["joint_error_deg"] for dt in (1e-3, 2.5e-4)]
    assert errors[1] < 0.5 * errors[0]


def _mechanical_energy(sim) -> float:
    rec = sim.body_records
    mass, inertia = np.asarray(B.mass_kg), np.asarray(B.inertia_kgm2)
    return _energy(mass, inertia, rec[:, 3:5], rec[:, 5]) + GRAVITY * float(mass @ rec[:, 2])


@pytest.mark.parametrize(
    ("knee_flexion", "tilt_deg", "height", "first"),
    [(40.0, -8.0, 0.3, "toe"), (40.0, 0.0, 0.3, "flat"), (60.0, 3.0, 0.1, "heel")],
)
def test_no_landing_adds_energy(knee_flexion, tilt_deg, height, first, monkeypatch):
    """The step back to the ground and the impact together never raise the energy; a heel
    landing pins the heel and brings the foot flat by a second impact."""
    jumps = []
    from envs.jumper import simulator

    for event, real in list(simulator._LANDING_EVENTS.items()):  # touch-, toe- and heel-down

        def measured(sim, real=real):
            e0 = _mechanical_energy(sim)
            real(sim)
            jumps.append(_mechanical_energy(sim) - e0)

        monkeypatch.setitem(simulator._LANDING_EVENTS, event, measured)
    sim = JumperSimulator(landing=True)
    u = sim.reset_drop(np.radians(balanced_posture(knee_flexion)), height)
    toe = kernel.foot_point(sim.body_records, *TOE)  # turned about the toe: heel down if > 0
    landing._move_rigidly(sim.bodies, toe, math.radians(tilt_deg), 0.0)
    sim._read_state()
    while sim.touch_down_time is None or sim.time < sim.touch_down_time + 0.1:
        sim.step(u)
    points = [i["point"] for i in sim.impacts]
    assert points[0] == first and (first != "heel" or points[1] == "toe-down")
    assert jumps and max(jumps) <= 1e-6 * sim.total_mass * GRAVITY
    assert sim.max_joint_gap() < 1e-4


def test_a_landing_simulator_jumps_as_jump_v0_until_it_lands():
    """Propulsion and flight are Jump-v0's bit for bit; then it lands and stands or falls."""
    from envs.jumper.sim import simulate, step_inputs
    from optimal.reference import load_reference

    ref = load_reference("Jump-v0", "squat")
    plain = simulate(ref.schedule, posture="squat")
    sim = JumperSimulator(landing=True)
    sim.reset(posture_angles("squat"))
    sim.run(*step_inputs(ref.schedule, sim.physics_dt, 3000), n_steps=3000)
    assert sim.lift_off_time == plain.lift_off_time
    assert sim.flights[0] == (plain.lift_off_time, plain.apex_height)
    assert sim.impacts[0]["time"] > plain.lift_off_time  # it flew on past the apex
    assert sim.impacts[0]["apex"] == plain.apex_height


def test_bad_drop_input_is_a_clear_error():
    with pytest.raises(ValueError, match="landing simulator"):
        JumperSimulator().reset_drop(DROP_POSTURE, 0.3)
    sim = JumperSimulator(landing=True)
    with pytest.raises(ValueError, match=r"drop height .* got -0.1"):
        sim.reset_drop(DROP_POSTURE, -0.1)
    with pytest.raises(ValueError, match="cannot be held in the air"):
        sim.reset_drop(posture_angles("squat"), 0.3)


def test_a_landed_simulator_pickles_and_continues_bit_for_bit():
    sim = JumperSimulator(landing=True)
    u = sim.reset_drop(DROP_POSTURE, 0.2)
    while sim.touch_down_time is None or sim.time < sim.touch_down_time + 0.02:
        sim.step(u)
    copy = pickle.loads(pickle.dumps(sim))
    for s in (sim, copy):
        s.run(u, n_steps=50)
    np.testing.assert_array_equal(copy.body_records, sim.body_records)
    assert copy.impacts == sim.impacts
