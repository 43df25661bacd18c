"""Landing: the jumper's foot meets the ground again after a flight (JumpLand-v0).

With ``landing`` on, the step kernel flies on past the apex and returns at the end of the
physics step in which a foot point, the toe or the heel, reached the ground.  Then:

1. **Back to the ground.**  The step overshot the contact by at most one step of fall.  The
   chain is moved rigidly (joints untouched) so that the foot point is exactly on the ground:
   translated up by the penetration, and, where the foot landed flat, first turned about the
   toe until the foot lies flat.  The translation's potential energy is taken out of the
   vertical velocity (all bodies alike), so the correction adds no energy.
2. **The impact** (``envs.ground.impact``): a perfectly inelastic, non-sliding impulse at the
   contact point (and, for a flat foot, on the foot's rotation), with the joints kept.
3. **Stance.**  The toe is pinned where it landed and the heel stop re-engaged (toe or flat
   landing); a heel landing pins the heel, and when the toe then reaches the ground the foot
   comes flat by a second impact (``Event.TOE_DOWN``) and the toe pin and heel stop take over.
   The vertical reaction turning negative releases the pin as at take-off (a bounce).

The impulse is not a force over a step: the step it happens in reads no ground reaction, and
each impact (time, point, impulse, energy lost) is kept in ``sim.impacts``.
"""

from __future__ import annotations

import math

from envs.constants import GRAVITY
from envs.ground.contact import heel_stop, joint, toe_pin
from envs.ground.impact import inelastic_impact
from envs.jumper import kernel
from envs.jumper.body import BodyParameters

# The default drop start: the knee flexed 40 deg, the ankle dorsiflexed in Domire & Challis's
# deep-squat ratio, the hip over the mid-foot (optimal.depth.balanced_posture(40)); the muscles
# can hold it in the air and standing (the squat's passive moments they cannot cancel in the air).
DROP_POSTURE_DEG = (112.272921, 140.0, 114.6478)


def toe_anchor(body: BodyParameters) -> tuple[float, float]:
    """The toe in the foot's frame, from the foot's COM (m): the foot's distal end."""
    return (-body.com_from_distal_m[0], 0.0)


def heel_anchor(body: BodyParameters) -> tuple[float, float]:
    """The heel in the foot's frame, from the foot's COM (m): the point of the floor under the
    ankle when the foot is flat (``JumperSimulator.reset`` puts the heel there)."""
    th = body.foot_flat_theta1_rad
    reach = body.length_m[0] * math.cos(th)  # toe to heel along the floor
    return (-body.com_from_distal_m[0] + reach * math.cos(th), reach * math.sin(th))


def _chain_joints(body: BodyParameters) -> list[tuple]:
    """(i, i + 1, anchor on i, anchor on i + 1) of the ankle, knee and hip."""
    c, ln = body.com_from_distal_m, body.length_m
    return [(i, i + 1, (ln[i] - c[i], 0.0), (-c[i + 1], 0.0)) for i in range(3)]


def _move_rigidly(bodies, about, turn: float, lift: float) -> None:
    """Turn every body by ``turn`` (rad) about the point ``about``, then lift it by ``lift``."""
    c, s = math.cos(turn), math.sin(turn)
    for b in bodies:
        x, y = b.position.x - about[0], b.position.y - about[1]
        b.position = (about[0] + c * x - s * y, about[1] + s * x + c * y + lift)
        b.angle = b.angle + turn


def _impact(sim, anchor, fix_angle: bool, point: str) -> None:
    """Apply the inelastic impact at the foot point ``anchor`` and record it."""
    bp, bodies = sim.body_params, sim.bodies
    hit = inelastic_impact(
        bp.mass_kg,
        bp.inertia_kgm2,
        [b.angle for b in bodies],
        [tuple(b.velocity) for b in bodies],
        [b.angular_velocity for b in bodies],
        _chain_joints(bp),
        0,
        anchor,
        fix_angle,
    )
    for b, v, w in zip(bodies, hit.velocity, hit.omega, strict=True):
        b.velocity = (float(v[0]), float(v[1]))
        b.angular_velocity = float(w)
    sim.impacts.append(
        {
            "time": sim.time,
            "point": point,
            "impulse": hit.impulse.tolist(),
            "angular_impulse": hit.angular_impulse,
            "energy_lost": hit.energy_lost,
            "apex": sim.flight_height,  # the apex of the flight that ended here
        }
    )


def _pin(sim, anchor, heel: bool) -> None:
    """Pin the foot point ``anchor`` where it is on the ground; add the heel stop unless the
    heel is the pin."""
    x, _ = kernel.foot_point(sim.body_records, anchor[0], anchor[1])
    for c in sim.ground_constraints:
        sim.space.remove(c)
    foot = sim.bodies[0]
    if heel:
        sim.ground_constraints = [joint(sim.space.static_body, foot, (x, 0.0), anchor)]
    else:
        stop = heel_stop(sim.space, foot, sim.body_params.foot_flat_phi0_rad)
        sim.ground_constraints = [toe_pin(sim.space, foot, anchor, at=(x, 0.0)), stop]
    sim.space.add(*sim.ground_constraints)
    s = sim._state[0]
    s["pin_point"] = (x, 0.0)
    s["pin_anchor"] = anchor
    s["heel_pinned"] = 1.0 if heel else 0.0


