r"""Per-state closed-loop kernels of the SO(3) family (the compiled-core contract of issue 14):
a rigid body with inertia 𝕀 tracking a free ("dummy") rigid body with inertia 𝕀_d — the closed loop of
``pipeline.families.so3`` (``vector_field``, ``project``, ``drift``, ``tracking_error``).

State x, length d = 24 (``pipeline.families.so3`` layout): x = (R row-major 9, Ω 3, R_r row-major 9, v_r 3).

    Ṙ = R Ω̂,     Ω̇ = 𝕀⁻¹((𝕀Ω) × Ω) + u,         (``dynliegrp``; u = 𝕀⁻¹τ from the law)
    Ṙ_r = R_r v̂_r, v̇_r = 𝕀_d⁻¹((𝕀_d v_r) × v_r)   (the free reference body).

Parameter vector p (float64, length ``P_LEN`` = 56; build it with ``params``):

    ======  =======  ===================================================================
    index   length   content
    ======  =======  ===================================================================
    0       1        law code: LAW_AGAT_LIE = 0 (``thm2eqn``), LAW_BULLO_MURRAY = 1 (``132``),
                     LAW_FREE = 2 (u ≡ 0: the free body, for tests); any other code → u = NaN
    1       1        K_p
    2       9        P, row-major (ψ(E) = tr(P(I₃ − E)))
    11      9        F_diss, row-major
    20      9        𝕀 (system inertia), row-major
    29      9        𝕀⁻¹
    38      9        𝕀_d (reference inertia), row-major
    47      9        𝕀_d⁻¹
    ======  =======  ===================================================================

Kernels (``numba.njit(cache=True)``, no fastmath, never raising; non-finite values propagate):

    field(t, x, p, dx, u)   writes ẋ (24) into dx and the control u (3) into u; allocates nothing
    project(x, p)           in place: R and R_r replaced by their nearest rotations (polar factor, det +1)
    drift(x, p)             max(‖RᵀR − I‖_F, ‖R_rᵀR_r − I‖_F)
    error(x, p)             rotation angle of R_rᵀR (DESIGN "Tracking error")
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry import so3
from ..geometry.so3 import jit, load3, load9, store3, store9
from ..geometry.rigid_body import attitude_rate_k, gyroscopic_k
from .agat_so3 import agat_lie_control_k
from .bullo_murray_so3 import bullo_murray_control_k

DIM = 24
"""State dimension d."""
N_CONTROL = 3

LAW_AGAT_LIE, LAW_BULLO_MURRAY, LAW_FREE = 0, 1, 2
LAW_CODES = {"agat_lie": LAW_AGAT_LIE, "bullo_murray": LAW_BULLO_MURRAY, "free": LAW_FREE}

I_LAW, I_KP, I_P, I_F, I_INERTIA, I_INERTIA_INV, I_REF_INERTIA, I_REF_INERTIA_INV = 0, 1, 2, 11, 20, 29, 38, 47
P_LEN = 56


def _matrix(name: str, value, allow_diagonal: bool) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if allow_diagonal and a.ndim == 0:
        a = np.full(3, float(a))
    if allow_diagonal and a.shape == (3,):
        a = np.diag(a)
    if a.shape != (3, 3):
        raise ValueError(f"{name}: expected a 3×3 matrix{' or 3 diagonal entries' if allow_diagonal else ''}, "
                         f"got shape {a.shape}")
    return a


def params(law, kp: float, P, f_diss, inertia, ref_inertia) -> np.ndarray:
    """The parameter vector p (layout in the module docstring). ``law``: a name of LAW_CODES or a code; ``P`` and
    ``f_diss``: 3 diagonal entries or a 3×3 matrix (``f_diss`` also a number: that times I₃); inertias 3×3 (symmetric
    positive definite; their inverses are computed here, once)."""
    code = LAW_CODES[law] if isinstance(law, str) else int(law)
    I = _matrix("inertia", inertia, False)
    Id = _matrix("ref_inertia", ref_inertia, False)
    p = np.empty(P_LEN)
    p[I_LAW] = code
    p[I_KP] = float(kp)
    p[I_P:I_P + 9] = _matrix("P", P, True).ravel()
    p[I_F:I_F + 9] = _matrix("f_diss", f_diss, True).ravel()
    p[I_INERTIA:I_INERTIA + 9] = I.ravel()
    p[I_INERTIA_INV:I_INERTIA_INV + 9] = np.linalg.inv(I).ravel()
    p[I_REF_INERTIA:I_REF_INERTIA + 9] = Id.ravel()
    p[I_REF_INERTIA_INV:I_REF_INERTIA_INV + 9] = np.linalg.inv(Id).ravel()
    return p


@jit
def law_k(p, R, w, Rr, vr, dvr):
    """u (3-tuple) of the law code p[0] (tuples as in pipeline.geometry.so3); NaN for an unknown code."""
    law = p[I_LAW]
    if law == LAW_AGAT_LIE:
        return agat_lie_control_k(p[I_KP], load9(p, I_P), load9(p, I_F), load9(p, I_INERTIA),
                                  load9(p, I_INERTIA_INV), R, w, Rr, vr, dvr)
    if law == LAW_BULLO_MURRAY:
        return bullo_murray_control_k(p[I_KP], load9(p, I_P), load9(p, I_F), load9(p, I_INERTIA),
                                      load9(p, I_INERTIA_INV), R, w, Rr, vr, dvr)
    if law == LAW_FREE:
        return (0.0, 0.0, 0.0)
    return (math.nan, math.nan, math.nan)


@jit
def field(t, x, p, dx, u):
    """ẋ into dx (24), u into u (3): the closed loop of ``pipeline.families.so3.vector_field``."""
    R, w, Rr, vr = load9(x, 0), load3(x, 9), load9(x, 12), load3(x, 21)
    dvr = gyroscopic_k(load9(p, I_REF_INERTIA), load9(p, I_REF_INERTIA_INV), vr)
    uu = law_k(p, R, w, Rr, vr, dvr)
    store3(u, 0, uu)
    store9(dx, 0, attitude_rate_k(R, w))
    store3(dx, 9, so3.add3(gyroscopic_k(load9(p, I_INERTIA), load9(p, I_INERTIA_INV), w), uu))
    store9(dx, 12, attitude_rate_k(Rr, vr))
    store3(dx, 21, dvr)


@jit
def project(x, p):
    """In place: R and R_r replaced by their nearest rotations; Ω, v_r unchanged (``families.so3.project``)."""
    so3.nearest_rotation_k(x, 0)
    so3.nearest_rotation_k(x, 12)


@jit
def drift(x, p):
    """max(‖RᵀR − I‖_F, ‖R_rᵀR_r − I‖_F) (NaN if either is NaN)."""
    a = so3.orthogonality_defect_k(load9(x, 0))
    b = so3.orthogonality_defect_k(load9(x, 12))
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


@jit
def error(t, x, p):
    """Tracking error: the rotation angle of R_rᵀR, in [0, π]."""
    return so3.rotation_angle_k(so3.matTmul3(load9(x, 12), load9(x, 0)))
