r"""Theorem 2 (``thm2``, law ``thm2eqn``): AGAT on a compact Lie group, here G = SO(3) with the rigid body's
left-invariant metric 𝕀 (conventions of pipeline.geometry.so3: vectors in R³ ≅ so(3), ad*_ω μ = μ × ω,
Ad_R ω = R ω, body velocity Ω = vee(RᵀṘ)).

Navigation function and error map
---------------------------------
ψ(E) = tr(P(I₃ − E)), P = diag(p) (section "AGAT for an SMS on a Lie group", Remark 1), and E(g, h) = h g⁻¹
(``errmap``), so along the run E = R_r Rᵀ. Its body-trivialised differential (⟨μ, ζ⟩ = d/ds ψ(E exp sζ̂)|₀):

    ⟨μ, ζ⟩ = −tr(P E ζ̂)  ⇒  μ(E) = vee(P E − Eᵀ P)                                                 (dpsi)

(using tr(A ζ̂) = vee(Aᵀ − A)·ζ). Critical points: μ = 0 ⇔ PE symmetric ⇔ E ∈ {I₃, rotations by π about the
principal axes of P}; they are non-degenerate (ψ is a Morse/navigation function) only if P's eigenvalues are distinct.

Derivation of the law (checked sign by sign)
-------------------------------------------
1. Error velocity (``eq:73`` with ``errmap``): Ė = Ṙ_r Rᵀ + R_r Ṙᵀ = R_r (v̂_r − Ω̂) Rᵀ, where v_r is the reference body
   velocity. So d1E(ġ) = −g_r g⁻¹ ġ g⁻¹ = −R_r Ω̂ Rᵀ and d2E(ġ_r) = ġ_r g⁻¹ = R_r v̂_r Rᵀ (the paper's
   "= T_g L_{g_r g⁻¹} R_{g⁻¹} ġ" drops the minus sign: misprint, ERRATA.md (SO(3))). The body velocity of the error
   trajectory (left trivialisation, as Lemma ``lem3`` needs for the left-invariant metric) is

       η̂ = E⁻¹Ė = R (v̂_r − Ω̂) Rᵀ   ⇔   η = R (v_r − Ω) = Ad_g (v_r − ξ).                                    (eta)

2. The designed error dynamics ``errdynlie``, ∇_Ė Ė = 𝔾_𝕀^♯(−K_p dψ(E) + F_diss Ė), read through Lemma ``lem3``
   (∇_Ė Ė = E(η̇ + ∇^𝔤_η η)) and 𝔾_𝕀^♯ α = E 𝕀^♯(T_eL_E)* α in body coordinates:

       η̇ + ∇^𝔤_η η = 𝕀⁻¹(−K_p μ(E) + F_diss η) =: w,                                          (errdynlie, body)

   with F_diss a symmetric negative (semi)definite matrix acting on the body error velocity η.
3. ``eq:55``/``eq:51`` split η = E⁻¹d1E(ġ) + E⁻¹d2E(ġ_r) = −Ad_g ξ + Ad_g v_r. Differentiating each part:
   d/dt(E⁻¹ d1E(ġ)) = d/dt(−R Ω̂ Rᵀ) = −R Ω̂̇ Rᵀ = −g ξ̇ g⁻¹ (``eq:51`` prints +g ξ̇ g⁻¹; the next display restores the
   minus sign: misprint) and d/dt(E⁻¹ d2E(ġ_r)) = d/dt(R v̂_r Rᵀ) = R (v̇_r + Ω × v_r)^ Rᵀ. This last term is
   the time derivative of the *whole* product E⁻¹ d2E(ġ_r) = Ad_g v_r, i.e. d/dt(Ad_g v_r) = Ad_g(v̇_r + ad_ξ v_r),
   not Ad_g v̇_r alone. The two ∇^𝔤 terms of ``eq:51`` add up to ∇^𝔤_η η by bilinearity. Hence

       E⁻¹ ∇_Ė Ė = −g ξ̇ g⁻¹ + ∇^𝔤_η η + d/dt(E⁻¹ d2E(ġ_r)).                                           (eq:51)

4. Equating with E⁻¹u₁, u₁ = 𝔾_𝕀^♯(−K_p dψ + F_diss Ė) (the paper's definition of u₁ drops K_p: misprint) and
   substituting ξ̇ = u + 𝕀^♯ ad*_ξ 𝕀ξ (``dynliegrp``), then solving for u (``eq:53``) with g⁻¹E⁻¹ = g_r⁻¹:

       u = −g_r⁻¹ u₁ g + g⁻¹(∇^𝔤_η η + d/dt(E⁻¹d2E(ġ_r))) g − 𝕀^♯ ad*_ξ 𝕀ξ                          (thm2eqn)

   which is ``thm2eqn`` as printed (the outer signs check). In vectors (g⁻¹ X̂ g = (Rᵀx)^, g_r⁻¹ u₁ g = (Rᵀw)^):

       u = −Rᵀ w + Rᵀ ∇^𝔤_η η + v̇_r + Ω × v_r − 𝕀⁻¹((𝕀Ω) × Ω),    w = 𝕀⁻¹(−K_p μ(E) + F_diss η).      (law)

5. Lyapunov function (Lemma ``lem1``): V = K_p ψ(E) + ½⟨η, 𝕀η⟩. Along (errdynlie, body),
   V̇ = K_p⟨μ, η⟩ + ⟨𝕀η, w − ∇^𝔤_η η⟩ = ⟨F_diss η, η⟩ ≤ 0 (⟨𝕀η, ∇^𝔤_η η⟩ = −⟨η, ad*_η 𝕀η⟩ = 0).

Gains: the paper's SO(3) example gives P = diag(4, 4.5, 4.2) and F_diss = −diag(3.5, 3.5, 3.7) but no K_p; P carries
the proportional gain and we use K_p = 1 (``controller.kp``).

Shapes: R, R_r ``(..., 3, 3)``; Ω, v_r, v̇_r ``(..., 3)``; inertia, P, F_diss ``(3, 3)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import so3
from ..geometry.linalg import dot
from ..geometry.rigid_body import gyroscopic


@dataclass(frozen=True)
class LieGains:
    """K_p > 0, P (3×3 SPD, the navigation function's weight) and F_diss (3×3, negative semidefinite)."""

    kp: float
    P: np.ndarray
    f_diss: np.ndarray

    @staticmethod
    def diagonal(kp: float, p, f_diss) -> "LieGains":
        return LieGains(float(kp), np.diag(np.asarray(p, dtype=float)), np.diag(np.asarray(f_diss, dtype=float)))


def psi(P: np.ndarray, E: np.ndarray) -> np.ndarray:
    """ψ(E) = tr(P(I₃ − E)) (Remark 1 of section "AGAT for an SMS on a Lie group"). ``(..., 3, 3)`` → ``(...)``."""
    return np.trace(P) - np.einsum("ij,...ji->...", P, E)


def dpsi(P: np.ndarray, E: np.ndarray) -> np.ndarray:
    """Body-trivialised differential μ(E) = (T_eL_E)* dψ(E) = vee(PE − EᵀP), ``(..., 3, 3)`` → ``(..., 3)``."""
    PE = P @ E
    return so3.vee(PE - so3.transpose(PE))


def psi_hessian(P: np.ndarray, E: np.ndarray) -> np.ndarray:
    """Second derivative of s ↦ ψ(E exp(s ζ̂)) as a quadratic form in ζ: H = tr(PE) I − sym(PE).

    d²/ds² ψ(E exp sζ̂) = −tr(PE ζ̂²) and ζ̂² = ζζᵀ − |ζ|² I. At a critical point (PE symmetric) this is the Hessian
    of ψ in exponential coordinates. ``(..., 3, 3)`` → ``(..., 3, 3)``."""
    PE = P @ E
    S = 0.5 * (PE + so3.transpose(PE))
    return np.trace(PE, axis1=-2, axis2=-1)[..., None, None] * np.eye(3) - S


def error_map(R: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    """E(g, g_r) = g_r g⁻¹ = R_r Rᵀ (``errmap``), ``(..., 3, 3)``."""
    return R_ref @ so3.transpose(R)


def error_velocity(R: np.ndarray, omega: np.ndarray, v_ref: np.ndarray) -> np.ndarray:
    """Body velocity of the error trajectory η = vee(E⁻¹Ė) = R(v_r − Ω) (step 1 of the derivation), ``(..., 3)``."""
    return so3.matvec(R, v_ref - omega)


def agat_lie_control(gains: LieGains, inertia: np.ndarray, R, omega, R_ref, v_ref, dv_ref) -> np.ndarray:
    """The proposed law ``thm2eqn`` (see "(law)" in the module docstring): u = 𝕀⁻¹τ in body coordinates, ``(..., 3)``."""
    I = np.asarray(inertia, dtype=float)
    E = error_map(R, R_ref)
    eta = error_velocity(R, omega, v_ref)
    w = so3.matvec(np.linalg.inv(I), -gains.kp * dpsi(gains.P, E) + so3.matvec(gains.f_diss, eta))
    Rt = so3.transpose(R)
    return (-so3.matvec(Rt, w) + so3.matvec(Rt, so3.connection(I, eta, eta)) + dv_ref + so3.ad(omega, v_ref)
            - gyroscopic(I, omega))


def lyapunov(gains: LieGains, inertia: np.ndarray, R, omega, R_ref, v_ref) -> np.ndarray:
    """V = K_p ψ(E) + ½⟨η, 𝕀η⟩ (Lemma ``lem1`` for the error dynamics ``errdynlie``), shape ``(...)``."""
    E = error_map(R, R_ref)
    eta = error_velocity(R, omega, v_ref)
    return gains.kp * psi(gains.P, E) + 0.5 * dot(eta, so3.matvec(inertia, eta))


@dataclass(frozen=True)
class AgatLie:
    """Theorem 2's law ``thm2eqn`` as a frozen callable: ``law(R, Ω, R_r, v_r, v̇_r)`` → u = 𝕀⁻¹τ ``(..., 3)``."""

    gains: LieGains
    inertia: np.ndarray  # (3, 3)

    def __call__(self, R, omega, R_ref, v_ref, dv_ref) -> np.ndarray:
        return agat_lie_control(self.gains, self.inertia, R, omega, R_ref, v_ref, dv_ref)

    def lyapunov(self, R, omega, R_ref, v_ref) -> np.ndarray:
        """V = K_p ψ(E) + ½⟨η, 𝕀η⟩ (Lemma ``lem1``), shape ``(...)``."""
        return lyapunov(self.gains, self.inertia, R, omega, R_ref, v_ref)
