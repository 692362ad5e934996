r"""Compiled explicit Runge–Kutta integration of a closed loop (issue 14), with the state projected onto the manifold
after every accepted step. One stepping core (``_solve``) serves single runs (states on an output grid) and basin
batches (per-state summaries in a ``numba.prange`` loop, every state with its own step size).

Methods: DOP853 (default), RK45 (Dormand–Prince 5(4) = MATLAB's ode45), RK23. Their tableaus and dense-output
coefficients are read from scipy's classes at import (``scipy.integrate._ivp.rk.DOP853/RK45/RK23``: A, B, C, E or
E3/E5, P or D, A_EXTRA, C_EXTRA) and passed to the kernels as arrays; the step-size control is scipy's
(``RungeKutta._step_impl``: error norm, SAFETY, MIN_FACTOR, MAX_FACTOR, max_step, min_step = 10·spacing(t)) and so
is the initial step (``common.select_initial_step``), so the accepted-step sequence is scipy's up to rounding.

Per accepted step, in this order (the semantics of scipy's stepping loop as the single-run path used it before the compiled core):

1. cap: u at the step end (t_new, y_new) — the last stage, before projection. If |u| ≥ u_max or u is non-finite,
   the crossing of |u| = u_max is located on the step's dense output by Brent's method (scipy's brentq, xtol 1e-12,
   rtol 4·eps) → status ``breakdown``, t_end = the crossing; the end state is the dense output at t_end
   (projected), the step is redone from (t_old, y_old) with h = t_end − t_old for the effort norms (below), and
   u_peak ← u_max (the event is |u(t_end)| = u_max);
2. grid points in (t_old, t_end]: raw states from the dense output → ``drift`` (distance from the manifold), then
   projected → the reported states;
3. a non-finite step-end state → ``breakdown`` at t_new (the effort norms stop at t_old; no end state);
4. effort norms: ∫|u|² dt += h Σ_i b_i |u_i|², ∫|u| dt += h Σ_i b_i |u_i| (|u_i| at the step's stages, b_i its RK
   weights); u_peak ← max(u_peak, |u(t_new, y_new)|) and, when a stage |u| exceeds both step ends and u_peak (an
   interior maximum), the maximum of |u| on the step's dense output (golden-section search to 1e-12 s);
5. step_drift_max ← max(step_drift_max, drift(y_new)); y ← project(y_new); f ← field(t_new, y) (the FSAL
   derivative refreshed at the projected state, counted in nfev; its |u| is stage 0 of the next step);
6. max_steps > 0 accepted steps before the horizon → ``step_limited``.

The effort norms are the quadrature states q̇ = (|u|², |u|), q(0) = 0, integrated with the state by the same RK
method on the same steps — exactly, since q does not enter the field: q_new = q + h Σ b_i g(t + c_i h, Y_i). They are
left out of the error norm and of the projection, so the accepted-step sequence is the one without them (scipy's),
and they are independent of the output grid. Their accuracy is the method's order on the state's steps (on the
partial last step of a cap breakdown too: there |u| ≤ u_max by the event's definition, stage values above it —
Brent's tolerance, a law singular at the event — count as u_max).

|u(0)| ≥ u_max (or non-finite) at the projected initial state, or a non-finite initial state → ``breakdown`` at t = 0.
A step size below max(10·spacing(t), h_min) → ``solver_failed`` (scipy's "required step size is less than spacing
between numbers"; h_min = 0 for single runs).

Status codes: OK = 0 (ok), BREAKDOWN = 1 (breakdown), SOLVER_FAILED = 2 (solver_failed), STEP_LIMITED = 3
(step_limited); ``STATUS_NAMES[code]`` is the name.

Statistics (``stats_out``, float64 of length ``N_STATS``): [STAT_NFEV] rhs evaluations (every ``field`` call:
stages, initial-step probe, FSAL refresh, DOP853's three extra dense-output stages — made only on steps that need
the dense output, where scipy's stepping loop makes them on every step —, and the cap root finder),
[STAT_STEPS] accepted steps, [STAT_REJECTED] rejected step attempts, [STAT_DRIFT_MAX] largest drift at a step end
before projection, [STAT_REASON] a ``REASON_*`` code, and the run's effort norms over [0, t_end]: [STAT_U_PEAK]
max |u| over t = 0, the accepted step ends, the interior maxima of the steps and the event point, [STAT_U_L2SQ] ∫|u|² dt, [STAT_U_L1] ∫|u| dt; and
[STAT_DRIFT_END] the drift of the end state before projection.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numba as nb
import numpy as np
from scipy.integrate._ivp import rk as _scipy_rk

from ..control import closed_loop as cl

# --- codes ---------------------------------------------------------------------------------------------------------
OK, BREAKDOWN, SOLVER_FAILED, STEP_LIMITED = 0, 1, 2, 3
STATUS_NAMES = ("ok", "breakdown", "solver_failed", "step_limited")

REASON_NONE, REASON_CAP0, REASON_NONFINITE0, REASON_CAP, REASON_NONFINITE, REASON_TOO_SMALL, REASON_MAX_STEPS = range(7)

(STAT_NFEV, STAT_STEPS, STAT_REJECTED, STAT_DRIFT_MAX, STAT_REASON, STAT_U_PEAK, STAT_U_L2SQ, STAT_U_L1,
 STAT_DRIFT_END) = range(9)
N_STATS = 9

DOP853, RK45, RK23 = 0, 1, 2
METHOD_CODES = {"DOP853": DOP853, "RK45": RK45, "RK23": RK23}
COMPILED_METHODS = tuple(METHOD_CODES)
"""Methods run by the compiled kernels; the others (Radau, BDF, LSODA) go through scipy's solve_ivp in chunks."""

