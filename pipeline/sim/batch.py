r"""Batched simulation of N initial states at once (library, no I/O) on arrays ``(N, d)``: explicit Runge–Kutta
with projection back onto the state manifold after every accepted step, per-trajectory stopping, and
per-trajectory summaries only (memory O(N)).

Two steppers (``BatchSettings.method``):

- ``dopri5`` (default): Dormand–Prince 5(4) with a step size *per trajectory* (each row has its own t and h; a
  rejected row retries with a smaller h while the others go on). Needed because the AGAT laws are stiff near their
  singular set (|u| spikes of 10⁴–10⁵ on runs that do not break down): a fixed step that is fine for most rows is
  wrong for those, and changes their outcome class (tests/test_batch.py shows it). FSAL: the last stage at the
  unprojected new state is reused as the first of the next step (the projection moves it by the drift, ~1e-12).
- ``rk4``: classical RK4 with the fixed step ``dt``, projected after every step.

A family provides a ``BatchSystem`` built from the *same* vector field as its single-run ``ClosedLoop``
(``Family.vector_field``: the law functions broadcast over the leading axis, so there is one copy of the math).

Per-trajectory rules, at the accepted step times t_k of that trajectory (for ``rk4``: t_k = k h, h = horizon/K,
K = ceil(horizon/dt)):

- ``breakdown``: |u(t_k)| ≥ u_max or non-finite (the law is singular there), or the state turns non-finite during
  the step from t_k (then t_breakdown = t_{k+1}). The trajectory is frozen from then on (never stepped again), so a
  singular trajectory never reaches the arrays of the others — each step works on a compacted copy of the survivors.
- ``converged``: no breakdown, T reached, and the error settles: there is a step time t_settle from which the
  tracking error is < ``tol`` at every step time up to the horizon T (inclusive) — "by T and stays", made precise,
  and the same rule as the single-run metric ``t_settle`` (``analysis.settling_time``). An error that dips below
  ``tol`` and comes back, then settles, counts as converged.
- ``not_converged``: neither.

Summaries kept per trajectory (arrays ``(N,)``): outcome code, t_end, t_breakdown (NaN if none), final_error,
min_error, peak_u (max |u| over the step times reached; inf when the law was singular), t_first_below (t*, NaN if
never), t_settle (first time after which the error stays < tol, NaN if it does not end below tol), steps,
step_limited (stopped by ``max_steps`` before T: then not_converged, because "stays" was not established).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from ..geometry.linalg import dot

OUTCOMES = ("converged", "breakdown", "not_converged")
CONVERGED, BREAKDOWN, NOT_CONVERGED = range(3)


@dataclass(frozen=True)
class BatchSystem:
    """A closed loop as the batch integrator sees it.

    vector_field(t, x) → (ẋ, u): states ``(n, d)`` → derivatives ``(n, d)`` and controls ``(n, k)``;
    project(x) → nearest state on the manifold, ``(n, d)``; error(t, x) → tracking error ``(n,)`` (t a number or ``(n,)``).
    """

    vector_field: Callable[[float, np.ndarray], tuple[np.ndarray, np.ndarray]]
    project: Callable[[np.ndarray], np.ndarray]
    error: Callable[[np.ndarray], np.ndarray]
    dim: int


@dataclass(frozen=True)
class BatchSettings:
    horizon: float
    dt: float = 0.005
    u_max: float = 1e6
    tol: float = 1e-3
    chunk: int = 20000  # states integrated together; bounds the temporaries of the law (memory O(chunk))
    method: str = "dopri5"  # dopri5 (adaptive per trajectory) | rk4 (fixed step dt)
    rtol: float = 1e-9
    atol: float = 1e-11
    h_min: float = 1e-9  # dopri5: a trajectory whose step would fall below this is a breakdown (law singular)
    max_steps: int | None = None  # dopri5: a trajectory still running after this many accepted steps is stopped and
    #                               flagged ``step_limited`` (counted as not_converged, reported separately)


def rk4_projected_step(system: BatchSystem, t: float, x: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One classical RK4 step followed by projection. Returns (x_next, u at (t, x), ẋ at (t, x))."""
    f = system.vector_field
    k1, u = f(t, x)
    k2, _ = f(t + 0.5 * h, x + 0.5 * h * k1)
    k3, _ = f(t + 0.5 * h, x + 0.5 * h * k2)
    k4, _ = f(t + h, x + h * k3)
    with np.errstate(invalid="ignore", over="ignore"):
        return system.project(x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)), u, k1


