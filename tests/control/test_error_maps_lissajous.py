"""Tests of the Lissajous error map (eq. ``confige``) and its tensors (``onet``, ``twot``): derivatives against
central finite differences, compatibility (Definition 2), and the printed rows that are not derivatives."""
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pipeline.control.error_maps import LISSAJOUS_ERROR_MAP as EM

from pipeline.geometry import lissajous as liss

from .printed import liss_printed_tensors

angle = st.floats(0.0, 2 * np.pi, allow_nan=False)
ambient = arrays(np.float64, (3,), elements=st.floats(-2.0, 2.0))
STEP = 1e-5
RTOL = 1e-6  # relative to the tensor's magnitude (central differences, step 1e-5, away from β = 0)


def _beta(q1, q2):
    return np.linalg.norm(np.cross(q1, q2)) / (np.linalg.norm(q1) * np.linalg.norm(q2))


def _fd(f, q1, q2, slot):
    """Central differences of f(q1, q2) in q1 (slot 1) or q2 (slot 2); the new axis is last."""
    cols = []
    for j in range(3):
        e = np.zeros(3)
        e[j] = STEP
        if slot == 1:
            cols.append((f(q1 + e, q2) - f(q1 - e, q2)) / (2 * STEP))
        else:
            cols.append((f(q1, q2 + e) - f(q1, q2 - e)) / (2 * STEP))
    return np.stack(cols, axis=-1)


def _close(a, b):
    scale = max(1.0, float(np.max(np.abs(b))))
    np.testing.assert_allclose(a, b, rtol=0, atol=RTOL * scale)


def _pairs():
    """Pairs of points: both on L (the law's use) or both generic in R³ (the ambient extension)."""
    return st.one_of(st.tuples(angle, angle).map(lambda ts: (liss.psi1(ts[0]), liss.psi1(ts[1]))),
                     st.tuples(ambient, ambient))


@settings(max_examples=80, deadline=None)
@given(_pairs())
def test_tensors_are_derivatives(pair):
    """d1E, d2E, d1d1E, d2d1E ([i,j,k] = ∂²E_i/∂q2_j∂q1_k), d2d2E and d1d2E equal central finite differences of
    E and of the (1,1) tensors (relative tolerance 1e-6), at points with β ≥ 0.05 (E is not differentiable at β = 0)."""
    q1, q2 = pair
    assume(min(np.linalg.norm(q1), np.linalg.norm(q2)) > 0.3 and 0.05 < _beta(q1, q2))
    _close(EM.d1E(q1, q2), _fd(EM.E, q1, q2, 1))
    _close(EM.d2E(q1, q2), _fd(EM.E, q1, q2, 2))
    _close(EM.d1d1E(q1, q2), _fd(EM.d1E, q1, q2, 1))
    _close(EM.d2d2E(q1, q2), _fd(EM.d2E, q1, q2, 2))
    _close(EM.d2d1E(q1, q2), np.swapaxes(_fd(EM.d1E, q1, q2, 2), -1, -2))
    _close(EM.d1d2E(q1, q2), np.swapaxes(_fd(EM.d2E, q1, q2, 1), -1, -2))


@settings(max_examples=80, deadline=None)
@given(angle, angle)
def test_E_maps_into_L_and_is_psi1_of_pi_minus_theta(a, b):
    """E(q1, q2) ∈ L for q1, q2 ∈ L (|h(E)| ≤ 1e-12), and E = ψ1(π − θ) with θ the angle between q1 and q2
    (an independent closed form: E covers the half ψ1([0, π]) of L)."""
    q1, q2 = liss.psi1(a), liss.psi1(b)
    E = EM.E(q1, q2)
    assert np.max(np.abs(liss.h(E))) <= 1e-12
    theta = np.arccos(np.clip(q1 @ q2 / (np.linalg.norm(q1) * np.linalg.norm(q2)), -1, 1))
    np.testing.assert_allclose(E, liss.psi1(np.pi - theta), atol=1e-7)


