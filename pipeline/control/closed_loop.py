r"""The closed-loop dispatch of the compiled integrator (issue 14): one integer family code selects the kernels.

Every family provides four per-state kernels (``@numba.njit(cache=True)``, float64 1-D arrays, no allocation):

    field(t, x, p, dx, u)   -> None   # writes ẋ into dx (len d) and the control u into u (len 3)
    project(x, p)           -> None   # in place: nearest state on the state manifold
    drift(x, p)             -> float  # distance of x from the state manifold (max constraint violation)
    error(t, x, p)          -> float  # tracking error at time t (S²: great-circle angle; L: shorter arc length; SO(3): angle
                                      #                 of R_rᵀR)

and optional monitors, recorded per state by the basin batches:

    monitors(t, x, p)       -> (float, float)  # (gain, β): the coefficient of the law's linear system and the distance
                                      # from the set where the error map is not differentiable, where a family defines
                                      # them (L: |t_Eᵀ d1E t_γ| and sin θ, ``lissajous_loop.monitors``); NaN otherwise

``p`` is the family's 1-D parameter vector (its layout is documented in the family module). A law that is singular
writes non-finite u (inf/nan); the integrator turns that into status ``breakdown``.

Family codes (``fam``):
    FAM_TEST_OSC = 0      harmonic oscillator (tests only, ``test_systems``)
    FAM_TEST_S2_FREE = 1  free particle on S² (tests only, ``test_systems``)
    FAM_TEST_BLOWUP = 2   ẋ = x², finite-time blow-up (tests only, ``test_systems``)
    FAM_S2 = 10           ``s2_loop``        FAM_LISSAJOUS = 20  ``lissajous_loop``        FAM_SO3 = 30  ``so3_loop``

An unknown code writes NaN (field) / returns NaN (drift, error), so a run with it ends at once as a breakdown.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from . import lissajous_loop, s2_loop, so3_loop, test_systems as ts

FAM_TEST_OSC = 0
FAM_TEST_S2_FREE = 1
FAM_TEST_BLOWUP = 2
FAM_S2 = 10
FAM_LISSAJOUS = 20
FAM_SO3 = 30

GAIN_FAMILIES = (FAM_LISSAJOUS,)
"""The families whose ``monitors`` kernel is defined (the basin batches record it only for these)."""

FAMILIES = {"test_osc": FAM_TEST_OSC, "test_s2_free": FAM_TEST_S2_FREE, "test_blowup": FAM_TEST_BLOWUP,
            "s2": FAM_S2, "lissajous": FAM_LISSAJOUS, "so3": FAM_SO3}


@nb.njit(cache=True)
def field(fam, t, x, p, dx, u):
    if fam == FAM_S2:
        s2_loop.field(t, x, p, dx, u)
    elif fam == FAM_LISSAJOUS:
        lissajous_loop.field(t, x, p, dx, u)
    elif fam == FAM_SO3:
        so3_loop.field(t, x, p, dx, u)
    elif fam == FAM_TEST_OSC:
        ts.osc_field(t, x, p, dx, u)
    elif fam == FAM_TEST_S2_FREE:
        ts.s2_free_field(t, x, p, dx, u)
    elif fam == FAM_TEST_BLOWUP:
        ts.blowup_field(t, x, p, dx, u)
    else:
        dx[:] = np.nan
        u[:] = np.nan


@nb.njit(cache=True)
def project(fam, x, p):
    if fam == FAM_S2:
        s2_loop.project(x, p)
    elif fam == FAM_LISSAJOUS:
        lissajous_loop.project(x, p)
    elif fam == FAM_SO3:
        so3_loop.project(x, p)
    elif fam == FAM_TEST_OSC:
        ts.osc_project(x, p)
    elif fam == FAM_TEST_S2_FREE:
        ts.s2_free_project(x, p)
    elif fam == FAM_TEST_BLOWUP:
        ts.blowup_project(x, p)


@nb.njit(cache=True)
def drift(fam, x, p):
    if fam == FAM_S2:
        return s2_loop.drift(x, p)
    elif fam == FAM_LISSAJOUS:
        return lissajous_loop.drift(x, p)
    elif fam == FAM_SO3:
        return so3_loop.drift(x, p)
    elif fam == FAM_TEST_OSC:
        return ts.osc_drift(x, p)
    elif fam == FAM_TEST_S2_FREE:
        return ts.s2_free_drift(x, p)
    elif fam == FAM_TEST_BLOWUP:
        return ts.blowup_drift(x, p)
    return np.nan


@nb.njit(cache=True)
def error(fam, t, x, p):
    if fam == FAM_S2:
        return s2_loop.error(t, x, p)
    elif fam == FAM_LISSAJOUS:
        return lissajous_loop.error(t, x, p)
    elif fam == FAM_SO3:
        return so3_loop.error(t, x, p)
    elif fam == FAM_TEST_OSC:
        return ts.osc_error(t, x, p)
    elif fam == FAM_TEST_S2_FREE:
        return ts.s2_free_error(t, x, p)
    elif fam == FAM_TEST_BLOWUP:
        return ts.blowup_error(t, x, p)
    return np.nan


@nb.njit(cache=True)
def monitors(fam, t, x, p):
    if fam == FAM_LISSAJOUS:
        return lissajous_loop.monitors(t, x, p)
    return np.nan, np.nan


# --- rows: the batch API of the four kernels (one compiled loop over the rows of (K, d) arrays) ----------------------
@nb.njit(cache=True)
def field_rows(fam, T, X, p, DX, U):
    """field at every row: T (K,), X (K, d) → DX (K, d), U (K, 3)."""
    for k in range(X.shape[0]):
        field(fam, T[k], X[k], p, DX[k], U[k])


@nb.njit(cache=True)
def project_rows(fam, X, p):
    """project every row of X (K, d) in place."""
    for k in range(X.shape[0]):
        project(fam, X[k], p)


@nb.njit(cache=True)
def drift_rows(fam, X, p, out):
    """drift of every row of X (K, d) → out (K,)."""
    for k in range(X.shape[0]):
        out[k] = drift(fam, X[k], p)


@nb.njit(cache=True)
def error_rows(fam, T, X, p, out):
    """error at every row: T (K,), X (K, d) → out (K,)."""
    for k in range(X.shape[0]):
        out[k] = error(fam, T[k], X[k], p)
