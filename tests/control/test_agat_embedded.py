"""Theorem 1's law (thm11) on S², pointwise: the exact variant realises the designed error dynamics errdyn;
the printed variant does not (ERRATA S2-4)."""
import numpy as np
import pytest

from pipeline.control.agat_embedded import AgatGains, agat_control, error_acceleration, error_velocity
from pipeline.control.error_maps import S2_ERROR_MAP as EM
from pipeline.control.navigation import HEIGHT_Z
from pipeline.geometry import sphere

GAINS = AgatGains(kp=3.7, f_diss=-4.0)


def random_states(n, seed):
    rng = np.random.default_rng(seed)
    q, qr = rng.normal(size=(2, n, 3))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    qr /= np.linalg.norm(qr, axis=-1, keepdims=True)
    v = sphere.project_tangent(q, rng.normal(size=(n, 3)))
    vr = sphere.project_tangent(qr, rng.normal(size=(n, 3)))
    ar = sphere.constraint_acceleration(qr, vr) + sphere.project_tangent(qr, rng.normal(size=(n, 3)))
    c = np.einsum("ni,ni->n", q, qr)
    keep = np.abs(c) < 0.95
    return q[keep], v[keep], qr[keep], vr[keep], ar[keep]


def designed_residual(u, q, v, qr, vr, ar):
    """P_TE(Ë) − P_TE(−K_p ∇ψ(E) + F_diss Ė) with Ë from the chain rule and the realised γ̈ = a_N + u."""
    E = EM.E(q, qr)
    a = sphere.constraint_acceleration(q, v) + u
    Edd = error_acceleration(EM, q, v, a, qr, vr, ar)
    Ed = error_velocity(EM, q, v, qr, vr)
    target = -GAINS.kp * HEIGHT_Z.grad(E) + GAINS.f_diss * Ed
    return sphere.project_tangent(E, Edd - target)


def test_exact_law_realises_designed_error_dynamics_and_is_tangent():
    """errdyn holds pointwise: |P_TE(Ë) − P_TE(−K_p∇ψ + F_diss Ė)| ≤ 1e-9 (scaled), and u ∈ T_γS² (thm11's P^⊥u = 0)."""
    q, v, qr, vr, ar = random_states(400, 0)
    u = agat_control("exact", GAINS, sphere.SPHERE, EM, HEIGHT_Z, q, v, qr, vr, ar)
    res = designed_residual(u, q, v, qr, vr, ar)
    scale = 1 + np.linalg.norm(u, axis=-1)
    assert np.max(np.linalg.norm(res, axis=-1) / scale) < 1e-9
    assert np.max(np.abs(np.einsum("ni,ni->n", q, u)) / scale) < 1e-12


def test_printed_law_does_not_realise_designed_error_dynamics():
    """thm11 as printed (signs of the d2(d1E) and d/dt(d2E γ̇_r) terms, missing d1E a_N) leaves a residual O(1)."""
    q, v, qr, vr, ar = random_states(400, 1)
    u = agat_control("printed", GAINS, sphere.SPHERE, EM, HEIGHT_Z, q, v, qr, vr, ar)
    res = np.linalg.norm(designed_residual(u, q, v, qr, vr, ar), axis=-1)
    assert np.median(res) > 1e-2


def test_min_norm_solution_uses_only_the_reachable_direction():
    """Remark 1: u is the minimum-norm solution, so it is parallel to P_γ γ_r (the only direction d1E sees on T_γS²)."""
    q, v, qr, vr, ar = random_states(200, 2)
    u = agat_control("exact", GAINS, sphere.SPHERE, EM, HEIGHT_Z, q, v, qr, vr, ar)
    w = sphere.project_tangent(q, qr)
    cross = np.linalg.norm(np.cross(u, w), axis=-1)
    assert np.max(cross / (np.linalg.norm(u, axis=-1) * np.linalg.norm(w, axis=-1) + 1e-300)) < 1e-9


