"""The Lissajous curve L ⊂ R³ (paper, section "AGAT on Lissajous curve", figure ``lissfig``).

L = h⁻¹(0) with h(x, y, z) = (x² + y² + z² − 2xyz − 1, 4x²y − 2xz − y): an instance of
``pipeline.geometry.embedded.EmbeddedManifold`` (k = 2, m = 3).

Parametrisations (section "Navigation function"):

- ψ1(t) = (cos t, sin 2t, sin 3t) lies on L for every t (h1 ∘ ψ1 = cos² + sin² − 1, h2 ∘ ψ1 = 0 by
  sin 3t = sin t (4cos² t − 1)); it is one-to-one on [0, 2π) with |ψ1'| > 0, so it is a global chart of L.
  ψ1(0) = (1, 0, 0) (the maximum of ψ = x), ψ1(π) = (−1, 0, 0) (the minimum). The paper says ψ1 is "around
  (−1, 0, 0)" with t ∈ (−π, π): that interval contains (1, 0, 0) = ψ1(0) and excludes (−1, 0, 0).
- ψ2 as printed, (cos t, sin 2t, −sin 3t), is *not* on L (h2 ∘ ψ2 = 4 sin t cos t (4cos² t − 1) ≢ 0); it lies on the
  mirror image z ↦ −z of L. What is on L and passes through (−1, 0, 0) is ψ1(t + π) = (−cos t, sin 2t, −sin 3t)
  (``psi2``): one sign (on x) differs from the print.

Intrinsic distance: the shorter arc length between two points, from the parameter of ψ1 (nearest-point search over a
full period, then Newton) and the arc length S(t) = ∫₀ᵗ |ψ1'(s)| ds by composite Gauss-Legendre quadrature.

Shapes: points ``(..., 3)``, parameters ``(...)``; every function broadcasts over leading batch axes.
"""
from __future__ import annotations

import numpy as np

from .embedded import EmbeddedManifold

TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------------------------- constraint h --
def h(q: np.ndarray) -> np.ndarray:
    """h(x, y, z) = (x² + y² + z² − 2xyz − 1, 4x²y − 2xz − y), shape ``(..., 2)``."""
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    return np.stack([x * x + y * y + z * z - 2.0 * x * y * z - 1.0, 4.0 * x * x * y - 2.0 * x * z - y], axis=-1)


def Dh(q: np.ndarray) -> np.ndarray:
    """Jacobian Dh, rows (2x − 2yz, 2y − 2xz, 2z − 2xy) and (8xy − 2z, 4x² − 1, −2x); shape ``(..., 2, 3)``."""
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    J = np.empty(q.shape[:-1] + (2, 3))
    J[..., 0, 0], J[..., 0, 1], J[..., 0, 2] = 2.0 * x - 2.0 * y * z, 2.0 * y - 2.0 * x * z, 2.0 * z - 2.0 * x * y
    J[..., 1, 0], J[..., 1, 1], J[..., 1, 2] = 8.0 * x * y - 2.0 * z, 4.0 * x * x - 1.0, -2.0 * x
    return J


def D2h(q: np.ndarray) -> np.ndarray:
    """Hessians D²h_a, ``[..., a, i, j] = ∂²h_a/∂q_i∂q_j``, shape ``(..., 2, 3, 3)``.

    D²h1 = [[2, −2z, −2y], [−2z, 2, −2x], [−2y, −2x, 2]],  D²h2 = [[8y, 8x, −2], [8x, 0, 0], [−2, 0, 0]].
    """
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    H = np.zeros(q.shape[:-1] + (2, 3, 3))
    H[..., 0, 0, 0] = H[..., 0, 1, 1] = H[..., 0, 2, 2] = 2.0
    H[..., 0, 0, 1] = H[..., 0, 1, 0] = -2.0 * z
    H[..., 0, 0, 2] = H[..., 0, 2, 0] = -2.0 * y
    H[..., 0, 1, 2] = H[..., 0, 2, 1] = -2.0 * x
    H[..., 1, 0, 0] = 8.0 * y
    H[..., 1, 0, 1] = H[..., 1, 1, 0] = 8.0 * x
    H[..., 1, 0, 2] = H[..., 1, 2, 0] = -2.0
    return H


LISSAJOUS = EmbeddedManifold(name="L", dim_ambient=3, codim=2, h=h, Dh=Dh, D2h=D2h)
"""L = h⁻¹(0) as an embedded manifold (tangent projector, constraint acceleration ``geod1``/``geod2``, projection)."""


# ------------------------------------------------------------------------------------------ parametrisations --
def psi1(t) -> np.ndarray:
    """ψ1(t) = (cos t, sin 2t, sin 3t), shape ``(..., 3)``."""
    t = np.asarray(t, dtype=float)
    return np.stack([np.cos(t), np.sin(2 * t), np.sin(3 * t)], axis=-1)


