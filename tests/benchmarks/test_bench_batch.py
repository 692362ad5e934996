"""Speed of the batched simulator (make bench). Figures go into the issue note; the targets are in issue 6.

Each benchmark runs once (pedantic, 1 round): the quantities are long-running and the 2-core machine is shared.
"""
import time
import tracemalloc

import numpy as np
import pytest

from pipeline.sim.batch import BatchSettings, simulate_batch
from pipeline.families import s2
from pipeline.sim.integrate import simulate
from pipeline.sim.sampling import s2_initial_states

from ..conftest import spec_for


def _x0(spec, n, seed=1):
    ref0, _ = s2.initial_state(spec)
    q, v = s2_initial_states(seed, n, 1.0)
    return np.concatenate([q, v, np.broadcast_to(ref0[6:12], (n, 6))], axis=1)


def _batch(controller, n, horizon, u_max=None):
    spec = spec_for("experiment=s2_run1", f"controller={controller}", f"horizon={horizon}")
    x0 = _x0(spec, n)
    settings = BatchSettings(horizon=horizon, rtol=1e-8, atol=1e-10, u_max=u_max or spec.controller.u_max)
    return lambda: simulate_batch(s2.build(spec), x0, settings)


def _record(benchmark, out, **info):
    steps = out["steps"]
    benchmark.extra_info.update(**info, states_per_s=info["n"] / benchmark.stats.stats.mean,
                                total_steps=int(steps.sum()), median_steps=float(np.median(steps)),
                                max_steps=int(steps.max()),
                                breakdown=int(np.sum(out["outcome"] == 1)), converged=int(np.sum(out["outcome"] == 0)))


@pytest.mark.parametrize("n,horizon", [(1000, 2.0), (10000, 2.0), (1000, 4.0)])
def test_bench_batch_agat_exact(benchmark, n, horizon):
    """agat_exact, N × T: cost against N (10³, 10⁴ at T = 2 s) and against T (2 s, 4 s at N = 10³)."""
    out = benchmark.pedantic(_batch("agat_exact", n, horizon), rounds=1, iterations=1)
    _record(benchmark, out, n=n, horizon=horizon)


@pytest.mark.parametrize("u_max", [1e4, 1e6])
def test_bench_batch_agat_exact_work_vs_cap(benchmark, u_max):
    """The work of the issue's target case, agat_exact over T = 20 s, on 100 states: accepted steps per trajectory at
    the configured cap u_max = 1e6 and at 1e4. Almost every trajectory ends in the lateral-momentum breakdown
    (|u| = L²/θ³, tests/test_claim_s2_run2_lateral_momentum.py) after spinning round the reference at ω = L/θ²; the
    spin to the cap θ_b = (L²/u_max)^{1/3} takes ≈ L/(2λθ_b²) rad, so the step count grows like u_max^{2/3}."""
    out = benchmark.pedantic(_batch("agat_exact", 100, 20.0, u_max=u_max), rounds=1, iterations=1)
    _record(benchmark, out, n=100, horizon=20.0, u_max=u_max)


@pytest.mark.parametrize("n,horizon", [(1000, 2.0), (10000, 2.0)])
def test_bench_batch_bullo_murray(benchmark, n, horizon):
    """bullo_murray (smooth, no early stops): the cost of the vectorised law at N = 10³ and 10⁴."""
    out = benchmark.pedantic(_batch("bullo_murray", n, horizon), rounds=1, iterations=1)
    _record(benchmark, out, n=n, horizon=horizon)


def test_bench_single_run_loop(benchmark):
    """The single-run solve_ivp (DOP853, rtol 1e-10) path looped over 5 of the same states, agat_exact, T = 2 s: the
    per-state cost that the batch speed-up is measured against."""
    spec = spec_for("experiment=s2_run1", "controller=agat_exact", "horizon=2.0")
    x0 = _x0(spec, 5)
    loop = s2.build(spec)

    def run():
        for row in x0:
            simulate(loop, row, spec.horizon, 0.01, spec.solver, spec.controller.u_max)

    benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info.update(n=5, seconds_per_state=benchmark.stats.stats.mean / 5)


def test_bench_peak_memory_1e5_states(benchmark):
    """Peak traced memory of a 10⁵-state study (tracemalloc; the summaries are O(N) and the law's temporaries are
    bounded by the chunk size, so the peak does not depend on the horizon — measured at T = 0.01 s)."""
    spec = spec_for("experiment=s2_run1", "controller=agat_exact", "horizon=0.01")
    x0 = _x0(spec, 100_000)

    def run():
        tracemalloc.start()
        simulate_batch(s2.build(spec), x0, BatchSettings(horizon=0.01, rtol=1e-8, atol=1e-10))
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        return peak

    peak = benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info.update(peak_mib=peak / 2**20)
    assert peak < 2**30


@pytest.mark.parametrize("controller", ["agat_lie", "bullo_murray"])
def test_bench_batch_so3(benchmark, controller):
    """SO(3) basin case: 10³ Haar-sampled states × 20 s (so3_ic1 reference and gains, nearest-rotation projection)."""
    from pipeline.families import so3

    spec = spec_for("experiment=so3_ic1", f"controller={controller}", "horizon=20.0")
    x0, _ = so3.basin_initial_states(spec, 1, 1000, 1.0)
    settings = BatchSettings(horizon=20.0, rtol=1e-8, atol=1e-10, u_max=spec.controller.u_max)
    out = benchmark.pedantic(lambda: simulate_batch(so3.build(spec), x0, settings), rounds=1, iterations=1)
    _record(benchmark, out, n=1000, horizon=20.0)
