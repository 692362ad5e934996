r"""Compiled explicit Runge–Kutta integration of a closed loop (issue 14), with the state projected onto the manifold
after every accepted step. One stepping core (``_solve``) serves single runs (states on an output grid) and basin
batches (per-state summaries in a ``numba.prange`` loop, every state with its own step size).

Methods: DOP853 (default), RK45 (Dormand–Prince 5(4) = MATLAB's ode45), RK23. Their tableaus and dense-output
coefficients are read from scipy's classes at import (``scipy.integrate._ivp.rk.DOP853/RK45/RK23``: A, B, C, E or
E3/E5, P or D, A_EXTRA, C_EXTRA) and passed to the kernels as arrays; the step-size control is scipy's
(``RungeKutta._step_impl``: error norm, SAFETY, MIN_FACTOR, MAX_FACTOR, max_step, min_step = 10·spacing(t)) and so
is the initial step (``common.select_initial_step``), so the accepted-step sequence is scipy's up to rounding.

Per accepted step, in this order (the semantics of the scipy stepping loop ``pipeline.sim.integrate._stepped``):

1. cap: u at the step end (t_new, y_new) — the last stage, before projection. If |u| ≥ u_max or u is non-finite,
   the crossing of |u| = u_max is located on the step's dense output by Brent's method (scipy's brentq, xtol 1e-12,
   rtol 4·eps) → status ``breakdown``, t_end = the crossing;
2. grid points in (t_old, t_end]: raw states from the dense output → ``drift`` (distance from the manifold), then
   projected → the reported states;
3. a non-finite step-end state → ``breakdown`` at t_new;
4. step_drift_max ← max(step_drift_max, drift(y_new)); y ← project(y_new); f ← field(t_new, y) (the FSAL
   derivative refreshed at the projected state, counted in nfev);
5. max_steps > 0 accepted steps before the horizon → ``step_limited``.

|u(0)| ≥ u_max (or non-finite) at the projected initial state, or a non-finite initial state → ``breakdown`` at t = 0.
A step size below max(10·spacing(t), h_min) → ``solver_failed`` (scipy's "required step size is less than spacing
between numbers"; h_min = 0 for single runs).

Status codes: OK = 0 (ok), BREAKDOWN = 1 (breakdown), SOLVER_FAILED = 2 (solver_failed), STEP_LIMITED = 3
(step_limited); ``STATUS_NAMES[code]`` is the name.

Statistics (``stats_out``, float64 of length ``N_STATS``): [STAT_NFEV] rhs evaluations (every ``field`` call:
stages, initial-step probe, FSAL refresh, DOP853's three extra dense-output stages — made only on steps that need
the dense output, where scipy's stepping loop makes them on every step —, and the cap root finder),
[STAT_STEPS] accepted steps, [STAT_REJECTED] rejected step attempts, [STAT_DRIFT_MAX] largest drift at a step end
before projection, [STAT_REASON] a ``REASON_*`` code.
"""
from __future__ import annotations

import math
import sys
import time
import warnings
from dataclasses import dataclass, field as dc_field
from typing import Callable, Optional

import numba as nb
import numpy as np
from scipy.integrate import solve_ivp
from scipy.integrate._ivp import rk as _scipy_rk

from ..control import closed_loop as cl
from ..spec import SolverSpec

# --- codes ---------------------------------------------------------------------------------------------------------
OK, BREAKDOWN, SOLVER_FAILED, STEP_LIMITED = 0, 1, 2, 3
STATUS_NAMES = ("ok", "breakdown", "solver_failed", "step_limited")

REASON_NONE, REASON_CAP0, REASON_NONFINITE0, REASON_CAP, REASON_NONFINITE, REASON_TOO_SMALL, REASON_MAX_STEPS = range(7)

STAT_NFEV, STAT_STEPS, STAT_REJECTED, STAT_DRIFT_MAX, STAT_REASON = range(5)
N_STATS = 5

DOP853, RK45, RK23 = 0, 1, 2
METHOD_CODES = {"DOP853": DOP853, "RK45": RK45, "RK23": RK23}
COMPILED_METHODS = tuple(METHOD_CODES)
"""Methods run by the compiled kernels; the others (Radau, BDF, LSODA) go through scipy's solve_ivp in chunks."""

# batch summaries: one float64 row per state (split into typed arrays by ``simulate_batch``)
OUTCOMES = ("converged", "breakdown", "not_converged")
CONVERGED, BREAKDOWN_OUTCOME, NOT_CONVERGED = range(3)
(S_OUTCOME, S_STATUS, S_T_END, S_T_BREAKDOWN, S_FINAL_ERROR, S_MIN_ERROR, S_PEAK_U, S_T_FIRST_BELOW, S_T_SETTLE,
 S_STEPS, S_STEP_LIMITED, S_BELOW_SINCE, S_NFEV, S_REJECTED, S_DRIFT_MAX) = range(15)
N_SUMMARY = 15

_BRENT_XTOL = 1e-12  # as in pipeline.sim.integrate (brentq(..., xtol=1e-12))
_BRENT_RTOL = 4 * np.finfo(float).eps  # scipy's brentq default
_BRENT_MAXITER = 100


