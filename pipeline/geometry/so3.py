r"""The rotation group SO(3) and its Lie algebra so(3) ≅ R³ (paper section "AGAT for an SMS on a Lie group").

Conventions (fixed here, used by every SO(3) module):

* hat: R³ → so(3), hat(ω) v = ω × v; vee is its inverse.  A Lie-algebra element is stored as its vector ω.
* Lie bracket [ω̂, ν̂] = ω̂ν̂ − ν̂ω̂ = (ω × ν)^, so ad_ω ν = ω × ν and the matrix of ad_ω is hat(ω).
* Pairing ⟨μ, ν⟩ = μ·ν identifies so(3)* with R³; the coadjoint map is the transpose of ad:
  ⟨ad*_ω μ, ν⟩ = ⟨μ, ad_ω ν⟩ = μ·(ω × ν) = (μ × ω)·ν, so **ad*_ω μ = μ × ω = −ω × μ** (matrix −hat(ω)).
  With this sign ``dynliegrp`` (ξ̇ − 𝕀^♯ ad*_ξ 𝕀ξ = 𝕀^♯F) is Euler's equation 𝕀Ω̇ = (𝕀Ω) × Ω + τ.
* Ad_R ω = R ω (Ad_R ω̂ = R ω̂ Rᵀ); the body velocity of a curve R(t) is Ω = vee(Rᵀ Ṙ) (left trivialisation).
* Body-trivialised covector of a function f at R: μ with ⟨μ, ζ⟩ = d/ds f(R exp(s ζ̂))|₀.

All functions broadcast over leading batch axes: vectors ``(..., 3)``, matrices ``(..., 3, 3)``.
"""
from __future__ import annotations

import numpy as np

from .linalg import dot

SMALL_ANGLE = 1e-4
"""Below this angle exp/log use Taylor series of sin θ/θ, (1 − cos θ)/θ², θ/sin θ."""
NEAR_PI = 1e-2
"""Within this of π, log takes the axis from the symmetric part of R (the skew part vanishes at π)."""


def hat(w: np.ndarray) -> np.ndarray:
    """ω ``(..., 3)`` → ω̂ ``(..., 3, 3)`` with ω̂ v = ω × v."""
    w = np.asarray(w, dtype=float)
    z = np.zeros(w.shape[:-1])
    x, y, zz = w[..., 0], w[..., 1], w[..., 2]
    return np.stack([np.stack([z, -zz, y], -1), np.stack([zz, z, -x], -1), np.stack([-y, x, z], -1)], -2)


def vee(W: np.ndarray) -> np.ndarray:
    """ω̂ ``(..., 3, 3)`` → ω ``(..., 3)``; for a non-skew W, the vee of its skew part (W − Wᵀ)/2."""
    W = np.asarray(W, dtype=float)
    return 0.5 * np.stack([W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0], W[..., 1, 0] - W[..., 0, 1]], -1)


def matvec(A: np.ndarray, v: np.ndarray) -> np.ndarray:
    """A v for stacks: ``(..., 3, 3)``, ``(..., 3)`` → ``(..., 3)``."""
    return np.einsum("...ij,...j->...i", A, v)


def transpose(A: np.ndarray) -> np.ndarray:
    return np.swapaxes(A, -1, -2)


def exp(w: np.ndarray) -> np.ndarray:
    """Rodrigues: exp(ω̂) = I + (sin θ/θ) ω̂ + ((1 − cos θ)/θ²) ω̂², θ = |ω|. ``(..., 3)`` → ``(..., 3, 3)``.

    Series for θ < SMALL_ANGLE (error O(θ⁶) relative)."""
    w = np.asarray(w, dtype=float)
    th2 = dot(w, w)
    th = np.sqrt(th2)
    small = th < SMALL_ANGLE
    ths = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th2 / 6.0 + th2**2 / 120.0, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th2 / 24.0 + th2**2 / 720.0, (1.0 - np.cos(ths)) / ths**2)
    W = hat(w)
    return np.eye(3) + a[..., None, None] * W + b[..., None, None] * (W @ W)


def rotation_angle(R: np.ndarray) -> np.ndarray:
    """θ ∈ [0, π] of a rotation, θ = atan2(|vee(R − Rᵀ)|, tr R − 1) (accurate at 0 and at π). ``(..., 3, 3)`` → ``(...)``.

    |vee(R − Rᵀ)| = 2 sin θ and tr R − 1 = 2 cos θ; the atan2 form avoids arccos's loss of accuracy near 0 and π."""
    R = np.asarray(R, dtype=float)
    s = np.linalg.norm(2.0 * vee(R), axis=-1)
    c = np.trace(R, axis1=-2, axis2=-1) - 1.0
    return np.arctan2(s, c)


