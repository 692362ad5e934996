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
    c = np.einsum("...i,...i->...", q1, q2)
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
            first = (-sign / s**3)[..., None, None] * (qb[..., :, None] * qb[..., None, :])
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
            first = -sign * ((q1[..., :, None] * q2[..., None, :]) + (c * s * s)[..., None, None] * eye) / (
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


def s2_error_map_printed(q1: Array, q2: Array) -> Array:
    """Eq. ``126`` exactly as printed: (sqrt(1 − c²), 0, {−c}²). Not on S²; kept only to test the misprint."""
    c, s = _c_s(q1, q2)
    return np.stack([s, np.zeros_like(c), (-c) ** 2], axis=-1)


def s2_printed_tensors(q1: Array, q2: Array) -> dict[str, Array]:
    """The S² tensors exactly as printed after eq. ``126`` (as 3-row arrays in our index convention).

    Printed d1E has ``sqrt(1 − c)`` in the denominator; printed d2d1E/d1d2E have ``q1 q2ᵀ``/``q2 q1ᵀ`` in
    component 0. Returned literally so that tests can say which map they differentiate.
    """
    c, s = _c_s(q1, q2)
    eye = np.broadcast_to(np.eye(3), q1.shape[:-1] + (3, 3))
    zeros3 = np.zeros_like(q1)
    zeros33 = np.zeros_like(eye)
    with np.errstate(divide="ignore", invalid="ignore"):
        d1E = np.stack([(c / np.sqrt(1.0 - c))[..., None] * q2, zeros3, -q2], axis=-2)
        d2E = np.stack([(c / s)[..., None] * q1, zeros3, -q1], axis=-2)
        s3 = (s**3)[..., None, None]
        d1d1E = np.stack([(q2[..., :, None] * q2[..., None, :]) / s3, zeros33, zeros33], axis=-3)
        mixed_21 = (q1[..., :, None] * q2[..., None, :] - (c**3)[..., None, None] * eye + c[..., None, None] * eye) / s3
        d2d1E = np.stack([mixed_21, zeros33, -eye], axis=-3)
        d2d2E = np.stack([(q1[..., :, None] * q1[..., None, :]) / s3, zeros33, zeros33], axis=-3)
        mixed_12 = (q2[..., :, None] * q1[..., None, :] - (c**3)[..., None, None] * eye + c[..., None, None] * eye) / s3
        d1d2E = np.stack([mixed_12, zeros33, -eye], axis=-3)
    return {"d1E": d1E, "d2E": d2E, "d1d1E": d1d1E, "d2d1E": d2d1E, "d2d2E": d2d2E, "d1d2E": d1d2E}