def test_singular_states_give_non_finite_control():
    """At γ = γ_r (s = 0) the tensors contain 1/s: the law reports inf instead of a finite wrong number."""
    q = np.array([0.0, 0.0, 1.0])
    v = np.array([0.1, 0.0, 0.0])
    u = agat_control("exact", GAINS, sphere.SPHERE, EM, HEIGHT_Z, q, v, q, np.zeros(3), np.zeros(3))
    assert not np.all(np.isfinite(u))


def test_unknown_variant_is_refused():
    with pytest.raises(ValueError, match="controller.variant"):
        agat_control("bogus", GAINS, sphere.SPHERE, EM, HEIGHT_Z, *[np.eye(3)[0]] * 5)


def _pinv_solution(M, b):
    from pipeline.control.agat_embedded import PINV_RCOND

    return np.einsum("...ij,...j->...i", np.linalg.pinv(M, rcond=PINV_RCOND), b)


@pytest.mark.parametrize("rank", [0, 1, 2, 3])
def test_min_norm_solution_equals_pseudo_inverse_for_every_rank(rank):
    """min_norm_tangent_solution = M⁺b (numpy's SVD pseudo-inverse, same rcond) to 1e-12 relative, for batches of
    random 3 × 3 matrices of rank 0–3 (rank one: outer products, the fast path M⁺ = Mᵀ/‖M‖²_F), mixed in one batch with
    full-rank rows so both paths run together; and for broadcast (non-batched) input."""
    from pipeline.control.agat_embedded import min_norm_tangent_solution

    rng = np.random.default_rng(rank)
    n = 500
    A = rng.normal(size=(n, 3, 3))
    U, _, Vt = np.linalg.svd(A)
    sig = np.exp(rng.uniform(-3, 3, size=(n, 3))) * (np.arange(3) < rank)
    M = np.concatenate([(U * sig[:, None, :]) @ Vt, rng.normal(size=(50, 3, 3))])
    b = rng.normal(size=(M.shape[0], 3))
    u = min_norm_tangent_solution(M, b)
    ref = _pinv_solution(M, b)
    scale = np.linalg.norm(ref, axis=-1) + np.linalg.norm(b, axis=-1) / np.maximum(np.linalg.norm(M, axis=(-2, -1)), 1e-300)
    assert np.max(np.linalg.norm(u - ref, axis=-1) / scale) < 1e-12
    np.testing.assert_allclose(min_norm_tangent_solution(M[3], b[3]), ref[3], rtol=1e-12, atol=1e-14)


def test_min_norm_rank_one_path_holds_on_the_law_matrices():
    """On S² the law's matrix M = P_E d1E P_γ has rank one at random states (all rows take the fast path), the law's
    system (M, b) is the one built from E's tensors here, and the control equals numpy's pseudo-inverse solution
    M⁺b to 1e-12 relative."""
    from pipeline.control import agat_embedded as agat_mod

    q, v, qr, vr, ar = random_states(300, 4)
    u = agat_control("exact", GAINS, sphere.SPHERE, EM, HEIGHT_Z, q, v, qr, vr, ar)
    E, A1 = EM.E(q, qr), EM.d1E(q, qr)
    M = sphere.tangent_projector(E) @ A1 @ sphere.tangent_projector(q)
    minors = np.linalg.svd(M, compute_uv=False)
    assert np.all(minors[:, 1] <= agat_mod.PINV_RCOND * minors[:, 0])
    M_law, b_law = agat_mod.law_system("exact", GAINS, sphere.SPHERE, EM, HEIGHT_Z, q, v, qr, vr, ar)
    np.testing.assert_allclose(M_law, M, rtol=0, atol=1e-13 * np.max(np.abs(M)))
    u_ref = _pinv_solution(M_law, b_law)
    np.testing.assert_allclose(u, u_ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(u_ref)))
