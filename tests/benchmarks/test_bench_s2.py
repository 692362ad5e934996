"""Benchmarks (run with `make bench`): one closed-loop RHS evaluation and a whole s2_run1 simulation.

Target: one S² run at the default tolerances ≤ 2 s on the 2-core machine.
"""
import numpy as np

from pipeline.families import s2

from ..conftest import spec_for
from pipeline import families


def test_bench_s2_rhs(benchmark):
    spec = spec_for("experiment=s2_run1", "controller=agat_exact")
    x0, _ = s2.initial_state(spec)
    loop = s2.build(spec)
    out = benchmark(loop.rhs, 0.0, x0)
    assert np.all(np.isfinite(out))


def test_bench_s2_run1_exact(benchmark):
    spec = spec_for("experiment=s2_run1", "controller=agat_exact")
    res = benchmark.pedantic(families.run, args=(spec,), rounds=3, iterations=1).result
    assert res.status in ("ok", "breakdown")


def test_bench_s2_run1_printed(benchmark):
    spec = spec_for("experiment=s2_run1", "controller=agat_printed")
    res = benchmark.pedantic(families.run, args=(spec,), rounds=1, iterations=1).result
    assert res.t_end > 0


def test_bench_s2_run2_printed(benchmark):
    spec = spec_for("experiment=s2_run2", "controller=agat_printed")
    res = benchmark.pedantic(families.run, args=(spec,), rounds=3, iterations=1).result
    assert res.status == "ok"
