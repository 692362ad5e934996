"""Tests of pipeline.geometry.embedded: the level-set manifold M = h⁻¹(0) and S² as an instance of it."""
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pipeline.geometry import lissajous as liss
from pipeline.geometry import sphere
from pipeline.geometry.embedded import SPHERE_AS_LEVEL_SET

finite = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)
vec3 = arrays(np.float64, (3,), elements=finite)
batch = arrays(np.float64, (5, 3), elements=finite)


def _nonzero(x):
    return np.all(np.linalg.norm(x, axis=-1) > 1e-2)


@settings(max_examples=60, deadline=None)
@given(batch, batch)
def test_sphere_is_an_instance(q, v):
    """S² = h⁻¹(0), h = |x|² − 1: the general level-set formulas equal sphere.py's closed forms (projector,
    tangent projection, constraint acceleration on S², point and state projection, residual), batched."""
    if not _nonzero(q):
        return
    g = SPHERE_AS_LEVEL_SET
    np.testing.assert_allclose(g.tangent_projector(q), sphere.tangent_projector(q), atol=1e-12)
    np.testing.assert_allclose(g.project_tangent(q, v), sphere.project_tangent(q, v), atol=1e-11)
    qs = q / np.linalg.norm(q, axis=-1, keepdims=True)
    vs = sphere.project_tangent(qs, v)
    np.testing.assert_allclose(g.constraint_acceleration(qs, vs), sphere.constraint_acceleration(qs, vs), atol=1e-10)
    np.testing.assert_allclose(g.project_point(q), sphere.project_point(q), atol=1e-12)
    for a, b in zip(g.project_state(q, v), sphere.project_state(q, v)):
        np.testing.assert_allclose(a, b, atol=1e-11)
    np.testing.assert_allclose(g.constraint_residual(q), sphere.SPHERE.constraint_residual(q), atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 2 * np.pi), vec3)
def test_projector_on_L_is_orthogonal_projection_onto_kernel(t, v):
    """On L: P is symmetric, idempotent, annihilated by Dh (P maps into ker Dh) and has rank m − k = 1."""
    q = liss.psi1(t)
    P = liss.LISSAJOUS.tangent_projector(q)
    np.testing.assert_allclose(P, P.T, atol=1e-12)
    np.testing.assert_allclose(P @ P, P, atol=1e-12)
    np.testing.assert_allclose(liss.Dh(q) @ P, 0.0, atol=1e-11)
    assert abs(np.trace(P) - 1.0) < 1e-12
    np.testing.assert_allclose(liss.LISSAJOUS.project_tangent(q, v), P @ v, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 2 * np.pi), st.floats(-5.0, 5.0))
def test_constraint_acceleration_is_normal_and_keeps_hddot_zero(t, speed):
    """For v ∈ T_qL, a_N(q, v) is normal (P a_N = 0) and ḧ = D²h(v, v) + Dh a_N = 0 (geod1, geod2); along the curve
    ψ1 the normal part of ψ1'' equals a_N(ψ1, ψ1') (free motion differs from ψ1'' only tangentially)."""
    q, v = liss.psi1(t), speed * liss.dpsi1(t)
    a = liss.LISSAJOUS.constraint_acceleration(q, v)
    P = liss.LISSAJOUS.tangent_projector(q)
    scale = 1.0 + speed**2
    np.testing.assert_allclose(P @ a, 0.0, atol=1e-10 * scale)
    hdd = np.einsum("aij,i,j->a", liss.D2h(q), v, v) + liss.Dh(q) @ a
    np.testing.assert_allclose(hdd, 0.0, atol=1e-10 * scale)
    np.testing.assert_allclose(a, (np.eye(3) - P) @ (speed**2 * liss.ddpsi1(t)), atol=1e-10 * scale)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 2 * np.pi), arrays(np.float64, (3,), elements=st.floats(-1e-3, 1e-3)))
def test_project_point_lands_on_L_near_the_start(t, dq):
    """Gauss-Newton projection of a point within 1e-3 of L lands on L (|h| ≤ 1e-13) and moves it no farther than
    twice its distance to L (it is the nearest point to first order)."""
    q = liss.psi1(t) + dq
    p = liss.LISSAJOUS.project_point(q)
    assert np.max(np.abs(liss.h(p))) <= 1e-13
    assert np.linalg.norm(p - q) <= 2.0 * np.linalg.norm(dq) + 1e-15
