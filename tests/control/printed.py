"""The paper's printed (misprinted) formulas, verbatim, as test fixtures: the S² map of eq. ``126`` and its tensors,
and the rows of the Lissajous tensors ``onet``/``twot`` that differ from the corrected ones. Only the tests use them,
to show which map the printed formulas differentiate (ERRATA.md)."""
from __future__ import annotations

import numpy as np

Array = np.ndarray


def outer(a: Array, b: Array) -> Array:
    return a[..., :, None] * b[..., None, :]


def _c_s(q1: Array, q2: Array) -> tuple[Array, Array]:
    c = np.sum(q1 * q2, axis=-1)
    return c, np.sqrt(np.maximum(1.0 - c * c, 0.0))


def _liss_scalars(q1: Array, q2: Array):
    """(|q1|, |q2|, E1, β) of eq. ``confige``."""
    n1, n2 = np.linalg.norm(q1, axis=-1), np.linalg.norm(q2, axis=-1)
    E1 = -np.sum(q1 * q2, axis=-1) / (n1 * n2)
    return n1, n2, E1, np.linalg.norm(np.cross(q1, q2), axis=-1) / (n1 * n2)


def liss_dE1(qa: Array, qb: Array) -> Array:
    """The true ∂E1/∂qa = −qb/(|qa||qb|) − E1 qa/|qa|²."""
    na, nb, E1, _ = _liss_scalars(qa, qb)
    return -qb / (na * nb)[..., None] - (E1 / na**2)[..., None] * qa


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
        d1d1E = np.stack([outer(q2, q2) / s3, zeros33, zeros33], axis=-3)
        mixed_21 = (outer(q1, q2) - (c**3)[..., None, None] * eye + c[..., None, None] * eye) / s3
        d2d1E = np.stack([mixed_21, zeros33, -eye], axis=-3)
        d2d2E = np.stack([outer(q1, q1) / s3, zeros33, zeros33], axis=-3)
        mixed_12 = (outer(q2, q1) - (c**3)[..., None, None] * eye + c[..., None, None] * eye) / s3
        d1d2E = np.stack([mixed_12, zeros33, -eye], axis=-3)
    return {"d1E": d1E, "d2E": d2E, "d1d1E": d1d1E, "d2d1E": d2d1E, "d2d2E": d2d2E, "d1d2E": d1d2E}


def liss_printed_tensors(q1: Array, q2: Array) -> dict[str, Array]:
    """The rows of ``onet``/``twot`` that differ from the corrected ones, exactly as printed.

    - ``d1E_row1``:   −E1 q1/(2|q1|²) − q2/(|q1||q2|)                                       shape ``(..., 3)``;
    - ``d1d1E_row1``: q1⊗q2/(2|q1|³|q2|) − I E1/(2|q1|²) + E1 q1⊗q1/(2|q1|⁴) − ∂_1E1⊗q1/(2|q1|²)   ``(..., 3, 3)``;
    - ``d2d1E_row1``: −I/(|q1||q2|) + q2⊗q2/(2|q2|³|q1|) − ∂_2E1⊗q1/(2|q1|²)                  ``(..., 3, 3)``
      (``q1ᵀ ∂E1/∂q2`` read as the outer product with the q2 index first, our convention).
    ∂_aE1 inside them is the true partial derivative (the most favourable reading of the print).
    """
    n1, n2, E1, _ = _liss_scalars(q1, q2)
    eye = np.broadcast_to(np.eye(3), q1.shape[:-1] + (3, 3))
    s = lambda x: x[..., None, None]  # noqa: E731
    d1E_row1 = -(E1 / (2 * n1**2))[..., None] * q1 - q2 / (n1 * n2)[..., None]
    d1d1E_row1 = (outer(q1, q2) / s(2 * n1**3 * n2) - s(E1 / (2 * n1**2)) * eye
                  + s(E1 / (2 * n1**4)) * outer(q1, q1) - outer(liss_dE1(q1, q2), q1) / s(2 * n1**2))
    d2d1E_row1 = (-eye / s(n1 * n2) + outer(q2, q2) / s(2 * n2**3 * n1)
                  - outer(liss_dE1(q2, q1), q1) / s(2 * n1**2))
    return {"d1E_row1": d1E_row1, "d1d1E_row1": d1d1E_row1, "d2d1E_row1": d2d1E_row1}
