"""SO(3) essentials (pipeline.geometry.so3): group axioms, exp/log, Ad/ad/ad*, the eq:60 connection, nearest rotation."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pipeline.geometry import so3

finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
vec = arrays(float, 3, elements=finite)
seeds = st.integers(0, 2**32 - 1)
INERTIA = np.array([[4.0, 1.0, 1.0], [1.0, 5.0, 2.0], [1.0, 2.0, 6.3]])


def unit(v):
    n = np.linalg.norm(v)
    return v / n if n > 1e-6 else np.array([0.0, 0.0, 1.0])


@given(vec, vec)
def test_hat_vee(w, v):
    """hat(ω) v = ω × v, vee(hat(ω)) = ω, hat(ω) is skew."""
    W = so3.hat(w)
    assert np.allclose(W @ v, np.cross(w, v))
    assert np.allclose(so3.vee(W), w)
    assert np.allclose(W, -W.T)


@given(seeds)
def test_group_axioms(seed):
    """Products and inverses (transposes) of rotations are rotations; identity; associativity."""
    rng = np.random.default_rng(seed)
    A, B, C = so3.random_rotation(rng, (3,))
    for M in (A @ B, A.T, B @ C @ A):
        assert so3.orthogonality_defect(M) < 1e-13 and abs(np.linalg.det(M) - 1) < 1e-13
    assert np.allclose(A @ A.T, np.eye(3), atol=1e-14) and np.allclose(np.eye(3) @ A, A)
    assert np.allclose((A @ B) @ C, A @ (B @ C), atol=1e-14)


@given(vec)
def test_exp_is_rotation_and_log_round_trip(w):
    """exp(ω̂) ∈ SO(3); log(exp ω) = ω for |ω| < π; exp(log R) = R."""
    th = np.linalg.norm(w)
    w = w if th < np.pi - 1e-3 else w * ((np.pi - 1e-3) / th) * 0.999
    R = so3.exp(w)
    assert so3.orthogonality_defect(R) < 1e-13 and abs(np.linalg.det(R) - 1) < 1e-12
    assert np.allclose(so3.log(R), w, atol=1e-10)
    assert np.allclose(so3.exp(so3.log(R)), R, atol=1e-13)


@given(seeds)
def test_exp_log_random_rotations(seed):
    """exp(log R) = R for Haar-random rotations (batched)."""
    R = so3.random_rotation(np.random.default_rng(seed), (16,))
    assert np.allclose(so3.exp(so3.log(R)), R, atol=1e-12)


@given(vec, st.floats(-16, -4))
def test_exp_log_near_zero(axis, log10_th):
    """Near angle 0 (θ ∈ [1e-16, 1e-4]): log(exp ω) = ω to relative 1e-12 and rotation_angle = θ (no arccos loss)."""
    th = 10.0**log10_th
    w = th * unit(axis)
    R = so3.exp(w)
    assert np.allclose(so3.log(R), w, rtol=1e-10, atol=1e-20)
    assert abs(so3.rotation_angle(R) - th) <= 1e-10 * th


@given(vec, st.floats(-12, -2))
def test_exp_log_near_pi(axis, log10_gap):
    """Near angle π (π − θ ∈ [1e-12, 1e-2]): log(exp ω) = ω and exp(log R) = R."""
    k = unit(axis)
    w = (np.pi - 10.0**log10_gap) * k
    R = so3.exp(w)
    assert np.allclose(so3.log(R), w, atol=1e-7)
    assert np.allclose(so3.exp(so3.log(R)), R, atol=1e-12)


@given(vec)
def test_log_at_pi(axis):
    """At θ = π exactly: log R = ±π k (both are logarithms) and exp(log R) = R."""
    k = unit(axis)
    R = so3.exp(np.pi * k)
    w = so3.log(R)
    assert abs(np.linalg.norm(w) - np.pi) < 1e-12
    assert min(np.linalg.norm(w - np.pi * k), np.linalg.norm(w + np.pi * k)) < 1e-7
    assert np.allclose(so3.exp(w), R, atol=1e-12)


@given(seeds)
def test_Ad_ad_identities(seed):
    """R ω̂ Rᵀ = (Ad_R ω)^; Ad_R [a, b] = [Ad_R a, Ad_R b]; exp(Ad_R ω) = R exp(ω) Rᵀ; Jacobi identity;
    ad* is the transpose of ad: ⟨ad*_ω μ, ν⟩ = ⟨μ, ad_ω ν⟩."""
    rng = np.random.default_rng(seed)
    R = so3.random_rotation(rng)
    a, b, c, mu = rng.normal(size=(4, 3))
    assert np.allclose(R @ so3.hat(a) @ R.T, so3.hat(so3.Ad(R) @ a))
    assert np.allclose(so3.Ad(R) @ so3.ad(a, b), so3.ad(so3.Ad(R) @ a, so3.Ad(R) @ b))
    assert np.allclose(so3.exp(R @ a), R @ so3.exp(a) @ R.T)
    jac = so3.ad(a, so3.ad(b, c)) + so3.ad(b, so3.ad(c, a)) + so3.ad(c, so3.ad(a, b))
    assert np.allclose(jac, 0, atol=1e-12)
    assert np.isclose(so3.ad_star(a, mu) @ b, mu @ so3.ad(a, b))
    assert np.allclose(so3.hat(so3.ad(a, b)), so3.hat(a) @ so3.hat(b) - so3.hat(b) @ so3.hat(a))


@given(seeds)
def test_connection_levi_civita(seed):
    """eq:60 is the Levi-Civita connection of the left-invariant metric 𝕀 on left-invariant fields: torsion-free
    (∇_a b − ∇_b a = [a, b]) and metric (⟨𝕀∇_a b, c⟩ + ⟨𝕀b, ∇_a c⟩ = 0); ∇_ξ ξ = −𝕀⁻¹ ad*_ξ 𝕀ξ (geodesics = free body)."""
    a, b, c = np.random.default_rng(seed).normal(size=(3, 3))
    nab = lambda x, y: so3.connection(INERTIA, x, y)  # noqa: E731
    assert np.allclose(nab(a, b) - nab(b, a), so3.ad(a, b))
    assert np.isclose((INERTIA @ nab(a, b)) @ c + (INERTIA @ b) @ nab(a, c), 0, atol=1e-10)
    assert np.allclose(nab(a, a), -np.linalg.solve(INERTIA, so3.ad_star(a, INERTIA @ a)))


@given(seeds, st.floats(1e-6, 1e-2))
def test_nearest_rotation(seed, eps):
    """nearest_rotation: rotations are fixed points; a perturbed rotation comes back within O(eps) and the result is
    closer (Frobenius) than the original and than random rotations; it equals the polar factor A(AᵀA)^(-1/2);
    a det −1 input still gives det +1."""
    rng = np.random.default_rng(seed)
    R = so3.random_rotation(rng)
    assert np.allclose(so3.nearest_rotation(R), R, atol=1e-14)
    A = R + eps * rng.normal(size=(3, 3))
    Q = so3.nearest_rotation(A)
    assert so3.orthogonality_defect(Q) < 1e-13 and np.linalg.det(Q) > 0
    assert np.linalg.norm(A - Q) <= np.linalg.norm(A - R) + 1e-15
    others = so3.random_rotation(rng, (32,))
    assert np.all(np.linalg.norm(A - Q) <= np.linalg.norm(A - others, axis=(-2, -1)))
    w, V = np.linalg.eigh(A.T @ A)
    assert np.allclose(Q, A @ V @ np.diag(w**-0.5) @ V.T, atol=1e-10)
    assert np.linalg.det(so3.nearest_rotation(np.diag([1.0, 1.0, -1.0]) @ R)) > 0


def test_batch_shapes():
    """Every function broadcasts over leading batch axes ((2, 5, 3) vectors, (2, 5, 3, 3) matrices)."""
    rng = np.random.default_rng(0)
    w = rng.normal(size=(2, 5, 3))
    R = so3.exp(w)
    assert R.shape == (2, 5, 3, 3) and so3.log(R).shape == (2, 5, 3)
    assert so3.rotation_angle(R).shape == (2, 5) and so3.nearest_rotation(R).shape == (2, 5, 3, 3)
    assert so3.connection(INERTIA, w, w[::-1]).shape == (2, 5, 3)
    assert np.allclose(so3.connection(INERTIA, w, w)[1, 3], so3.connection(INERTIA, w[1, 3], w[1, 3]))
    assert np.allclose(so3.exp(so3.log(R)), R, atol=1e-12)
