"""Physics of the ankle-only jumper (envs.ankle) and its optimum (optimal.ankle*)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from envs.ankle.actuator import actuator_record, advance, torque
from envs.ankle.kernel import SAMPLE_DTYPE
from envs.ankle.params import MODELS, ZWL_ACTUATOR, ZWL_BODY
from envs.ankle.simulator import AnkleSimulator
from envs.constants import GRAVITY
from optimal.ankle_dynamics import Plant


def test_the_reconstructed_geometry_puts_the_balance_point_where_zwl_report_it():
    # ZWL L910: the vertical jump's reversal state on the boundary is at theta2 = 82.6 deg,
    # next to the balance point (COM over the toes).
    assert ZWL_BODY.balance_theta2_deg == pytest.approx(82.40, abs=0.01)
    assert abs(ZWL_BODY.balance_theta2_deg - 82.6) < 0.3


@pytest.mark.parametrize("model", MODELS)
def test_a_static_hold_at_the_start_stays_put(model):
    sim = AnkleSimulator(model)
    start = sim.body_records.copy()
    assert sim.grf[1] == pytest.approx(sim.total_mass * GRAVITY)
    sim.run(sim.static_excitation, n_steps=round(1.0 / sim.physics_dt))
    assert sim.failure is None and sim.phase == "flat"
    assert abs(sim.theta2 - start[1, 0]) < 1e-4
    assert sim.grf[1] == pytest.approx(sim.total_mass * GRAVITY, rel=1e-4)
    assert sim.max_joint_gap() < 1e-6


def test_the_com_at_reset_is_zwl_app_a_com():
    sim = AnkleSimulator("A")
    sim.reset(0.0)
    assert sim.com[1] == pytest.approx(ZWL_BODY.standing_com_height_m, abs=1e-6)
    assert sim.com[0] == pytest.approx(-ZWL_BODY.a1_m * math.cos(math.radians(34.31)), abs=1e-6)


@pytest.mark.parametrize("model", MODELS)
def test_the_compiled_torque_step_matches_the_ode_of_the_same_model(model):
    """The kernel's exact step against a fine RK4 of optimal.ankle_dynamics' state rate."""
    rec = actuator_record(model, ZWL_ACTUATOR)[0]
    plant = Plant(ZWL_BODY, ZWL_ACTUATOR, model)
    theta, omega, u = math.radians(125.0), 2.0, 0.8
    x0 = plant.state_for_torque(60.0, theta)
    x, dt = x0, 0.01
    exact = advance(x0, u, u, dt, theta, omega, dt, rec)
    h = dt / 1000
    for _ in range(1000):
        k1 = plant.state_rate(x, u, theta, omega)
        k2 = plant.state_rate(x + h / 2 * k1, u, theta, omega)
        k3 = plant.state_rate(x + h / 2 * k2, u, theta, omega)
        k4 = plant.state_rate(x + h * k3, u, theta, omega)
        x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert exact == pytest.approx(x, rel=1e-9, abs=1e-12)
    assert torque(exact, theta, rec) == pytest.approx(plant.torque(x, theta), rel=1e-8)


def test_model_c_tendon_goes_slack_instead_of_pushing():
    rec = actuator_record("C", ZWL_ACTUATOR)[0]
    x = math.log1p(20.0 / 50.0) / 60.0  # 20 N m
    for _ in range(200):  # fast plantarflexion with the muscle off
        x = advance(x, 0.0, 0.0, 1e-3, math.radians(140.0), 15.0, 1e-3, rec)
    assert x < 0.0 and torque(x, math.radians(140.0), rec) == 0.0


def test_a_variant_curve_is_a_shift_in_theta():
    # ZWL L532: the nominal curve times a constant "is equivalent to a shift with respect to
    # theta" (the unsaturated curve is exponential).
    scaled = dataclasses.replace(ZWL_ACTUATOR, t0_scale=1.2)
    shift = math.log(1.2) / ZWL_ACTUATOR.t0_decay_per_rad
    for deg in (125.0, 135.0, 150.0):
        th = math.radians(deg)
        assert scaled.t0(th) == pytest.approx(min(340.0, ZWL_ACTUATOR.t0(th - shift)), rel=1e-12)


def test_the_heel_lifts_and_comes_back_down():
    sim = AnkleSimulator("B")
    dt = sim.physics_dt
    n = round(1.3 / dt)
    u = np.zeros(n)  # fall forward past the balance point, a short push, relax again
    u[round(0.85 / dt) : round(0.95 / dt)] = 0.6
    out = np.zeros(n, SAMPLE_DTYPE)
    done = sim.run(u, n_steps=n, out=out)
    foot = out["bodies"][:done, 0, 0]
    flat = foot >= math.pi - math.radians(34.31) - 1e-4
    assert sim.failure is None and sim.on_ground
    assert not flat.all() and flat[-1], "the heel must lift, then come back down"
    assert sim.heel_off_time is not None


def test_flight_is_ballistic_and_lift_off_interpolated():
    sim = AnkleSimulator("B")
    n = round(2.0 / sim.physics_dt)
    u = np.zeros(n)
    u[round(0.9 / sim.physics_dt) :] = 1.0
    out = np.zeros(n, SAMPLE_DTYPE)
    done = sim.run(u, n_steps=n, out=out)
    assert sim.at_apex() and sim.lift_off_time is not None
    assert sim.lift_off_step_end - 1.5 * sim.physics_dt <= sim.lift_off_time
    assert sim.lift_off_time <= sim.lift_off_step_end
    t = np.arange(1, done + 1) * sim.physics_dt
    flying = t > sim.lift_off_step_end + 1e-12
    y, vy = out["com"][:done, 1][flying], out["com_velocity"][:done, 1][flying]
    h = y + np.maximum(vy, 0.0) ** 2 / (2 * GRAVITY)
    assert np.ptp(h[vy > 0]) < 1e-9  # H is constant in flight: no pymunk g dt^2 / 2 rise


def test_a_piecewise_constant_excitation_is_averaged_exactly_per_step():
    from optimal.ankle import per_step_mean

    levels, ends = np.array([0.0, 1.0, 0.25, 1.0]), np.array([0.30013, 0.70007, 0.9, 2.0])
    dt = 2.5e-4
    u = per_step_mean(levels, ends, dt, round(2.0 / dt))
    widths = np.diff(np.concatenate([[0.0], ends]))
    assert u.sum() * dt == pytest.approx(float(levels @ widths), rel=1e-12)
    assert u[0] == 0.0 and u[-1] == pytest.approx(1.0, abs=1e-9)
    k = int(0.30013 // dt)
    assert u[k] == pytest.approx((k * dt + dt - 0.30013) / dt)  # the switch's step


def test_the_direct_search_height_is_continuous_in_a_switch_time():
    """Switch times act exactly inside physics steps: no 1/dt staircase in the objective."""
    from optimal.ankle_search import NODES, evaluate

    sim = AnkleSimulator("B")
    base = np.concatenate([np.where(np.arange(NODES) < 11, 0.0, 1.0), np.zeros(NODES)])
    heights = []
    for shift in np.linspace(0.0, 1e-3, 9):  # moves every switch by up to 4 physics steps
        x = base.copy()
        x[NODES] = math.log(1.0 + shift / (2.0 / NODES))
        heights.append(evaluate(sim, x, 1.0))
    steps = np.abs(np.diff(heights))
    assert np.all(np.isfinite(heights)) and steps.max() < 3 * np.median(steps) + 1e-9
