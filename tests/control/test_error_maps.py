"""The S² error map (eq. 126, corrected) and its (1,1)/(2,1) tensors.

Every closed-form tensor is checked against central finite differences of the map (or of the lower tensor) at
hypothesis-drawn points (relative tolerance 1e-6 with step 1e-6 on a map whose third derivatives are O(1/s⁵); the
points keep s = sqrt(1 − c²) ≥ 0.3).
"""
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pipeline.control.error_maps import S2_ERROR_MAP, S2_ERROR_MAP_MIRRORED
from pipeline.control.navigation import HEIGHT_Z

from .printed import s2_error_map_printed, s2_printed_tensors

vec3 = arrays(np.float64, 3, elements=st.floats(-1, 1, allow_nan=False, width=64))
H = 1e-6


def on_sphere(x):
    n = np.linalg.norm(x)
    assume(n > 0.1)
    return x / n


def fd_jacobian(f, x, h=H):
    """Central differences: J[..., j] = ∂f/∂x_j."""
    cols = []
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        cols.append((f(x + e) - f(x - e)) / (2 * h))
    return np.stack(cols, axis=-1)


def pair():
    return st.tuples(vec3, vec3)


def draw(p):
    q1, q2 = on_sphere(p[0]), on_sphere(p[1])
    c = q1 @ q2
    assume(abs(c) < 0.95)
    return q1, q2


def close(a, b):
    scale = max(1.0, np.max(np.abs(b)))
    np.testing.assert_allclose(a, b, atol=2e-6 * scale, rtol=0)


@pytest.mark.parametrize("em", [S2_ERROR_MAP, S2_ERROR_MAP_MIRRORED], ids=["E", "E_mirrored"])
@settings(max_examples=60, deadline=None)
@given(p=pair())
def test_tensors_match_finite_differences(em, p):
    """d1E, d2E = ∂E/∂q1, ∂E/∂q2; d1d1E, d2d1E, d2d2E, d1d2E = FD of the (1,1) tensors (index convention of the module)."""
    q1, q2 = draw(p)
    close(em.d1E(q1, q2), fd_jacobian(lambda x: em.E(x, q2), q1))
    close(em.d2E(q1, q2), fd_jacobian(lambda x: em.E(q1, x), q2))
    # d1d1E[i, j, k] = ∂/∂q1_k (∂E_i/∂q1_j)   (symmetric in j, k)
    close(em.d1d1E(q1, q2), fd_jacobian(lambda x: em.d1E(x, q2), q1))
    close(em.d2d2E(q1, q2), fd_jacobian(lambda x: em.d2E(q1, x), q2))
    # d2d1E[i, j, k] = ∂²E_i/∂q2_j ∂q1_k: differentiate d1E[i, k] in q2_j → FD gives [i, k, j]; swap.
    close(em.d2d1E(q1, q2), np.swapaxes(fd_jacobian(lambda x: em.d1E(q1, x), q2), -1, -2))
    close(em.d1d2E(q1, q2), np.swapaxes(fd_jacobian(lambda x: em.d2E(x, q2), q1), -1, -2))


@given(p=pair())
def test_error_map_lands_on_sphere_and_is_compatible_with_height(p):
    """Definition 2: E(q1, q2) ∈ S², E(q, q) = (0, 0, −1) = argmin ψ, ψ∘E symmetric in its arguments."""
    q1, q2 = on_sphere(p[0]), on_sphere(p[1])
    E = S2_ERROR_MAP.E(q1, q2)
    assert abs(np.linalg.norm(E) - 1) < 1e-12
    np.testing.assert_allclose(S2_ERROR_MAP.E(q1, q1), [0, 0, -1], atol=1e-7)
    assert abs(HEIGHT_Z.value(E) - HEIGHT_Z.value(S2_ERROR_MAP.E(q2, q1))) < 1e-15


@given(p=pair())
def test_printed_error_map_is_not_on_sphere_and_maps_the_diagonal_to_the_maximum(p):
    """Misprint (ERRATA S2-1): the printed third component {−⟨q1,q2⟩}² gives |E| ≠ 1 and E(q, q) = (0, 0, +1)."""
    q1, q2 = on_sphere(p[0]), on_sphere(p[1])
    c = q1 @ q2
    assume(0.05 < abs(c) < 0.95)
    assert abs(np.linalg.norm(s2_error_map_printed(q1, q2)) - 1) > 1e-4
    np.testing.assert_allclose(s2_error_map_printed(q1, q1), [0, 0, 1], atol=1e-7)


@settings(max_examples=60)
@given(p=pair())
def test_printed_tensors_are_derivatives_of_mirrored_map(p):
    """ERRATA S2-2/S2-3: the printed tensors are those of E⁻ = (−sqrt(1 − c²), 0, −c), not of the printed E,
    except printed d1E whose denominator sqrt(1 − c) must read sqrt(1 − c²)."""
    q1, q2 = draw(p)
    assume(abs(q1 @ q2) > 0.05)
    printed = s2_printed_tensors(q1, q2)
    mirrored = S2_ERROR_MAP_MIRRORED
    for name in ("d2E", "d1d1E", "d2d1E", "d2d2E", "d1d2E"):
        np.testing.assert_allclose(printed[name], getattr(mirrored, name)(q1, q2), atol=1e-12, err_msg=name)
    # first row of printed d1E: c q2ᵀ / sqrt(1 − c) ≠ c q2ᵀ / sqrt(1 − c²) (the derivative of −sqrt(1 − c²))
    assert not np.allclose(printed["d1E"][0], mirrored.d1E(q1, q2)[0], atol=1e-6)
    np.testing.assert_allclose(printed["d1E"][1:], mirrored.d1E(q1, q2)[1:], atol=1e-15)
    # …and none of the printed first-order tensors is a derivative of the corrected E (sign of row 0)
    assert not np.allclose(printed["d2E"], S2_ERROR_MAP.d2E(q1, q2), atol=1e-6)


def test_tensors_broadcast_over_a_batch_axis():
    """Shapes: (N, 3) points give (N, 3, 3) and (N, 3, 3, 3) tensors equal to the per-point values."""
    rng = np.random.default_rng(4)
    q1 = rng.normal(size=(5, 3))
    q1 /= np.linalg.norm(q1, axis=1, keepdims=True)
    q2 = rng.normal(size=(5, 3))
    q2 /= np.linalg.norm(q2, axis=1, keepdims=True)
    for name in ("E", "d1E", "d2E", "d1d1E", "d2d1E", "d2d2E", "d1d2E"):
        batch = getattr(S2_ERROR_MAP, name)(q1, q2)
        for n in range(5):
            np.testing.assert_allclose(batch[n], getattr(S2_ERROR_MAP, name)(q1[n], q2[n]), atol=1e-15)
