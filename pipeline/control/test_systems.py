r"""Closed-loop kernels of the test families (tests and benchmarks of the compiled integrator only; no paper content).

Each family provides the four per-state kernels of the closed-loop contract (``pipeline/control/closed_loop.py``):
``field(t, x, p, dx, u)``, ``project(x, p)``, ``drift(x, p) -> float``, ``error(x, p) -> float`` on 1-D float64
arrays; ``u`` has length 3.

``FAM_TEST_OSC`` — harmonic oscillator x'' = −ω² x, state x = (x, ẋ), d = 2. Parameters
    p = [ω]                 u = 0
    p = [ω, c]              u = (c·t, 0, 0): |u| crosses u_max at t* = u_max / c (closed form, for the cap test)
    p = [ω, c, t_s]         as above, and u = (nan, 0, 0) for t ≥ t_s (a law singular from t_s on; ẋ stays finite)
    p = [ω, c, t_s, a]      u = (c·t, a·x, a·ẋ) (nan in u[0] for t ≥ t_s): on the exact solution from x₀ = (1, 0) with
                            ω = 1, |u|² = c²t² + a² (closed-form effort integrals through the state)
  project: no-op; drift: 0; error: |x|. Exact solution x(t) = x₀ cos ωt + (ẋ₀/ω) sin ωt.

``FAM_TEST_S2_FREE`` — free particle on S² (geodesic flow), state x = (q, v), d = 6:
    q̇ = v,  v̇ = −|v|² q,  u = 0;   p = [r₀, r₁, r₂] a reference point for the error.
  project: (q/|q|, v − ⟨q̂, v⟩ q̂); drift: max(||q| − 1|, |⟨q, v⟩|); error: great-circle angle between q and r.
  Exact solution: q(t) = cos(|v|t) q₀ + sin(|v|t) v₀/|v| (|v| constant, q on the great circle ⟂ q₀ × v₀).

``FAM_TEST_BLOWUP`` — ẋ = x², d = 1 (finite-time blow-up at t = 1/x₀: the step size collapses → solver_failed).
  u = 0; project no-op; drift 0; error |x|.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np


# --- harmonic oscillator -------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def osc_field(t, x, p, dx, u):
    w = p[0]
    dx[0] = x[1]
    dx[1] = -w * w * x[0]
    u[0] = 0.0
    u[1] = 0.0
    u[2] = 0.0
    if p.shape[0] > 1:
        u[0] = p[1] * t
    if p.shape[0] > 2 and t >= p[2]:
        u[0] = np.nan
    if p.shape[0] > 3:
        u[1] = p[3] * x[0]
        u[2] = p[3] * x[1]


@nb.njit(cache=True)
def osc_project(x, p):
    pass


@nb.njit(cache=True)
def osc_drift(x, p):
    return 0.0


@nb.njit(cache=True)
def osc_error(t, x, p):
    return abs(x[0])


# --- free particle on S² -------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def s2_free_field(t, x, p, dx, u):
    vv = x[3] * x[3] + x[4] * x[4] + x[5] * x[5]
    for i in range(3):
        dx[i] = x[3 + i]
        dx[3 + i] = -vv * x[i]
        u[i] = 0.0


@nb.njit(cache=True)
def s2_free_project(x, p):
    r = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
    for i in range(3):
        x[i] = x[i] / r
    qv = x[0] * x[3] + x[1] * x[4] + x[2] * x[5]
    for i in range(3):
        x[3 + i] = x[3 + i] - qv * x[i]


@nb.njit(cache=True)
def s2_free_drift(x, p):
    r = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
    qv = x[0] * x[3] + x[1] * x[4] + x[2] * x[5]
    return max(abs(r - 1.0), abs(qv))


@nb.njit(cache=True)
def s2_free_error(t, x, p):
    c0 = x[1] * p[2] - x[2] * p[1]
    c1 = x[2] * p[0] - x[0] * p[2]
    c2 = x[0] * p[1] - x[1] * p[0]
    return math.atan2(math.sqrt(c0 * c0 + c1 * c1 + c2 * c2), x[0] * p[0] + x[1] * p[1] + x[2] * p[2])


# --- scalar blow-up ------------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def blowup_field(t, x, p, dx, u):
    dx[0] = x[0] * x[0]
    u[0] = 0.0
    u[1] = 0.0
    u[2] = 0.0


@nb.njit(cache=True)
def blowup_project(x, p):
    pass


@nb.njit(cache=True)
def blowup_drift(x, p):
    return 0.0


@nb.njit(cache=True)
def blowup_error(t, x, p):
    return abs(x[0])
