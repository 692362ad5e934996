"""Speed of the batched simulator (make bench). Figures go into the issue note; the targets are in issue 6.

Each benchmark runs once (pedantic, 1 round): the quantities are long-running and the 2-core machine is shared.
"""
import time
import tracemalloc

import numpy as np
import pytest

from pipeline.batch import BatchSettings, simulate_batch
from pipeline.families import s2
from pipeline.integrate import simulate
from pipeline.sampling import s2_initial_states

from ..conftest import spec_for


def _x0(spec, n, seed=1):
    ref0, _ = s2.initial_state(spec)
    q, v = s2_initial_states(seed, n, 1.0)
    return np.concatenate([q, v, np.broadcast_to(ref0[6:12], (n, 6))], axis=1)


def _batch(controller, n, horizon):
    spec = spec_for("experiment=s2_run1", f"controller={controller}", f"horizon={horizon}")
    x0 = _x0(spec, n)
    return lambda: simulate_batch(s2.batch_system(spec), x0, BatchSettings(horizon=horizon, rtol=1e-8, atol=1e-10))


@pytest.mark.parametrize("n,horizon", [(100, 2.0), (1000, 2.0), (100, 4.0)])
def test_bench_batch_agat_exact(benchmark, n, horizon):
    """agat_exact, N × T (cost vs N at T = 2 s, and vs T at N = 100)."""
    out = benchmark.pedantic(_batch("agat_exact", n, horizon), rounds=1, iterations=1)
    benchmark.extra_info.update(n=n, horizon=horizon, states_per_s=n / benchmark.stats.stats.mean,
                                total_steps=int(out["steps"].sum()))


@pytest.mark.parametrize("n,horizon", [(1000, 2.0), (10000, 2.0)])
def test_bench_batch_bullo_murray(benchmark, n, horizon):
    """bullo_murray (smooth, no early stops): the cost of the vectorised law at N = 10³ and 10⁴."""
    out = benchmark.pedantic(_batch("bullo_murray", n, horizon), rounds=1, iterations=1)
    benchmark.extra_info.update(n=n, horizon=horizon, states_per_s=n / benchmark.stats.stats.mean,
                                total_steps=int(out["steps"].sum()))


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
        simulate_batch(s2.batch_system(spec), x0, BatchSettings(horizon=0.01, rtol=1e-8, atol=1e-10))
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        return peak

    peak = benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info.update(peak_mib=peak / 2**20)
    assert peak < 2**30
