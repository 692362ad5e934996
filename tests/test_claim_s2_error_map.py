"""Claims about the S² error map (eq. 126, corrected: E = (√(1 − c²), 0, −c), c = ⟨q1, q2⟩) against the hypotheses of
Theorem 1 ("a C² map E: M × M → M") and of the error dynamics errdyn (an SMS on all of TS²). ERRATA.md, entries S2-7 to
S2-9.

- E is continuous but not differentiable where q1 = ±q2 (the target set and the antipodal set): √(1 − c²) = |sin θ|.
- Its image is the closed half great circle {(sin θ, 0, −cos θ): θ ∈ [0, π]} (y = 0, x ≥ 0), a 1-dimensional subset
  of S²; the maximum (0, 0, 1) of ψ = z is an end point of it.
- d1E restricted to T_γS² has rank one, with singular value exactly 1: range span t_E (t_E = ∂E/∂θ), kernel the
  lateral direction γ × γ_r. The law can act only along one direction; every right-hand side the law produces lies in
  that range (so the exact law realises errdyn wherever it is defined).
"""
import numpy as np
import pytest

from pipeline.control.agat_embedded import AgatGains, agat_control
from pipeline.control.error_maps import S2_ERROR_MAP as EM
from pipeline.control.navigation import HEIGHT_Z
from pipeline.geometry import sphere


def _unit(x):
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _pairs(n, seed):
    rng = np.random.default_rng(seed)
    q1, q2 = _unit(rng.normal(size=(2, n, 3)))
    keep = np.abs(np.einsum("ni,ni->n", q1, q2)) < 0.999
    return q1[keep], q2[keep]


@pytest.mark.parametrize("sign", [+1, -1], ids=["q1=q2", "q1=-q2"])
def test_E_is_not_differentiable_where_q1_is_plus_or_minus_q2(sign):
    """Along the geodesic q1(t) = cos t·p + sin t·w through p = ±q2 the first component of E is |sin t|: its one-sided
    derivatives at t = 0 are +1 and −1 (Theorem 1 assumes E ∈ C²; the tensors carry 1/s and 1/s³)."""
    q2 = _unit(np.array([0.3, -0.5, 0.8]))
    w = _unit(np.cross(q2, [1.0, 0.0, 0.0]))
    p = sign * q2
    h = 1e-3  # |sin h|/h = 1 − h²/6; E(p, q2)[0] itself is √(rounding of 1 − c²) ≈ 1e-8
    at = lambda t: EM.E(np.cos(t) * p + np.sin(t) * w, q2)[0]  # noqa: E731
    right, left = (at(h) - at(0.0)) / h, (at(0.0) - at(-h)) / h
    np.testing.assert_allclose([right, left], [1.0, -1.0], atol=1e-4)


def test_image_is_the_closed_half_meridian():
    """E(q1, q2) has y = 0 and x ≥ 0 for all pairs, so E covers only the half great circle of the xz-plane with x ≥ 0
    (a set of measure zero in S²); every point (sin θ, 0, −cos θ), θ ∈ [0, π], is attained (θ = angle(q1, q2))."""
    q1, q2 = _pairs(2000, 0)
    E = EM.E(q1, q2)
    np.testing.assert_allclose(np.linalg.norm(E, axis=-1), 1.0, atol=1e-14)
    assert np.all(E[:, 1] == 0.0) and np.all(E[:, 0] >= 0.0)
    theta = np.linspace(0.0, np.pi, 7)
    a = np.array([0.0, 0.0, 1.0])
    b = np.stack([np.sin(theta), np.zeros_like(theta), np.cos(theta)], axis=-1)
    np.testing.assert_allclose(EM.E(b, np.broadcast_to(a, b.shape)),
                               np.stack([np.sin(theta), 0 * theta, -np.cos(theta)], axis=-1), atol=1e-12)


