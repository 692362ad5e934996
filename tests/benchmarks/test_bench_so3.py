"""Benchmark: one full SO(3) run (so3_ic1-agat_lie, T = 20 s, DOP853 rtol 1e-10, 1 ms grid), simulation only."""
from __future__ import annotations

from ..conftest import compose_plain

from pipeline.stages.config import run_spec
from pipeline.families import so3 as fam
from pipeline.sim.integrate import simulate


def test_bench_so3_ic1_agat_lie(benchmark):
    """Wall time of simulate() for so3_ic1-agat_lie; the run must end ok."""
    spec = run_spec(compose_plain(["experiment=so3_ic1", "controller=agat_lie"]))
    x0, _ = fam.initial_state(spec)
    loop = fam.build(spec)
    res = benchmark.pedantic(simulate, args=(loop, x0, spec.horizon, spec.output_dt, spec.solver,
                                             spec.controller.u_max), rounds=5, iterations=1)
    assert res.status == "ok"
