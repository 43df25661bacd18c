"""The simulation core of Jump-v0: an excitation schedule in, the jump out (no gymnasium).

:func:`simulate` runs the jumper (``envs.jumper.simulator.JumperSimulator``) from a static
posture under an excitation schedule (switch times, exact inside physics steps, or a callable
of time) to the flight apex, and returns the :class:`Trajectory` and the jump height.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from envs.ground.chipmunk import ANGLE, OMEGA
from envs.jumper.layout import SAMPLE_DTYPE
from envs.jumper.posture import posture_angles
from envs.jumper.schedule import SwitchSchedule, step_inputs
from envs.jumper.simulator import DEFAULT_PHYSICS_DT_S, JumperSimulator

SERIES = (
    "time",
    "phi",
    "phi_dot",
    "com",
    "com_velocity",
    "grf",
    "activation",
    "tendon_force",
    "excitation",
)
"""The per-sample arrays of a :class:`Trajectory` (``in_flight`` aside)."""


@dataclass
class Trajectory:
    """Result of :func:`simulate`; arrays are sampled at the end of every physics step."""

    time: np.ndarray
    phi: np.ndarray
    phi_dot: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    grf: np.ndarray
    activation: np.ndarray
    tendon_force: np.ndarray
    excitation: np.ndarray
    jump_height: float
    apex_height: float
    lift_off_time: float | None
    heel_off_time: float | None
    standing_com_height: float
    failure: str | None
    max_ground_height: float = -math.inf  # highest H reached while on the ground (m)
    in_flight: np.ndarray | None = None  # per sample: the toe pin has been removed


def simulate(
    schedule: SwitchSchedule | Callable[[float], np.ndarray],
    posture: str | Sequence[float] = "squat",
    physics_dt: float = DEFAULT_PHYSICS_DT_S,
    t_max: float = 2.0,
    record: bool = True,
    sim: JumperSimulator | None = None,
) -> Trajectory:
    """Run the jumper from a static squat under an excitation schedule, to the flight apex.

    Args:
        schedule: a :class:`SwitchSchedule` (switch times placed exactly inside physics steps,
            so the result is continuous in them) or a callable ``u(t) -> (8,)`` sampled at the
            start of every physics step.
        posture: a named posture or joint angles (ankle, knee, hip) in degrees.
        physics_dt: physics step in s.
        t_max: give up at this time (s).
        record: keep the time series (off for a cheaper objective evaluation).
        sim: reuse this simulator (its physics_dt is used).

    Returns:
        The :class:`Trajectory`; ``jump_height`` is the apex COM height minus the standing COM
        height (Pandy's definition), ``-inf`` if the jumper never leaves the ground.
    """
    if sim is None:
        sim = JumperSimulator(physics_dt)
    dt = sim.physics_dt
    sim.reset(posture_angles(posture))
    sim.record_log = False  # no pickling by replay needed here
    n_max = round(t_max / dt)
    out = np.zeros(n_max, dtype=SAMPLE_DTYPE) if record else None
    if isinstance(schedule, SwitchSchedule):  # one compiled run; it stops at the apex etc.
        done = sim.run(*step_inputs(schedule, dt, n_max), n_steps=n_max, out=out)
    else:  # sampled at the start of every physics step
        done = 0
        while done < n_max:
            u = np.clip(np.asarray(schedule(done * dt), dtype=float), 0.0, 1.0)
            done += sim.run(u, n_steps=1, out=None if out is None else out[done : done + 1])
            if sim.failure is not None or sim.at_apex() or (sim.on_ground and sim.collapsed()):
                break
    return _trajectory(sim, out[:done] if out is not None else np.zeros(0, SAMPLE_DTYPE))


def _trajectory(sim: JumperSimulator, samples: np.ndarray) -> Trajectory:
    """The :class:`Trajectory` of a finished run from its samples."""
    in_flight = not sim.on_ground and sim.failure is None
    apex = sim.height_function() if in_flight else -math.inf
    time = np.arange(1, len(samples) + 1) * sim.physics_dt
    if sim.lift_off_step_end is None:
        flying = np.zeros(len(samples), bool)
    else:
        flying = time >= sim.lift_off_step_end - 0.5 * sim.physics_dt

    def field(name, *index):
        return np.ascontiguousarray(samples[name][(slice(None), *index)])

    return Trajectory(
        time=time,
        phi=field("bodies", slice(None), ANGLE),
        phi_dot=field("bodies", slice(None), OMEGA),
        com=field("com"),
        com_velocity=field("com_velocity"),
        grf=field("grf"),
        activation=field("activation"),
        tendon_force=field("tendon_force"),
        excitation=field("excitation"),
        jump_height=apex - sim.standing_com_height,
        apex_height=apex,
        lift_off_time=sim.lift_off_time,
        heel_off_time=sim.heel_off_time,
        standing_com_height=sim.standing_com_height,
        failure=sim.failure,
        max_ground_height=sim.max_ground_height,
        in_flight=flying,
    )