def _norm_or_inf(u: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", over="ignore"):
        n = np.sqrt(dot(u, u))
    return np.where(np.isfinite(n), n, np.inf)


def n_steps(settings: BatchSettings) -> int:
    return max(1, math.ceil(settings.horizon / settings.dt - 1e-9))


def simulate_batch(
    system: BatchSystem,
    x0: np.ndarray,
    settings: BatchSettings,
    progress: Optional[Callable[[int], None]] = None,
) -> dict[str, np.ndarray]:
    """Integrate every row of x0 ``(N, d)`` over [0, horizon]; returns the per-trajectory summaries (module docstring).

    ``progress(n)`` is called with the number of initial states finished after each chunk.
    """
    x0 = np.asarray(x0, dtype=float)
    if x0.ndim != 2 or x0.shape[1] != system.dim:
        raise ValueError(f"x0 has shape {x0.shape}; expected (N, {system.dim})")
    N = x0.shape[0]
    out = {
        "outcome": np.full(N, NOT_CONVERGED, dtype=np.int8),
        "t_end": np.full(N, settings.horizon),
        "t_breakdown": np.full(N, np.nan),
        "final_error": np.full(N, np.nan),
        "min_error": np.full(N, np.inf),
        "peak_u": np.zeros(N),
        "t_first_below": np.full(N, np.nan),
        "t_settle": np.full(N, np.nan),
        "steps": np.zeros(N, dtype=np.int32),
        "step_limited": np.zeros(N, dtype=bool),
    }
    for start in range(0, N, settings.chunk):
        sl = slice(start, min(N, start + settings.chunk))
        _run_chunk(system, x0[sl], settings, {k: v[sl] for k, v in out.items()})
        if progress is not None:
            progress(sl.stop - sl.start)
    return out


def _run_chunk(system, x0, s: BatchSettings, out) -> None:
    if s.method == "dopri5":
        _run_chunk_dopri5(system, x0, s, out)
    elif s.method == "rk4":
        _run_chunk_fixed(system, x0, s, out)
    else:
        raise ValueError(f"BatchSettings.method = {s.method!r}: expected dopri5 or rk4")


class _Tracker:
    """Error/effort bookkeeping at accepted step times (rows of one chunk)."""

    def __init__(self, n: int, out: dict, tol: float):
        self.out, self.tol = out, tol
        self.below_since = np.full(n, np.nan)  # start of the current stretch below tol (for t_settle)

    def record(self, idx, t, err, un, steps=None):
        out = self.out
        below = err < self.tol
        fb = out["t_first_below"][idx]
        newly = below & np.isnan(fb)
        out["t_first_below"][idx[newly]] = np.broadcast_to(t, idx.shape)[newly]
        bs = self.below_since[idx]
        start = below & np.isnan(bs)
        self.below_since[idx[start]] = np.broadcast_to(t, idx.shape)[start]
        self.below_since[idx[~below]] = np.nan
        out["min_error"][idx] = np.minimum(out["min_error"][idx], np.where(np.isnan(err), np.inf, err))
        out["final_error"][idx] = err
        out["peak_u"][idx] = np.maximum(out["peak_u"][idx], un)
        if steps is not None:
            out["steps"][idx] = steps

    def breakdown(self, idx, t):
        self.out["outcome"][idx] = BREAKDOWN
        self.out["t_breakdown"][idx] = t
        self.out["t_end"][idx] = t

    def finish(self):
        out = self.out
        alive = out["outcome"] != BREAKDOWN
        conv = alive & ~np.isnan(self.below_since) & ~out["step_limited"].astype(bool)
        out["outcome"][conv] = CONVERGED
        out["t_settle"][alive] = self.below_since[alive]


def _initial(system, x0, out):
    with np.errstate(invalid="ignore"):
        x = system.project(x0)
    idx = np.flatnonzero(np.isfinite(x).all(axis=1))  # a non-finite initial state is a breakdown at t = 0
    bad0 = np.setdiff1d(np.arange(x0.shape[0]), idx)
    out["outcome"][bad0], out["t_breakdown"][bad0], out["t_end"][bad0], out["peak_u"][bad0] = BREAKDOWN, 0.0, 0.0, np.inf
    return x[idx], idx


# Dormand–Prince 5(4) tableau (the one of scipy's RK45 / MATLAB's ode45)
_DP_C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1])
_DP_A = [
    [],
    [1 / 5],
    [3 / 40, 9 / 40],
    [44 / 45, -56 / 15, 32 / 9],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
]
_DP_B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0])
_DP_E = np.array([71 / 57600, 0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])  # b − b̂