def log(R: np.ndarray) -> np.ndarray:
    """The principal logarithm: ω with exp(ω̂) = R and |ω| = θ ∈ [0, π]. ``(..., 3, 3)`` → ``(..., 3)``.

    Generic: ω = (θ / sin θ) vee(R), since vee(R) = vee((R − Rᵀ)/2) = sin θ · k. Near 0 the factor θ/sin θ is a series. Near π
    (θ > π − NEAR_PI) the skew part is O(π − θ), so the axis k comes from (R + Rᵀ)/2 = cos θ I + (1 − cos θ) k kᵀ
    (the column with the largest diagonal entry of k kᵀ), its sign from the skew part, and ω = θ k. At θ = π exactly
    both ±πk are logarithms; the sign convention then is that of the chosen column.
    """
    R = np.asarray(R, dtype=float)
    th = rotation_angle(R)
    v = vee(R)  # = sin θ · k
    small = th < SMALL_ANGLE
    sin_th = np.sin(th)
    safe = np.where(small | (sin_th == 0), 1.0, sin_th)
    factor = np.where(small, 1.0 + th**2 / 6.0 + 7.0 * th**4 / 360.0, th / safe)
    w = factor[..., None] * v
    near_pi = th > np.pi - NEAR_PI
    if np.any(near_pi):
        S = 0.5 * (R + transpose(R))
        c = np.cos(th)
        kk = (S - c[..., None, None] * np.eye(3)) / (1.0 - c)[..., None, None]
        diag = np.diagonal(kk, axis1=-2, axis2=-1)
        j = np.argmax(diag, axis=-1)
        col = np.take_along_axis(kk, j[..., None, None], axis=-1)[..., 0]  # kk[..., :, j] = k k_j
        kj = np.sqrt(np.maximum(np.take_along_axis(diag, j[..., None], axis=-1), 1e-300))
        k = col / kj
        k = k / np.linalg.norm(k, axis=-1, keepdims=True)
        sgn = np.where(dot(k, v) < 0, -1.0, 1.0)
        w_pi = (sgn * th)[..., None] * k
        w = np.where(near_pi[..., None], w_pi, w)
    return w


def Ad(R: np.ndarray) -> np.ndarray:
    """Matrix of Ad_R on so(3) ≅ R³: Ad_R ω = R ω (since R ω̂ Rᵀ = (Rω)^). ``(..., 3, 3)`` → ``(..., 3, 3)``."""
    return np.asarray(R, dtype=float)


def ad(w: np.ndarray, v: np.ndarray) -> np.ndarray:
    """ad_ω ν = [ω, ν] = ω × ν. ``(..., 3)``."""
    return np.cross(w, v)


def ad_star(w: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """ad*_ω μ = μ × ω (the transpose of ad_ω under the dot-product pairing; see the module docstring). ``(..., 3)``."""
    return np.cross(mu, w)


def connection(inertia: np.ndarray, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Lie-algebra connection of the left-invariant metric 𝕀 (eq. ``eq:60``, Lemma ``lem3``):

        ∇^𝔤_η ν = ½ [η, ν] − ½ 𝕀^♯ ( ad*_η 𝕀ν + ad*_ν 𝕀η ).

    ``inertia`` ``(3, 3)`` (symmetric positive definite), η, ν ``(..., 3)`` → ``(..., 3)``."""
    I = np.asarray(inertia, dtype=float)
    Ieta, Inu = matvec(I, eta), matvec(I, nu)
    s = ad_star(eta, Inu) + ad_star(nu, Ieta)
    return 0.5 * ad(eta, nu) - 0.5 * matvec(np.linalg.inv(I), s)


def nearest_rotation(A: np.ndarray) -> np.ndarray:
    """The rotation nearest to A in the Frobenius norm: U diag(1, 1, det(UVᵀ)) Vᵀ from A = U Σ Vᵀ (polar factor with
    det +1). ``(..., 3, 3)`` → ``(..., 3, 3)``. For det A < 0 the result is the nearest *rotation*, not the nearest
    orthogonal matrix (callers that must refuse reflections check det A first)."""
    U, _, Vt = np.linalg.svd(np.asarray(A, dtype=float))
    d = np.sign(np.linalg.det(U @ Vt))
    d = np.where(d == 0, 1.0, d)
    D = np.ones(U.shape[:-1])
    D[..., -1] = d
    return (U * D[..., None, :]) @ Vt


def orthogonality_defect(R: np.ndarray) -> np.ndarray:
    """‖RᵀR − I‖_F, shape ``(...)`` (the drift of an integrated rotation)."""
    R = np.asarray(R, dtype=float)
    return np.linalg.norm(transpose(R) @ R - np.eye(3), axis=(-2, -1))


def random_rotation(rng: np.random.Generator, shape: tuple = ()) -> np.ndarray:
    """Haar-uniform rotations from uniform unit quaternions, ``shape + (3, 3)``."""
    q = rng.normal(size=shape + (4,))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)
