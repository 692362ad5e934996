r"""The rigid body as an SMS on SO(3) (``dynliegrp`` with G = SO(3)), and the free ("dummy") rigid body that generates
the reference of the SO(3) experiments.

    Ṙ = R Ω̂,        𝕀 Ω̇ = (𝕀Ω) × Ω + τ,        u = 𝕀⁻¹ τ   (body coordinates).

With ad*_Ω μ = μ × Ω (pipeline.geometry.so3), (𝕀Ω) × Ω = ad*_Ω 𝕀Ω, so the second equation is exactly ``dynliegrp``:
Ω̇ − 𝕀^♯ ad*_Ω 𝕀Ω = 𝕀^♯ F = u. The free body (u = 0) conserves the energy ½⟨Ω, 𝕀Ω⟩ and |𝕀Ω| (the spatial angular
momentum R𝕀Ω is constant and R is orthogonal).

Shapes: R ``(..., 3, 3)``, Ω, u ``(..., 3)``, inertia ``(3, 3)``.
"""
from __future__ import annotations

import numpy as np

from . import so3
from .linalg import dot


def gyroscopic(inertia: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """𝕀^♯ ad*_Ω 𝕀Ω = 𝕀⁻¹((𝕀Ω) × Ω) (``dynliegrp``), shape ``(..., 3)``."""
    I = np.asarray(inertia, dtype=float)
    return so3.matvec(np.linalg.inv(I), so3.ad_star(omega, so3.matvec(I, omega)))


def angular_acceleration(inertia: np.ndarray, omega: np.ndarray, u: np.ndarray | float = 0.0) -> np.ndarray:
    """Ω̇ = 𝕀⁻¹((𝕀Ω) × Ω) + u (``dynliegrp``), shape ``(..., 3)``."""
    return gyroscopic(inertia, omega) + u


def energy(inertia: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Kinetic energy ½⟨Ω, 𝕀Ω⟩, shape ``(...)``."""
    return 0.5 * dot(omega, so3.matvec(np.asarray(inertia, dtype=float), omega))


def momentum_norm(inertia: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """|𝕀Ω| (body angular momentum magnitude), shape ``(...)``."""
    return np.linalg.norm(so3.matvec(np.asarray(inertia, dtype=float), omega), axis=-1)
