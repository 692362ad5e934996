"""Sampler distributions, each checked with a stated statistical test at a fixed seed (α = 0.01)."""
import numpy as np
from scipy import stats

from pipeline.sim.sampling import s2_initial_states, tangent_gaussian, uniform_sphere

N = 20000
ALPHA = 0.01


def test_positions_uniform_on_sphere_z_and_azimuth():
    """Archimedes: q uniform on S² ⇔ z ~ U(−1, 1) and azimuth ~ U(−π, π) independent. KS tests of both marginals,
    and a χ² test of independence on a 4×4 contingency table of (z, azimuth) quartiles, at seed 7."""
    q = uniform_sphere(np.random.default_rng(7), N)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    assert stats.kstest(q[:, 2], stats.uniform(-1, 2).cdf).pvalue > ALPHA
    phi = np.arctan2(q[:, 1], q[:, 0])
    assert stats.kstest(phi, stats.uniform(-np.pi, 2 * np.pi).cdf).pvalue > ALPHA
    table = np.histogram2d(q[:, 2], phi, bins=[np.linspace(-1, 1, 5), np.linspace(-np.pi, np.pi, 5)])[0]
    assert stats.chi2_contingency(table).pvalue > ALPHA


def test_uniformity_test_rejects_a_biased_sampler():
    """The z-KS test above has power: normalised uniform-cube points (not uniform on S²) are rejected at seed 7."""
    x = np.random.default_rng(7).uniform(-1, 1, (N, 3))
    q = x / np.linalg.norm(x, axis=1, keepdims=True)
    assert stats.kstest(q[:, 2], stats.uniform(-1, 2).cdf).pvalue < ALPHA


def test_tangent_velocities_isotropic_gaussian_with_configured_std():
    """v ∈ T_qS², and its coordinates in an orthonormal tangent frame (e1, e2) are N(0, std²): KS test of each against
    the normal CDF, and equal variances (Levene) — at seed 11, std = 0.7."""
    rng = np.random.default_rng(11)
    std = 0.7
    q = uniform_sphere(rng, N)
    v = tangent_gaussian(rng, q, std)
    assert np.max(np.abs(np.einsum("ij,ij->i", q, v))) < 1e-12
    helper = np.where(np.abs(q[:, [0]]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    e1 = np.cross(q, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(q, e1)
    a, b = np.einsum("ij,ij->i", v, e1), np.einsum("ij,ij->i", v, e2)
    for comp in (a, b):
        assert stats.kstest(comp, stats.norm(0, std).cdf).pvalue > ALPHA
    assert stats.levene(a, b).pvalue > ALPHA


def test_seed_determines_the_sample():
    """The same seed gives the same states; another seed different ones (the seed recorded in summary.json suffices)."""
    q1, v1 = s2_initial_states(3, 50, 1.0)
    q2, v2 = s2_initial_states(3, 50, 1.0)
    q3, _ = s2_initial_states(4, 50, 1.0)
    np.testing.assert_array_equal(q1, q2)
    np.testing.assert_array_equal(v1, v2)
    assert not np.allclose(q1, q3)


def _angle_cdf(theta):
    """CDF of the rotation angle of a Haar-uniform rotation: density (1 − cos θ)/π on [0, π] (Weyl's formula)."""
    return (theta - np.sin(theta)) / np.pi


def test_rotations_haar_uniform_angle_and_axis():
    """R ~ Haar on SO(3) ⇔ (by conjugation invariance and Weyl's integration formula) the rotation angle has density
    (1 − cos θ)/π and the axis is uniform on S², independent of it. KS test of the angle against that CDF and of the
    axis z against U(−1, 1), at seed 13; RᵀR = I and det R = 1 to 1e-12."""
    from pipeline.geometry import so3
    from pipeline.sim.sampling import so3_initial_states

    R, w = so3_initial_states(13, N, 1.0)
    np.testing.assert_allclose(R.transpose(0, 2, 1) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    theta = so3.rotation_angle(R)
    assert stats.kstest(theta, _angle_cdf).pvalue > ALPHA
    axis = so3.log(R)
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    assert stats.kstest(axis[:, 2], stats.uniform(-1, 2).cdf).pvalue > ALPHA


def test_haar_angle_test_rejects_uniform_euler_angles():
    """The angle-KS test has power: ZYZ Euler angles drawn uniformly (not Haar) are rejected at seed 13."""
    from pipeline.geometry import so3

    rng = np.random.default_rng(13)
    a, b, c = rng.uniform(0, 2 * np.pi, N), rng.uniform(0, np.pi, N), rng.uniform(0, 2 * np.pi, N)
    z, y = np.array([0, 0, 1.0]), np.array([0, 1.0, 0])
    R = so3.exp(a[:, None] * z) @ so3.exp(b[:, None] * y) @ so3.exp(c[:, None] * z)
    assert stats.kstest(so3.rotation_angle(R), _angle_cdf).pvalue < ALPHA


def test_angular_velocities_isotropic_gaussian_with_configured_std():
    """Ω(0) components are N(0, std²) (KS against the normal CDF) with equal variances (Levene), seed 17, std 0.7."""
    from pipeline.sim.sampling import so3_initial_states

    _, w = so3_initial_states(17, N, 0.7)
    for comp in w.T:
        assert stats.kstest(comp, stats.norm(0, 0.7).cdf).pvalue > ALPHA
    assert stats.levene(*w.T).pvalue > ALPHA