def dpsi1(t) -> np.ndarray:
    """ψ1'(t) = (−sin t, 2 cos 2t, 3 cos 3t), shape ``(..., 3)``."""
    t = np.asarray(t, dtype=float)
    return np.stack([-np.sin(t), 2 * np.cos(2 * t), 3 * np.cos(3 * t)], axis=-1)


def ddpsi1(t) -> np.ndarray:
    """ψ1''(t) = (−cos t, −4 sin 2t, −9 sin 3t), shape ``(..., 3)``."""
    t = np.asarray(t, dtype=float)
    return np.stack([-np.cos(t), -4 * np.sin(2 * t), -9 * np.sin(3 * t)], axis=-1)


def psi2_printed(t) -> np.ndarray:
    """ψ2 exactly as printed, (cos t, sin 2t, −sin 3t): not on L (module docstring). Shape ``(..., 3)``."""
    t = np.asarray(t, dtype=float)
    return np.stack([np.cos(t), np.sin(2 * t), -np.sin(3 * t)], axis=-1)


def psi2(t) -> np.ndarray:
    """Corrected ψ2(t) = ψ1(t + π) = (−cos t, sin 2t, −sin 3t): a chart of L around the minimum (−1, 0, 0)."""
    t = np.asarray(t, dtype=float)
    return np.stack([-np.cos(t), np.sin(2 * t), -np.sin(3 * t)], axis=-1)


def speed(t) -> np.ndarray:
    """|ψ1'(t)| = sqrt(sin² t + 4 cos² 2t + 9 cos² 3t), shape ``(...)``."""
    return np.linalg.norm(dpsi1(t), axis=-1)


# --------------------------------------------------------------------------------------------- arc length --
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(12)
_PANELS = 512
_EDGES = np.linspace(0.0, TWO_PI, _PANELS + 1)


def _gauss(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """∫_a^b |ψ1'| by 12-point Gauss-Legendre on one interval (elementwise), shape of a."""
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    s = speed(mid[..., None] + half[..., None] * _GL_NODES)
    return half * (s @ _GL_WEIGHTS)


_CUMULATIVE = np.concatenate([[0.0], np.cumsum(_gauss(_EDGES[:-1], _EDGES[1:]))])
LENGTH = float(_CUMULATIVE[-1])
"""Total length of L, ∫₀^{2π} |ψ1'(t)| dt."""


def arc_length(t) -> np.ndarray:
    """S(t) = ∫₀ᵗ |ψ1'(s)| ds for t ∈ [0, 2π] (composite 12-point Gauss-Legendre, 512 panels), shape ``(...)``."""
    t = np.clip(np.asarray(t, dtype=float), 0.0, TWO_PI)
    k = np.minimum((t / TWO_PI * _PANELS).astype(int), _PANELS - 1)
    return _CUMULATIVE[k] + _gauss(_EDGES[k], t)


# ---------------------------------------------------------------------------------- parameter and distance --
_SEARCH_GRID = np.linspace(0.0, TWO_PI, 2048, endpoint=False)
_SEARCH_POINTS = psi1(_SEARCH_GRID)


def parameter(q: np.ndarray, newton_steps: int = 8, chunk: int = 1024) -> np.ndarray:
    """t ∈ [0, 2π) minimising |ψ1(t) − q| (global search on a 2048-point grid, then Newton on
    f(t) = ⟨ψ1(t) − q, ψ1'(t)⟩ = 0). For q ∈ L it is the chart coordinate ψ1⁻¹(q). Shape ``(...)``."""
    q = np.asarray(q, dtype=float)
    flat = q.reshape(-1, 3)
    t = np.empty(flat.shape[0])
    for i in range(0, flat.shape[0], chunk):
        d2 = np.sum((flat[i:i + chunk, None, :] - _SEARCH_POINTS[None, :, :]) ** 2, axis=-1)
        t[i:i + chunk] = _SEARCH_GRID[np.argmin(d2, axis=1)]
    t0 = t.copy()
    for _ in range(newton_steps):
        r = psi1(t) - flat
        d1, d2_ = dpsi1(t), ddpsi1(t)
        f = np.sum(r * d1, axis=-1)
        fp = np.sum(d1 * d1, axis=-1) + np.sum(r * d2_, axis=-1)
        t = t - f / fp
    # Newton stays in the grid cell's basin for points on or near L; fall back to the grid value otherwise.
    worse = np.sum((psi1(t) - flat) ** 2, -1) > np.sum((psi1(t0) - flat) ** 2, -1) + 1e-15
    t = np.where(worse | ~np.isfinite(t), t0, t)
    return np.mod(t, TWO_PI).reshape(q.shape[:-1])


def nearest_point(q: np.ndarray) -> np.ndarray:
    """ψ1(parameter(q)): the nearest point of L to q (global search, then Newton), shape ``(..., 3)``."""
    return psi1(parameter(q))


def arc_distance(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Intrinsic distance on L: the shorter of the two arcs between q1, q2 ∈ L, in [0, LENGTH/2]. Shape ``(...)``."""
    d = np.abs(arc_length(parameter(q1)) - arc_length(parameter(q2)))
    return np.minimum(d, LENGTH - d)
