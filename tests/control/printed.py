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


def liss_literal_tensors(q1: Array, q2: Array) -> dict[str, Array]:
    """d1E, d2E, d1(d1E), d2(d1E) of ``onet``/``twot`` on L read literally (the ``agat_literal`` reading), as full 3-row arrays.

    Row 1 of each is the printed formula for ∂E1/∂q_a, ∂²E1/∂q_a∂q_b; the printed rows 2, 3 are written in terms of
    them, so the printed row 1 (not the true derivative) is substituted there; ∂β/∂q_a = −(E1/β) ∂E1/∂q_a (printed);
    ∂²β is not printed: −∂_aE1ᵀ∂_bE1/β³ − (E1/β)∂_a∂_bE1 (from β² = 1 − E1²); α = 4E1² − 1; sym(X) = (X + Xᵀ)/2;
    d2(d2E), d1(d2E) "obtained similarly as E is symmetric". ``q1ᵀ/(2|q1|²) ∂E1/∂q2`` is read with the q2 index first.
    Shapes ``(..., 3, 3)`` and ``(..., 3, 3, 3)``; index convention of ``pipeline.control.error_maps``.
    """
    n1, n2, E1, beta = _liss_scalars(q1, q2)
    eye = np.broadcast_to(np.eye(3), q1.shape[:-1] + (3, 3))
    v = lambda x: x[..., None]  # noqa: E731
    m = lambda x: x[..., None, None]  # noqa: E731
    sym = lambda X: 0.5 * (X + np.swapaxes(X, -1, -2))  # noqa: E731
    alpha = 4 * E1**2 - 1
    dE1_1 = -v(E1) * q1 / v(2 * n1**2) - q2 / v(n1 * n2)          # onet, d1E row 1
    dE1_2 = -v(E1) * q2 / v(2 * n2**2) - q1 / v(n1 * n2)          # onet, d2E row 1
    db_1, db_2 = -v(E1 / beta) * dE1_1, -v(E1 / beta) * dE1_2
    d1E = np.stack([dE1_1, 2 * v(E1) * db_1 + 2 * v(beta) * dE1_1,
                    v(alpha) * db_1 + 8 * v(beta * E1) * dE1_1], axis=-2)
    d2E = np.stack([dE1_2, 2 * v(E1) * db_2 + 2 * v(beta) * dE1_2,
                    v(alpha) * db_2 + 8 * v(beta * E1) * dE1_2], axis=-2)
    dd_11 = (outer(q1, q2) / m(2 * n1**3 * n2) - eye * m(E1 / (2 * n1**2)) + m(E1) * outer(q1, q1) / m(2 * n1**4)
             - outer(dE1_1, q1) / m(2 * n1**2))
    ddb_11 = -outer(dE1_1, dE1_1) / m(beta**3) - m(E1 / beta) * dd_11
    d1d1E = np.stack([dd_11,
                      4 * sym(outer(dE1_1, db_1)) + 2 * m(E1) * ddb_11 + 2 * m(beta) * dd_11,
                      16 * m(E1) * sym(outer(dE1_1, db_1)) + m(alpha) * ddb_11 + 8 * m(beta * E1) * dd_11
                      + 8 * m(beta) * outer(dE1_1, dE1_1)], axis=-3)
    dd_21 = -eye / m(n1 * n2) + outer(q2, q2) / m(2 * n2**3 * n1) - outer(dE1_2, q1) / m(2 * n1**2)
    ddb_21 = -outer(dE1_2, dE1_1) / m(beta**3) - m(E1 / beta) * dd_21
    d2d1E = np.stack([dd_21,
                      2 * outer(dE1_2, db_1) + 2 * outer(db_2, dE1_1) + 2 * m(E1) * ddb_21 + 2 * m(beta) * dd_21,
                      8 * m(E1) * (outer(dE1_2, db_1) + outer(db_2, dE1_1)) + m(alpha) * ddb_21
                      + 8 * m(beta) * (m(E1) * dd_21 + outer(dE1_2, dE1_1))], axis=-3)
    return {"d1E": d1E, "d2E": d2E, "d1d1E": d1d1E, "d2d1E": d2d1E}


def liss_literal_d2d2E(q1: Array, q2: Array) -> Array:
    """d2(d2E)(q1, q2) = d1(d1E)(q2, q1) ("obtained similarly as E is symmetric")."""
    return liss_literal_tensors(q2, q1)["d1d1E"]
