r"""Theorem 1 (``thm11``): the AGAT law on an embedded manifold M ⊂ Rᵐ, in ambient coordinates.

Two variants, chosen by ``controller.variant``:

``exact`` — derived here from the chain rule, so that the error trajectory obeys the designed error dynamics
``errdyn`` exactly.

    Let E(t) = E(γ(t), γ_r(t)) with the ambient formula of E (an extension off M; along curves on M the chain rule
    with it is exact). Differentiating twice (eq. ``eq:73`` and its derivative):

        Ė = d1E γ̇ + d2E γ̇_r                                                             (eq:73)
        Ë = d1E γ̈ + d2E γ̈_r + d1d1E(γ̇, γ̇) + 2 d1d2E(γ̇, γ̇_r) + d2d2E(γ̇_r, γ̇_r).

    The system (eq. ``134``/``130``) is γ̈ = a_N(γ, γ̇) + u with u ∈ T_γM, where a_N is the normal
    (constraint) acceleration of free motion (−|γ̇|² γ on S², the Lagrange-multiplier term of ``geod1``/``geod2`` on
    L). The designed error dynamics ``errdyn`` with the constrained connection ∇^D_Ė Ė = P_{T_E}(Ë) (Lemma ``lem2``)
    read  P_{T_E}(Ë) = P_{T_E}(−K_p ∇ψ(E) + F_diss Ė). Substituting γ̈:

        P_{T_E} d1E P_{T_γ} u = P_{T_E}( −K_p ∇ψ(E) + F_diss Ė
                                       − d1E a_N(γ, γ̇) − d2E γ̈_r
                                       − d1d1E(γ̇, γ̇) − 2 d1d2E(γ̇, γ̇_r) − d2d2E(γ̇_r, γ̇_r) ).

    u is the minimum-norm least-squares solution in T_γM (Remark 1: the system is under-determined); it is obtained
    with the pseudo-inverse of M = P_{T_E} d1E P_{T_γ}, whose row space lies in T_γM, so P^⊥_γ u = 0 holds.

    Compared with the paper: eq. ``120`` writes d/dt(d1E γ̇) = d1d1E(γ̇,γ̇) + d2d1E(γ̇_r,γ̇) + d1E(∇^D_γ̇ γ̇), i.e.
    it replaces d1E γ̈ by d1E applied to the *tangential* part u of γ̈ and so drops d1E a_N (d1E does not annihilate
    normal vectors: on S², d1E(γ) = (−c²/s, 0, −c) ≠ 0); with the transport d/dt(d2E γ̇_r) = d1d2E(γ̇, γ̇_r) +
    d2d2E(γ̇_r, γ̇_r) + d2E γ̈_r the mixed term appears twice in total. Eqs. ``122``/``thm11`` then move the three
    groups to the right-hand side with signs (−, +, +) where subtraction needs (−, −, −). ERRATA.md lists both.

``printed`` — ``thm11`` literally, term by term, with its printed signs:

    d1E(u) = P_{T_E}( −K_p ∇ψ(E) + F_diss Ė − d1d1E(γ̇, γ̇) + d2d1E(γ̇_r, γ̇) + d/dt(d2E γ̇_r) ),   P^⊥_γ u = 0,

    with d/dt(d2E γ̇_r) = d1d2E(γ̇, γ̇_r) + d2d2E(γ̇_r, γ̇_r) + d2E γ̈_r, solved in the same least-squares sense.

Shapes: points and vectors ``(..., m)``; every function broadcasts over leading batch axes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.linalg import dot
from .error_maps import ErrorMap
from .navigation import LinearNavigation

VARIANTS = ("exact", "printed")

PINV_RCOND = 1e-10
"""Relative cut-off of the pseudo-inverse: singular values below ``PINV_RCOND × σ_max`` count as zero."""


@dataclass(frozen=True)
class AgatGains:
    """K_p > 0 and a scalar dissipation F_diss ≤ 0 (F_diss(v) = F_diss·v is then dissipative, ``errdyn``)."""

    kp: float
    f_diss: float


def _apply2(T: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """T(a, b)_i = Σ_jk T_ijk a_j b_k, shapes ``(..., m, m, m)``, ``(..., m)``, ``(..., m)`` → ``(..., m)``."""
    return (np.matmul(T, b[..., None, :, None])[..., 0] @ a[..., :, None])[..., 0]


def _apply1(A: np.ndarray, a: np.ndarray) -> np.ndarray:
    """(A a)_i = Σ_j A_ij a_j, shapes ``(..., m, m)``, ``(..., m)`` → ``(..., m)``."""
    return (A @ a[..., :, None])[..., 0]


def error_velocity(errmap: ErrorMap, q, v, qr, vr) -> np.ndarray:
    """Ė = d1E γ̇ + d2E γ̇_r (eq. ``eq:73``), shape ``(..., m)``."""
    return _apply1(errmap.d1E(q, qr), v) + _apply1(errmap.d2E(q, qr), vr)


def error_acceleration(errmap: ErrorMap, q, v, a, qr, vr, ar) -> np.ndarray:
    """Ë by the chain rule from (γ, γ̇, γ̈) and (γ_r, γ̇_r, γ̈_r): the derivative of eq. ``eq:73``. Shape ``(..., m)``.

    Independent of the law: it uses only E's tensors and the accelerations actually realised.
    """
    return (
        _apply1(errmap.d1E(q, qr), a)
        + _apply1(errmap.d2E(q, qr), ar)
        + _apply2(errmap.d1d1E(q, qr), v, v)
        + 2.0 * _apply2(errmap.d1d2E(q, qr), v, vr)
        + _apply2(errmap.d2d2E(q, qr), vr, vr)
    )


def min_norm_tangent_solution(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """u = M⁺ b, the minimum-norm least-squares solution (Remark 1), shapes ``(..., m, m)``, ``(..., m)``.

    Rank-1 fast path (m = 3): if M = σ₁ a cᵀ has rank one, M⁺ = Mᵀ / ‖M‖²_F exactly (then ‖M‖_F = σ₁ and
    M⁺ = c aᵀ/σ₁). On S² and on the Lissajous curve M = P_E d1E P_γ always has rank ≤ 1 (the rows of d1E are multiples
    of one covector), and this closed form costs a few multiply-adds where the SVD of ``np.linalg.pinv`` costs ≈ 60 %
    of a batched evaluation of the law. The rank test uses Cauchy–Binet: the sum of the squared 2 × 2 minors (the
    squared cross products of the rows) is Σ_{i<j} σ_i²σ_j², and a row counts as rank one when it is
    ≤ ``PINV_RCOND``² ‖M‖⁴_F — i.e. σ₂/σ₁ ≤ ``PINV_RCOND`` within a factor 3, the pseudo-inverse's own cut-off. The
    other rows (rank 2 or 3) go through ``np.linalg.pinv``. M = 0 gives u = 0, as M⁺ = 0.
    """
    if M.shape[-2:] != (3, 3):
        return _apply1(np.linalg.pinv(M, rcond=PINV_RCOND), b)
    r0, r1, r2 = M[..., 0, :], M[..., 1, :], M[..., 2, :]
    minors2 = _cross2(r0, r1) + _cross2(r0, r2) + _cross2(r1, r2)
    fro2 = np.einsum("...ij,...ij->...", M, M)
    rank1 = minors2 <= PINV_RCOND**2 * fro2 * fro2
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where((fro2 > 0)[..., None], np.einsum("...ji,...j->...i", M, b) / fro2[..., None], 0.0)
    if not np.all(rank1):
        full = ~rank1
        u = np.array(u, copy=True)
        u[full] = _apply1(np.linalg.pinv(M[full], rcond=PINV_RCOND), b[full])
    return u


def _cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a × b|², shapes ``(..., 3)`` → ``(...)``."""
    x = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    y = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    z = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return x * x + y * y + z * z


