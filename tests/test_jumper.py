"""Jump-v0 and its pymunk simulator: physics checks and its own arguments (the gym contract:
test_env_contract.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import interp1d

import envs  # noqa: F401  (registers the environments)
from envs.constants import GRAVITY
from envs.jumper.body import PANDY_BODY
from envs.jumper.env import JumpEnv
from envs.jumper.posture import posture_angles, standing_com_height
from envs.jumper.schedule import EXTENSOR_PUSH, SwitchSchedule
from envs.jumper.sim import simulate
from envs.jumper.simulator import DEFAULT_PHYSICS_DT_S, JumperSimulator

JUMP = EXTENSOR_PUSH  # a fixed schedule that jumps (envs.jumper.schedule)


@pytest.fixture(scope="module")
def jump():
    return simulate(JUMP, physics_dt=5e-4)


# ---------------------------------------------------------------- physics
def test_the_schedule_jumps(jump):
    assert jump.failure is None
    assert jump.lift_off_time is not None and 0.2 < jump.lift_off_time < 0.6
    assert jump.jump_height > 0.1


def test_standing_com_height_is_the_weighted_segment_sum():
    # Upright: every segment vertical above the flat foot.
    m, c, ln = PANDY_BODY.mass_kg, PANDY_BODY.com_from_distal_m, PANDY_BODY.length_m
    ankle_y = ln[0] * math.sin(PANDY_BODY.foot_flat_theta1_rad)
    ys = [
        c[0] * math.sin(PANDY_BODY.foot_flat_theta1_rad),
        ankle_y + c[1],
        ankle_y + ln[1] + c[2],
        ankle_y + ln[1] + ln[2] + c[3],
    ]
    assert standing_com_height() == pytest.approx(np.dot(m, ys) / sum(m), rel=1e-12)


def test_impulse_momentum_over_the_stance(jump):
    mass = sum(PANDY_BODY.mass_kg)
    dt = np.diff(np.concatenate([[0.0], jump.time]))
    stance = ~jump.in_flight
    impulse = np.sum((jump.grf[stance, 1] - mass * GRAVITY) * dt[stance])
    k = int(np.flatnonzero(stance)[-1])
    assert impulse == pytest.approx(mass * jump.com_velocity[k, 1], rel=5e-3)


def test_height_function_is_constant_in_flight(jump):
    flight = jump.in_flight
    assert jump.time[flight][0] - 1.5 * 5e-4 < jump.lift_off_time <= jump.time[flight][0]
    vy = np.maximum(jump.com_velocity[flight, 1], 0.0)
    h = jump.com[flight, 1] + vy**2 / (2 * GRAVITY)
    rising = jump.com_velocity[flight, 1] > 0
    assert np.ptp(h[rising]) < 1e-9


def _pymunk_joint_gaps(sim: JumperSimulator) -> list[float]:
    """Anchor separations of every joint (and the toe pin on the ground), from pymunk."""
    gaps = [
        (j.a.local_to_world(j.anchor_a) - j.b.local_to_world(j.anchor_b)).length for j in sim.joints
    ]
    if sim.on_ground:
        t = sim.ground_constraints[0]
        gaps.append((t.b.local_to_world(t.anchor_b) - t.anchor_a).length)
    return gaps


def test_joint_gaps_stay_below_01_mm_and_the_kernel_measures_them():
    """The gap the kernel checks every step (max_joint_gap) is pymunk's, and stays small at
    the default step and solver iterations."""
    sim = JumperSimulator()
    sim.reset(posture_angles("squat"))
    worst = 0.0
    for k in range(2000):
        t = k * sim.physics_dt
        sim.step(JUMP.excitation(t))
        gap = sim.max_joint_gap()
        assert gap == pytest.approx(max(_pymunk_joint_gaps(sim)), rel=1e-6, abs=1e-12)
        worst = max(worst, gap)
        if sim.at_apex():
            break
    assert sim.lift_off_time is not None
    assert 0.0 < worst < 1e-4


def test_physics_dt_convergence_of_jump_height():
    """The default step (1 ms) is within 0.5 % of the height at 0.125 ms (measured -0.23 %)."""
    steps = (DEFAULT_PHYSICS_DT_S, 1.25e-4)
    h = [simulate(JUMP, physics_dt=dt, record=False).jump_height for dt in steps]
    assert abs(h[0] / h[1] - 1) < 5e-3


def test_jump_height_is_nearly_continuous_as_lift_off_moves_between_physics_steps():
    """Shifting the whole schedule moves lift-off across seven physics steps.

    The height's largest second difference over 0.05 ms shifts was 4.6e-4 of the height with
    the toe pin held for the whole step in which the reaction crosses zero, and is 1.6e-4 with
    the pin's pull after the crossing given back (JumperSimulator._lift_off); the remainder
    is the integrator's dependence on where lift-off falls in the step grid.
    """
    sim = JumperSimulator(5e-4)
    heights, lift_offs = [], []
    for d in np.arange(-1.5e-3, 1.5e-3, 5e-5):
        ivs = {
            k: [(t_on + 0.02 + d, t_off) for t_on, t_off in v] for k, v in JUMP.intervals.items()
        }
        tr = simulate(SwitchSchedule(ivs), sim=sim, record=False)
        heights.append(tr.jump_height)
        lift_offs.append(tr.lift_off_time)
    h = np.array(heights)
    assert np.ptp(lift_offs) > 6 * sim.physics_dt
    assert np.max(np.abs(np.diff(h, 2))) < 2.5e-4 * h.mean()


def test_lift_off_time_converges_with_the_physics_step():
    t = [simulate(JUMP, physics_dt=dt, record=False).lift_off_time for dt in (5e-4, 6.25e-5)]
    assert abs(t[0] - t[1]) < 0.5e-3
    # and at the default step within one step of the finest (measured 0.67 ms at 1 ms)
    t_default = simulate(JUMP, physics_dt=DEFAULT_PHYSICS_DT_S, record=False).lift_off_time
    assert abs(t_default - t[1]) < DEFAULT_PHYSICS_DT_S


def test_a_reset_simulator_runs_like_a_new_one_bit_for_bit():
    sim = JumperSimulator()  # the default physics step, as the fresh one below
    simulate(JUMP, posture="deep", sim=sim)
    reused = simulate(JUMP, posture="squat", sim=sim)
    fresh = simulate(JUMP, posture="squat")
    assert np.array_equal(reused.phi, fresh.phi) and np.array_equal(reused.grf, fresh.grf)
    assert reused.jump_height == fresh.jump_height


@pytest.mark.parametrize("posture", ["squat", "preferred", "deep"])
def test_static_excitation_holds_the_squat(posture):
    sim = JumperSimulator(5e-4)
    u = sim.reset(posture_angles(posture))
    q0 = sim.joint_angles.copy()
    for _ in range(600):  # 0.3 s
        sim.step(u)
    assert np.max(np.abs(np.degrees(sim.joint_angles - q0))) < 0.5
    assert sim.phase == "flat"


def _lagrange_rhs(phi_fixed_foot, moments_of_t, body=PANDY_BODY):
    """Reduced-coordinate equations of shank, thigh, HAT on the fixed flat foot."""
    m = np.asarray(body.mass_kg)
    c = np.asarray(body.com_from_distal_m)
    ln = np.asarray(body.length_m)
    inertia = np.asarray(body.inertia_kgm2)
    idx = [1, 2, 3]

    def coeff(i, j):  # lever of segment j in the COM position of segment i
        return ln[j] if j < i else (c[i] if j == i else 0.0)

    def rhs(t, y):
        phi = np.concatenate([[phi_fixed_foot], y[:3]])
        w = np.concatenate([[0.0], y[3:]])
        mm = np.zeros((3, 3))
        rhs_v = np.zeros(3)
        ma, mk, mh = moments_of_t(t)
        tau = np.array([ma + mk, -mk - mh, mh])
        for r, j in enumerate(idx):
            for s_, k in enumerate(idx):
                mm[r, s_] = sum(m[i] * coeff(i, j) * coeff(i, k) for i in range(4)) * math.cos(
                    phi[j] - phi[k]
                )
            mm[r, r] += inertia[j]
            cor = sum(
                m[i] * coeff(i, j) * coeff(i, k) * math.sin(phi[j] - phi[k]) * w[k] ** 2
                for i in range(4)
                for k in idx
            )
            grav = GRAVITY * math.cos(phi[j]) * (m[j] * c[j] + ln[j] * m[j + 1 :].sum())
            rhs_v[r] = tau[r] - cor - grav
        acc = np.linalg.solve(mm, rhs_v)
        return np.concatenate([y[3:], acc])

    return rhs


def test_pymunk_agrees_with_reduced_coordinate_model_until_heel_off():
    sim = JumperSimulator(5e-4)
    sim.reset(posture_angles("squat"))
    times, phis, moments = [0.0], [sim.phi.copy()], []
    from envs.jumper.muscle_params import N_LEGS

    while sim.phase == "flat" and sim.time < 0.5:
        sim.step(JUMP.excitation(sim.time))
        moments.append(sim.muscles.moments * N_LEGS)
        times.append(sim.time)
        phis.append(sim.phi.copy())
    times, phis = np.array(times), np.array(phis)
    assert len(times) > 50
    # Torque applied over step k is held: piecewise-constant interpolation at step starts.
    m_of_t = interp1d(
        times[:-1],
        np.array(moments),
        axis=0,
        kind="previous",
        bounds_error=False,
        fill_value=(moments[0], moments[-1]),
    )
    rhs = _lagrange_rhs(phis[0, 0], m_of_t)
    ode = solve_ivp(
        rhs,
        (0, times[-1]),
        np.concatenate([phis[0, 1:], np.zeros(3)]),
        t_eval=times,
        rtol=1e-9,
        atol=1e-11,
        max_step=5e-4,
    )
    err = np.degrees(np.abs(ode.y[:3].T - phis[:, 1:]))
    assert np.max(err) < 0.5


# ---------------------------------------------------------------- gym contract
@pytest.mark.parametrize("mode", ["dense", "sparse"])
def test_return_is_rise_of_height_and_jump_height_is_above_standing(mode):
    # Sparse and dense returns agreeing: tests/test_env_contract.py.
    env = JumpEnv(reward_mode=mode)
    env.reset()
    h0 = env.sim.height_function()
    total, t = 0.0, 0.0
    while True:
        _, r, term, trunc, info = env.step(JUMP.excitation(t))
        t += env.dt
        total += r
        if term or trunc:
            break
    assert info["phase"] == "flight" and info["failure"] is None
    assert total == pytest.approx(info["apex_height"] - h0, abs=1e-12)
    assert info["jump_height"] == pytest.approx(info["apex_height"] - env.sim.standing_com_height)


def test_bad_arguments_and_options_raise():
    with pytest.raises(ValueError, match="whole multiple"):
        JumpEnv(control_dt=0.01, physics_dt=3e-4)
    with pytest.raises(ValueError, match="posture must be one of"):
        JumpEnv(posture="crouch")
    env = JumpEnv()
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"angles": (90, 90, 90)})
    _obs, _ = env.reset(options={"joint_angles_deg": (100.0, 110.0, 100.0)})
    assert np.degrees(env.sim.joint_angles) == pytest.approx([100.0, 110.0, 100.0], abs=1e-6)


def test_static_hold_ground_reaction_is_body_weight_from_the_first_step():
    sim = JumperSimulator(5e-4)
    u = sim.reset(posture_angles("squat"))
    weight = sim.total_mass * GRAVITY
    for _ in range(20):
        sim.step(u)
        assert sim.grf[1] == pytest.approx(weight, rel=1e-3)


def test_a_simulator_without_its_step_log_refuses_to_pickle_after_stepping():
    import pickle

    sim = JumperSimulator(5e-4)
    u = sim.reset(posture_angles("squat"))
    sim.record_log = False
    pickle.dumps(sim)  # at the reset state there is nothing to replay
    sim.step(u)
    with pytest.raises(pickle.PicklingError, match="record_log"):
        pickle.dumps(sim)
