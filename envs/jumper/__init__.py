"""Pandy et al. (1990) jumper: body parameters and the eight-muscle layer (no gym imports)."""

from .geometry import mt_geometry
from .muscle_params import MUSCLES, N_LEGS, PANDY_MUSCLES, MuscleParameters
from .muscles import MuscleSet, isometric_moments
from .static import StaticOptimizationResult, static_optimization

__all__ = [
    "MUSCLES",
    "N_LEGS",
    "PANDY_MUSCLES",
    "MuscleParameters",
    "MuscleSet",
    "StaticOptimizationResult",
    "isometric_moments",
    "mt_geometry",
    "static_optimization",
]