def agat_control(
    variant: str,
    gains: AgatGains,
    manifold,
    errmap: ErrorMap,
    nav: LinearNavigation,
    q: np.ndarray,
    v: np.ndarray,
    qr: np.ndarray,
    vr: np.ndarray,
    ar: np.ndarray,
) -> np.ndarray:
    """Theorem 1's control u ∈ T_γM (``thm11``), variant ``exact`` or ``printed`` (module docstring).

    Args: system state (q, v), reference state and acceleration (qr, vr, ar), all ``(..., m)``.
    Returns: u, shape ``(..., m)``; non-finite where the law is singular (the caller's cap ends such a run).
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        E = errmap.E(q, qr)
        A1 = errmap.d1E(q, qr)
        A2 = errmap.d2E(q, qr)
        Edot = _apply1(A1, v) + _apply1(A2, vr)
        designed = -gains.kp * nav.grad(E) + gains.f_diss * Edot
        d11 = _apply2(errmap.d1d1E(q, qr), v, v)
        T21 = errmap.d2d1E(q, qr)  # one evaluation serves d1d2E (its (j, k) transpose) and the printed d2d1E term
        d12 = _apply2(np.swapaxes(T21, -1, -2), v, vr)
        d22 = _apply2(errmap.d2d2E(q, qr), vr, vr)
        if variant == "exact":
            rhs = designed - _apply1(A1, manifold.constraint_acceleration(q, v)) - _apply1(A2, ar) - d11 - 2.0 * d12 - d22
        elif variant == "printed":
            d21 = _apply2(T21, vr, v)  # d2(d1E)(γ̇_r, γ̇): equals d12 by symmetry of mixed partials
            ddt_d2E_vr = d12 + d22 + _apply1(A2, ar)
            rhs = designed - d11 + d21 + ddt_d2E_vr
        else:  # validated at the config boundary; kept as a guard for library callers
            raise ValueError(f"controller.variant = {variant!r}: expected one of {VARIANTS}")
        PE = manifold.tangent_projector(E)
        Pq = manifold.tangent_projector(q)
        M = PE @ A1 @ Pq
        b = _apply1(PE, rhs)
        if not (np.all(np.isfinite(M)) and np.all(np.isfinite(b))):
            bad = ~(np.isfinite(M).all(axis=(-1, -2)) & np.isfinite(b).all(axis=-1))
            M = np.where(bad[..., None, None], 0.0, M)
            b = np.where(bad[..., None], 0.0, b)
            u = min_norm_tangent_solution(M, b)
            return np.where(bad[..., None], np.inf, u)
        return min_norm_tangent_solution(M, b)


def closed_loop_lyapunov(gains: AgatGains, nav: LinearNavigation, E: np.ndarray, Edot: np.ndarray) -> np.ndarray:
    """E_cl = K_p ψ(E) + ½ |Ė|² (proof of Lemma ``lem1``), shape ``(...)``."""
    return gains.kp * nav.value(E) + 0.5 * dot(Edot, Edot)


@dataclass(frozen=True)
class Agat:
    """Theorem 1's law (``thm11``, variant ``exact`` or ``printed``) on an embedded manifold, as a frozen callable:
    ``law(q, v, qr, vr, ar)`` → u ∈ T_γM ``(..., m)``; ``law.lyapunov(q, v, qr, vr)`` → E_cl ``(...)``."""

    manifold: object  # a pipeline.geometry.Manifold
    errmap: ErrorMap
    nav: LinearNavigation
    gains: AgatGains
    variant: str = "exact"

    def __call__(self, q, v, qr, vr, ar) -> np.ndarray:
        return agat_control(self.variant, self.gains, self.manifold, self.errmap, self.nav, q, v, qr, vr, ar)

    def error(self, q, qr) -> np.ndarray:
        """E(γ, γ_r), ``(..., m)``."""
        return self.errmap.E(q, qr)

    def error_velocity(self, q, v, qr, vr) -> np.ndarray:
        """Ė (eq. ``eq:73``), ``(..., m)``."""
        return error_velocity(self.errmap, q, v, qr, vr)

    def lyapunov(self, q, v, qr, vr) -> np.ndarray:
        """E_cl = K_p ψ(E) + ½|Ė|² (Lemma ``lem1``), shape ``(...)``."""
        return closed_loop_lyapunov(self.gains, self.nav, self.errmap.E(q, qr), error_velocity(self.errmap, q, v, qr, vr))