# --- tableaus, from scipy ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Tableau:
    """An explicit RK pair as the kernels take it. ``kind`` 0: DOP853 (error from E5/E3, dense output from D and
    three extra stages A_EXTRA/C_EXTRA); 1: RK45/RK23 (error from E, dense output Q = Kᵀ P)."""

    name: str
    kind: int
    err_exp: float  # −1 / (error_estimator_order + 1)
    arrays: tuple  # (A, B, C, E, E3, A_extra, C_extra, P, D), float64, C-contiguous


def _tableau(name: str) -> Tableau:
    cls = getattr(_scipy_rk, name)
    s = cls.n_stages
    f = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    if name == "DOP853":
        arrays = (cls.A, cls.B, cls.C, cls.E5, cls.E3, cls.A_EXTRA, cls.C_EXTRA, np.zeros((0, 0)), cls.D)
        kind = 0
    else:
        arrays = (cls.A, cls.B, cls.C, cls.E, np.zeros(s + 1), np.zeros((0, s + 1)), np.zeros(0), cls.P,
                  np.zeros((0, s + 1)))
        kind = 1
    return Tableau(name, kind, -1.0 / (cls.error_estimator_order + 1), tuple(f(a) for a in arrays))


TABLEAUS = {name: _tableau(name) for name in METHOD_CODES}
_CONTROL = np.array([_scipy_rk.SAFETY, _scipy_rk.MIN_FACTOR, _scipy_rk.MAX_FACTOR], dtype=np.float64)


# --- kernels -------------------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def _unorm(u):
    """|u|, inf when u is non-finite (pipeline.sim.integrate.control_norm)."""
    n = math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    return n if np.isfinite(n) else np.inf


@nb.njit(cache=True)
def _all_finite(x):
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return False
    return True


@nb.njit(cache=True)
def _rms(x, scale):
    """scipy's ``norm(x / scale)``: ‖x/scale‖₂ / √n."""
    acc = 0.0
    for i in range(x.shape[0]):
        v = x[i] / scale[i]
        acc += v * v
    return math.sqrt(acc) / math.sqrt(x.shape[0])


