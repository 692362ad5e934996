"""Single-run integration: scipy ``solve_ivp`` in chunks, the state re-projected onto the manifold between chunks,
the control cap ``controller.u_max`` as a terminal event (status ``breakdown``), not an exception.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
from scipy.integrate import DOP853, RK23, RK45, solve_ivp
from scipy.optimize import brentq

from ..spec import SolverSpec


@dataclass(frozen=True)
class ClosedLoop:
    """A closed loop as the integrator sees it.

    rhs(t, x) → ẋ, shape ``(n,)``; control(t, x) → u with leading axes of x (``(..., n)`` → ``(..., k)``);
    project(x) → the nearest state on the manifold (used between steps/chunks and on the initial state);
    drift(x) → distance of x from the state manifold (max of the constraint violations), shape ``(...)``.
    """

    rhs: Callable[[float, np.ndarray], np.ndarray]
    control: Callable[[float, np.ndarray], np.ndarray]
    project: Callable[[np.ndarray], np.ndarray]
    drift: Callable[[np.ndarray], np.ndarray]


@dataclass
class SimResult:
    t: np.ndarray  # (K,) output grid up to t_end
    x: np.ndarray  # (K, n) states on the grid, projected onto the manifold
    drift: np.ndarray  # (K,) distance of the solver's (dense-output) state from the manifold before projection
    status: str  # ok | breakdown | solver_failed
    t_end: float
    reason: str = ""
    stats: dict = field(default_factory=dict)


def output_grid(horizon: float, dt: float) -> np.ndarray:
    """t_k = k·dt, k = 0..round(horizon/dt) (the last point is the horizon itself)."""
    n = int(round(horizon / dt))
    return np.arange(n + 1) * dt if abs(n * dt - horizon) < 1e-9 * max(1.0, horizon) else np.append(
        np.arange(int(np.floor(horizon / dt)) + 1) * dt, horizon
    )


def control_norm(loop: ClosedLoop, t: float, x: np.ndarray) -> float:
    u = loop.control(t, x)
    n = float(np.linalg.norm(u))
    return n if np.isfinite(n) else np.inf


STEPPERS = {"RK23": RK23, "RK45": RK45, "DOP853": DOP853}
"""Explicit Runge-Kutta methods: stepped one accepted step at a time and re-projected after each step."""


def simulate(
    loop: ClosedLoop,
    x0: np.ndarray,
    horizon: float,
    output_dt: float,
    solver: SolverSpec,
    u_max: float,
    progress: bool = False,
    label: str = "",
) -> SimResult:
    """Integrate ``loop`` from x0 over [0, horizon]; states are reported on the output grid.

    Explicit RK methods (RK23, RK45 = ode45, DOP853) are stepped one accepted step at a time: the grid points inside a
    step come from the step's dense output, then the state is projected back onto the manifold and the FSAL
    derivative refreshed (one extra rhs evaluation per step). Other methods (Radau, BDF, LSODA) run through
    ``solve_ivp`` in chunks of ``solver.reproject_every`` seconds with a projection between chunks. Either way the grid
    states are returned projected onto the manifold and ``drift`` holds their distance before projection (integration
    plus dense-output interpolation error); ``stats["step_drift_max"]`` is the largest distance at a step end.

    The run ends early with status ``breakdown`` when |u| reaches ``u_max`` (a terminal event located on the dense
    output; its time is t_end) or the state turns non-finite, and ``solver_failed`` when the solver gives up.
    """
    grid = output_grid(horizon, output_dt)
    x = loop.project(np.asarray(x0, dtype=float))
    if control_norm(loop, 0.0, x) >= u_max:
        return SimResult(grid[:1], x[None, :], np.zeros(1), "breakdown", 0.0, "|u(0)| ≥ controller.u_max",
                         {"nfev": 1})
    run = _stepped if solver.method in STEPPERS else _chunked
    ticker = _Progress(progress, label, horizon)
    result = run(loop, x, grid, solver, u_max, ticker)
    result.stats["wall_s"] = round(ticker.elapsed(), 3)
    return result


class _Progress:
    def __init__(self, enabled: bool, label: str, horizon: float):
        self.enabled, self.label, self.horizon = enabled, label, horizon
        self.started = self.last = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.started

    def __call__(self, t: float) -> None:
        now = time.perf_counter()
        if self.enabled and now - self.last > 2.0:
            print(f"[{self.label}] t = {t:6.2f} / {self.horizon:g} s  ({now - self.started:5.1f} s wall)",
                  file=sys.stderr)
            self.last = now


def _breakdown_reason(u_max: float, t: float) -> str:
    return f"|u| reached controller.u_max = {u_max:g} at t = {t:.6g} s"


def _stepped(loop, x, grid, solver, u_max, ticker):
    fun = loop.rhs
    stepper = STEPPERS[solver.method](fun, grid[0], x, grid[-1], rtol=solver.rtol, atol=solver.atol,
                                      max_step=solver.max_step)
    ts, xs, drifts = [grid[:1]], [x[None, :]], [np.zeros(1)]
    k = 1  # next grid index to fill
    nfev_extra, steps, step_drift = 0, 0, 0.0
    margin_prev = u_max - control_norm(loop, grid[0], x)
    status, reason, t_end = "ok", "", float(grid[-1])
    while stepper.status == "running":
        msg = stepper.step()
        steps += 1
        if stepper.status == "failed":
            status, reason, t_end = "solver_failed", str(msg), float(stepper.t)
            break
        t_old, t_new = stepper.t_old, stepper.t
        dense = stepper.dense_output()
        margin = u_max - control_norm(loop, t_new, stepper.y)
        if margin <= 0 or not np.isfinite(margin):
            if margin_prev > 0:
                t_end = brentq(lambda s: u_max - control_norm(loop, s, dense(s)), t_old, t_new, xtol=1e-12)
            else:
                t_end = t_old
            status, reason = "breakdown", _breakdown_reason(u_max, t_end)
            t_new = t_end
        k1 = int(np.searchsorted(grid, t_new, side="right"))
        if k1 > k:
            raw = dense(grid[k:k1]).T
            ts.append(grid[k:k1])
            xs.append(loop.project(raw))
            drifts.append(loop.drift(raw))
            k = k1
        if status != "ok":
            break
        if not np.all(np.isfinite(stepper.y)):
            status, reason, t_end = "breakdown", "state became non-finite", float(t_new)
            break
        step_drift = max(step_drift, float(loop.drift(stepper.y)))
        stepper.y = loop.project(stepper.y)
        stepper.f = fun(stepper.t, stepper.y)
        nfev_extra += 1
        margin_prev = margin
        ticker(t_new)
    stats = {"nfev": int(stepper.nfev) + nfev_extra, "njev": int(stepper.njev), "nlu": int(stepper.nlu),
             "steps": steps, "projection": "every step", "step_drift_max": step_drift}
    return SimResult(np.concatenate(ts), np.concatenate(xs), np.concatenate(drifts), status, float(t_end), reason, stats)


def _chunked(loop, x, grid, solver, u_max, ticker):
    per_chunk = max(1, int(round(solver.reproject_every / (grid[1] - grid[0])))) if len(grid) > 1 else 1
    bounds = list(range(0, len(grid) - 1, per_chunk)) + [len(grid) - 1]

    def cap(t, y):
        return u_max - control_norm(loop, t, y)

    cap.terminal = True
    cap.direction = -1
    ts, xs, drifts = [grid[:1]], [x[None, :]], [np.zeros(1)]
    stats = {"nfev": 0, "njev": 0, "nlu": 0, "chunks": 0, "projection": f"every {solver.reproject_every:g} s",
             "step_drift_max": 0.0}
    status, reason, t_end = "ok", "", float(grid[-1])
    for i0, i1 in zip(bounds[:-1], bounds[1:]):
        sol = solve_ivp(loop.rhs, (grid[i0], grid[i1]), x, method=solver.method, t_eval=grid[i0 + 1 : i1 + 1],
                        rtol=solver.rtol, atol=solver.atol, events=cap, max_step=solver.max_step)
        for key in ("nfev", "njev", "nlu"):
            stats[key] += int(getattr(sol, key))
        stats["chunks"] += 1
        if sol.y.shape[1]:
            ts.append(sol.t)
            xs.append(loop.project(sol.y.T))
            drifts.append(loop.drift(sol.y.T))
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
        stats["step_drift_max"] = max(stats["step_drift_max"], float(loop.drift(sol.y[:, -1])))
        x = loop.project(sol.y[:, -1])
        ticker(grid[i1])
    t_all, x_all, d_all = np.concatenate(ts), np.concatenate(xs), np.concatenate(drifts)
    keep = t_all <= t_end + 1e-12
    return SimResult(t_all[keep], x_all[keep], d_all[keep], status, t_end, reason, stats)
