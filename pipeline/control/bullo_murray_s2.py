r"""The Bullo–Murray PD+FF tracking law of the paper's Remark 4, on S² (``controller=bullo_murray`` with manifold s2).

Ingredients (Remark 4, following Bullo & Murray):

- tracking error function Ψ = ψ∘E (ψ = height z, E the corrected eq. ``126``), so Ψ(γ, γ_r) = −⟨γ, γ_r⟩;
  Ψ − Ψ_min with Ψ_min = ψ(E(q, q)) = ψ(q_m) = −1 is ≥ 0 and vanishes exactly at γ = γ_r;
- transport map T(γ, γ_r): T_{γ_r}S² → T_γS², the rotation about γ_r × γ that carries γ_r to γ (Rodrigues form
  T = c I + [k]_× + k kᵀ/(1 + c), k = γ_r × γ, c = ⟨γ_r, γ⟩; it is parallel transport along the shorter great circle,
  T(q, q) = I, singular only at the cut locus γ = −γ_r);
- velocity error along γ: ė = γ̇ − T γ̇_r  (the paper's v'_e);
- compatibility (eq. ``eq:93``): d₂E(γ, γ_r) w = −d₁E(γ, γ_r) T w for every w ∈ T_{γ_r}S². E depends on (γ, γ_r) only
  through c = ⟨γ, γ_r⟩, so eq:93 reduces to ⟨γ_r, T w⟩ = −⟨γ, w⟩, which this T satisfies (in the plane spanned by
  γ_r, γ, T rotates by θ and Tᵀγ_r = cos θ γ_r − sin θ t with t the unit tangent at γ_r towards γ).
  tests/control/test_bullo_murray_s2.py checks it numerically.

Control (eq:5, the covariant form of Remark 4's F with F_diss(v) = F_diss·v, F_diss ≤ 0, and gain K_p on Ψ):

    u = −K_p grad₁Ψ(γ, γ_r) + F_diss ė + P_γ( d/dt (T γ̇_r) ),      d/dt (T γ̇_r) = Ṫ γ̇_r + T γ̈_r,

so that ∇_γ̇ ė = P_γ(γ̈ − d/dt(Tγ̇_r)) = −K_p grad₁Ψ + F_diss ė, and with compatibility
W = K_p (Ψ − Ψ_min) + ½|ė|² has Ẇ = F_diss |ė|² ≤ 0 (``lyapunov``).

Shapes: points and vectors ``(..., 3)``, matrices ``(..., 3, 3)``; every function broadcasts over leading axes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.linalg import dot, outer
from ..geometry.so3 import hat
from .agat import AgatGains
from .error_maps import ErrorMap
from .navigation import LinearNavigation


def transport(q: np.ndarray, qr: np.ndarray) -> np.ndarray:
    """T(γ, γ_r): the rotation about γ_r × γ carrying γ_r to γ, shape ``(..., 3, 3)``. Non-finite at γ = −γ_r."""
    k = np.cross(qr, q)
    c = dot(qr, q)
    with np.errstate(divide="ignore", invalid="ignore"):
        return c[..., None, None] * np.eye(3) + hat(k) + outer(k, k) / (1.0 + c)[..., None, None]


def transport_rate(q: np.ndarray, v: np.ndarray, qr: np.ndarray, vr: np.ndarray) -> np.ndarray:
    """Ṫ = d/dt T(γ(t), γ_r(t)) along (γ̇, γ̇_r), shape ``(..., 3, 3)`` (derivative of the Rodrigues form)."""
    k = np.cross(qr, q)
    kd = np.cross(vr, q) + np.cross(qr, v)
    c = dot(qr, q)
    cd = dot(vr, q) + dot(qr, v)
    with np.errstate(divide="ignore", invalid="ignore"):
        opc = (1.0 + c)[..., None, None]
        return (cd[..., None, None] * np.eye(3) + hat(kd) + (outer(kd, k) + outer(k, kd)) / opc
                - cd[..., None, None] * outer(k, k) / opc**2)


def tracking_function(errmap: ErrorMap, nav: LinearNavigation, q: np.ndarray, qr: np.ndarray) -> np.ndarray:
    """Ψ(γ, γ_r) − Ψ_min = ψ(E(γ, γ_r)) − ψ(E(γ_r, γ_r)) ≥ 0 (Remark 4), shape ``(...)``."""
    return nav.value(errmap.E(q, qr)) - nav.value(errmap.E(qr, qr))


def tracking_gradient(manifold, errmap: ErrorMap, nav: LinearNavigation, q: np.ndarray, qr: np.ndarray) -> np.ndarray:
    """grad₁Ψ = P_γ(d₁Eᵀ ∇ψ(E)), shape ``(..., 3)``.

    ψ is linear, so ∇ψ = a is constant; the contraction runs only over the components i with a_i ≠ 0, so a component
    of d₁E that is singular (the c/s of component 0 at γ = γ_r) but multiplied by a_i = 0 does not turn 0·∞ into NaN.
    """
    a = nav.direction
    nz = np.flatnonzero(a)
    A1 = errmap.d1E(q, qr)[..., nz, :]
    return manifold.project_tangent(q, np.einsum("...ij,i->...j", A1, a[nz]))


def velocity_error(q: np.ndarray, v: np.ndarray, qr: np.ndarray, vr: np.ndarray) -> np.ndarray:
    """ė = γ̇ − T(γ, γ_r) γ̇_r ∈ T_γS² (Remark 4's v'_e), shape ``(..., 3)``."""
    return v - (transport(q, qr) @ vr[..., None])[..., 0]


def control(gains: AgatGains, manifold, errmap: ErrorMap, nav: LinearNavigation, q, v, qr, vr, ar) -> np.ndarray:
    """u = −K_p grad₁Ψ + F_diss ė + P_γ(Ṫ γ̇_r + T γ̈_r) (Remark 4 / eq:5), shape ``(..., 3)``; non-finite at γ = −γ_r."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        T = transport(q, qr)
        e = v - (T @ vr[..., None])[..., 0]
        ff = (transport_rate(q, v, qr, vr) @ vr[..., None])[..., 0] + (T @ ar[..., None])[..., 0]
        u = -gains.kp * tracking_gradient(manifold, errmap, nav, q, qr) + gains.f_diss * e + manifold.project_tangent(q, ff)
    return np.where(np.isfinite(u).all(axis=-1, keepdims=True), u, np.inf)


def lyapunov(gains: AgatGains, errmap: ErrorMap, nav: LinearNavigation, q, v, qr, vr) -> np.ndarray:
    """W = K_p (Ψ − Ψ_min) + ½|ė|², non-increasing along the closed loop (Ẇ = F_diss|ė|²), shape ``(...)``."""
    e = velocity_error(q, v, qr, vr)
    return gains.kp * tracking_function(errmap, nav, q, qr) + 0.5 * dot(e, e)


@dataclass(frozen=True)
class BulloMurrayS2:
    """Remark 4's law on S² as a frozen callable: ``law(q, v, qr, vr, ar)`` → u ∈ T_γS² ``(..., 3)``;
    ``law.lyapunov(q, v, qr, vr)`` → W ``(...)``."""

    manifold: object  # a pipeline.geometry.Manifold (S²)
    errmap: ErrorMap
    nav: LinearNavigation
    gains: AgatGains

    def __call__(self, q, v, qr, vr, ar) -> np.ndarray:
        return control(self.gains, self.manifold, self.errmap, self.nav, q, v, qr, vr, ar)

    def lyapunov(self, q, v, qr, vr) -> np.ndarray:
        return lyapunov(self.gains, self.errmap, self.nav, q, v, qr, vr)
