"""Summaries of a basin study (pure functions): outcome fractions with Wilson intervals, |u| quantiles, and the
outcome class of one single-run trajectory by the batch rule."""
from __future__ import annotations

import math

import numpy as np

from ..sim.batch import OUTCOMES
from .run_metrics import settling_time

Z95 = 1.959963984540054  # standard normal 97.5 % quantile
U_QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95, 0.99)


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion k/n (95 % for the default z). (nan, nan) when n = 0."""
    if n <= 0:
        return (math.nan, math.nan)
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # at k = 0 (k = n) the bound is exactly 0 (1): centre = half there; do not let rounding say otherwise
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return (lo, hi)


def summarise(outcome: np.ndarray, peak_u: np.ndarray, t_breakdown: np.ndarray, step_limited: np.ndarray) -> dict:
    """{n, fractions: {class: {count, fraction, wilson95}}, peak_u_quantiles, t_breakdown_quantiles, step_limited}."""
    outcome = np.asarray(outcome)
    n = int(outcome.size)
    fr = {}
    for code, name in enumerate(OUTCOMES):
        k = int(np.sum(outcome == code))
        fr[name] = {"count": k, "fraction": k / n if n else math.nan, "wilson95": list(wilson_interval(k, n))}
    pu = np.asarray(peak_u, dtype=float)
    pu = pu[np.isfinite(pu)]
    tb = np.asarray(t_breakdown, dtype=float)
    tb = tb[np.isfinite(tb)]
    q = lambda a: {f"q{int(round(p * 100))}": float(np.quantile(a, p)) for p in U_QUANTILES} if a.size else {}
    return {"n": n, "fractions": fr, "peak_u_quantiles": q(pu), "t_breakdown_quantiles": q(tb),
            "step_limited": int(np.sum(step_limited))}


def classify_trajectory(t: np.ndarray, error: np.ndarray, status: str, tol: float = 1e-3) -> str:
    """The outcome class of one sampled trajectory by the same rule as ``simulate_batch`` (for the single-run path):
    converged iff the run reached T and the error settles below ``tol`` (``analysis.settling_time`` exists)."""
    if status != "ok":
        return "breakdown"
    return "converged" if settling_time(t, error, status, tol) is not None else "not_converged"
