"""ψ(x, y, z) = z on S² is a navigation function (Definition navfn): unique minimum, non-degenerate critical points."""
import numpy as np

from pipeline.control.navigation import HEIGHT_Z
from pipeline.geometry import sphere


def riemannian_grad(q):
    return sphere.project_tangent(q, HEIGHT_Z.grad(q))


def test_critical_points_are_the_poles_and_only_they():
    """grad ψ = P_q e_z vanishes exactly at (0, 0, ±1): |P_q e_z| = sqrt(1 − z²) on a dense sample of S²."""
    rng = np.random.default_rng(1)
    q = rng.normal(size=(2000, 3))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    np.testing.assert_allclose(np.linalg.norm(riemannian_grad(q), axis=1), np.sqrt(1 - q[:, 2] ** 2), atol=1e-12)
    for pole in ([0, 0, 1.0], [0, 0, -1.0]):
        np.testing.assert_allclose(riemannian_grad(np.array(pole)), 0.0, atol=1e-15)


def test_minimum_is_south_pole_with_positive_definite_hessian_and_north_pole_is_a_maximum():
    """Hess ψ(v, v) = ⟨e_z, −|v|² q⟩: +|v|² at (0,0,−1) (minimum), −|v|² at (0,0,1) (maximum): non-degenerate."""
    rng = np.random.default_rng(2)
    south, north = np.array([0, 0, -1.0]), np.array([0, 0, 1.0])
    for _ in range(10):
        v = rng.normal(size=3)
        vs, vn = sphere.project_tangent(south, v), sphere.project_tangent(north, v)
        assert HEIGHT_Z.hessian_form(sphere.SPHERE, south, vs) > 0
        assert HEIGHT_Z.hessian_form(sphere.SPHERE, north, vn) < 0
    q = rng.normal(size=(500, 3))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    assert HEIGHT_Z.value(q).min() > -1.0 == HEIGHT_Z.value(south)


def test_hessian_form_is_second_derivative_along_geodesics():
    """Hess ψ(q)(v, v) = d²/dt² ψ(exp_q(t v))|₀ (central difference, h = 1e-4)."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.normal(size=3)
        q /= np.linalg.norm(q)
        v = sphere.project_tangent(q, rng.normal(size=3))
        h = 1e-4
        fd = (HEIGHT_Z.value(sphere.exp(q, h * v)) - 2 * HEIGHT_Z.value(q) + HEIGHT_Z.value(sphere.exp(q, -h * v))) / h**2
        assert abs(fd - HEIGHT_Z.hessian_form(sphere.SPHERE, q, v)) < 1e-6