def test_d1E_on_the_tangent_plane_has_rank_one_with_unit_gain():
    """d1E P_γ = −t_E (P_γ γ_r)ᵀ / s: singular values (1, 0, 0); range t_E = (c, 0, s); γ × γ_r in the kernel."""
    q1, q2 = _pairs(500, 1)
    A = EM.d1E(q1, q2) @ sphere.tangent_projector(q1)
    sv = np.linalg.svd(A, compute_uv=False)
    np.testing.assert_allclose(sv[:, 0], 1.0, atol=1e-9)
    assert np.max(sv[:, 1:]) < 1e-9
    c = np.einsum("ni,ni->n", q1, q2)
    tE = np.stack([c, 0 * c, np.sqrt(1 - c**2)], axis=-1)
    col = A @ _unit(sphere.project_tangent(q1, q2))[..., None]
    np.testing.assert_allclose(np.abs(np.einsum("ni,ni->n", col[..., 0], tE)), 1.0, atol=1e-9)
    lateral = _unit(np.cross(q1, q2))
    assert np.max(np.linalg.norm(np.einsum("nij,nj->ni", A, lateral), axis=-1)) < 1e-9


def test_the_exact_law_solves_its_rank_one_system_exactly():
    """Every right-hand side b = P_E(rhs) of the exact law lies in the range span t_E of M = P_E d1E P_γ, so the
    minimum-norm u gives M u = b (no least-squares residual): errdyn on S² reduces to the scalar pendulum of θ."""
    rng = np.random.default_rng(2)
    q1, q2 = _pairs(300, 3)
    v = sphere.project_tangent(q1, rng.normal(size=q1.shape))
    vr = sphere.project_tangent(q2, rng.normal(size=q2.shape))
    ar = sphere.constraint_acceleration(q2, vr) + sphere.project_tangent(q2, rng.normal(size=q2.shape))
    gains = AgatGains(kp=3.7, f_diss=-4.0)
    u = agat_control("exact", gains, sphere.SPHERE, EM, HEIGHT_Z, q1, v, q2, vr, ar)
    b = sphere.project_tangent(EM.E(q1, q2), exact_rhs(gains, q1, v, q2, vr, ar))
    M = sphere.tangent_projector(EM.E(q1, q2)) @ EM.d1E(q1, q2) @ sphere.tangent_projector(q1)
    c = np.einsum("ni,ni->n", q1, q2)
    tE = np.stack([c, 0 * c, np.sqrt(1 - c**2)], axis=-1)
    scale = 1 + np.linalg.norm(b, axis=-1)
    assert np.max(np.linalg.norm(np.cross(b, tE), axis=-1) / scale) < 1e-9
    assert np.max(np.linalg.norm(np.einsum("nij,nj->ni", M, u) - b, axis=-1) / scale) < 1e-9


def exact_rhs(gains, q, v, qr, vr, ar):
    """−K_p∇ψ(E) + F_diss Ė − d1E a_N − d2E γ̈_r − d1d1E(γ̇,γ̇) − 2 d1d2E(γ̇,γ̇_r) − d2d2E(γ̇_r,γ̇_r) (corrected thm11)."""
    ap1 = lambda A, x: np.einsum("...ij,...j->...i", A, x)  # noqa: E731
    ap2 = lambda T, x, y: np.einsum("...ijk,...j,...k->...i", T, x, y)  # noqa: E731
    E, A1, A2 = EM.E(q, qr), EM.d1E(q, qr), EM.d2E(q, qr)
    Edot = ap1(A1, v) + ap1(A2, vr)
    return (-gains.kp * HEIGHT_Z.grad(E) + gains.f_diss * Edot - ap1(A1, sphere.constraint_acceleration(q, v))
            - ap1(A2, ar) - ap2(EM.d1d1E(q, qr), v, v) - 2 * ap2(EM.d1d2E(q, qr), v, vr) - ap2(EM.d2d2E(q, qr), vr, vr))


def test_E_reaches_the_minimum_only_on_the_diagonal():
    """Definition 2 asks E(q, q) = q_0 but not the converse, which tracking needs; for eq. 126 (corrected) it holds:
    E = (0, 0, −1) ⇔ c = 1 ⇔ q1 = q2 (|E − q_0| = 2 sin(θ/2))."""
    q1, q2 = _pairs(1000, 4)
    theta = sphere.great_circle_angle(q1, q2)
    np.testing.assert_allclose(np.linalg.norm(EM.E(q1, q2) - [0, 0, -1], axis=-1), 2 * np.sin(theta / 2), atol=1e-12)
