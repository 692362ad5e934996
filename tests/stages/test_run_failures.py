"""The metrics of a run that ended early (solver_failed, breakdown) are computed up to where it ended. (That such a
run ends with a status, not an exception, is tested on the integrator: tests/sim/test_rk.py.)"""
import numpy as np

from pipeline.analysis.run_metrics import run_metrics

def test_metrics_of_a_failed_run_stop_at_t_end():
    t = np.linspace(0, 1, 101)
    cols = {"t": t, "error": np.ones_like(t), "u_norm": np.ones_like(t), "drift": np.zeros_like(t),
            "lyapunov": np.zeros_like(t)}
    rec = run_metrics(cols, "solver_failed", 1.0, "h", {"u_peak": 1.0, "u_l2sq": 1.0, "u_l1": 1.0})
    assert rec["status"] == "solver_failed" and rec["error_t1"] == 1.0 and rec["error_t2"] is None
    assert rec["t_settle"] is None
