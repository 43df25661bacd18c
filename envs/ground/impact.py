"""A perfectly inelastic impact of a jointed planar chain on the ground, by impulse theory.

At touch-down the ground stops a foot point (or the whole foot) within an instant, through an
impulse; the muscles' and gravity's finite forces do nothing in that instant, so positions are
unchanged and only velocities jump.  In maximal coordinates (each body's COM velocity and
angular velocity, ``V``) with mass matrix ``M`` and the velocity constraints ``G V = 0`` of the
joints and of the new contact, the post-impact velocities are

    V+ = V- - M^-1 G^T (G M^-1 G^T)^-1 G V-,

the multipliers ``Lambda = -(G M^-1 G^T)^-1 G V-`` being the constraint impulses (Kane &
Levinson's impulse-momentum equations for an inelastic, non-sliding contact).  V+ is the
M-orthogonal projection of V- onto the constraints' null space, so the kinetic energy never
rises, the momentum changes by the contact impulse alone and the angular momentum about a
contact point is kept when that point is the only contact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Impact:
    """The outcome of an impact: post-impact velocities and the contact impulse."""

    velocity: np.ndarray  # (n, 2) COM velocities after (m/s)
    omega: np.ndarray  # (n,) angular velocities after (rad/s)
    impulse: np.ndarray  # (2,) contact impulse on the chain (N s), at the contact point
    angular_impulse: float  # contact impulse moment held by a fixed body angle (N m s)
    energy_lost: float  # kinetic energy before minus after (J), >= 0


def _rotate(angle: float, r) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * r[0] - s * r[1], s * r[0] + c * r[1]])


def _point_rows(n: int, body: int, offset: np.ndarray, sign: float = 1.0) -> np.ndarray:
    """Two rows of G: the velocity of the point ``offset`` (world, from the COM) of ``body``."""
    rows = np.zeros((2, 3 * n))
    rows[0, 3 * body] = rows[1, 3 * body + 1] = sign
    rows[0, 3 * body + 2] = -sign * offset[1]  # omega x r = omega (-r_y, r_x)
    rows[1, 3 * body + 2] = sign * offset[0]
    return rows


def inelastic_impact(
    mass,
    inertia,
    angle,
    velocity,
    omega,
    joints,
    contact_body: int,
    contact_anchor,
    fix_angle: bool = False,
) -> Impact:
    """Velocities after a perfectly inelastic, non-sliding impact.

    Args:
        mass, inertia: (n,) kg and kg m^2 about each COM.
        angle: (n,) body angles (rad); ``velocity`` (n, 2), ``omega`` (n,) before.
        joints: (i, j, anchor_i, anchor_j): a revolute between bodies i and j at the two
            anchors (each in its body's frame, from the COM).
        contact_body, contact_anchor: the body and the point (its frame) the ground stops.
        fix_angle: the ground also stops that body's rotation (a flat foot).
    """
    mass, inertia = np.asarray(mass, float), np.asarray(inertia, float)
    n = mass.size
    v = np.column_stack([velocity, omega]).ravel()
    m_inv = 1.0 / np.repeat(np.column_stack([mass, mass, inertia]), 1, axis=0).ravel()
    rows = []
    for i, j, ai, aj in joints:
        rows.append(
            _point_rows(n, i, _rotate(angle[i], ai)) + _point_rows(n, j, _rotate(angle[j], aj), -1)
        )
    rows.append(_point_rows(n, contact_body, _rotate(angle[contact_body], contact_anchor)))
    if fix_angle:
        row = np.zeros((1, 3 * n))
        row[0, 3 * contact_body + 2] = 1.0
        rows.append(row)
    g = np.vstack(rows)
    gm = g * m_inv
    lam = -np.linalg.solve(gm @ g.T, g @ v)
    v_after = v + m_inv * (g.T @ lam)
    k = 2 * len(joints)  # the contact's multipliers follow the joints'
    energy = 0.5 * np.sum(v**2 / m_inv) - 0.5 * np.sum(v_after**2 / m_inv)
    out = v_after.reshape(n, 3)
    return Impact(
        velocity=out[:, :2].copy(),
        omega=out[:, 2].copy(),
        impulse=lam[k : k + 2].copy(),
        angular_impulse=float(lam[k + 2]) if fix_angle else 0.0,
        energy_lost=float(energy),
    )