# batch summaries: one float64 row per state (split into typed arrays by ``simulate_batch``)
OUTCOMES = ("converged", "breakdown", "not_converged")
CONVERGED, BREAKDOWN_OUTCOME, NOT_CONVERGED = range(3)
(S_OUTCOME, S_STATUS, S_T_END, S_T_BREAKDOWN, S_FINAL_ERROR, S_MIN_ERROR, S_PEAK_U, S_T_FIRST_BELOW, S_T_SETTLE,
 S_STEPS, S_STEP_LIMITED, S_BELOW_SINCE, S_NFEV, S_REJECTED, S_DRIFT_MAX) = range(15)
S_GAIN_MIN, S_GAIN_END, S_BETA_END = 15, 16, 17  # the family's monitors (closed_loop.monitors): the law gain's min over
N_SUMMARY = 18                                   # the step times and its value at t_end, β at t_end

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
def _rk_step(fam, p, t, y, h, A, B, C, n_stages, K, y_new, ytmp, u, g):
    """scipy ``rk_step``: K[0] = f(t, y) on entry; stages into K[1..s-1], y_new, K[s] = f(t + h, y_new);
    u = u(t + h, y_new); g[s] = |u| at stage s = 1..s-1 (g[0], |u(t, y)|, is the caller's)."""
    n = y.shape[0]
    for s in range(1, n_stages):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * A[s, j]
            ytmp[i] = y[i] + acc * h
        cl.field(fam, t + C[s] * h, ytmp, p, K[s], u)
        g[s] = _unorm(u)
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


_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_PEAK_XTOL = 1e-12  # s: golden-section search for an interior maximum of |u| on a step, to this width


@nb.njit(cache=True)
def _unorm_dense(fam, p, tau, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u):
    """|u(τ, dense(τ))|."""
    _dense_eval(kind, tau, t_old, h, y_old, F, n_f, ytmp)
    cl.field(fam, tau, ytmp, p, dxtmp, u)
    return _unorm(u)


@nb.njit(cache=True)
def _peak_in_step(fam, p, a, b, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u, stats):
    """max |u| on the step's dense output over [a, b] by golden-section search (an interior maximum of a smooth |u|,
    unimodal on the step), to _PEAK_XTOL; returns the largest value evaluated."""
    x1 = b - _GOLDEN * (b - a)
    x2 = a + _GOLDEN * (b - a)
    f1 = _unorm_dense(fam, p, x1, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u)
    f2 = _unorm_dense(fam, p, x2, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u)
    stats[STAT_NFEV] += 2
    best = max(f1, f2)
    for _ in range(200):
        if b - a <= _PEAK_XTOL * max(1.0, abs(b)):
            break
        if f1 >= f2:
            b = x2
            x2 = x1
            f2 = f1
            x1 = b - _GOLDEN * (b - a)
            f1 = _unorm_dense(fam, p, x1, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u)
            best = max(best, f1)
        else:
            a = x1
            x1 = x2
            f1 = f2
            x2 = a + _GOLDEN * (b - a)
            f2 = _unorm_dense(fam, p, x2, kind, t_old, h, y_old, F, n_f, ytmp, dxtmp, u)
            best = max(best, f2)
        stats[STAT_NFEV] += 1
    return best


@nb.njit(cache=True)
def _effort_step(B, g, n_stages, h, cap, stats):
    """Adds one step's effort quadratures h Σ_i b_i |u_i|² and h Σ_i b_i |u_i| (|u_i| = g[i] at the stages) to
    stats[STAT_U_L2SQ], stats[STAT_U_L1]: the step's own RK weights, i.e. the quadrature states q̇ = (|u|², |u|)
    integrated with the state by the same method (exactly: q does not enter the field). Stage values above ``cap``
    are taken as cap (the partial step up to the cap event, on which |u| ≤ u_max by the event's definition)."""
    a2 = 0.0
    a1 = 0.0
    for j in range(n_stages):
        v = g[j]
        if not (v <= cap):
            v = cap
        a2 += B[j] * v * v
        a1 += B[j] * v
    stats[STAT_U_L2SQ] += h * a2
    stats[STAT_U_L1] += h * a1


