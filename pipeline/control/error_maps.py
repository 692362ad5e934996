"""Configuration error maps E: M × M → M (Definition 2) and their tensors, in ambient coordinates.

Index convention for every tensor (all broadcast over leading axes):

- ``d1E(q1, q2)[..., i, j] = ∂E_i/∂q1_j`` and ``d2E[..., i, j] = ∂E_i/∂q2_j``  — the (1,1) tensors, ``(..., m, m)``;
- ``d1d1E[..., i, j, k] = ∂²E_i/∂q1_j ∂q1_k``, ``d2d2E`` likewise in q2;
- ``d2d1E[..., i, j, k] = ∂²E_i/∂q2_j ∂q1_k`` so that the paper's d₂(d₁E)(γ̇_ref, γ̇) is
  ``einsum('...ijk,...j,...k', d2d1E, γ̇_ref, γ̇)``; ``d1d2E`` is its transpose in (j, k)  — the (2,1) tensors,
  ``(..., m, m, m)``.

The tensors are derivatives of the ambient formula of E (an extension of E off the manifold); along curves that stay
on the manifold the chain rule with them is exact, which is all the laws use.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..geometry.linalg import dot, outer

Array = np.ndarray


@dataclass(frozen=True)
class ErrorMap:
    """An error map with its (1,1) and (2,1) tensors (the paper's ``d_1E``, ``d_2E``, ``d_1(d_1E)``, …)."""

    name: str
    E: Callable[[Array, Array], Array]
    d1E: Callable[[Array, Array], Array]
    d2E: Callable[[Array, Array], Array]
    d1d1E: Callable[[Array, Array], Array]
    d2d1E: Callable[[Array, Array], Array]
    d2d2E: Callable[[Array, Array], Array]

    def d1d2E(self, q1: Array, q2: Array) -> Array:
        """∂²E_i/∂q1_j ∂q2_k: the mixed tensor with the q1 slot first (symmetry of mixed partials)."""
        return np.swapaxes(self.d2d1E(q1, q2), -1, -2)


# --------------------------------------------------------------------------------------------------------------------
# S²: eq. ``126``, corrected.
#
# Printed:   E(q1, q2) = ( sqrt(1 − c²), 0, {−c}² ),  c = ⟨q1, q2⟩.  Its third component c² makes |E| ≠ 1 and
#            E(q, q) = (0, 0, +1), the *maximum* of ψ = z, contradicting the paper's own compatibility claim.
# Used here: E(q1, q2) = ( sqrt(1 − c²), 0, −c ).  |E| = 1, E(q, q) = (0, 0, −1), ψ∘E = −c symmetric.
# With θ = angle(q1, q2) ∈ [0, π] this is E = (sin θ, 0, −cos θ): a point of the half great circle y = 0, x ≥ 0.
#
# The printed tensors are the derivatives of E⁻ = (−sqrt(1 − c²), 0, −c) (the mirror image x ↦ −x of the map above),
# once the printed d1E's sqrt(1 − c) is read as sqrt(1 − c²) (see ERRATA.md and
# tests/control/test_error_maps.py::test_printed_tensors_are_derivatives_of_mirrored_map).
# --------------------------------------------------------------------------------------------------------------------

def _c_s(q1: Array, q2: Array) -> tuple[Array, Array]:
    c = dot(q1, q2)
    s = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    return c, s


def _s2_factory(sign: float) -> ErrorMap:
    """E^σ(q1, q2) = (σ sqrt(1 − c²), 0, −c): σ = +1 is the corrected eq. ``126``, σ = −1 the map of the printed tensors."""

    def E(q1: Array, q2: Array) -> Array:
        c, s = _c_s(q1, q2)
        return np.stack([sign * s, np.zeros_like(c), -c], axis=-1)

    def _d(qa: Array, qb: Array) -> Array:
        # ∂E/∂qa where c depends on qa through ⟨qa, qb⟩: ∂c/∂qa = qb; d(σ s)/dc = −σ c / s.
        c, s = _c_s(qa, qb)
        with np.errstate(divide="ignore", invalid="ignore"):
            first = (-sign * c / s)[..., None] * qb
        return np.stack([first, np.zeros_like(qb), -qb], axis=-2)

    def d1E(q1: Array, q2: Array) -> Array:
        """(1,1) tensor ∂E/∂q1, shape ``(..., 3, 3)``: rows (−σ c/s q2ᵀ, 0, −q2ᵀ)."""
        return _d(q1, q2)

    def d2E(q1: Array, q2: Array) -> Array:
        """(1,1) tensor ∂E/∂q2, shape ``(..., 3, 3)``: rows (−σ c/s q1ᵀ, 0, −q1ᵀ)."""
        return _d(q2, q1)

    def _dd_same(qa: Array, qb: Array) -> Array:
        # ∂²(σ s)/∂qa² = σ s''(c) qb qbᵀ with s'' = −1/s³; the third component −c is linear in qa.
        c, s = _c_s(qa, qb)
        with np.errstate(divide="ignore", invalid="ignore"):
            first = (-sign / s**3)[..., None, None] * outer(qb, qb)
        zero = np.zeros_like(first)
        return np.stack([first, zero, zero], axis=-3)

    def d1d1E(q1: Array, q2: Array) -> Array:
        """(2,1) tensor ∂²E/∂q1², shape ``(..., 3, 3, 3)``: component 0 is −σ q2 q2ᵀ / s³."""
        return _dd_same(q1, q2)

    def d2d2E(q1: Array, q2: Array) -> Array:
        """(2,1) tensor ∂²E/∂q2², shape ``(..., 3, 3, 3)``: component 0 is −σ q1 q1ᵀ / s³."""
        return _dd_same(q2, q1)

    def d2d1E(q1: Array, q2: Array) -> Array:
        """(2,1) tensor [i, j, k] = ∂²E_i/∂q2_j ∂q1_k, shape ``(..., 3, 3, 3)``.

        Component 0: σ (s'' q1 q2ᵀ + s' I) = −σ (q1 q2ᵀ + c s² I) / s³  (rows j: q2-direction, columns k: q1-direction);
        component 2: −I (∂²(−c)/∂q2∂q1).
        """
        c, s = _c_s(q1, q2)
        eye = np.broadcast_to(np.eye(3), q1.shape[:-1] + (3, 3))
        with np.errstate(divide="ignore", invalid="ignore"):
            first = -sign * (outer(q1, q2) + (c * s * s)[..., None, None] * eye) / (
                s**3
            )[..., None, None]
        return np.stack([first, np.zeros_like(first), -eye], axis=-3)

    return ErrorMap(
        name="s2" if sign > 0 else "s2_mirrored",
        E=E,
        d1E=d1E,
        d2E=d2E,
        d1d1E=d1d1E,
        d2d1E=d2d1E,
        d2d2E=d2d2E,
    )


S2_ERROR_MAP = _s2_factory(+1.0)
"""Corrected eq. ``126``: E = (sqrt(1 − c²), 0, −c)."""

S2_ERROR_MAP_MIRRORED = _s2_factory(-1.0)
"""E⁻ = (−sqrt(1 − c²), 0, −c): the map whose derivatives the paper's printed tensors are (ERRATA.md)."""


# --------------------------------------------------------------------------------------------------------------------
# Lissajous curve L: eq. ``confige`` with the tensors ``onet``/``twot`` (corrected where misprinted).
#
# With n_a = |q_a|, E1 = −⟨q1, q2⟩/(n1 n2) and β = |q1 × q2|/(n1 n2) (= sqrt(1 − E1²), Lagrange's identity),
#     E(q1, q2) = (E1, 2 β E1, (4E1² − 1) β)                                                       (eq. confige)
# which is the printed (−c, −2βc, 4βc² − β), c = −E1. With θ = angle(q1, q2) ∈ [0, π]: E = (−cos θ, −sin 2θ, sin 3θ)
# = ψ1(π − θ) ∈ L, E(q, q) = ψ1(π) = (−1, 0, 0) and E is symmetric: the printed map is compatible (Definition 2).
# It covers only the half ψ1([0, π]) of L, and it is not differentiable where β = 0 (q1 ∥ q2, in particular on the
# diagonal q1 = q2): the tensors below carry 1/β, 1/β³.
#
# Tensors, ∂_a = ∂/∂q_a (row vectors written as arrays of shape (..., 3)), ⊗ the outer product [j, k] = u_j w_k:
#     ∂_1E1 = −q2/(n1 n2) − E1 q1/n1²                     (onet row 1; printed with E1 q1/(2 n1²), a misprint)
#     ∂_aβ = −(E1/β) ∂_aE1                                (printed in the text before onet)
#     ∂_aE2 = 2E1 ∂_aβ + 2β ∂_aE1,  ∂_aE3 = (4E1² − 1) ∂_aβ + 8βE1 ∂_aE1   (onet rows 2, 3, as printed)
#     ∂_1∂_1E1 = q2⊗q1/(n1³n2) − E1 I/n1² + 2E1 q1⊗q1/n1⁴ − q1⊗∂_1E1/n1²      (twot row 1, corrected)
#     ∂_2∂_1E1 = −I/(n1 n2) + q2⊗q2/(n1 n2³) − ∂_2E1⊗q1/n1²                  (twot d2d1E row 1, corrected)
#     ∂_a∂_bβ = −∂_aE1⊗∂_bE1/β³ − (E1/β) ∂_a∂_bE1                            (not printed; from β² = 1 − E1²)
#     ∂_a∂_bE2 = 2(∂_aE1⊗∂_bβ + ∂_aβ⊗∂_bE1) + 2E1 ∂_a∂_bβ + 2β ∂_a∂_bE1      (twot rows 2, as printed)
#     ∂_a∂_bE3 = 8E1(∂_aE1⊗∂_bβ + ∂_aβ⊗∂_bE1) + α ∂_a∂_bβ + 8βE1 ∂_a∂_bE1 + 8β ∂_aE1⊗∂_bE1,  α = 4E1² − 1
#                                                                            (twot rows 3; α is not defined in print)
# See ERRATA.md (Lissajous) and tests/control/test_error_maps_lissajous.py.
# --------------------------------------------------------------------------------------------------------------------

def _liss_scalars(q1: Array, q2: Array):
    """(|q1|, |q2|, E1, β) with β from the cross product (accurate near q1 ∥ q2), each ``(...)``."""
    x1, y1, z1 = q1[..., 0], q1[..., 1], q1[..., 2]
    x2, y2, z2 = q2[..., 0], q2[..., 1], q2[..., 2]
    n1 = np.sqrt(x1 * x1 + y1 * y1 + z1 * z1)
    n2 = np.sqrt(x2 * x2 + y2 * y2 + z2 * z2)
    cx, cy, cz = y1 * z2 - z1 * y2, z1 * x2 - x1 * z2, x1 * y2 - y1 * x2
    E1 = -(x1 * x2 + y1 * y2 + z1 * z2) / (n1 * n2)
    beta = np.sqrt(cx * cx + cy * cy + cz * cz) / (n1 * n2)
    return n1, n2, E1, beta


def liss_dE1(qa: Array, qb: Array) -> Array:
    """∂E1/∂qa = −qb/(|qa||qb|) − E1 qa/|qa|² (``onet`` row 1, corrected), shape ``(..., 3)``."""
    na, nb, E1, _ = _liss_scalars(qa, qb)
    return -qb / (na * nb)[..., None] - (E1 / na**2)[..., None] * qa


def _liss_rows(E1: Array, beta: Array, dE1: Array) -> Array:
    """(1,1) tensor from ∂E1 (``onet``): rows ∂E1, 2E1∂β + 2β∂E1, (4E1² − 1)∂β + 8βE1∂E1; shape ``(..., 3, 3)``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        dbeta = (-E1 / beta)[..., None] * dE1
    e, b = E1[..., None], beta[..., None]
    return np.stack([dE1, 2 * e * dbeta + 2 * b * dE1, (4 * e**2 - 1) * dbeta + 8 * b * e * dE1], axis=-2)


def _liss_second(E1: Array, beta: Array, dE1_a: Array, dE1_b: Array, ddE1_ab: Array) -> Array:
    """(2,1) tensor component rows from ∂_aE1, ∂_bE1, ∂_a∂_bE1 (``twot``): shape ``(..., 3, 3, 3)``, [i, j, k] with
    j the q_a index and k the q_b index."""
    with np.errstate(divide="ignore", invalid="ignore"):
        dbeta_a = (-E1 / beta)[..., None] * dE1_a
        dbeta_b = (-E1 / beta)[..., None] * dE1_b
        ddbeta = -outer(dE1_a, dE1_b) / (beta**3)[..., None, None] - (E1 / beta)[..., None, None] * ddE1_ab
    e, b = E1[..., None, None], beta[..., None, None]
    cross = outer(dE1_a, dbeta_b) + outer(dbeta_a, dE1_b)
    alpha = 4 * e**2 - 1
    row2 = 2 * cross + 2 * e * ddbeta + 2 * b * ddE1_ab
    row3 = 8 * e * cross + alpha * ddbeta + 8 * b * e * ddE1_ab + 8 * b * outer(dE1_a, dE1_b)
    return np.stack([ddE1_ab, row2, row3], axis=-3)


def _liss_E(q1: Array, q2: Array) -> Array:
    """Eq. ``confige``: (E1, 2βE1, (4E1² − 1)β), shape ``(..., 3)``."""
    _, _, E1, beta = _liss_scalars(q1, q2)
    return np.stack([E1, 2 * beta * E1, (4 * E1**2 - 1) * beta], axis=-1)


def _liss_d1E(q1: Array, q2: Array) -> Array:
    """(1,1) tensor d1E = ∂E/∂q1 (``onet``, corrected row 1), shape ``(..., 3, 3)``."""
    _, _, E1, beta = _liss_scalars(q1, q2)
    return _liss_rows(E1, beta, liss_dE1(q1, q2))


def _liss_d2E(q1: Array, q2: Array) -> Array:
    """(1,1) tensor d2E = ∂E/∂q2 (``onet``), shape ``(..., 3, 3)``."""
    _, _, E1, beta = _liss_scalars(q1, q2)
    return _liss_rows(E1, beta, liss_dE1(q2, q1))


def _liss_ddE1_same(qa: Array, qb: Array) -> Array:
    """∂²E1/∂qa² = qb⊗qa/(na³nb) − E1 I/na² + 2E1 qa⊗qa/na⁴ − qa⊗∂_aE1/na² (``twot`` row 1, corrected)."""
    na, nb, E1, _ = _liss_scalars(qa, qb)
    eye = np.broadcast_to(np.eye(3), qa.shape[:-1] + (3, 3))
    dE1 = liss_dE1(qa, qb)
    return (outer(qb, qa) / (na**3 * nb)[..., None, None] - (E1 / na**2)[..., None, None] * eye
            + (2 * E1 / na**4)[..., None, None] * outer(qa, qa) - outer(qa, dE1) / (na**2)[..., None, None])


def _liss_d2d1E1(q1: Array, q2: Array) -> Array:
    """∂²E1/∂q2∂q1 [j, k] = −I/(n1n2) + q2⊗q2/(n1n2³) − ∂_2E1⊗q1/n1² (``twot`` d2d1E row 1, corrected)."""
    n1, n2, _, _ = _liss_scalars(q1, q2)
    eye = np.broadcast_to(np.eye(3), q1.shape[:-1] + (3, 3))
    return (-eye / (n1 * n2)[..., None, None] + outer(q2, q2) / (n1 * n2**3)[..., None, None]
            - outer(liss_dE1(q2, q1), q1) / (n1**2)[..., None, None])


def _liss_d1d1E(q1: Array, q2: Array) -> Array:
    """(2,1) tensor ∂²E/∂q1² (``twot``), shape ``(..., 3, 3, 3)``."""
    _, _, E1, beta = _liss_scalars(q1, q2)
    d = liss_dE1(q1, q2)
    return _liss_second(E1, beta, d, d, _liss_ddE1_same(q1, q2))


def _liss_d2d2E(q1: Array, q2: Array) -> Array:
    """(2,1) tensor ∂²E/∂q2² (``twot``, "obtained similarly" by symmetry), shape ``(..., 3, 3, 3)``."""
    return _liss_d1d1E(q2, q1)


def _liss_d2d1E(q1: Array, q2: Array) -> Array:
    """(2,1) tensor [i, j, k] = ∂²E_i/∂q2_j∂q1_k (``twot``), shape ``(..., 3, 3, 3)``."""
    _, _, E1, beta = _liss_scalars(q1, q2)
    return _liss_second(E1, beta, liss_dE1(q2, q1), liss_dE1(q1, q2), _liss_d2d1E1(q1, q2))


LISSAJOUS_ERROR_MAP = ErrorMap(
    name="lissajous", E=_liss_E, d1E=_liss_d1E, d2E=_liss_d2E, d1d1E=_liss_d1d1E, d2d1E=_liss_d2d1E,
    d2d2E=_liss_d2d2E,
)
"""Eq. ``confige`` (as printed: it is compatible) with the corrected tensors ``onet``/``twot``."""