def _settle(sim) -> None:
    """After an impact: read the new state, no ground reaction for the impact's step."""
    sim._read_state()
    sim.grf[:] = 0.0
    sim._state["grf_prev"][0] = 0.0


def touch_down(sim) -> None:
    """The foot reached the ground in flight: back to the ground, impact, stance."""
    _apex_reached(sim)
    bp = sim.body_params
    rec = sim.body_records
    toe, heel = toe_anchor(bp), heel_anchor(bp)
    toe_x, toe_y = kernel.foot_point(rec, *toe)
    heel_y = kernel.foot_point(rec, *heel)[1]
    flat = toe_y <= 0.0 and heel_y <= 0.0  # both within the step: it came down flat
    turn = bp.foot_flat_phi0_rad - rec[0, 0] if flat else 0.0  # ANGLE column
    _move_rigidly(sim.bodies, (toe_x, toe_y), turn, 0.0)
    sim._read_state()
    rec = sim.body_records
    lift = -min(kernel.foot_point(rec, *toe)[1], kernel.foot_point(rec, *heel)[1])
    vy = sim.com_velocity[1]
    # the fall over ``lift`` taken back out of the speed: the move adds no energy
    slow = -math.sqrt(max(vy * vy - 2.0 * GRAVITY * lift, 0.0)) - vy if vy < 0.0 else 0.0
    _move_rigidly(sim.bodies, (0.0, 0.0), 0.0, lift)
    for b in sim.bodies:
        b.velocity = (b.velocity.x, b.velocity.y + slow)
    on_heel = heel_y < toe_y and not flat
    point = "flat" if flat else ("heel" if on_heel else "toe")
    _impact(sim, heel if on_heel else toe, flat, point)
    sim._read_state()  # the moved bodies, for the pin's ground point
    _pin(sim, heel if on_heel else toe, on_heel)
    sim._state["heel_up"] = 1.0 if point == "toe" else 0.0
    sim.on_ground = True
    if sim.touch_down_time is None:
        sim.touch_down_time = sim.time
        sim._state["landed"] = 1.0
    _settle(sim)


def _apex_reached(sim) -> None:
    """A flight that ends with the COM still rising reached no ballistic apex: its record
    (and the flight height) becomes the highest COM height it did reach, the present one."""
    if sim.flights and sim.com_velocity[1] > 0.0:
        sim.flight_height = float(sim.com[1])
        sim.flights[-1] = (sim.flights[-1][0], sim.flight_height)


def _come_flat(sim, pivot, point: str) -> None:
    """The chain turned about the foot point ``pivot`` until the foot lies flat, then the
    flat impact (toe stopped, foot rotation stopped), recorded as ``point``."""
    bp = sim.body_params
    rec = sim.body_records
    about = kernel.foot_point(rec, *pivot)
    _move_rigidly(sim.bodies, about, bp.foot_flat_phi0_rad - rec[0, 0], 0.0)
    _impact(sim, toe_anchor(bp), True, point)


def toe_down(sim) -> None:
    """Landed on the heel, the toe has now reached the ground: the foot comes flat about
    the heel, then the toe pin and heel stop."""
    _come_flat(sim, heel_anchor(sim.body_params), "toe-down")
    sim._read_state()
    _pin(sim, toe_anchor(sim.body_params), False)
    _settle(sim)


def heel_down(sim) -> None:
    """Standing on the toe after a landing, the heel has reached the ground: the foot comes
    flat about the toe, and the heel stop then holds it (left to pymunk's stop, a
    stiff-legged heel strike came back up at 1 m/s, its joint errors corrected within a
    step)."""
    _come_flat(sim, toe_anchor(sim.body_params), "heel-down")
    _settle(sim)


def lift_into_flight(sim, height_m: float) -> None:
    """From the static start just set up, lift the jumper ``height_m`` (> 0) into the air at
    rest, the foot's lowest point that high (a drop)."""
    if not (math.isfinite(height_m) and height_m > 0.0):
        raise ValueError(f"a drop height must be a positive number of metres, got {height_m!r}")
    for c in sim.ground_constraints:
        sim.space.remove(c)
    sim.ground_constraints = []
    _move_rigidly(sim.bodies, (0.0, 0.0), 0.0, float(height_m))
    sim.on_ground = False
    sim._read_state()
    sim.grf[:] = 0.0
    sim.initial_com = sim.com.copy()
    sim.flight_height = float(sim.com[1])  # the drop's apex is its start
