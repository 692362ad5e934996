"""Metrics of one run from its trajectory columns (pure functions; DESIGN "Conventions" fixes the keys)."""
from __future__ import annotations

from typing import Mapping

import numpy as np

METRIC_KEYS = (
    "status", "t_end", "error_t1", "error_t2", "error_t5", "error_t10", "error_t20", "t_settle",
    "u_peak", "u_l2sq", "u_l1", "drift_max", "lyapunov_max_increase", "t_predictable", "config_hash",
)
ERROR_TIMES = (1, 2, 5, 10, 20)
SETTLE_THRESHOLD = 1e-3
PREDICTABLE_TOL = 1e-3
"""A run is predictable up to the first time its tracking error and its tighter-tolerance twin's differ by more."""


def error_at(t: np.ndarray, error: np.ndarray, when: float, t_end: float) -> float | None:
    """Tracking error at time ``when`` (linear interpolation on the grid); None past t_end."""
    if when > t_end + 1e-9 or t.size == 0 or when > t[-1] + 1e-9:
        return None
    return float(np.interp(when, t, error))


def settling_time(t: np.ndarray, error: np.ndarray, status: str, threshold: float = SETTLE_THRESHOLD) -> float | None:
    """First grid time after which the error stays below ``threshold`` until the horizon.

    None if it never does, or if the run did not reach the horizon (a run that broke down has no "stays").
    """
    if status != "ok" or t.size == 0:
        return None
    above = np.flatnonzero(~(error < threshold))
    if above.size == 0:
        return float(t[0])
    last = above[-1]
    return None if last == t.size - 1 else float(t[last + 1])


def divergence_time(t: np.ndarray, error: np.ndarray, twin: np.ndarray, t_end: float,
                      tol: float = PREDICTABLE_TOL) -> float | None:
    """The first grid time at which |error − error_twin| > tol, or where one of the two is defined and the other not
    (one run ended, the other goes on); None when the two agree up to t_end (the run is reproducible throughout)."""
    error, twin = np.asarray(error, dtype=float), np.asarray(twin, dtype=float)
    both = np.isfinite(error) & np.isfinite(twin)
    parted = np.where(both, np.abs(error - twin) > tol, np.isfinite(error) != np.isfinite(twin))
    idx = np.flatnonzero(parted & (t <= t_end + 1e-12))
    return float(t[idx[0]]) if idx.size else None


def predictable_until(rec: dict) -> float | None:
    """``t_predictable`` of a metrics record when it limits the run (key present, a number, before t_end), else None.

    Metrics at later times are not reproducible (the run at a 100× tighter tolerance differs by more than 1e-3 rad
    after t_predictable). A record without the key, or with None, is taken as predictable throughout."""
    t = rec.get("t_predictable")
    if t is None or rec.get("t_end") is None or t >= rec["t_end"]:
        return None
    return float(t)


def reproducible(rec: dict, key: str) -> bool:
    """False for a metric that depends on the run after ``t_predictable``: error_t{w} with w > t_predictable, and the
    whole-run quantities (t_settle, u_peak, u_l2sq, u_l1, lyapunov_max_increase, drift_max)."""
    t = predictable_until(rec)
    if t is None:
        return True
    if key.startswith("error_t"):
        return float(key[len("error_t"):]) <= t
    return key in ("status", "t_end", "config_hash", "t_predictable")


EFFORT_KEYS = ("u_peak", "u_l2sq", "u_l1")
"""The effort norms, integrated by the solver along the run up to t_end (``pipeline.sim``: SimResult.effort(),
meta.json's ``effort``): max |u| over the step points and t_end, ∫|u|² dt, ∫|u| dt — not from the output grid."""


def _number(value) -> float | None:
    return float(value) if value is not None and np.isfinite(float(value)) else None


def run_metrics(columns: Mapping[str, np.ndarray], status: str, t_end: float, config_hash: str,
                effort: Mapping[str, float | None]) -> dict:
    """The flat metrics record of one run (keys ``METRIC_KEYS``); ``effort``: {u_peak, u_l2sq, u_l1} of the run
    (EFFORT_KEYS; None or non-finite → None)."""
    t = np.asarray(columns["t"], dtype=float)
    err = np.asarray(columns["error"], dtype=float)
    lyap = np.asarray(columns["lyapunov"], dtype=float)
    steps = np.diff(lyap[np.isfinite(lyap)])
    rec = {
        "status": status,
        "t_end": float(t_end),
        **{f"error_t{w}": error_at(t, err, w, t_end) for w in ERROR_TIMES},
        "t_settle": settling_time(t, err, status),
        **{k: _number(effort[k]) for k in EFFORT_KEYS},
        "drift_max": float(np.nanmax(columns["drift"])) if len(t) else None,
        "lyapunov_max_increase": float(max(0.0, steps.max())) if steps.size else 0.0,
        "t_predictable": (divergence_time(t, err, columns["error_twin"], t_end) if "error_twin" in columns
                          else None),
        "config_hash": config_hash,
    }
    return {k: rec[k] for k in METRIC_KEYS}