def _run_chunk_dopri5(system, x0, s: BatchSettings, out) -> None:
    """Per-trajectory adaptive Dormand–Prince 5(4) with projection after every accepted step."""
    f = system.vector_field
    T = s.horizon
    x, idx = _initial(system, x0, out)
    tr = _Tracker(x0.shape[0], out, s.tol)
    if idx.size == 0:
        tr.finish()
        return
    k1, u = f(0.0, x)
    un = _norm_or_inf(u)
    tr.record(idx, 0.0, system.error(0.0, x), un, 0)
    bad = ~(un < s.u_max)
    tr.breakdown(idx[bad], 0.0)
    keep = ~bad
    idx, x, k1 = idx[keep], x[keep], k1[keep]
    t = np.zeros(idx.size)
    h = np.full(idx.size, min(1e-3, T))
    steps = np.zeros(idx.size, dtype=np.int32)
    while idx.size:
        hh = np.minimum(h, T - t)
        H = hh[:, None]
        ks = [k1]
        with np.errstate(invalid="ignore", over="ignore"):
            for i in range(1, 7):
                xi = x + H * sum(a * kj for a, kj in zip(_DP_A[i], ks) if a != 0)
                ki, ui = f(t + _DP_C[i] * hh, xi)
                ks.append(ki)
            y = x + H * sum(b * kj for b, kj in zip(_DP_B, ks) if b != 0)
            e = H * sum(c * kj for c, kj in zip(_DP_E, ks))
            scale = s.atol + s.rtol * np.maximum(np.abs(x), np.abs(y))
            en = np.sqrt(np.mean((e / scale) ** 2, axis=1))
        finite = np.isfinite(y).all(axis=1) & np.isfinite(en)
        acc = finite & (en <= 1.0)
        # step-size update (standard controller, safety 0.9, factors in [0.2, 5]); non-finite → quarter step
        with np.errstate(divide="ignore", invalid="ignore"):
            fac = np.where(finite, np.clip(0.9 * np.where(en > 0, en, 1e-10) ** -0.2, 0.2, 5.0), 0.25)
        fac = np.where(acc, fac, np.minimum(fac, 1.0))
        h_new = hh * fac
        # accepted rows: project, FSAL, bookkeeping, stopping
        ai = np.flatnonzero(acc)
        if ai.size:
            xa = system.project(y[ai])
            t[ai] += hh[ai]
            steps[ai] += 1
            x[ai] = xa
            k1[ai] = ks[6][ai]
            una = _norm_or_inf(ui[ai])
            tr.record(idx[ai], t[ai], system.error(t[ai], xa), una, steps[ai])
        stop = np.zeros(idx.size, dtype=bool)
        if ai.size:
            broke_a = ~(una < s.u_max)
            tr.breakdown(idx[ai[broke_a]], t[ai[broke_a]])
            stop[ai[broke_a]] = True
            stop[ai[~broke_a]] = t[ai[~broke_a]] >= T * (1 - 1e-12)
        if s.max_steps is not None:
            lim = ~stop & (steps >= s.max_steps)
            out["step_limited"][idx[lim]] = True
            out["t_end"][idx[lim]] = t[lim]  # "stays until T" is not established: not converged (finish)
            stop |= lim
        tiny = ~acc & (h_new < s.h_min)
        tr.breakdown(idx[tiny], t[tiny])
        stop |= tiny
        keep = ~stop
        idx, x, k1, t, h, steps = idx[keep], x[keep], k1[keep], t[keep], h_new[keep], steps[keep]
    tr.finish()


def _run_chunk_fixed(system: BatchSystem, x0: np.ndarray, s: BatchSettings, out: dict[str, np.ndarray]) -> None:
    """Fill the views ``out[...]`` for one chunk with the fixed step (see ``simulate_batch``)."""
    K = n_steps(s)
    h = s.horizon / K
    x, idx = _initial(system, x0, out)
    tr = _Tracker(x0.shape[0], out, s.tol)
    for k in range(K + 1):
        if idx.size == 0:
            break
        t = k * h
        if k < K:
            x_next, u, _ = rk4_projected_step(system, t, x, h)
        else:  # at the horizon: only u and the error are needed
            u = system.vector_field(t, x)[1]
        un = _norm_or_inf(u)
        tr.record(idx, t, system.error(t, x), un, k)
        broke = ~(un < s.u_max)
        if k < K:
            broke |= ~np.isfinite(x_next).all(axis=1)
            t_b = np.where(un < s.u_max, t + h, t)
        else:
            t_b = np.full(idx.size, t)
        if broke.any():
            tr.breakdown(idx[broke], t_b[broke])
        keep = ~broke
        idx = idx[keep]
        if k < K:
            x = x_next[keep]
    tr.finish()


def outcome_names(codes: np.ndarray) -> np.ndarray:
    return np.asarray(OUTCOMES, dtype=object)[np.asarray(codes, dtype=int)]
