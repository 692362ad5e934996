"""Navigation functions (Definition ``navfn``) that are restrictions of a linear function ψ(x) = ⟨a, x⟩.

S² uses ψ(x, y, z) = z (a = e_z, section "Navigation function", minimum (0,0,−1)); the Lissajous curve
uses ψ = x (a = e_x, minimum (−1,0,0)). Shapes: points ``(..., m)``.

In kernels a linear navigation function is its direction a (a float64 array): ψ(x) = ``value_k(a, x)``, and its
ambient gradient is a itself (``pipeline.control.agat_embedded.agat_u_k`` uses it so).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.linalg import kernel


@kernel
def value_k(a, x):
    """ψ(x) = ⟨a, x⟩ for one point."""
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * x[i]
    return s


@dataclass(frozen=True)
class LinearNavigation:
    """ψ(x) = ⟨a, x⟩ restricted to an embedded manifold."""

    a: tuple[float, ...]

    @property
    def direction(self) -> np.ndarray:
        return np.asarray(self.a, dtype=float)

    def value(self, x: np.ndarray) -> np.ndarray:
        """ψ(x), shape ``(...)``."""
        return np.asarray(x) @ self.direction

    def grad(self, x: np.ndarray) -> np.ndarray:
        """Ambient gradient G_id^♯ dψ(x) = a, broadcast to ``(..., m)``; P_{T_x} of it is the Riemannian gradient."""
        return np.broadcast_to(self.direction, np.shape(x)).copy()

    def hessian_form(self, manifold, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Riemannian Hessian Hess ψ(x)(v, v) = ⟨a, II(v, v)⟩ (ambient Hessian of a linear ψ is 0).

        Along the geodesic c with c(0) = x, ċ(0) = v: d²/dt² ψ(c) = ⟨a, c̈⟩ and c̈ is the constraint
        acceleration of free motion. Shape ``(...)``.
        """
        return manifold.constraint_acceleration(x, v) @ self.direction


HEIGHT_Z = LinearNavigation((0.0, 0.0, 1.0))