@nb.njit(cache=True)
def _record_monitors(summ, gb):
    """The monitors (g, β) at a recorded state: S_GAIN_END ← g, S_BETA_END ← β, S_GAIN_MIN ← min (a NaN gain does not
    lower a finite min)."""
    g = gb[0]
    summ[S_GAIN_END] = g
    summ[S_BETA_END] = gb[1]
    if np.isnan(summ[S_GAIN_MIN]) or g < summ[S_GAIN_MIN]:
        summ[S_GAIN_MIN] = g


@nb.njit(cache=True)
def _record(summ, t, err, un, tol, steps, gb):
    """Batch bookkeeping at a step time (pipeline.sim.batch._Tracker.record); gb: the monitors (gain, β) there."""
    _record_monitors(summ, gb)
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
           max_steps, x_out, drift_out, x_end, stats, tol, summ):
    """The stepping core for one initial state (module docstring). Grid output into x_out/drift_out (grid[0] = t0;
    a grid of length 1 gives no output beyond t0), the projected state at t_end into x_end (d,) (NaN when there is
    none: a non-finite state); the batch summaries into ``summ`` when it has length N_SUMMARY.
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
    u0 = np.empty(3)  # u at (t, y): the FSAL refresh's control (stage 0 of the next step)
    g = np.empty(n_stages)  # |u| at the stages of the current step
    n_grid = grid.shape[0]
    track = summ.shape[0] == N_SUMMARY  # a runtime test, not a literal: one compiled _solve for both uses
    for j in range(N_STATS):
        stats[j] = 0.0
    for i in range(n):
        x_end[i] = np.nan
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
        summ[S_GAIN_MIN] = np.nan
        summ[S_GAIN_END] = np.nan
        summ[S_BETA_END] = np.nan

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
        stats[STAT_U_PEAK] = np.inf
        if track:
            summ[S_PEAK_U] = np.inf
    else:
        for i in range(n):
            x_end[i] = y[i]
        cl.field(fam, t, y, p, K[0], u)
        stats[STAT_NFEV] += 1
        un = _unorm(u)
        g[0] = un
        stats[STAT_U_PEAK] = un
        if track:
            _record(summ, t, cl.error(fam, t, y, p), un, tol, steps, cl.monitors(fam, t, y, p))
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
            _rk_step(fam, p, t, y, h, A, B, C, n_stages, K, y_new, ytmp, u, g)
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
            # the state at the event (dense output, as the grid rows) and the effort up to it: the step redone from
            # (t_old, y) with h = t_cut − t_old, its stage |u| capped at u_max; |u(t_end)| = u_max is the peak
            _dense_eval(kind, t_cut, t_old, h, y, F, n_f, x_end)
            stats[STAT_DRIFT_END] = cl.drift(fam, x_end, p)
            cl.project(fam, x_end, p)
            if t_cut > t_old:
                _rk_step(fam, p, t_old, y, t_cut - t_old, A, B, C, n_stages, K, y_new, ytmp, u, g)
                stats[STAT_NFEV] += n_stages
                _effort_step(B, g, n_stages, t_cut - t_old, u_max, stats)
            if u_max > stats[STAT_U_PEAK]:
                stats[STAT_U_PEAK] = u_max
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
                summ[S_PEAK_U] = stats[STAT_U_PEAK]
                summ[S_STEPS] = steps
                _dense_eval(kind, t_cut, t_old, h, y, F, n_f, ytmp)  # the state at the cap crossing
                cl.project(fam, ytmp, p)
                _record_monitors(summ, cl.monitors(fam, t_cut, ytmp, p))
            break
        if not _all_finite(y_new):  # the effort norms stop at t_old, the last finite state; no end state
            status, reason, t_end = BREAKDOWN, REASON_NONFINITE, t
            stats[STAT_U_PEAK] = np.inf
            for i in range(n):
                x_end[i] = np.nan
            if track:
                summ[S_PEAK_U] = np.inf
                summ[S_STEPS] = steps
            break
        _effort_step(B, g, n_stages, h, np.inf, stats)
        if un > stats[STAT_U_PEAK]:
            stats[STAT_U_PEAK] = un
        g_in = 0.0  # the largest stage |u| inside the step: above both ends, |u| has an interior maximum to locate
        for j in range(1, n_stages):
            if g[j] > g_in:
                g_in = g[j]
        if g_in > stats[STAT_U_PEAK] and g_in > un and g_in > g[0] and np.isfinite(g_in):
            if n_f == 0:
                n_f = _dense_prepare(fam, p, kind, t_old, h, y, y_new, K, A_ex, C_ex, P, D, n_stages, F, ytmp, u)
                if kind == 0:
                    stats[STAT_NFEV] += A_ex.shape[0]
            pk = _peak_in_step(fam, p, t_old, t, kind, t_old, h, y, F, n_f, ytmp, dxtmp, u, stats)
            if pk > stats[STAT_U_PEAK]:
                stats[STAT_U_PEAK] = pk
        dr = cl.drift(fam, y_new, p)
        if dr > stats[STAT_DRIFT_MAX]:
            stats[STAT_DRIFT_MAX] = dr
        stats[STAT_DRIFT_END] = dr
        cl.project(fam, y_new, p)
        for i in range(n):
            y[i] = y_new[i]
            x_end[i] = y_new[i]
        cl.field(fam, t, y, p, K[0], u0)  # FSAL refresh at the projected state; its |u| is stage 0 of the next step
        g[0] = _unorm(u0)
        stats[STAT_NFEV] += 1
        if track:
            _record(summ, t, cl.error(fam, t, y, p), un, tol, steps, cl.monitors(fam, t, y, p))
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
        summ[S_PEAK_U] = stats[STAT_U_PEAK]  # the single run's u_peak (interior maxima of the steps, u_max at the cap)
        summ[S_NFEV] = stats[STAT_NFEV]
        summ[S_REJECTED] = stats[STAT_REJECTED]
        summ[S_DRIFT_MAX] = stats[STAT_DRIFT_MAX]
    return status, t_end, k


@nb.njit(cache=True)
def _integrate_kernel(fam, p, x0, grid, tab, kind, err_exp, ctrl, rtol, atol, max_step, h_fixed, u_max, max_steps,
                      x_out, drift_out, x_end, stats_out):
    no_summary = np.empty(0)
    return _solve(fam, p, x0, grid[grid.shape[0] - 1], grid, tab, kind, err_exp, ctrl, rtol, atol, max_step, 0.0,
                  h_fixed, u_max, max_steps, x_out, drift_out, x_end, stats_out, 0.0, no_summary)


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
        x_end = np.empty(d)
        stats = np.empty(N_STATS)
        row = np.empty(N_SUMMARY)
        _solve(fam, p, x0, horizon, grid, tab_i, kind, err_exp, ctrl_i, rtol, atol, max_step, h_min, 0.0, u_max,
               max_steps, x_out, drift_out, x_end, stats, tol, row)
        summ[i, :] = row


# --- Python API ----------------------------------------------------------------------------------------------------
def _method(method) -> Tableau:
    if isinstance(method, (int, np.integer)):
        method = COMPILED_METHODS[int(method)]
    if method not in TABLEAUS:
        raise ValueError(f"compiled integrator: method {method!r} is not one of {COMPILED_METHODS}")
    return TABLEAUS[method]


def integrate(fam, p, x0, grid, method, rtol, atol, max_step, u_max, max_steps, x_out, drift_out, stats_out,
              h_fixed: float = 0.0, x_end=None):
    """One run of family ``fam`` (parameters ``p``) from x0 over [grid[0], grid[-1]] (compiled; module docstring).

    Writes the projected states on the grid into ``x_out`` (len(grid), d), their drift before projection into
    ``drift_out`` (len(grid),) (drift_out[0] = 0: x0 is projected), statistics and effort norms into ``stats_out``
    (N_STATS,), and (if given) the projected state at t_end into ``x_end`` (d,) (NaN if the state became non-finite;
    its drift is stats_out[STAT_DRIFT_END]).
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
    if x_end is None:
        x_end = np.empty(x0.size)
    for name, arr, shape in (("x_out", x_out, (grid.size, x0.size)), ("drift_out", drift_out, (grid.size,)),
                             ("x_end", x_end, (x0.size,)), ("stats_out", stats_out, (N_STATS,))):
        if not (isinstance(arr, np.ndarray) and arr.dtype == np.float64 and arr.flags.c_contiguous
                and arr.shape == shape):
            raise ValueError(f"integrate: {name} must be a C-contiguous float64 array of shape {shape}")
    rtol, max_step = _validated(rtol, atol, max_step)
    status, t_end, n_filled = _integrate_kernel(
        int(fam), np.ascontiguousarray(p, dtype=np.float64), x0, grid, tb.arrays, tb.kind, tb.err_exp, _CONTROL,
        rtol, float(atol), max_step, float(h_fixed), float(u_max), int(max_steps), x_out, drift_out, x_end, stats_out)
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
