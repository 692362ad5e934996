r"""The existing law (Remark 1 of section "AGAT for an SMS on a Lie group", eq. ``132``): Bullo & Murray's
proportional-derivative plus feedforward (PD+FF) tracking law on a Lie group with left-invariant metric 𝕀, here SO(3)
(conventions of pipeline.geometry.so3).

Construction (Bullo & Murray, "Tracking for fully actuated mechanical systems: a geometric framework"):

* Tracking error function Ψ(g, g_r) = ψ(g_r⁻¹ g) with ψ(e) = tr(P(I₃ − e)), e = R_rᵀR (the argument printed in
  ``132``). The paper's remark also says "Ψ = ψ∘E with E as in ``errmap``", i.e. ψ(g_r g⁻¹); that pairs with a
  different transport, and ``132`` is written for g_r⁻¹g, so we follow ``132``.
* Compatible transport T(g, g_r): T_{g_r}G → T_gG, defined by d₂Ψ = −d₁Ψ ∘ T (``eq:93``). With e = g_r⁻¹g:
  d₂Ψ(g_r ζ) = −dψ(e)(ζ e) and d₁Ψ(g ζ') = dψ(e)(e ζ'), so ζ' = e⁻¹ ζ e: in body coordinates T maps v_r to

      ζ = Ad_{g⁻¹ g_r} v_r = Rᵀ R_r v_r.

  ``132`` prints Ad_{g⁻¹ g_r⁻¹} v_r inside F_diss(·) and Ad_{g⁻¹ g_r} in the three other places; only Ad_{g⁻¹g_r} is
  compatible (and g⁻¹g_r⁻¹ is not even invariant under a change of the inertial frame). Misprint, ERRATA.md (SO(3)).
* Velocity error along g(t): v_e = ξ − ζ (Remark 4's v'_e = γ̇ − Tγ̇_r in body coordinates).
* PD: −d₁Ψ + F_diss(v_e), with d₁Ψ body-trivialised at g equal to T_eL*_{g_r⁻¹g} dψ(g_r⁻¹g) = μ(e) = vee(Pe − eᵀP).
* FF: 𝕀 times the covariant derivative of the transported reference velocity along g (eq. ``eq:5``: the law makes
  ∇_ġ v_e = 𝔾^♯(−d₁Ψ + F_diss v_e)). By Lemma ``lem3``, ∇_ġ(gζ) = g(ζ̇ + ∇^𝔤_ξ ζ), and with ė = e(ξ − ζ),
  ζ̇ = d/dt(Ad_{e⁻¹} v_r) = [ζ, ξ] + Ad_{g⁻¹g_r} v̇_r. So F_FF = 𝕀(∇^𝔤_ξ ζ + [ζ, ξ] + Ad_{g⁻¹g_r} v̇_r), as in
  ``132`` except that ``132`` writes 𝕀^♯ in front of the bracket: F is a covector and 𝕀^♯: 𝔤* → 𝔤, so the factor
  must be 𝕀 (= 𝔾^♭); with 𝕀^♯ the feedforward has the wrong units and does not cancel the reference motion
  (misprint, ERRATA.md (SO(3))).

With u = 𝕀^♯F (``dynliegrp``; note ∇^𝔤_ξ ξ = −𝕀^♯ad*_ξ𝕀ξ, so no separate gyroscopic term appears):

    u = 𝕀⁻¹(−K_p μ(e) + F_diss (Ω − ζ)) + ∇^𝔤_Ω ζ + ζ × Ω + Rᵀ R_r v̇_r.                               (132)

``132`` has no K_p; we scale the potential with the same K_p as the proposed law (K_p = 1 in the experiments).
Its own Lyapunov function (Bullo & Murray's total energy of the error): W = K_p Ψ(g, g_r) + ½⟨v_e, 𝕀 v_e⟩, with
Ẇ = ⟨F_diss v_e, v_e⟩ ≤ 0 along the closed loop (compatibility gives d/dt Ψ = ⟨μ(e), v_e⟩).

Shapes: R, R_r ``(..., 3, 3)``; Ω, v_r, v̇_r ``(..., 3)``; inertia ``(3, 3)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import so3
from ..geometry.linalg import dot
from .agat_lie import LieGains, dpsi, psi


def configuration_error(R: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    """e = g_r⁻¹ g = R_rᵀ R (the argument of Ψ in ``132``), ``(..., 3, 3)``."""
    return so3.transpose(R_ref) @ R


def transported_reference(R: np.ndarray, R_ref: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Ad_{g⁻¹g_r} v = Rᵀ R_r v (the compatible transport, body coordinates at g), ``(..., 3)``."""
    return so3.matvec(so3.transpose(R) @ R_ref, v)


def velocity_error(R, omega, R_ref, v_ref) -> np.ndarray:
    """v_e = Ω − Ad_{g⁻¹g_r} v_r, ``(..., 3)``."""
    return omega - transported_reference(R, R_ref, v_ref)


def bullo_murray_control(gains: LieGains, inertia: np.ndarray, R, omega, R_ref, v_ref, dv_ref) -> np.ndarray:
    """Eq. ``132`` as corrected above ("(132)" in the module docstring): u = 𝕀⁻¹τ, ``(..., 3)``."""
    I = np.asarray(inertia, dtype=float)
    e = configuration_error(R, R_ref)
    zeta = transported_reference(R, R_ref, v_ref)
    ve = omega - zeta
    pd = so3.matvec(np.linalg.inv(I), -gains.kp * dpsi(gains.P, e) + so3.matvec(gains.f_diss, ve))
    ff = so3.connection(I, omega, zeta) + so3.ad(zeta, omega) + transported_reference(R, R_ref, dv_ref)
    return pd + ff


def lyapunov(gains: LieGains, inertia: np.ndarray, R, omega, R_ref, v_ref) -> np.ndarray:
    """W = K_p ψ(R_rᵀR) + ½⟨v_e, 𝕀 v_e⟩ (Bullo–Murray's error energy), shape ``(...)``."""
    ve = velocity_error(R, omega, R_ref, v_ref)
    return gains.kp * psi(gains.P, configuration_error(R, R_ref)) + 0.5 * dot(ve, so3.matvec(inertia, ve))


@dataclass(frozen=True)
class BulloMurray:
    """Eq. ``132`` (corrected) as a frozen callable: ``law(R, Ω, R_r, v_r, v̇_r)`` → u = 𝕀⁻¹τ ``(..., 3)``."""

    gains: LieGains
    inertia: np.ndarray  # (3, 3)

    def __call__(self, R, omega, R_ref, v_ref, dv_ref) -> np.ndarray:
        return bullo_murray_control(self.gains, self.inertia, R, omega, R_ref, v_ref, dv_ref)

    def lyapunov(self, R, omega, R_ref, v_ref) -> np.ndarray:
        """W = K_p ψ(R_rᵀR) + ½⟨v_e, 𝕀 v_e⟩, shape ``(...)``."""
        return lyapunov(self.gains, self.inertia, R, omega, R_ref, v_ref)
