"""Bullo–Murray law (pipeline.control.bullo_murray_so3, eq. 132 corrected): compatibility of the transport, the PD+FF
design (eq:5), its Lyapunov function, and tests that show the two printed forms of eq. 132 are misprints."""
from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from pipeline.control import bullo_murray_so3 as B
from pipeline.control.agat_so3 import LieGains, dpsi, psi
from pipeline.geometry import so3
from pipeline.geometry.rigid_body import angular_acceleration

seeds = st.integers(0, 2**32 - 1)
INERTIA = np.array([[4.0, 1.0, 1.0], [1.0, 5.0, 2.0], [1.0, 2.0, 6.3]])
I_REF = np.diag([1.0, 1.2, 2.0])
GAINS = LieGains.diagonal(1.0, [4.0, 4.5, 4.2], [-3.5, -3.5, -3.7])
P = GAINS.P


def random_state(rng):
    R, Rr = so3.random_rotation(rng, (2,))
    w, vr = rng.normal(size=(2, 3))
    return R, w, Rr, vr


def Psi(R, Rr):
    return psi(P, Rr.T @ R)


def transport_defect(R, Rr, v, transported):
    """d₂Ψ(g_r v) + d₁Ψ(g T v) by central differences (zero iff T is compatible with Ψ, eq:93)."""
    h = 1e-5
    d2 = (Psi(R, Rr @ so3.exp(h * v)) - Psi(R, Rr @ so3.exp(-h * v))) / (2 * h)
    d1 = (Psi(R @ so3.exp(h * transported), Rr) - Psi(R @ so3.exp(-h * transported), Rr)) / (2 * h)
    return d2 + d1


@given(seeds)
def test_transport_is_compatible(seed):
    """Ad_{g⁻¹g_r} = RᵀR_r satisfies d₂Ψ = −d₁Ψ∘T (eq:93) for Ψ(g, g_r) = ψ(g_r⁻¹g)."""
    R, _, Rr, v = random_state(np.random.default_rng(seed))
    assert abs(transport_defect(R, Rr, v, B.transported_reference(R, Rr, v))) < 1e-7


def test_printed_transport_is_not_compatible():
    """Misprint: the printed Ad_{g⁻¹g_r⁻¹} (= RᵀR_rᵀ) in the F_diss term of eq. 132 violates eq:93."""
    rng = np.random.default_rng(11)
    defects = [abs(transport_defect(R, Rr, v, R.T @ Rr.T @ v)) for R, _, Rr, v in (random_state(rng) for _ in range(20))]
    assert max(defects) > 0.5


@given(seeds)
def test_pd_ff_error_dynamics(seed):
    """Design eq:5: with u from eq. 132, v̇_e + ∇^𝔤_Ω v_e = 𝕀⁻¹(−K_pμ(e) + F_diss v_e), where v_e = Ω − RᵀR_r v_r and
    v̇_e = Ω̇ − (ṘᵀR_r v_r + RᵀṘ_r v_r + RᵀR_r v̇_r) by the product rule (residual ≤ 1e-10)."""
    R, w, Rr, vr = random_state(np.random.default_rng(seed))
    dvr = angular_acceleration(I_REF, vr)
    u = B.bullo_murray_control(GAINS, INERTIA, R, w, Rr, vr, dvr)
    dw = angular_acceleration(INERTIA, w, u)
    dR, dRr = R @ so3.hat(w), Rr @ so3.hat(vr)
    ve = w - R.T @ Rr @ vr
    dve = dw - (dR.T @ Rr @ vr + R.T @ dRr @ vr + R.T @ Rr @ dvr)
    rhs = np.linalg.solve(INERTIA, -dpsi(P, Rr.T @ R) + GAINS.f_diss @ ve)
    assert np.allclose(dve + so3.connection(INERTIA, w, ve), rhs, atol=1e-10)


@given(seeds)
def test_lyapunov_rate(seed):
    """dW/dt = ⟨F_diss v_e, v_e⟩ ≤ 0 for W = K_pψ(R_rᵀR) + ½⟨v_e, 𝕀v_e⟩ (central differences along the loop)."""
    R, w, Rr, vr = random_state(np.random.default_rng(seed))
    dvr = angular_acceleration(I_REF, vr)
    dw = angular_acceleration(INERTIA, w, B.bullo_murray_control(GAINS, INERTIA, R, w, Rr, vr, dvr))
    h = 1e-6
    W = lambda s: B.lyapunov(GAINS, INERTIA, R @ so3.exp(s * w), w + s * dw, Rr @ so3.exp(s * vr),  # noqa: E731
                             vr + s * dvr)
    ve = B.velocity_error(R, w, Rr, vr)
    assert np.isclose((W(h) - W(-h)) / (2 * h), ve @ GAINS.f_diss @ ve, rtol=1e-5, atol=1e-7)


def test_on_the_reference_the_body_follows_it():
    """At zero error the corrected law gives Ω̇ = v̇_r; with the printed 𝕀^♯ in front of the feedforward it does not
    (misprint in eq. 132: the feedforward covector is 𝕀(…), not 𝕀^♯(…))."""
    rng = np.random.default_rng(5)
    R = so3.random_rotation(rng)
    vr = rng.normal(size=3)
    dvr = angular_acceleration(I_REF, vr)
    u = B.bullo_murray_control(GAINS, INERTIA, R, vr, R, vr, dvr)
    assert np.allclose(angular_acceleration(INERTIA, vr, u), dvr, atol=1e-13)
    ff = so3.connection(INERTIA, vr, vr) + so3.ad(vr, vr) + dvr  # 𝕀⁻¹F_FF with F_FF = 𝕀(ff): u_FF = ff
    u_printed = np.linalg.solve(INERTIA, np.linalg.solve(INERTIA, ff))  # u = 𝕀^♯F with F_FF = 𝕀^♯(ff)
    assert not np.allclose(angular_acceleration(INERTIA, vr, u_printed), dvr, atol=1e-3)
