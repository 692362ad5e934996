"""S² closed forms (eq. 125, eq. 130): projector algebra, free-motion invariants, intrinsic distance."""
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pipeline.geometry import sphere

vec3 = arrays(np.float64, 3, elements=st.floats(-3, 3, allow_nan=False))


def unit(x):
    n = np.linalg.norm(x)
    return x / n if n > 1e-3 else np.array([0.0, 0.0, 1.0])


@given(vec3, vec3)
def test_projector_is_orthogonal_projection_onto_tangent_plane(q, v):
    """P = −q̂² (eq. 125) is symmetric, idempotent, annihilates q and fixes tangent vectors."""
    q = unit(q)
    P = sphere.tangent_projector(q)
    np.testing.assert_allclose(P, P.T, atol=1e-14)
    np.testing.assert_allclose(P @ P, P, atol=1e-13)
    np.testing.assert_allclose(P @ q, 0.0, atol=1e-14)
    hat = np.array([[0, -q[2], q[1]], [q[2], 0, -q[0]], [-q[1], q[0], 0]])
    np.testing.assert_allclose(P, -hat @ hat, atol=1e-13)  # the printed form −q̂²
    w = sphere.project_tangent(q, v)
    np.testing.assert_allclose(sphere.project_tangent(q, w), w, atol=1e-12)
    assert abs(q @ w) < 1e-12


@given(vec3, vec3)
def test_constraint_acceleration_keeps_second_derivative_of_constraint_zero(q, v):
    """For h = |q|² − 1 along free motion: ḧ = 2|v|² + 2⟨q, a_N⟩ = 0 on TS² (geod2 for the sphere)."""
    q = unit(q)
    v = sphere.project_tangent(q, v)
    a = sphere.constraint_acceleration(q, v)
    assert abs(2 * v @ v + 2 * q @ a) <= 1e-12 * max(1.0, v @ v)
    np.testing.assert_allclose(sphere.project_tangent(q, a), 0.0, atol=1e-12 * max(1.0, v @ v))


def test_exp_is_the_geodesic_of_the_constraint_acceleration():
    """d²/dt² exp_q(t v) at t = 0 equals a_N(q, v) = −|v|² q (central second difference, h = 1e-4)."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = unit(rng.normal(size=3))
        v = sphere.project_tangent(q, rng.normal(size=3))
        h = 1e-4
        second = (sphere.exp(q, h * v) - 2 * q + sphere.exp(q, -h * v)) / h**2
        np.testing.assert_allclose(second, sphere.constraint_acceleration(q, v), atol=1e-6)


def test_great_circle_angle_is_accurate_near_zero_and_pi():
    """atan2 form: angle(q, exp_q(εv̂)) = ε for ε down to 1e-9 and for ε close to π (where arccos loses digits)."""
    q = np.array([0.0, 0.0, 1.0])
    w = np.array([1.0, 0.0, 0.0])
    for eps in (1e-9, 1e-6, 1e-3, 1.0, np.pi - 1e-6, np.pi - 1e-9):
        p = sphere.exp(q, eps * w)
        assert abs(sphere.great_circle_angle(q, p) - eps) < 1e-12 * max(1.0, eps) + 1e-15


@settings(max_examples=50)
@given(vec3, vec3)
def test_project_state_lands_on_tangent_bundle(q, v):
    """project_state maps any (q ≠ 0, v) to |q| = 1 and ⟨q, v⟩ = 0, and leaves points of TS² unchanged."""
    if np.linalg.norm(q) < 1e-3:
        q = q + 1.0
    qn, vn = sphere.project_state(q, v)
    dn, dt = sphere.drift(qn, vn)
    assert dn < 1e-14 and dt < 1e-12 * max(1.0, np.linalg.norm(v))
    q2, v2 = sphere.project_state(qn, vn)
    np.testing.assert_allclose(q2, qn, atol=1e-15)
    np.testing.assert_allclose(v2, vn, atol=1e-12)
