"""Metrics of a run (pipeline.analysis) on closed-form signals."""
import numpy as np

from pipeline.analysis.run_metrics import METRIC_KEYS, error_at, run_metrics, settling_time, trapezoid


def test_settling_time_of_an_exponential_is_log_1000():
    """e^{−t} stays below 1e-3 from t = ln 1000 on: t_settle is the first grid point after it."""
    t = np.linspace(0, 20, 20001)
    ts = settling_time(t, np.exp(-t), "ok")
    assert np.log(1000) <= ts <= np.log(1000) + 1e-3


def test_settling_time_is_none_if_error_returns_or_run_broke_down():
    t = np.linspace(0, 10, 1001)
    e = np.exp(-t)
    e[-1] = 1.0
    assert settling_time(t, e, "ok") is None
    assert settling_time(t, np.exp(-t), "breakdown") is None


def test_effort_integrals_match_closed_forms():
    """∫₀² 1 dt = 2, ∫₀² t² dt = 8/3 (trapezoid on 2001 points, error ≤ 1e-6)."""
    t = np.linspace(0, 2, 2001)
    assert abs(trapezoid(np.ones_like(t), t) - 2) < 1e-12
    assert abs(trapezoid(t**2, t) - 8 / 3) < 1e-6


def test_metrics_record_has_exactly_the_convention_keys_and_nulls_past_t_end():
    t = np.linspace(0, 5, 501)
    cols = {"t": t, "error": np.exp(-t), "u_norm": 1 + t, "drift": np.zeros_like(t),
            "lyapunov": np.r_[np.linspace(1, 0, 500), 0.25]}
    rec = run_metrics(cols, "breakdown", 5.0, "abc")
    assert tuple(rec) == METRIC_KEYS
    assert rec["error_t10"] is None and rec["error_t20"] is None
    assert abs(rec["error_t2"] - np.exp(-2)) < 1e-4
    assert rec["u_peak"] == 6.0
    assert abs(rec["u_l2sq"] - (6**3 - 1) / 3) < 1e-3  # ∫₀⁵ (1+t)² dt
    assert abs(rec["lyapunov_max_increase"] - 0.25) < 1e-12
    assert error_at(t, cols["error"], 6.0, 5.0) is None
