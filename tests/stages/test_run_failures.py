"""A run whose state turns non-finite or whose solver gives up ends with a status, not an exception; the metrics
of such a run are still computed up to where it ended."""
import numpy as np

from pipeline.analysis.run_metrics import run_metrics
from pipeline.spec import SolverSpec
from pipeline.sim.integrate import ClosedLoop, simulate

SOLVER = SolverSpec("dop853", "DOP853", 1e-10, 1e-12, 0.5, 0.05)


def loop_with(rhs):
    return ClosedLoop(rhs=rhs, control=lambda t, x: np.zeros(np.shape(x)[:-1] + (1,)),
                      project=lambda x: x, drift=lambda x: np.zeros(np.shape(x)[:-1]))


def test_nan_right_hand_side_ends_the_run_as_solver_failed_at_the_time_it_appears():
    """ẋ = −x until t = 1, NaN afterwards: status solver_failed, t_end within one step of 1, grid up to t_end kept."""
    res = simulate(loop_with(lambda t, x: -x if t < 1.0 else np.full_like(x, np.nan)), np.ones(2), 3.0, 1e-3,
                   SOLVER, u_max=1.0)
    assert res.status == "solver_failed" and res.reason
    assert 0.9 < res.t_end <= 1.0 + 1e-6
    assert np.all(np.isfinite(res.x)) and res.t[-1] <= res.t_end
    np.testing.assert_allclose(res.x[:, 0], np.exp(-res.t), rtol=1e-8)


def test_state_that_overflows_to_inf_ends_the_run_with_a_status():
    """ẋ = x² from x(0) = 1 blows up at t = 1 (closed form x = 1/(1 − t)): the run stops before t = 1 with a status
    and the recorded part agrees with 1/(1 − t)."""
    res = simulate(loop_with(lambda t, x: x**2), np.ones(1), 2.0, 1e-3, SOLVER, u_max=1.0)
    assert res.status in ("solver_failed", "breakdown")
    assert res.t_end <= 1.0 + 1e-9
    keep = res.t < 0.99
    np.testing.assert_allclose(res.x[keep, 0], 1 / (1 - res.t[keep]), rtol=1e-6)


def test_metrics_of_a_failed_run_stop_at_t_end():
    t = np.linspace(0, 1, 101)
    cols = {"t": t, "error": np.ones_like(t), "u_norm": np.ones_like(t), "drift": np.zeros_like(t),
            "lyapunov": np.zeros_like(t)}
    rec = run_metrics(cols, "solver_failed", 1.0, "h")
    assert rec["status"] == "solver_failed" and rec["error_t1"] == 1.0 and rec["error_t2"] is None
    assert rec["t_settle"] is None
