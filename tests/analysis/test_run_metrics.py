"""Metrics of a run (pipeline.analysis) on closed-form signals."""
import numpy as np
import pytest

from pipeline.analysis.run_metrics import METRIC_KEYS, error_at, run_metrics, settling_time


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


def test_effort_norms_are_the_solvers_not_the_grids():
    """u_peak, u_l2sq, u_l1 are the run's (integrated by the solver up to t_end, tests/sim/test_effort.py), not
    sums over the u_norm column: a grid that misses the peak does not change them; a non-finite norm is None."""
    t = np.linspace(0, 1, 11)
    cols = {"t": t, "error": np.ones_like(t), "u_norm": np.ones_like(t), "drift": np.zeros_like(t),
            "lyapunov": np.zeros_like(t)}
    rec = run_metrics(cols, "breakdown", 1.0, "h", {"u_peak": 1e6, "u_l2sq": 2.5e9, "u_l1": 6.3e3})
    assert (rec["u_peak"], rec["u_l2sq"], rec["u_l1"]) == (1e6, 2.5e9, 6.3e3)
    rec = run_metrics(cols, "breakdown", 0.0, "h", {"u_peak": float("inf"), "u_l2sq": None, "u_l1": 0.0})
    assert (rec["u_peak"], rec["u_l2sq"], rec["u_l1"]) == (None, None, 0.0)


def test_metrics_record_has_exactly_the_convention_keys_and_nulls_past_t_end():
    t = np.linspace(0, 5, 501)
    cols = {"t": t, "error": np.exp(-t), "u_norm": 1 + t, "drift": np.zeros_like(t),
            "lyapunov": np.r_[np.linspace(1, 0, 500), 0.25]}
    rec = run_metrics(cols, "breakdown", 5.0, "abc", {"u_peak": 6.0, "u_l2sq": (6**3 - 1) / 3, "u_l1": 17.5})
    assert tuple(rec) == METRIC_KEYS
    assert rec["error_t10"] is None and rec["error_t20"] is None
    assert abs(rec["error_t2"] - np.exp(-2)) < 1e-4
    assert abs(rec["lyapunov_max_increase"] - 0.25) < 1e-12
    assert error_at(t, cols["error"], 6.0, 5.0) is None


def test_divergence_time_is_the_first_grid_time_the_twins_part():
    """|error − error_twin| > 1e-3 first at t = 0.3 (closed form: the twin departs linearly from t = 0.2 at slope
    0.0125, so the gap is 1.25e-4 at 0.21…, 1.25e-3 at 0.3); identical twins → None; a twin that ended earlier parts
    where it ended."""
    from pipeline.analysis.run_metrics import divergence_time

    t = np.round(np.arange(0, 1.0001, 0.1), 12)
    err = np.ones_like(t)
    twin = err + np.where(t > 0.2, 0.0125 * (t - 0.2), 0.0)  # departs at slope 0.0125: 1.25e-3 at 0.3
    assert divergence_time(t, err, twin, 1.0) == pytest.approx(0.3)
    assert divergence_time(t, err, err.copy(), 1.0) is None
    ended = err.copy()
    ended[t > 0.55] = np.nan
    assert divergence_time(t, err, ended, 1.0) == pytest.approx(0.6)
    assert divergence_time(t, err, ended, 0.5) is None  # the run itself ended before: nothing parted up to t_end


def test_metrics_after_t_predictable_are_marked_not_reproducible():
    """reproducible(): errors at times ≤ t_predictable and the status are; later errors and whole-run norms are not;
    a record without t_predictable (or with None) is reproducible throughout."""
    from pipeline.analysis.run_metrics import reproducible

    rec = {"t_end": 20.0, "t_predictable": 5.5}
    assert reproducible(rec, "error_t5") and reproducible(rec, "status")
    assert not reproducible(rec, "error_t10") and not reproducible(rec, "u_l2sq") and not reproducible(rec, "u_peak")
    assert all(reproducible({"t_end": 20.0, "t_predictable": None}, k) for k in ("error_t20", "u_l2sq"))
