"""A shipped reference replayed through the Jump-v0 environment, as an agent would act.

The env holds each action for a control step, so a switch inside a control step is given as
the fraction of the step the muscle is on (``Reference.held_excitation``).  The gap between
this and the simulation core's exact switch times is what a policy acting every control step
cannot recover.

    python -m optimal.env_replay [--posture squat] [--control-dt 0.01 0.02 0.03]

prints, per control step, the env's jump height and its % of the reference's: what a policy
acting at that control step could reach at best by holding the optimum's excitations.
"""

from __future__ import annotations

import argparse
import math

from envs.jumper.env import JumpEnv
from envs.jumper.sim import simulate
from optimal.reference import Reference


def replay(ref: Reference, control_dt: float = 0.01) -> dict[str, float]:
    """Run a reference through the core (exact switch times) and through the gym env.

    The env holds each action for a control step; a switch inside a control step is given as
    the fraction of the step the muscle is on (the excitation's mean over the step).
    """
    core = simulate(ref.schedule, posture=ref.posture, physics_dt=ref.physics_dt, record=False)
    env = JumpEnv(control_dt=control_dt, physics_dt=ref.physics_dt, posture=ref.posture)
    env.reset(seed=0)
    t, info = 0.0, {}
    while True:
        _, _, term, trunc, info = env.step(ref.held_excitation(t, control_dt))
        t += control_dt
        if term or trunc:
            break
    env_h = info.get("jump_height")
    return {
        "core_jump_height": core.jump_height,
        "env_jump_height": env_h if env_h is not None else -math.inf,
        "control_dt": control_dt,
    }


def main(argv: list[str] | None = None) -> None:
    from optimal.reference import load_reference

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--posture", default="squat")
    ap.add_argument("--control-dt", nargs="+", type=float, default=[0.01, 0.02, 0.03])
    args = ap.parse_args(argv)
    ref = load_reference(posture=args.posture)
    print(f"| control step (s) | env jump height (cm) | % of the reference ({ref.posture}) |")
    print("|---|---|---|")
    for dt in args.control_dt:
        h = replay(ref, dt)["env_jump_height"]
        print(f"| {dt:g} | {100 * h:.2f} | {100 * h / ref.jump_height:.2f} |")


if __name__ == "__main__":
    main()
