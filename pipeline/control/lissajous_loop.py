"""Closed-loop kernels of the Lissajous family (``pipeline.families.lissajous``) for the compiled integrator
(the contract of ``control.closed_loop``: ``field``, ``project``, ``drift``, ``error``).

State x, length 6:  x = (γ, γ̇)  (``families.lissajous.split``); the reference is analytic in t (no state).

Parameter vector p, length 4 (build it with ``params``):

    p[0]  law code: 0 = agat exact, 1 = agat printed, 2 = agat literal (Theorem 1, ``thm11``, the variant codes of
          ``agat_embedded``; E = eq. ``confige``, ψ = x), 3 = free (u = 0: geodesic motion on L, for the physics tests)
    p[1]  K_p
    p[2]  F_diss (≤ 0)
    p[3]  reference code: 0 = psi1_of_sin_t (γ_r = ψ1(sin t)), 1 = psi1_of_t (γ_r = ψ1(t))

Closed loop: γ̈ = a_N(γ, γ̇) + u (``geod1``/``geod2`` with a control), u from Theorem 1 with the exact derivatives
(γ_r, γ̇_r, γ̈_r) of the analytic reference. A singular law writes u = (inf, inf, inf); an unknown law or reference
code writes nan. ``project`` is Gauss-Newton onto L (tolerance 1e-14, at most 50 steps, as
``EmbeddedManifold.project_state``) followed by the tangential part of γ̇ there; ``drift`` is
max(max_a |h_a(γ)|, max_a |(Dh(γ) γ̇)_a|); ``error(t, x, p)`` is the shorter arc length along L between γ and γ_r(t)
(grid search + Newton for the parameters, Gauss-Legendre arc length: ``lissajous.arc_distance``); ``gain(t, x, p)`` is
the coefficient |t_Eᵀ d1E t_γ| of the law's 1×1 system (``law_gain_k``) and ``monitors(t, x, p)`` that gain with
β = sin θ, which the basin batches record per state.
"""
from __future__ import annotations

import numpy as np

from ..geometry import embedded, lissajous as liss
from ..geometry.embedded import MAN_LISSAJOUS
from ..geometry.linalg import dot3, kernel, matvec, nanmax2
from . import agat_embedded as agat
from . import error_maps as em_k
from .error_maps import EM_LISSAJOUS

DIM = 6
N_PARAMS = 4
P_LAW, P_KP, P_FDISS, P_REF = 0, 1, 2, 3
LAW_AGAT_EXACT, LAW_AGAT_PRINTED, LAW_AGAT_LITERAL = agat.VARIANT_EXACT, agat.VARIANT_PRINTED, agat.VARIANT_LITERAL
LAW_FREE = 3
REF_PSI1_OF_SIN_T, REF_PSI1_OF_T = 0, 1
REFERENCES = ("psi1_of_sin_t", "psi1_of_t")
_E_X = np.array([1.0, 0.0, 0.0])
"""∇ψ for ψ = x (``families.lissajous.NAVIGATION``)."""


def params(variant: str | int = "exact", kp: float = 1.0, f_diss: float = 0.0, reference: str | int = "psi1_of_t"
           ) -> np.ndarray:
    """p for the kernels of this module (layout in the module docstring); variant and reference by name or code."""
    law = variant if isinstance(variant, (int, np.integer)) else agat.variant_code(variant)
    if isinstance(reference, (int, np.integer)):
        ref = int(reference)
    elif reference in REFERENCES:
        ref = REFERENCES.index(reference)
    else:
        raise ValueError(f"reference kind {reference!r}: expected one of {REFERENCES}")
    return np.array([float(law), float(kp), float(f_diss), float(ref)], dtype=np.float64)


@kernel
def reference_k(ref, t, qr, vr, ar):
    """(γ_r, γ̇_r, γ̈_r) at time t, exact derivatives (``families.lissajous.reference``):
    psi1_of_sin_t: ψ1(sin t), ψ1'(sin t) cos t, ψ1''(sin t) cos² t − ψ1'(sin t) sin t;  psi1_of_t: ψ1, ψ1', ψ1''."""
    if ref == REF_PSI1_OF_SIN_T:
        s, c = np.sin(t), np.cos(t)
        liss.psi1_k(s, qr)
        liss.dpsi1_k(s, vr)
        liss.ddpsi1_k(s, ar)
        for i in range(3):
            d = vr[i]
            vr[i] = d * c
            ar[i] = ar[i] * c * c - d * s
    elif ref == REF_PSI1_OF_T:
        liss.psi1_k(t, qr)
        liss.dpsi1_k(t, vr)
        liss.ddpsi1_k(t, ar)
    else:
        qr[:] = np.nan
        vr[:] = np.nan
        ar[:] = np.nan


