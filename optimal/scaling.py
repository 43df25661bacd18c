"""Scaled copies of the Jump-v0 model: the parameters of the sensitivity study.

Zajac (1993, abstract) reports that the jump height of Pandy et al.'s (1990) model is more
sensitive to muscle strength than to muscle speed and insensitive to musculotendon
compliance; Pandy et al. (1990, Discussion) plan exactly those studies.  A :class:`Scaling`
names one factor per parameter; :meth:`Scaling.simulator` builds the jumper from the scaled
parameter data (``MuscleParameters.scaled``, ``BodyParameters.scaled``), never by editing
constants.

* ``strength``: every muscle's peak isometric force F0 (Pandy 1990 Table 1).
* ``speed``: every muscle's maximum shortening velocity Vmax = 10 l0M/s (App. 2).
* ``compliance``: every tendon's strain at F0, eps0 (Table 1; k_T = F0/(eps0 lsT)).
* ``mass``: every segment's mass and moment of inertia (App. 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from envs._common import check_factor
from envs.jumper.body import PANDY_BODY
from envs.jumper.muscle_params import PANDY_MUSCLES
from envs.jumper.simulator import JumperSimulator

PARAMETERS = ("strength", "speed", "compliance", "mass")


@dataclass(frozen=True)
class Scaling:
    """One factor per model parameter (1 = Pandy's model)."""

    strength: float = 1.0
    speed: float = 1.0
    compliance: float = 1.0
    mass: float = 1.0

    def __post_init__(self) -> None:
        for name in PARAMETERS:
            object.__setattr__(self, name, check_factor(name, getattr(self, name)))

    @classmethod
    def of(cls, factors: dict[str, Any] | Scaling | None) -> Scaling:
        """A Scaling from a dict of factors by parameter name (None: the nominal model).

        Raises:
            ValueError: for an unknown parameter name or a factor that is not > 0.
        """
        if isinstance(factors, Scaling):
            return factors
        factors = dict(factors or {})
        unknown = sorted(set(factors) - set(PARAMETERS))
        if unknown:
            raise ValueError(f"unknown model parameter {unknown[0]!r}; known: {PARAMETERS}")
        return cls(**factors)

    def simulator(self, physics_dt: float) -> JumperSimulator:
        """A jumper simulator of the scaled model."""
        muscles = PANDY_MUSCLES.scaled(self.strength, self.speed, self.compliance)
        return JumperSimulator(physics_dt, body=PANDY_BODY.scaled(self.mass), muscle_params=muscles)
