"""Claim (section "AGAT for an SMS on a Lie group", Remark 1): ψ(E) = tr(P(I₃ − E)) with P = diag(4, 4.5, 4.2) is a
navigation function on SO(3): unique minimum at I₃, every critical point non-degenerate. Its critical points are I₃
and the three rotations by π about the principal axes of P."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.control.agat_so3 import dpsi, psi, psi_hessian
from pipeline.geometry import so3

P = np.diag([4.0, 4.5, 4.2])
CRITICAL = {
    "identity": (np.eye(3), 0),
    "pi_about_e1": (np.diag([1.0, -1.0, -1.0]), 3),  # Hessian diag(−8.7, −0.2, −0.5): maximum
    "pi_about_e2": (np.diag([-1.0, 1.0, -1.0]), 1),  # diag(0.3, −8.2, 0.5): saddle of index 1
    "pi_about_e3": (np.diag([-1.0, -1.0, 1.0]), 2),  # diag(−0.3, 0.2, −8.5): saddle of index 2
}


def fd_hessian(E, h=1e-4):
    """Second derivatives of ζ ↦ ψ(E exp ζ̂) at ζ = 0 by central differences."""
    H = np.zeros((3, 3))
    e = np.eye(3)
    for i in range(3):
        for j in range(3):
            f = lambda a, b: psi(P, E @ so3.exp(a * e[i] + b * e[j]))  # noqa: E731
            H[i, j] = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4 * h * h)
    return H


@pytest.mark.parametrize("name", CRITICAL)
def test_critical_points_and_hessian_index(name):
    """dψ = 0 at I₃ and at the π-rotations about the axes of P; the Hessian (closed form = central differences) is
    non-degenerate with index 0 (I₃, the minimum ψ = 0), 1, 2 and 3 (the maximum)."""
    E, index = CRITICAL[name]
    assert np.allclose(dpsi(P, E), 0, atol=1e-15)
    H = psi_hessian(P, E)
    assert np.allclose(H, fd_hessian(E), atol=1e-5)
    eig = np.linalg.eigvalsh(H)
    assert np.all(np.abs(eig) > 0.1)
    assert int(np.sum(eig < 0)) == index


def test_unique_minimum():
    """ψ > 0 = ψ(I₃) on 20 000 Haar-random rotations, and ψ ≥ 0 everywhere (ψ = Σ p_i(1 − E_ii))."""
    R = so3.random_rotation(np.random.default_rng(1), (20000,))
    values = psi(P, R)
    assert psi(P, np.eye(3)) == 0 and np.all(values > 0)


def test_no_other_critical_points():
    """Among 4000 Haar-random rotations, |dψ| < 0.05 happens only near the four critical points (dψ = 0 ⇔ PE symmetric;
    with distinct p_i that forces E diagonal, i.e. E ∈ {I₃, diag(1,−1,−1), diag(−1,1,−1), diag(−1,−1,1)})."""
    rng = np.random.default_rng(2)
    R = so3.random_rotation(rng, (4000,))
    g = np.linalg.norm(dpsi(P, R), axis=-1)
    near = R[g < 0.05]
    crit = np.stack([c for c, _ in CRITICAL.values()])
    d = np.min(np.linalg.norm(near[:, None] - crit[None], axis=(-2, -1)), axis=1)
    assert np.all(d < 0.1)


def test_equal_weights_are_degenerate():
    """The paper asks only for P symmetric positive definite; with a repeated eigenvalue (P = diag(4, 4, 4.2)) the π
    rotations about e1 and e2 lie on a circle of critical points and the Hessian is singular: ψ is then not a
    navigation function. Distinct eigenvalues, as in the paper's P, are needed (ERRATA.md (SO(3)))."""
    Pd = np.diag([4.0, 4.0, 4.2])
    E = so3.exp(np.pi * np.array([np.cos(0.3), np.sin(0.3), 0.0]))
    assert np.allclose(dpsi(Pd, E), 0, atol=1e-12)
    assert np.min(np.abs(np.linalg.eigvalsh(psi_hessian(Pd, E)))) < 1e-12


def test_error_map_and_psi_are_a_compatible_pair():
    """Definition 2 for errmap E(g, h) = h g⁻¹ and ψ = tr(P(I₃ − E)): ψ(E(g, h)) = ψ(E(h, g)) (tr(PEᵀ) = tr(PE) for P
    symmetric) and E(g, g) = I₃, the minimum of ψ; and E(g, h) = I₃ only if g = h (the property Definition 2 omits)."""
    from pipeline.control.agat_so3 import error_map

    rng = np.random.default_rng(5)
    for _ in range(50):
        g, h = so3.exp(rng.normal(size=3) * 2), so3.exp(rng.normal(size=3) * 2)
        assert abs(psi(P, error_map(g, h)) - psi(P, error_map(h, g))) < 1e-12
        np.testing.assert_allclose(error_map(g, g), np.eye(3), atol=1e-14)
        assert psi(P, error_map(g, h)) > 0
