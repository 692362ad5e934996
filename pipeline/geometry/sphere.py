"""The unit sphere S² ⊂ R³ with closed forms (paper section "AGAT on S²").

All functions broadcast over leading axes: points and vectors have shape ``(..., 3)``.
The sphere is the level set h⁻¹(0) of h(x) = |x|² − 1; the closed forms below are what the
general level-set formulas reduce to for that h.
"""
from __future__ import annotations

import numpy as np

from .linalg import dot, outer

DIM_AMBIENT = 3


def tangent_projector(q: np.ndarray) -> np.ndarray:
    """P_{D_q} = −q̂² = I − q qᵀ (eq. ``125``), shape ``(..., 3, 3)``.

    Written as I − q qᵀ/|q|², which equals eq. ``125`` on S² and stays an orthogonal projector at a numerically
    drifted q (so a projected control never has a normal component).
    """
    q = np.asarray(q, dtype=float)
    return np.eye(3) - outer(q, q) / dot(q, q)[..., None, None]


def project_tangent(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """P_{D_q} v = v − ⟨q, v⟩ q/|q|² (eq. ``125``). Shapes ``(..., 3)``."""
    return v - (dot(q, v) / dot(q, q))[..., None] * q


def constraint_acceleration(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Normal acceleration of free motion on S²: γ̈ = −|γ̇|² γ (eq. ``130`` with u = 0). Shape ``(..., 3)``.

    It is the Lagrange-multiplier term of ``geod1``/``geod2`` for h(q) = |q|² − 1 (the term that keeps ḧ = 0).
    """
    return -dot(v, v)[..., None] * q


def project_point(q: np.ndarray) -> np.ndarray:
    """Nearest point of S²: q / |q|. Shape ``(..., 3)``; q = 0 has no nearest point (caller's check)."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def project_state(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(q, v) ↦ (q/|q|, (I − q̂q̂ᵀ) v): the nearest point of TS² in the sense used by ``initial_state_policy``."""
    qn = project_point(q)
    return qn, project_tangent(qn, np.asarray(v, dtype=float))


def drift(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from TS²: (| |q| − 1 |, |⟨q, v⟩|). Shapes ``(...)``."""
    return np.abs(np.linalg.norm(q, axis=-1) - 1.0), np.abs(dot(q, v))


def great_circle_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Intrinsic distance on S²: atan2(|a × b|, ⟨a, b⟩) ∈ [0, π], accurate near 0 and π. Shape ``(...)``."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), dot(a, b))


def exp(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Riemannian exponential: the geodesic from q with initial velocity v at time 1. Shape ``(..., 3)``."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        direction = np.where(n > 0, v / np.where(n > 0, n, 1.0), 0.0)
    return np.cos(n) * q + np.sin(n) * direction


class Sphere:
    """S² as a ``pipeline.geometry.Manifold`` (the interface the closed loops use; see ``pipeline.geometry.embedded``)."""

    name = "S2"
    dim_ambient = DIM_AMBIENT
    tangent_projector = staticmethod(tangent_projector)
    project_tangent = staticmethod(project_tangent)
    constraint_acceleration = staticmethod(constraint_acceleration)
    project_point = staticmethod(project_point)
    project_state = staticmethod(project_state)
    drift = staticmethod(drift)

    @staticmethod
    def constraint_residual(q: np.ndarray) -> np.ndarray:
        """h(q) = |q|² − 1, shape ``(..., 1)``."""
        return (dot(q, q) - 1.0)[..., None]


SPHERE = Sphere()
