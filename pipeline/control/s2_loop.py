"""Closed-loop kernels of the S² family (``pipeline.families.s2``) for the compiled integrator (contract of
``control.closed_loop``: ``field``, ``project``, ``drift``, ``error``).

State x, length 12:  x = (γ, γ̇, γ_r, γ̇_r)   (``families.s2.split``).

Parameter vector p, length 6 (build it with ``params``):

    p[0]    law code: 0 = agat exact, 1 = agat printed, 2 = agat literal (Theorem 1, ``thm11``: the variant codes of
            ``agat_embedded``), 3 = bullo_murray (Remark 4)
    p[1]    K_p
    p[2]    F_diss (≤ 0)
    p[3:6]  u_ref, the constant force driving the reference

Closed loop (eq. ``130`` for system and dummy pendulum):

    γ̈ = −|γ̇|² γ + u,        u from the law (E = corrected eq. ``126`` — the literal variant swaps in the printed map
                              inside the law —, ψ = z, ``sphere`` closed forms),
    γ̈_r = −|γ̇_r|² γ_r + P_{γ_r} u_ref.

A singular law (γ = γ_r for agat, γ = −γ_r for bullo_murray) writes u = (inf, inf, inf); an unknown law code writes
nan. ``project`` maps both halves onto TS² (q/|q|, tangential part of v), ``drift`` is the largest of
| |γ| − 1 |, |⟨γ, γ̇⟩|, | |γ_r| − 1 |, |⟨γ_r, γ̇_r⟩|, and ``error`` is the great-circle angle between γ and γ_r.
"""
from __future__ import annotations

import numpy as np

from ..geometry import sphere
from ..geometry.embedded import MAN_SPHERE
from ..geometry.linalg import kernel, nanmax2
from . import agat_embedded as agat, bullo_murray_s2
from .error_maps import EM_S2

DIM = 12
N_PARAMS = 6
P_LAW, P_KP, P_FDISS, P_UREF = 0, 1, 2, 3
LAW_AGAT_EXACT, LAW_AGAT_PRINTED, LAW_AGAT_LITERAL = agat.VARIANT_EXACT, agat.VARIANT_PRINTED, agat.VARIANT_LITERAL
LAW_BULLO_MURRAY = 3
_E_Z = np.array([0.0, 0.0, 1.0])
"""∇ψ for ψ = z (``navigation.HEIGHT_Z``)."""


def law_code(law: str, variant: str = "exact") -> int:
    """(``controller.law``, ``controller.variant``) → the law code of p[0]."""
    if law == "bullo_murray":
        return LAW_BULLO_MURRAY
    if law == "agat":
        return agat.variant_code(variant)  # 0 exact, 1 printed, 2 literal (raises for anything else)
    raise ValueError(f"controller.law = {law!r}: expected 'agat' or 'bullo_murray'")


def params(law: str | int = "agat", variant: str = "exact", kp: float = 1.0, f_diss: float = 0.0,
           u_ref=(0.0, 0.0, 0.0)) -> np.ndarray:
    """p for the kernels of this module (layout in the module docstring); ``law`` is a name or a code."""
    code = law if isinstance(law, (int, np.integer)) else law_code(law, variant)
    u_ref = np.asarray(u_ref, dtype=float).reshape(3)
    return np.array([float(code), float(kp), float(f_diss), *u_ref], dtype=np.float64)


@kernel
def reference_acceleration_k(qr, vr, u_ref, out):
    """out = γ̈_r = −|γ̇_r|² γ_r + P_{γ_r} u_ref (``families.s2.reference_acceleration``)."""
    sphere.project_tangent_k(qr, u_ref, out)
    s = -(vr[0] * vr[0] + vr[1] * vr[1] + vr[2] * vr[2])
    for i in range(3):
        out[i] = s * qr[i] + out[i]


@kernel
def field(t, x, p, dx, u):
    """dx = ẋ = (γ̇, −|γ̇|²γ + u, γ̇_r, γ̈_r) and u = the law's control at state x (dx must not alias x)."""
    q, v, qr, vr = x[0:3], x[3:6], x[6:9], x[9:12]
    ar = dx[9:12]
    reference_acceleration_k(qr, vr, p[3:6], ar)
    law = int(p[0])
    if law == LAW_BULLO_MURRAY:
        bullo_murray_s2.control_k(p[1], p[2], MAN_SPHERE, EM_S2, _E_Z, q, v, qr, vr, ar, u)
    elif law == LAW_AGAT_EXACT or law == LAW_AGAT_PRINTED or law == LAW_AGAT_LITERAL:
        agat.agat_u_k(law, p[1], p[2], MAN_SPHERE, EM_S2, _E_Z, q, v, qr, vr, ar, u)
    else:
        u[:] = np.nan
    s = -(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    for i in range(3):
        dx[i] = v[i]
        dx[3 + i] = s * q[i] + u[i]
        dx[6 + i] = vr[i]


@kernel
def project(x, p):
    """In place: (γ, γ̇) ↦ (γ/|γ|, tangential part), the same for (γ_r, γ̇_r)."""
    sphere.project_state_k(x[0:3], x[3:6], x[0:3], x[3:6])
    sphere.project_state_k(x[6:9], x[9:12], x[6:9], x[9:12])


@kernel
def drift(x, p):
    """max(| |γ| − 1 |, |⟨γ, γ̇⟩|) over system and reference (nan propagates)."""
    a, b = sphere.drift_k(x[0:3], x[3:6])
    c, d = sphere.drift_k(x[6:9], x[9:12])
    return nanmax2(nanmax2(a, b), nanmax2(c, d))


@kernel
def error(t, x, p):
    """Great-circle angle between γ and γ_r, in [0, π]."""
    return sphere.great_circle_angle_k(x[0:3], x[6:9])
