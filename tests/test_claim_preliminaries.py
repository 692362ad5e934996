"""Section II (Preliminaries) on the embedded S²: the constrained connection (Definition constcon, eq:111), the free
equations (123/112), Lemma 2 (lem2, eq. 116), the projector of eq. 125 and the S² connection of eq. 130. ERRATA.md
entries P-1 to P-6. Ambient derivatives are central differences along explicit curves.
"""
import numpy as np

from pipeline.geometry import sphere
from pipeline.geometry.so3 import hat


def _unit(x):
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def curve(t):
    """A non-geodesic curve on S² (a tilted, non-uniformly traversed circle of latitude)."""
    s = t + 0.3 * np.sin(t)
    return np.array([0.6 * np.cos(s), 0.6 * np.sin(s) * np.cos(0.4), 0.8 + 0.0 * s]) @ _rot()


def _rot():
    c, s = np.cos(0.7), np.sin(0.7)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def d(f, t, h=1e-5):
    return (f(t + h) - f(t - h)) / (2 * h)


def _on_sphere(t):
    return _unit(curve(t))


def test_projector_eq125_is_minus_hat_squared():
    """P_q v = −q̂² v = v − ⟨q, v⟩q for |q| = 1 (eq. 125)."""
    rng = np.random.default_rng(0)
    for q, v in zip(_unit(rng.normal(size=(20, 3))), rng.normal(size=(20, 3))):
        np.testing.assert_allclose(-hat(q) @ hat(q) @ v, sphere.tangent_projector(q) @ v, atol=1e-14)


def test_constrained_connection_eq111_equals_projected_derivative_lemma2():
    """For Y tangent along the curve: ∇^D_γ̇ Y = Ẏ + (d/dt P^⊥) Y (eq:111) equals P(Ẏ) (Lemma 2, eq. 116)."""
    Pperp = lambda t: np.outer(_on_sphere(t), _on_sphere(t))  # noqa: E731
    Y = lambda t: sphere.project_tangent(_on_sphere(t), np.array([np.sin(t), 1.0, t]))  # noqa: E731
    for t in (0.1, 1.3, 2.9):
        lhs = d(Y, t) + d(Pperp, t) @ Y(t)
        np.testing.assert_allclose(lhs, sphere.project_tangent(_on_sphere(t), d(Y, t)), atol=1e-8)


def test_free_equation_112_on_the_sphere_is_eq130():
    """(d/dt P^⊥) γ̇ = |γ̇|² γ on S², so eq. 112 reads γ̈ + |γ̇|²γ = 0 and ∇^D_γ̇ γ̇ = γ̈ + |γ̇|²γ (eq. 130's connection);
    the pipeline's normal acceleration a_N = −|γ̇|²γ (sphere.constraint_acceleration) is the same term."""
    Pperp = lambda t: np.outer(_on_sphere(t), _on_sphere(t))  # noqa: E731
    for t in (0.2, 1.1, 2.5):
        q, v = _on_sphere(t), d(_on_sphere, t)
        np.testing.assert_allclose(d(Pperp, t) @ v, (v @ v) * q, atol=1e-8)
        np.testing.assert_allclose(sphere.constraint_acceleration(q, v), -(v @ v) * q, atol=1e-14)
        acc = d(lambda s: d(_on_sphere, s, 1e-4), t, 1e-4)
        # ∇^D_γ̇ γ̇ = γ̈ + |γ̇|²γ is tangent: the normal part of γ̈ is exactly −|γ̇|²γ
        assert abs(q @ (acc + (v @ v) * q)) < 1e-6