@settings(max_examples=60, deadline=None)
@given(angle, st.floats(0.2, 3.0))
def test_E_of_q_q_is_the_minimum(a, lam):
    """E(q, q) = (−1, 0, 0), the minimum of ψ = x, for q ∈ L (and for q2 = λ q, λ > 0: only the direction counts)."""
    q = liss.psi1(a)
    np.testing.assert_allclose(EM.E(q, q), [-1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(EM.E(q, lam * q), [-1.0, 0.0, 0.0], atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(_pairs())
def test_psi_of_E_is_symmetric(pair):
    """ψ∘E(q1, q2) = ψ∘E(q2, q1) (Definition 2); in fact E itself is symmetric."""
    q1, q2 = pair
    assume(min(np.linalg.norm(q1), np.linalg.norm(q2)) > 0.1)
    assert abs(EM.E(q1, q2)[0] - EM.E(q2, q1)[0]) < 1e-14
    np.testing.assert_allclose(EM.E(q1, q2), EM.E(q2, q1), atol=1e-14)


def test_E_is_not_differentiable_on_the_diagonal():
    """The paper calls E a C² map, but it has a kink on q1 = q2: along q1 = ψ1(t0 + s), q2 = ψ1(t0), the one-sided
    derivatives of E2 at s = 0 have opposite signs (E2 = −sin 2θ with θ ∝ |s|)."""
    t0, s = 1.0, 1e-6
    q2 = liss.psi1(t0)
    right = (EM.E(liss.psi1(t0 + s), q2)[1] - EM.E(q2, q2)[1]) / s
    left = (EM.E(q2, q2)[1] - EM.E(liss.psi1(t0 - s), q2)[1]) / s
    assert abs(right) > 0.1 and abs(left) > 0.1 and np.sign(right) != np.sign(left)


@pytest.mark.parametrize("seed", range(5))
def test_printed_rows_are_misprints(seed):
    """Misprints (ERRATA.md (Lissajous)): the printed first rows of d1E (onet), d1d1E and d2d1E (twot) differ from the
    finite-difference derivatives of E by much more than the tolerance, while the corrected rows agree."""
    rng = np.random.default_rng(seed)
    q1, q2 = liss.psi1(rng.uniform(0, 2 * np.pi)), liss.psi1(rng.uniform(0, 2 * np.pi))
    if _beta(q1, q2) < 0.05:
        q2 = liss.psi1(rng.uniform(0, 2 * np.pi))
    printed = liss_printed_tensors(q1, q2)
    fd_d1E = _fd(EM.E, q1, q2, 1)[0]
    fd_d1d1E = _fd(EM.d1E, q1, q2, 1)[0]
    fd_d2d1E = np.swapaxes(_fd(EM.d1E, q1, q2, 2), -1, -2)[0]
    for name, fd in (("d1E_row1", fd_d1E), ("d1d1E_row1", fd_d1d1E), ("d2d1E_row1", fd_d2d1E)):
        assert np.max(np.abs(printed[name] - fd)) > 1e-3 * max(1.0, np.max(np.abs(fd))), name
    _close(EM.d1E(q1, q2)[0], fd_d1E)
    _close(EM.d1d1E(q1, q2)[0], fd_d1d1E)
    _close(EM.d2d1E(q1, q2)[0], fd_d2d1E)


def test_batched_tensors_equal_single_evaluations():
    """The tensors broadcast over a leading batch axis: a batch of 4 pairs equals 4 single evaluations."""
    rng = np.random.default_rng(7)
    q1 = liss.psi1(rng.uniform(0, 2 * np.pi, 4))
    q2 = liss.psi1(rng.uniform(0, 2 * np.pi, 4))
    for f in (EM.E, EM.d1E, EM.d2E, EM.d1d1E, EM.d2d1E, EM.d2d2E, EM.d1d2E):
        batched = f(q1, q2)
        for i in range(4):
            np.testing.assert_allclose(batched[i], f(q1[i], q2[i]), atol=1e-14)