@nb.njit(cache=True)
def _initial_step(fam, p, t0, y0, f0, t_bound, max_step, err_order_exp, rtol, atol, scale, y1, f1, u):
    """scipy ``common.select_initial_step`` (direction +1); ``err_order_exp`` = −1/(order+1)."""
    n = y0.shape[0]
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    for i in range(n):
        scale[i] = atol + abs(y0[i]) * rtol
    d0 = _rms(y0, scale)
    d1 = _rms(f0, scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n):
        y1[i] = y0[i] + h0 * f0[i]
    cl.field(fam, t0 + h0, y1, p, f1, u)
    for i in range(n):
        f1[i] = f1[i] - f0[i]
    d2 = _rms(f1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (-err_order_exp)
    return min(100 * h0, h1, interval, max_step)


@nb.njit(cache=True)
def _rk_step(fam, p, t, y, h, A, B, C, n_stages, K, y_new, ytmp, u):
    """scipy ``rk_step``: K[0] = f(t, y) on entry; stages into K[1..s-1], y_new, K[s] = f(t + h, y_new);
    u = u(t + h, y_new)."""
    n = y.shape[0]
    for s in range(1, n_stages):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * A[s, j]
            ytmp[i] = y[i] + acc * h
        cl.field(fam, t + C[s] * h, ytmp, p, K[s], u)
    for i in range(n):
        acc = 0.0
        for j in range(n_stages):
            acc += K[j, i] * B[j]
        y_new[i] = y[i] + h * acc
    cl.field(fam, t + h, y_new, p, K[n_stages], u)


@nb.njit(cache=True)
def _error_norm(kind, K, E, E3, n_stages, h, y, y_new, rtol, atol):
    """scipy ``_estimate_error_norm`` of DOP853 (kind 0) / RK45, RK23 (kind 1), scale = atol + max(|y|,|y_new|)·rtol."""
    n = y.shape[0]
    if kind == 0:
        e5 = 0.0
        e3 = 0.0
        for i in range(n):
            a5 = 0.0
            a3 = 0.0
            for j in range(n_stages + 1):
                a5 += K[j, i] * E[j]
                a3 += K[j, i] * E3[j]
            sc = atol + np.maximum(abs(y[i]), abs(y_new[i])) * rtol
            v5 = a5 / sc
            v3 = a3 / sc
            e5 += v5 * v5
            e3 += v3 * v3
        n5 = math.sqrt(e5)
        n3 = math.sqrt(e3)
        e5 = n5 * n5
        e3 = n3 * n3
        if e5 == 0.0 and e3 == 0.0:
            return 0.0
        return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
    acc = 0.0
    for i in range(n):
        a = 0.0
        for j in range(n_stages + 1):
            a += K[j, i] * E[j]
        sc = atol + np.maximum(abs(y[i]), abs(y_new[i])) * rtol
        v = a * h / sc
        acc += v * v
    return math.sqrt(acc) / math.sqrt(n)


@nb.njit(cache=True)
def _dense_prepare(fam, p, kind, t_old, h, y_old, y_new, K, A_ex, C_ex, P, D, n_stages, F, ytmp, u):
    """Coefficients of the step's dense output into F (scipy ``_dense_output_impl``); returns the number of rows.
    DOP853: three extra stages into K[s+1..s+3], F = (Δy, h f_old − Δy, 2Δy − h (f_new + f_old), h D K).
    RK45/RK23: F[r] = (Kᵀ P)[:, r]."""
    n = y_old.shape[0]
    if kind == 0:
        n_ex = A_ex.shape[0]
        for r in range(n_ex):
            s = n_stages + 1 + r
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += K[j, i] * A_ex[r, j]
                ytmp[i] = y_old[i] + acc * h
            cl.field(fam, t_old + C_ex[r] * h, ytmp, p, K[s], u)
        for i in range(n):
            dy = y_new[i] - y_old[i]
            F[0, i] = dy
            F[1, i] = h * K[0, i] - dy
            F[2, i] = 2 * dy - h * (K[n_stages, i] + K[0, i])
        n_k = n_stages + 1 + n_ex
        for r in range(D.shape[0]):
            for i in range(n):
                acc = 0.0
                for j in range(n_k):
                    acc += D[r, j] * K[j, i]
                F[3 + r, i] = h * acc
        return 3 + D.shape[0]
    for r in range(P.shape[1]):
        for i in range(n):
            acc = 0.0
            for j in range(n_stages + 1):
                acc += K[j, i] * P[j, r]
            F[r, i] = acc
    return P.shape[1]


@nb.njit(cache=True)
def _dense_eval(kind, tau, t_old, h, y_old, F, n_f, out):
    """The dense output at tau (scipy ``Dop853DenseOutput`` / ``RkDenseOutput._call_impl``)."""
    n = y_old.shape[0]
    x = (tau - t_old) / h
    if kind == 0:
        for i in range(n):
            out[i] = 0.0
        for r in range(n_f):
            row = n_f - 1 - r
            fac = x if r % 2 == 0 else 1 - x
            for i in range(n):
                out[i] = (out[i] + F[row, i]) * fac
        for i in range(n):
            out[i] += y_old[i]
        return
    for i in range(n):
        acc = 0.0
        pw = 1.0
        for r in range(n_f):
            pw = pw * x
            acc += F[r, i] * pw
        out[i] = h * acc + y_old[i]


@nb.njit(cache=True)
def _cap_margin(fam, p, tau, u_max, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u):
    """u_max − |u(τ, dense(τ))| (±1 when u_max is infinite), the function whose root is the cap crossing."""
    _dense_eval(kind, tau, t_old, h, y_old, F, n_f, ytmp)
    cl.field(fam, tau, ytmp, p, dxtmp, u)
    un = _unorm(u)
    if np.isinf(u_max):
        return 1.0 if np.isfinite(un) else -1.0
    return u_max - un


@nb.njit(cache=True)
def _locate_cap(fam, p, a, b, u_max, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u, stats):
    """Brent's method on [a, b] for |u| = u_max, scipy's brentq (Zeros/brentq.c) transcribed; f(b) ≤ 0 is known.
    Returns a when f(a) ≤ 0 (no bracket)."""
    xpre = a
    xcur = b
    fpre = _cap_margin(fam, p, xpre, u_max, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u)
    fcur = _cap_margin(fam, p, xcur, u_max, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u)
    stats[STAT_NFEV] += 2
    if fpre <= 0.0:
        return a
    if fcur == 0.0:
        return xcur
    xblk = 0.0
    fblk = 0.0
    spre = 0.0
    scur = 0.0
    for _ in range(_BRENT_MAXITER):
        if fpre != 0.0 and fcur != 0.0 and (np.signbit(fpre) != np.signbit(fcur)):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = (_BRENT_XTOL + _BRENT_RTOL * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)  # interpolate
            else:
                dpre = (fpre - fcur) / (xpre - xcur)  # extrapolate
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre = scur  # good short step
                scur = stry
            else:
                spre = sbis  # bisect
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = _cap_margin(fam, p, xcur, u_max, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u)
        stats[STAT_NFEV] += 1
    return xcur


@nb.njit(cache=True)
def _record(summ, t, err, un, tol, steps):
    """Batch bookkeeping at a step time (pipeline.sim.batch._Tracker.record)."""
    below = err < tol
    if below and np.isnan(summ[S_T_FIRST_BELOW]):
        summ[S_T_FIRST_BELOW] = t
    if below:
        if np.isnan(summ[S_BELOW_SINCE]):
            summ[S_BELOW_SINCE] = t
    else:
        summ[S_BELOW_SINCE] = np.nan
    e = np.inf if np.isnan(err) else err
    if e < summ[S_MIN_ERROR]:
        summ[S_MIN_ERROR] = e
    summ[S_FINAL_ERROR] = err
    if un > summ[S_PEAK_U]:
        summ[S_PEAK_U] = un
    summ[S_STEPS] = steps


@nb.njit(cache=True)
def _solve(fam, p, x0, t_bound, grid, tab, kind, err_exp, ctrl, rtol, atol, max_step, h_min, h_fixed, u_max,
           max_steps, x_out, drift_out, stats, tol, summ):
    """The stepping core for one initial state (module docstring). Grid output into x_out/drift_out (grid[0] = t0;
    a grid of length 1 gives no output beyond t0); the batch summaries into ``summ`` when it has length N_SUMMARY.
    Single runs pass an empty summ. h_fixed > 0: fixed steps of that size, every step accepted (convergence tests).
    Returns (status, t_end, n_filled)."""
    A, B, C, E, E3, A_ex, C_ex, P, D = tab
    safety = ctrl[0]
    min_factor = ctrl[1]
    max_factor = ctrl[2]
    n = x0.shape[0]
    n_stages = B.shape[0]
    K = np.empty((n_stages + 1 + A_ex.shape[0], n))
    F = np.empty((max(3 + D.shape[0], P.shape[1]), n))
    y = x0.copy()
    y_new = np.empty(n)
    ytmp = np.empty(n)
    dxtmp = np.empty(n)
    u = np.empty(3)
    n_grid = grid.shape[0]
    track = summ.shape[0] == N_SUMMARY  # a runtime test, not a literal: one compiled _solve for both uses
    for j in range(N_STATS):
        stats[j] = 0.0
    if track:
        summ[S_T_BREAKDOWN] = np.nan
        summ[S_FINAL_ERROR] = np.nan
        summ[S_MIN_ERROR] = np.inf
        summ[S_PEAK_U] = 0.0
        summ[S_T_FIRST_BELOW] = np.nan
        summ[S_T_SETTLE] = np.nan
        summ[S_BELOW_SINCE] = np.nan
        summ[S_STEPS] = 0.0
        summ[S_STEP_LIMITED] = 0.0

    t0 = grid[0]
    t = t0
    status = OK
    reason = REASON_NONE
    t_end = t_bound
    steps = 0
    cl.project(fam, y, p)
    for i in range(n):
        x_out[0, i] = y[i]
    drift_out[0] = 0.0
    k = 1
    if not _all_finite(y):
        status, reason, t_end = BREAKDOWN, REASON_NONFINITE0, t
        if track:
            summ[S_PEAK_U] = np.inf
    else:
        cl.field(fam, t, y, p, K[0], u)
        stats[STAT_NFEV] += 1
        un = _unorm(u)
        if track:
            _record(summ, t, cl.error(fam, y, p), un, tol, steps)
        if not (un < u_max):
            status, reason, t_end = BREAKDOWN, REASON_CAP0, t
    h_abs = 0.0
    if status == OK:
        if h_fixed > 0:
            h_abs = h_fixed
        else:
            h_abs = _initial_step(fam, p, t, y, K[0], t_bound, max_step, err_exp, rtol, atol, ytmp, y_new, dxtmp,
                                  u)
            stats[STAT_NFEV] += 1
    while status == OK and t < t_bound:
        # ---- one accepted step (scipy RungeKutta._step_impl)
        min_step = max(10 * abs(np.nextafter(t, np.inf) - t), h_min)
        if h_fixed > 0:
            h_abs = h_fixed
        elif h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        t_new = t
        h = 0.0
        while not accepted:
            if h_abs < min_step:
                break
            h = h_abs
            t_new = t + h
            if h_fixed > 0:  # fixed step: t_k = t0 + k·h exactly, the last step ends at t_bound
                t_new = t0 + (steps + 1) * h_fixed
                if t_bound - t_new < 1e-9 * h_fixed:
                    t_new = t_bound
            if t_new - t_bound > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            _rk_step(fam, p, t, y, h, A, B, C, n_stages, K, y_new, ytmp, u)
            stats[STAT_NFEV] += n_stages
            if h_fixed > 0:
                accepted = True
                break
            err = _error_norm(kind, K, E, E3, n_stages, h, y, y_new, rtol, atol)
            if err < 1:
                if err == 0:
                    factor = max_factor
                else:
                    factor = safety * err ** err_exp
                    if not (factor < max_factor):  # Python's min(MAX_FACTOR, ·)
                        factor = max_factor
                if rejected and not (factor < 1.0):
                    factor = 1.0
                h_abs *= factor
                accepted = True
            else:
                factor = safety * err ** err_exp
                if not (factor > min_factor):  # Python's max(MIN_FACTOR, ·): NaN → MIN_FACTOR
                    factor = min_factor
                h_abs *= factor
                rejected = True
                stats[STAT_REJECTED] += 1
        if not accepted:
            status, reason, t_end = SOLVER_FAILED, REASON_TOO_SMALL, t
            break
        steps += 1
        t_old = t
        t = t_new
        # ---- after the step: cap, grid output, finiteness, projection + FSAL refresh
        un = _unorm(u)
        n_f = 0
        t_cut = t
        if not (un < u_max):
            n_f = _dense_prepare(fam, p, kind, t_old, h, y, y_new, K, A_ex, C_ex, P, D, n_stages, F, ytmp, u)
            if kind == 0:
                stats[STAT_NFEV] += A_ex.shape[0]
            t_cut = _locate_cap(fam, p, t_old, t, u_max, kind, t_old, h, y, F, n_f, ytmp, dxtmp, u, stats)
            status, reason, t_end = BREAKDOWN, REASON_CAP, t_cut
        while k < n_grid and grid[k] <= t_cut:
            if n_f == 0:
                n_f = _dense_prepare(fam, p, kind, t_old, h, y, y_new, K, A_ex, C_ex, P, D, n_stages, F, ytmp, u)
                if kind == 0:
                    stats[STAT_NFEV] += A_ex.shape[0]
            _dense_eval(kind, grid[k], t_old, h, y, F, n_f, ytmp)
            drift_out[k] = cl.drift(fam, ytmp, p)
            cl.project(fam, ytmp, p)
            for i in range(n):
                x_out[k, i] = ytmp[i]
            k += 1
        if status != OK:
            if track:
                if un > summ[S_PEAK_U]:
                    summ[S_PEAK_U] = un
                summ[S_STEPS] = steps
            break
        if not _all_finite(y_new):
            status, reason, t_end = BREAKDOWN, REASON_NONFINITE, t
            if track:
                summ[S_PEAK_U] = np.inf
                summ[S_STEPS] = steps
            break
        dr = cl.drift(fam, y_new, p)
        if dr > stats[STAT_DRIFT_MAX]:
            stats[STAT_DRIFT_MAX] = dr
        cl.project(fam, y_new, p)
        for i in range(n):
            y[i] = y_new[i]
        cl.field(fam, t, y, p, K[0], dxtmp)  # FSAL refresh at the projected state (its u is not needed)
        stats[STAT_NFEV] += 1
        if track:
            _record(summ, t, cl.error(fam, y, p), un, tol, steps)
        if t >= t_bound:
            break
        if max_steps > 0 and steps >= max_steps:
            status, reason, t_end = STEP_LIMITED, REASON_MAX_STEPS, t
            break
    stats[STAT_STEPS] = steps
    stats[STAT_REASON] = reason
    if track:
        summ[S_STATUS] = status
        summ[S_T_END] = t_end
        summ[S_STEP_LIMITED] = 1.0 if status == STEP_LIMITED else 0.0
        if status == BREAKDOWN or status == SOLVER_FAILED:
            summ[S_OUTCOME] = BREAKDOWN_OUTCOME
            summ[S_T_BREAKDOWN] = t_end
        else:
            summ[S_T_SETTLE] = summ[S_BELOW_SINCE]
            if status == OK and not np.isnan(summ[S_BELOW_SINCE]):
                summ[S_OUTCOME] = CONVERGED
            else:
                summ[S_OUTCOME] = NOT_CONVERGED
        summ[S_NFEV] = stats[STAT_NFEV]
        summ[S_REJECTED] = stats[STAT_REJECTED]
        summ[S_DRIFT_MAX] = stats[STAT_DRIFT_MAX]
    return status, t_end, k


@nb.njit(cache=True)
def _integrate_kernel(fam, p, x0, grid, tab, kind, err_exp, ctrl, rtol, atol, max_step, h_fixed, u_max, max_steps,
                      x_out, drift_out, stats_out):
    no_summary = np.empty(0)
    return _solve(fam, p, x0, grid[grid.shape[0] - 1], grid, tab, kind, err_exp, ctrl, rtol, atol, max_step, 0.0,
                  h_fixed, u_max, max_steps, x_out, drift_out, stats_out, 0.0, no_summary)


@nb.njit(cache=True, parallel=True)
def _batch_kernel(fam, P, X0, horizon, tab, kind, err_exp, ctrl, rtol, atol, max_step, h_min, u_max, max_steps, tol,
                  summ):
    """Every row of X0 (N, d) with its parameter row P[i] (N, n_p) from t = 0 to horizon; summaries into summ
    (N, N_SUMMARY). Rows are independent (own t, h); the prange loop hands them out to the threads."""
    N = X0.shape[0]
    d = X0.shape[1]
    for i in nb.prange(N):
        # thread-private copies (~1 µs per state): views of shared arrays share the parent's reference count, and
        # atomic updates of it from both threads (numba's NRT incref/decref) would bounce one cache line
        A, B, C, E, E3, A_ex, C_ex, Pd, D = tab
        tab_i = (A.copy(), B.copy(), C.copy(), E.copy(), E3.copy(), A_ex.copy(), C_ex.copy(), Pd.copy(), D.copy())
        p = P[i].copy()
        x0 = X0[i].copy()
        ctrl_i = ctrl.copy()
        grid = np.zeros(1)
        x_out = np.empty((1, d))
        drift_out = np.empty(1)
        stats = np.empty(N_STATS)
        row = np.empty(N_SUMMARY)
        _solve(fam, p, x0, horizon, grid, tab_i, kind, err_exp, ctrl_i, rtol, atol, max_step, h_min, 0.0, u_max,
               max_steps, x_out, drift_out, stats, tol, row)
        summ[i, :] = row


# --- Python API ----------------------------------------------------------------------------------------------------
def _method(method) -> Tableau:
    if isinstance(method, (int, np.integer)):
        method = COMPILED_METHODS[int(method)]
    if method not in TABLEAUS:
        raise ValueError(f"compiled integrator: method {method!r} is not one of {COMPILED_METHODS}")
    return TABLEAUS[method]


def integrate(fam, p, x0, grid, method, rtol, atol, max_step, u_max, max_steps, x_out, drift_out, stats_out,
              h_fixed: float = 0.0):
    """One run of family ``fam`` (parameters ``p``) from x0 over [grid[0], grid[-1]] (compiled; module docstring).

    Writes the projected states on the grid into ``x_out`` (len(grid), d), their drift before projection into
    ``drift_out`` (len(grid),) (drift_out[0] = 0: x0 is projected), statistics into ``stats_out`` (N_STATS,).
    ``method``: "DOP853" | "RK45" | "RK23" or its code; max_steps 0 = no budget; h_fixed > 0 = fixed step (tests).
    Returns (status code, t_end, n_filled): rows [0, n_filled) of x_out/drift_out are the grid points ≤ t_end.
    """
    tb = _method(method)
    x0 = np.ascontiguousarray(x0, dtype=np.float64)
    grid = np.ascontiguousarray(grid, dtype=np.float64)
    # the kernels do not check bounds: the shapes are checked here
    if x0.ndim != 1 or grid.ndim != 1 or grid.size < 1:
        raise ValueError(f"integrate: x0 {x0.shape} and grid {grid.shape} must be 1-D (grid non-empty)")
    if np.any(np.diff(grid) <= 0):
        raise ValueError("integrate: the grid must be strictly increasing")
    for name, arr, shape in (("x_out", x_out, (grid.size, x0.size)), ("drift_out", drift_out, (grid.size,)),
                             ("stats_out", stats_out, (N_STATS,))):
        if not (isinstance(arr, np.ndarray) and arr.dtype == np.float64 and arr.flags.c_contiguous
                and arr.shape == shape):
            raise ValueError(f"integrate: {name} must be a C-contiguous float64 array of shape {shape}")
    rtol, max_step = _validated(rtol, atol, max_step)
    status, t_end, n_filled = _integrate_kernel(
        int(fam), np.ascontiguousarray(p, dtype=np.float64), x0, grid, tb.arrays, tb.kind, tb.err_exp, _CONTROL,
        rtol, float(atol), max_step, float(h_fixed), float(u_max), int(max_steps), x_out, drift_out, stats_out)
    return int(status), float(t_end), int(n_filled)


def _validated(rtol, atol, max_step) -> tuple[float, float]:
    """scipy's validate_tol / validate_max_step: rtol ≥ 100·eps (raised with a warning), atol ≥ 0, max_step > 0."""
    rtol, atol, max_step = float(rtol), float(atol), float(max_step)
    if rtol < 100 * np.finfo(float).eps:
        warnings.warn(f"At least one element of `rtol` is too small. Setting `rtol = {100 * np.finfo(float).eps}`.",
                      stacklevel=3)
        rtol = 100 * np.finfo(float).eps
    if atol < 0:
        raise ValueError("`atol` must be positive.")
    if not max_step > 0:
        raise ValueError("`max_step` must be positive.")
    return rtol, max_step


@dataclass(frozen=True)
class CompiledLoop:
    """A closed loop as the compiled integrator sees it: family code (``closed_loop.FAM_*``), its parameter vector
    ``p`` (n_p,) — for ``simulate_batch`` also (N, n_p), one row per initial state —, and the state dimension."""

    fam: int
    p: np.ndarray
    dim: int


@dataclass
class SimResult:
    t: np.ndarray  # (K,) output grid up to t_end
    x: np.ndarray  # (K, n) states on the grid, projected onto the manifold
    drift: np.ndarray  # (K,) distance of the solver's (dense-output) state from the manifold before projection
    status: str  # ok | breakdown | solver_failed | step_limited
    t_end: float
    reason: str = ""
    stats: dict = dc_field(default_factory=dict)


def output_grid(horizon: float, dt: float) -> np.ndarray:
    """t_k = k·dt, k = 0..round(horizon/dt) (the last point is the horizon itself)."""
    n = int(round(horizon / dt))
    return np.arange(n + 1) * dt if abs(n * dt - horizon) < 1e-9 * max(1.0, horizon) else np.append(
        np.arange(int(np.floor(horizon / dt)) + 1) * dt, horizon
    )


def _breakdown_reason(u_max: float, t: float) -> str:
    return f"|u| reached controller.u_max = {u_max:g} at t = {t:.6g} s"


def _reason(code: int, u_max: float, t_end: float, max_steps: int) -> str:
    if code == REASON_CAP0:
        return "|u(0)| ≥ controller.u_max"
    if code == REASON_NONFINITE0:
        return "initial state is non-finite"
    if code == REASON_CAP:
        return _breakdown_reason(u_max, t_end)
    if code == REASON_NONFINITE:
        return "state became non-finite"
    if code == REASON_TOO_SMALL:
        return f"Required step size is less than spacing between numbers (t = {t_end:.6g} s)."
    if code == REASON_MAX_STEPS:
        return f"step budget of {max_steps} accepted steps used up at t = {t_end:.6g} s"
    return ""


def simulate(loop: CompiledLoop, x0: np.ndarray, horizon: float, output_dt: float, solver: SolverSpec,
             u_max: float, progress: bool = False, label: str = "") -> SimResult:
    """Integrate ``loop`` from x0 over [0, horizon]; states on the output grid (pipeline.sim.integrate.simulate's
    contract). ``solver``: method, rtol, atol, max_step (and reproject_every for the chunked methods; max_steps
    optional, 0/None = none). DOP853/RK45/RK23 run compiled; Radau/BDF/LSODA through scipy's solve_ivp in chunks of
    ``solver.reproject_every`` seconds with a projection between chunks (rhs = a Python wrapper of the field kernel).
    """
    started = time.perf_counter()
    grid = output_grid(horizon, output_dt)
    if solver.method in COMPILED_METHODS:
        max_steps = int(getattr(solver, "max_steps", 0) or 0)
        x_out = np.empty((grid.size, loop.dim))
        drift_out = np.empty(grid.size)
        st = np.zeros(N_STATS)
        status, t_end, n = integrate(loop.fam, loop.p, x0, grid, solver.method, solver.rtol, solver.atol,
                                     solver.max_step, u_max, max_steps, x_out, drift_out, st)
        stats = {"nfev": int(st[STAT_NFEV]), "njev": 0, "nlu": 0, "steps": int(st[STAT_STEPS]),
                 "rejected": int(st[STAT_REJECTED]), "projection": "every step",
                 "step_drift_max": float(st[STAT_DRIFT_MAX])}
        res = SimResult(grid[:n].copy(), x_out[:n], drift_out[:n], STATUS_NAMES[status], t_end,
                        _reason(int(st[STAT_REASON]), u_max, t_end, max_steps), stats)
    else:
        res = _chunked(loop, x0, grid, solver, u_max)
    res.stats["wall_s"] = round(time.perf_counter() - started, 3)
    if progress:
        print(f"[{label}] {res.status} at t = {res.t_end:.6g} / {horizon:g} s ({res.stats['wall_s']:.3f} s wall)",
              file=sys.stderr)
    return res


class _PyLoop:
    """Python wrappers of the dispatch kernels for scipy's implicit methods (rows of (K, d) arrays for project/drift)."""

    def __init__(self, loop: CompiledLoop):
        self.fam, self.p, self.dim = int(loop.fam), np.ascontiguousarray(loop.p, dtype=np.float64), loop.dim
        self._u = np.empty(3)

    def rhs(self, t, x):
        dx = np.empty(self.dim)
        cl.field(self.fam, float(t), np.ascontiguousarray(x, dtype=np.float64), self.p, dx, self._u)
        return dx

    def unorm(self, t, x):
        dx = np.empty(self.dim)
        u = np.empty(3)
        cl.field(self.fam, float(t), np.ascontiguousarray(x, dtype=np.float64), self.p, dx, u)
        n = float(np.linalg.norm(u))
        return n if np.isfinite(n) else np.inf

    def project(self, x):
        x = np.array(x, dtype=np.float64, ndmin=2, order="C")
        for row in x:
            cl.project(self.fam, row, self.p)
        return x

    def drift(self, x):
        x = np.array(x, dtype=np.float64, ndmin=2, order="C")
        return np.array([cl.drift(self.fam, row, self.p) for row in x])


def _chunked(loop: CompiledLoop, x0, grid, solver, u_max) -> SimResult:
    """scipy solve_ivp in chunks of ``solver.reproject_every`` s, projected between chunks, the cap as a terminal
    event (pipeline.sim.integrate._chunked)."""
    pl = _PyLoop(loop)
    x = pl.project(np.asarray(x0, dtype=float))[0]
    if not np.all(np.isfinite(x)):
        return SimResult(grid[:1], x[None, :], np.zeros(1), "breakdown", 0.0, "initial state is non-finite",
                         {"nfev": 0})
    if pl.unorm(0.0, x) >= u_max:
        return SimResult(grid[:1], x[None, :], np.zeros(1), "breakdown", 0.0, "|u(0)| ≥ controller.u_max",
                         {"nfev": 1})
    per_chunk = max(1, int(round(solver.reproject_every / (grid[1] - grid[0])))) if len(grid) > 1 else 1
    bounds = list(range(0, len(grid) - 1, per_chunk)) + [len(grid) - 1]

    def cap(t, y):
        return u_max - pl.unorm(t, y)

    cap.terminal = True
    cap.direction = -1
    ts, xs, drifts = [grid[:1]], [x[None, :]], [np.zeros(1)]
    stats = {"nfev": 0, "njev": 0, "nlu": 0, "chunks": 0, "projection": f"every {solver.reproject_every:g} s",
             "step_drift_max": 0.0}
    status, reason, t_end = "ok", "", float(grid[-1])
    for i0, i1 in zip(bounds[:-1], bounds[1:]):
        sol = solve_ivp(pl.rhs, (grid[i0], grid[i1]), x, method=solver.method, t_eval=grid[i0 + 1: i1 + 1],
                        rtol=solver.rtol, atol=solver.atol, events=cap, max_step=solver.max_step)
        for key in ("nfev", "njev", "nlu"):
            stats[key] += int(getattr(sol, key))
        stats["chunks"] += 1
        if sol.y.shape[1]:
            ts.append(sol.t)
            xs.append(pl.project(sol.y.T))
            drifts.append(pl.drift(sol.y.T))
        if sol.status == -1:
            status, reason = "solver_failed", str(sol.message)
            t_end = float(sol.t[-1]) if sol.t.size else float(grid[i0])
            break
        if sol.status == 1:
            t_end = float(sol.t_events[0][0])
            status, reason = "breakdown", _breakdown_reason(u_max, t_end)
            break
        if not np.all(np.isfinite(sol.y[:, -1])):
            status, reason, t_end = "breakdown", "state became non-finite", float(grid[i1])
            break
        stats["step_drift_max"] = max(stats["step_drift_max"], float(pl.drift(sol.y[:, -1])[0]))
        x = pl.project(sol.y[:, -1])[0]
    t_all, x_all, d_all = np.concatenate(ts), np.concatenate(xs), np.concatenate(drifts)
    keep = t_all <= t_end + 1e-12
    return SimResult(t_all[keep], x_all[keep], d_all[keep], status, t_end, reason, stats)


# --- batch ---------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BatchSettings:
    """Settings of ``simulate_batch`` (the fields of pipeline.sim.batch.BatchSettings that apply, plus the method's).

    horizon T; u_max the control cap; tol the convergence threshold of the tracking error; method DOP853 | RK45 |
    RK23 (pipeline.sim.batch's "dopri5" is accepted as RK45); rtol/atol/max_step as for single runs; h_min: a step below
    it → the state is a breakdown (solver_failed; the law is singular there); max_steps: accepted-step budget per
    state (None/0 = none; exhausted → step_limited, counted not_converged); chunk: states per compiled call (a
    progress callback runs between calls); threads: numba threads (None = numba's default)."""

    horizon: float
    u_max: float = 1e6
    tol: float = 1e-3
    method: str = "DOP853"
    rtol: float = 1e-9
    atol: float = 1e-11
    max_step: float = np.inf
    h_min: float = 0.0
    max_steps: Optional[int] = None
    chunk: int = 512
    threads: Optional[int] = None


def simulate_batch(loop_or_P, x0: np.ndarray, settings, progress: Optional[Callable[[int], None]] = None,
                   fam: Optional[int] = None) -> dict[str, np.ndarray]:
    """Integrate every row of x0 (N, d) over [0, settings.horizon]; returns per-state summaries, arrays (N,) with the
    keys of pipeline.sim.batch.simulate_batch (outcome int8 codes of ``OUTCOMES``, t_end, t_breakdown, final_error,
    min_error, peak_u, t_first_below, t_settle, steps int32, step_limited bool) plus status (int8 status codes),
    nfev, rejected, step_drift_max.

    ``loop_or_P``: a CompiledLoop (its p (n_p,) shared by all states, or (N, n_p) per state), or a parameter array
    (N, n_p) with ``fam`` given. ``settings``: a BatchSettings (pipeline.sim.batch.BatchSettings is accepted too).
    Rules (pipeline.sim.batch): summaries at the accepted step times (t = 0 included) on the projected state; breakdown
    when |u| ≥ u_max or u non-finite at a step end (t_breakdown = the crossing located on the dense output; the error
    summaries are not updated past it, peak_u takes the step-end |u|), or the state turns non-finite, or the step
    size collapses; converged iff T is reached and the error is < tol from t_settle on at every step time up to T.
    ``progress(n)`` is called with the number of states finished after each chunk.
    """
    if isinstance(loop_or_P, CompiledLoop):
        fam, P = loop_or_P.fam, np.asarray(loop_or_P.p, dtype=np.float64)
    else:
        if fam is None:
            raise ValueError("simulate_batch: a parameter array needs fam=")
        P = np.asarray(loop_or_P, dtype=np.float64)
    x0 = np.ascontiguousarray(x0, dtype=np.float64)
    if x0.ndim != 2:
        raise ValueError(f"x0 has shape {x0.shape}; expected (N, d)")
    if isinstance(loop_or_P, CompiledLoop) and x0.shape[1] != loop_or_P.dim:
        raise ValueError(f"x0 has shape {x0.shape}; expected (N, {loop_or_P.dim})")
    N = x0.shape[0]
    P = np.ascontiguousarray(np.broadcast_to(P, (N, P.shape[-1])) if P.ndim == 1 else P)
    if P.shape[0] != N:
        raise ValueError(f"parameters have shape {P.shape}; expected (N={N}, n_p)")
    method = getattr(settings, "method", "DOP853")
    method = {"dopri5": "RK45", "rk4": None}.get(method, method)
    if method is None:
        raise ValueError("simulate_batch: the fixed-step rk4 method is not compiled; use DOP853 or RK45")
    tb = _method(method)
    max_steps = int(getattr(settings, "max_steps", None) or 0)
    chunk = int(getattr(settings, "chunk", 512) or 512)
    chunk = min(chunk, 4096)
    threads = getattr(settings, "threads", None)
    summ = np.empty((N, N_SUMMARY))
    rtol, max_step = _validated(settings.rtol, settings.atol, getattr(settings, "max_step", np.inf))
    args = (tb.arrays, tb.kind, tb.err_exp, _CONTROL, rtol, float(settings.atol), max_step,
            float(getattr(settings, "h_min", 0.0) or 0.0), float(settings.u_max), max_steps, float(settings.tol))
    old_threads = nb.get_num_threads()
    old_chunksize = nb.get_parallel_chunksize()
    try:
        if threads is not None:
            nb.set_num_threads(max(1, min(int(threads), nb.config.NUMBA_NUM_THREADS)))
        nb.set_parallel_chunksize(4)  # dynamic hand-out: a few stiff states must not stall one thread
        for start in range(0, N, chunk):
            stop = min(N, start + chunk)
            _batch_kernel(int(fam), P[start:stop], x0[start:stop], float(settings.horizon), *args, summ[start:stop])
            if progress is not None:
                progress(stop - start)
    finally:
        nb.set_parallel_chunksize(old_chunksize)
        nb.set_num_threads(old_threads)
    return {
        "outcome": summ[:, S_OUTCOME].astype(np.int8),
        "t_end": summ[:, S_T_END].copy(),
        "t_breakdown": summ[:, S_T_BREAKDOWN].copy(),
        "final_error": summ[:, S_FINAL_ERROR].copy(),
        "min_error": summ[:, S_MIN_ERROR].copy(),
        "peak_u": summ[:, S_PEAK_U].copy(),
        "t_first_below": summ[:, S_T_FIRST_BELOW].copy(),
        "t_settle": summ[:, S_T_SETTLE].copy(),
        "steps": summ[:, S_STEPS].astype(np.int32),
        "step_limited": summ[:, S_STEP_LIMITED].astype(bool),
        "status": summ[:, S_STATUS].astype(np.int8),
        "nfev": summ[:, S_NFEV].astype(np.int64),
        "rejected": summ[:, S_REJECTED].astype(np.int64),
        "step_drift_max": summ[:, S_DRIFT_MAX].copy(),
    }


def outcome_names(codes: np.ndarray) -> np.ndarray:
    return np.asarray(OUTCOMES, dtype=object)[np.asarray(codes, dtype=int)]
