"""Theorem 2 law (pipeline.control.agat_so3): ψ and its differential, the error velocity, and the law against its
design (errdynlie) pointwise, with every derivative computed independently of the law's formulas."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.control import agat_so3 as A
from pipeline.geometry import so3
from pipeline.geometry.rigid_body import angular_acceleration

seeds = st.integers(0, 2**32 - 1)
INERTIA = np.array([[4.0, 1.0, 1.0], [1.0, 5.0, 2.0], [1.0, 2.0, 6.3]])
I_REF = np.diag([1.0, 1.2, 2.0])
GAINS = A.LieGains.diagonal(1.0, [4.0, 4.5, 4.2], [-3.5, -3.5, -3.7])


def random_state(rng):
    R, Rr = so3.random_rotation(rng, (2,))
    w, vr = rng.normal(size=(2, 3))
    return R, w, Rr, vr


def eta_dot_chain_rule(R, w, Rr, vr, dw, dvr):
    """η̇ from η̂ = EᵀĖ by the matrix chain rule: d/dt(EᵀĖ) = ĖᵀĖ + EᵀË with E = R_r Rᵀ, Ė = Ṙ_rRᵀ + R_rṘᵀ,
    Ë = R̈_rRᵀ + 2Ṙ_rṘᵀ + R_rR̈ᵀ, Ṙ = RΩ̂, R̈ = R(Ω̂² + Ω̂̇). Independent of agat_lie's vector formulas."""
    W, Wr = so3.hat(w), so3.hat(vr)
    dR, dRr = R @ W, Rr @ Wr
    ddR, ddRr = R @ (W @ W + so3.hat(dw)), Rr @ (Wr @ Wr + so3.hat(dvr))
    E = Rr @ R.T
    dE = dRr @ R.T + Rr @ dR.T
    ddE = ddRr @ R.T + 2 * dRr @ dR.T + Rr @ ddR.T
    return so3.vee(E.T @ dE), so3.vee(dE.T @ dE + E.T @ ddE)


@given(seeds)
def test_dpsi_is_the_body_differential(seed):
    """μ(E) = vee(PE − EᵀP) equals d/ds ψ(E exp sζ̂) (central differences, rel. 1e-7)."""
    rng = np.random.default_rng(seed)
    E = so3.random_rotation(rng)
    z = rng.normal(size=3)
    h = 1e-5
    fd = (A.psi(GAINS.P, E @ so3.exp(h * z)) - A.psi(GAINS.P, E @ so3.exp(-h * z))) / (2 * h)
    assert np.isclose(A.dpsi(GAINS.P, E) @ z, fd, rtol=1e-7, atol=1e-8)


@given(seeds)
def test_error_velocity(seed):
    """η = R(v_r − Ω) is vee(E⁻¹Ė) with Ė from central differences of E(t) = R_r(t)R(t)ᵀ along R exp(tΩ̂)."""
    R, w, Rr, vr = random_state(np.random.default_rng(seed))
    h = 1e-6
    E = lambda s: A.error_map(R @ so3.exp(s * w), Rr @ so3.exp(s * vr))  # noqa: E731
    dE = (E(h) - E(-h)) / (2 * h)
    assert np.allclose(so3.vee(E(0).T @ dE), A.error_velocity(R, w, vr), atol=1e-8)
    assert np.allclose(E(0).T @ dE, -(E(0).T @ dE).T, atol=1e-8)  # E⁻¹Ė ∈ so(3)


@given(seeds)
def test_law_realises_errdynlie_pointwise(seed):
    """With u from thm2eqn and Ω̇ = 𝕀⁻¹((𝕀Ω)×Ω) + u, the error obeys errdynlie in body form:
    η̇ + ∇^𝔤_η η = 𝕀⁻¹(−K_p μ(E) + F_diss η) (η̇ by the matrix chain rule; residual ≤ 1e-10)."""
    R, w, Rr, vr = random_state(np.random.default_rng(seed))
    dvr = angular_acceleration(I_REF, vr)
    u = A.agat_lie_control(GAINS, INERTIA, R, w, Rr, vr, dvr)
    eta, deta = eta_dot_chain_rule(R, w, Rr, vr, angular_acceleration(INERTIA, w, u), dvr)
    rhs = np.linalg.solve(INERTIA, -GAINS.kp * A.dpsi(GAINS.P, Rr @ R.T) + GAINS.f_diss @ eta)
    assert np.allclose(deta + so3.connection(INERTIA, eta, eta), rhs, atol=1e-10)


@given(seeds)
def test_lyapunov_rate(seed):
    """d/dt [K_pψ(E) + ½⟨η, 𝕀η⟩] = ⟨F_diss η, η⟩ ≤ 0 along the closed loop (Lemma lem1; central differences
    along the closed-loop vector field)."""
    R, w, Rr, vr = random_state(np.random.default_rng(seed))
    dvr = angular_acceleration(I_REF, vr)
    u = A.agat_lie_control(GAINS, INERTIA, R, w, Rr, vr, dvr)
    dw = angular_acceleration(INERTIA, w, u)
    h = 1e-6
    V = lambda s: A.lyapunov(GAINS, INERTIA, R @ so3.exp(s * w), w + s * dw, Rr @ so3.exp(s * vr),  # noqa: E731
                             vr + s * dvr)
    eta = A.error_velocity(R, w, vr)
    assert np.isclose((V(h) - V(-h)) / (2 * h), eta @ GAINS.f_diss @ eta, rtol=1e-5, atol=1e-7)


def test_on_the_reference_the_body_follows_it():
    """At zero error (R = R_r, Ω = v_r) the law gives Ω̇ = v̇_r: the reference is a closed-loop trajectory."""
    rng = np.random.default_rng(3)
    R = so3.random_rotation(rng)
    vr = rng.normal(size=3)
    dvr = angular_acceleration(I_REF, vr)
    u = A.agat_lie_control(GAINS, INERTIA, R, vr, R, vr, dvr)
    assert np.allclose(angular_acceleration(INERTIA, vr, u), dvr, atol=1e-13)


def test_batched_law_equals_pointwise():
    """The law broadcasts over a leading batch axis."""
    rng = np.random.default_rng(4)
    R, Rr = so3.random_rotation(rng, (2, 6))
    w, vr = rng.normal(size=(2, 6, 3))
    dvr = angular_acceleration(I_REF, vr)
    u = A.agat_lie_control(GAINS, INERTIA, R, w, Rr, vr, dvr)
    assert u.shape == (6, 3)
    assert np.allclose(u[2], A.agat_lie_control(GAINS, INERTIA, R[2], w[2], Rr[2], vr[2], dvr[2]))