@kernel
def reference_rows(ref, T, QR, VR, AR):
    """``reference_k`` at every time of T (K,) → QR, VR, AR (K, 3): the batch API of the reference."""
    for k in range(T.shape[0]):
        reference_k(ref, T[k], QR[k], VR[k], AR[k])


@kernel
def field(t, x, p, dx, u):
    """dx = ẋ = (γ̇, a_N(γ, γ̇) + u) and u = Theorem 1's control at (t, x) (dx must not alias x)."""
    q, v = x[0:3], x[3:6]
    r = np.empty((3, 3))
    qr, vr, ar = r[0], r[1], r[2]
    reference_k(int(p[3]), t, qr, vr, ar)
    law = int(p[0])
    if law == LAW_AGAT_EXACT or law == LAW_AGAT_PRINTED or law == LAW_AGAT_LITERAL:
        agat.agat_u_k(law, p[1], p[2], MAN_LISSAJOUS, EM_LISSAJOUS, _E_X, q, v, qr, vr, ar, u)
    elif law == LAW_FREE:
        u[:] = 0.0
    else:
        u[:] = np.nan
    a = dx[3:6]
    embedded.constraint_acceleration_k(MAN_LISSAJOUS, q, v, a)
    for i in range(3):
        dx[i] = v[i]
        a[i] = a[i] + u[i]


@kernel
def project(x, p):
    """In place: γ ← Gauss-Newton projection onto L, γ̇ ← its tangential part at the new γ."""
    q, v = x[0:3], x[3:6]
    embedded.project_point_k(MAN_LISSAJOUS, q, q, embedded.NEWTON_TOL, embedded.NEWTON_MAXITER)
    embedded.project_tangent_k(MAN_LISSAJOUS, q, v, v)


@kernel
def drift(x, p):
    """max(max_a |h_a(γ)|, max_a |(Dh(γ) γ̇)_a|) (nan propagates)."""
    dh, dv = embedded.drift_k(MAN_LISSAJOUS, x[0:3], x[3:6])
    return nanmax2(dh, dv)


@kernel
def error(t, x, p):
    """Shorter arc length along L between γ and γ_r(t)."""
    r = np.empty((3, 3))
    reference_k(int(p[3]), t, r[0], r[1], r[2])
    return liss.arc_distance_k(x[0:3], r[0])


@kernel
def law_gain_k(q, qr):
    """|t_Eᵀ d1E(γ, γ_r) t_γ|, t_γ and t_E the unit tangents of L at γ and at E = E(γ, γ_r) (eq. ``confige``): the
    coefficient of the law's system on L. T_γL is one-dimensional, so M = P_E d1E P_γ = (t_Eᵀ d1E t_γ) t_E t_γᵀ and
    the law solves (t_Eᵀ d1E t_γ) u_t = t_Eᵀ b; where the gain vanishes — a fold of d1E restricted to L, where moving
    γ along L does not move E — the required |u| = |t_Eᵀ b|/gain grows without bound. As E = ψ1(π − θ) with θ the angle
    between γ and γ_r, the gain is |ψ1'(π − θ)| |dθ/ds| (s arc length at γ). Non-finite where E is not
    differentiable (γ ∥ γ_r)."""
    buf = np.empty(21)
    E, tq, tE, w = buf[0:3], buf[3:6], buf[6:9], buf[9:12]
    A = buf[12:21].reshape((3, 3))
    em_k.E_k(EM_LISSAJOUS, q, qr, E)
    em_k.d1E_k(EM_LISSAJOUS, q, qr, A)
    liss.unit_tangent_k(q, tq)
    liss.unit_tangent_k(E, tE)
    matvec(A, tq, w)
    return abs(dot3(tE, w))


@kernel
def monitors(t, x, p):
    """(gain, β) at the state x and the reference γ_r(t): ``law_gain_k`` and β = |γ × γ_r|/(|γ||γ_r|) = sin θ, the
    distance from the set γ ∥ γ_r where E (eq. ``confige``) is not differentiable (its tensors carry 1/β, 1/β³)."""
    r = np.empty((3, 3))
    reference_k(int(p[3]), t, r[0], r[1], r[2])
    _, _, _, beta = em_k.liss_scalars_k(x[0:3], r[0])
    return law_gain_k(x[0:3], r[0]), beta


@kernel
def law_gain_rows(Q, QR, out):
    """``law_gain_k`` at every row: Q, QR (K, 3) → out (K,)."""
    for k in range(Q.shape[0]):
        out[k] = law_gain_k(Q[k], QR[k])
