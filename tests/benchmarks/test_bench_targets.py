"""The speed and memory targets of the compiled core (issue 14), each measured beside its baseline in the same run:
the pipeline before the compiled core, taken from git history (``baseline.py``). ``make bench`` prints every row as
measured / target (baseline). The machine is shared and has 2 cores: ratios hold, absolute times drift.

Where a baseline would take hours (basin studies at N = 10⁴ on the numpy batch), it is measured on a smaller N or T
and compared as throughput (state-seconds of simulated time per wall second); the row says so.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
import warnings

import numba as nb
import numpy as np
import pytest

from pipeline import families
from pipeline.control import closed_loop as cl
from pipeline.sim.batch import BatchSettings, simulate_batch

from ..conftest import REPO, spec_for
from .baseline import baseline

RUNS = [tuple(r.split("-", 1)) for r in (
    "s2_run1-agat_exact", "s2_run1-agat_printed", "s2_run2-agat_exact", "s2_run2-agat_printed",
    "lissajous_run1-agat_exact", "lissajous_run1-agat_printed", "lissajous_run2-agat_exact",
    "lissajous_run2-agat_printed", "so3_ic1-agat_lie", "so3_ic1-bullo_murray", "so3_ic2-agat_lie",
    "so3_ic2-bullo_murray", "so3_ic1_alt0p2-agat_lie", "so3_ic1_alt0p2-bullo_murray", "so3_ic2_alt0p2-agat_lie",
    "so3_ic2_alt0p2-bullo_murray")]
"""The 16 paper runs (conf/pipeline.yaml)."""


def row(benchmark, what: str, measured: float, target: float, unit: str, baseline_value=None, **more) -> None:
    benchmark.extra_info.update(what=what, measured=measured, target=target, unit=unit, baseline=baseline_value,
                                met=bool(measured <= target), **more)


def _spec(experiment, controller, *more):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return spec_for(f"experiment={experiment}", f"controller={controller}", *more)


# --------------------------------------------------------------------------------------------- one RHS call --
@nb.njit(cache=True)
def _field_loop(fam, x, p, n):
    dx, u = np.empty(x.shape[0]), np.empty(3)
    acc = 0.0
    for i in range(n):
        cl.field(fam, 1e-9 * i, x, p, dx, u)
        acc += dx[0]
    return acc


@pytest.mark.parametrize("experiment, controller, target_us", [("s2_run1", "agat_exact", 2.0),
                                                              ("so3_ic1", "agat_lie", 3.0),
                                                              ("lissajous_run2", "agat_exact", 5.0)])
def test_bench_rhs(benchmark, experiment, controller, target_us):
    """One closed-loop right-hand side at the run's initial state, as the integrator calls it (compiled, µs per call);
    the baseline is the numpy vector field called from Python."""
    spec = _spec(experiment, controller)
    fam = families.FAMILIES[spec.family]
    x0, _ = fam.initial_state(spec)
    loop = fam.build(spec)
    n = 200_000
    _field_loop(loop.fam, x0, loop.p, 10)
    benchmark.pedantic(_field_loop, args=(loop.fam, x0, loop.p, n), rounds=5, iterations=1)
    us = benchmark.stats.stats.min / n * 1e6
    dx, u = np.empty(loop.dim), np.empty(3)
    t0 = time.perf_counter()
    for _ in range(20000):
        cl.field(loop.fam, 0.0, x0, loop.p, dx, u)
    from_python = (time.perf_counter() - t0) / 20000 * 1e6
    base = baseline(f"""
spec = spec_for("experiment={experiment}", "controller={controller}")
fam = families.FAMILIES[spec.family]
x0, _ = fam.initial_state(spec)
f = fam.vector_field(spec)
f(0.0, x0)
t0 = time.perf_counter(); [f(0.0, x0) for _ in range(300)]
emit(us=(time.perf_counter() - t0) / 300 * 1e6)
""")["us"]
    row(benchmark, f"one closed-loop RHS, {spec.family}", us, target_us, "µs", base, us_from_python=from_python,
        speedup=base / us)


# ------------------------------------------------------------------------------------------------ paper runs --
@pytest.fixture(scope="module")
def baseline_runs():
    """Solver wall time of each of the 16 paper runs on the baseline (one process; ≈ 100 s)."""
    runs = json.dumps(RUNS)
    return baseline(f"""
out = {{}}
for e, c in {runs}:
    spec = spec_for(f"experiment={{e}}", f"controller={{c}}")
    out[f"{{e}}-{{c}}"] = families.run(spec).result.stats["wall_s"]
emit(**out)
""")


@pytest.mark.parametrize("run_id, target_s", [("s2_run2-agat_exact", 0.5), ("lissajous_run2-agat_exact", 0.3)])
def test_bench_whole_run(benchmark, baseline_runs, run_id, target_s):
    """A whole paper run, warm (rtol 1e-10, 1 ms output grid, to its end), through families.run."""
    spec = _spec(*run_id.split("-", 1))
    families.run(spec)
    res = benchmark.pedantic(families.run, args=(spec,), rounds=3, iterations=1).result
    row(benchmark, f"{run_id} whole run, warm", benchmark.stats.stats.min, target_s, "s", baseline_runs[run_id],
        solver_s=res.stats["wall_s"], steps=res.stats["steps"], status=res.status)


def test_bench_all_paper_runs(benchmark, baseline_runs):
    """Solver time of the 16 paper runs together (the integrator's own wall time, SimResult.stats['wall_s'])."""
    specs = [_spec(e, c) for e, c in RUNS]
    for s in specs[:1]:
        families.run(s)

    def solve():
        return sum(families.run(s).result.stats["wall_s"] for s in specs)

    solver = benchmark.pedantic(solve, rounds=1, iterations=1)
    row(benchmark, "all 16 paper runs, solver time together", solver, 3.0, "s", float(sum(baseline_runs.values())),
        wall_with_observables_s=benchmark.stats.stats.min)


# ----------------------------------------------------------------------------------------------- compilation --
def _fresh_process(cache_dir: str) -> float:
    """Seconds a new process spends getting the kernels ready: the first short run of each family (compile or load
    from the cache, plus one run) minus a second, identical run in the same process (the run alone)."""
    code = ("import time, warnings; warnings.simplefilter('ignore')\n"
            "from tests.conftest import spec_for\nfrom pipeline import families\n"
            "specs = [spec_for(f'experiment={e}', f'controller={c}', 'horizon=0.01') for e, c in\n"
            "         [('s2_run1', 'agat_exact'), ('lissajous_run2', 'agat_exact'), ('so3_ic1', 'agat_lie')]]\n"
            "t0 = time.perf_counter()\nfor s in specs: families.run(s)\nfirst = time.perf_counter() - t0\n"
            "t0 = time.perf_counter()\nfor s in specs: families.run(s)\n"
            "print(first - (time.perf_counter() - t0))")
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    env.pop("AGAT_NUMBA_CACHE_AUTO", None)
    proc = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True, check=True)
    return float(proc.stdout.strip().splitlines()[-1])


def test_bench_compilation(benchmark):
    """A fresh clone compiles every kernel once into the on-disk cache; a later process loads them. Measured in a new
    process as the extra time of its first short run of each family over an identical second one (empty cache, then
    the warm cache it left)."""
    with tempfile.TemporaryDirectory(prefix="agat-numba-") as cache:
        cold = _fresh_process(cache)
        warm = benchmark.pedantic(_fresh_process, args=(cache,), rounds=3, iterations=1)
    row(benchmark, "kernel compilation: fresh clone (empty cache)", cold, 60.0, "s", None,
        later_process_s=benchmark.stats.stats.min, later_target_s=0.5,
        note="kernel time of a new process: first runs minus identical second runs")


# ------------------------------------------------------------------------------------------------ basin studies --
def _study(experiment, controller, n, horizon, u_max=None, seed=1):
    spec = _spec(experiment, controller, f"horizon={horizon}")
    fam = families.FAMILIES[spec.family]
    x0, _ = fam.basin_initial_states(spec, seed, n, 1.0)
    settings = BatchSettings(horizon=horizon, u_max=u_max or spec.controller.u_max, rtol=1e-8, atol=1e-10)
    loop = fam.build(spec)
    simulate_batch(loop, x0[:2], BatchSettings(horizon=0.01, rtol=1e-8, atol=1e-10))
    return lambda: simulate_batch(loop, x0, settings)


def _baseline_study(experiment, controller, n, horizon, u_max=None):
    cap = f", u_max={u_max!r}" if u_max else ""
    return baseline(f"""
from pipeline.sim.batch import BatchSettings, simulate_batch
spec = spec_for("experiment={experiment}", "controller={controller}", "horizon={horizon}")
fam = families.FAMILIES[spec.family]
x0, _ = fam.basin_initial_states(spec, 1, {n}, 1.0)
t0 = time.perf_counter()
simulate_batch(fam.batch_system(spec), x0, BatchSettings(horizon={horizon}, rtol=1e-8, atol=1e-10{cap}))
emit(s=time.perf_counter() - t0)
""")["s"]


def _throughput_row(benchmark, what, n, horizon, target, base_n, base_T, base_s, out):
    new = benchmark.stats.stats.min
    base_equiv = base_s * (n * horizon) / (base_n * base_T)
    row(benchmark, what, new, target, "s", base_equiv, states_per_s=n / new,
        baseline_measured=f"{base_n} states × {base_T:g} s in {base_s:.3g} s (scaled ×{n * horizon / (base_n * base_T):g})",
        median_steps=float(np.median(out["steps"])), step_limited=int(out["step_limited"].sum()),
        outcomes={k: int(np.sum(out["outcome"] == i)) for i, k in enumerate(("converged", "breakdown", "not_converged"))})


def test_bench_s2_bullo_murray_1e4(benchmark):
    out = benchmark.pedantic(_study("s2_run1", "bullo_murray", 10_000, 20.0), rounds=1, iterations=1)
    _throughput_row(benchmark, "S² bullo_murray, 10⁴ states × 20 s, 2 cores", 10_000, 20.0, 20.0, 1000, 2.0,
                    _baseline_study("s2_run1", "bullo_murray", 1000, 2.0), out)


@pytest.mark.parametrize("controller", ["agat_lie", "bullo_murray"])
def test_bench_so3_1e4(benchmark, controller):
    out = benchmark.pedantic(_study("so3_ic1", controller, 10_000, 60.0), rounds=1, iterations=1)
    _throughput_row(benchmark, f"SO(3) {controller}, 10⁴ states × 60 s", 10_000, 60.0, 60.0, 1000, 20.0,
                    _baseline_study("so3_ic1", controller, 1000, 20.0), out)


def test_bench_s2_agat_exact_1e4(benchmark):
    out = benchmark.pedantic(_study("s2_run1", "agat_exact", 10_000, 20.0, u_max=1e4), rounds=1, iterations=1)
    _throughput_row(benchmark, "S² agat_exact, 10⁴ states × 20 s at u_max = 10⁴", 10_000, 20.0, 180.0, 100, 20.0,
                    _baseline_study("s2_run1", "agat_exact", 100, 20.0, u_max=1e4), out)


def test_bench_cost_against_n(benchmark):
    """Wall time at N = 10⁴ over N = 10³ (S² bullo_murray, 20 s): linear cost gives 10."""
    small = _study("s2_run1", "bullo_murray", 1000, 20.0)
    t0 = time.perf_counter()
    small()
    t_small = time.perf_counter() - t0
    benchmark.pedantic(_study("s2_run1", "bullo_murray", 10_000, 20.0), rounds=1, iterations=1)
    ratio = benchmark.stats.stats.min / t_small
    row(benchmark, "cost against N, 10³ → 10⁴", ratio, 11.0, "×", None, t_1e3_s=t_small)


def test_bench_peak_memory_1e5(benchmark):
    """Peak resident memory (ru_maxrss) of a whole process — Python, numpy, numba and the compiled kernels included —
    that runs a 10⁵-state study (S² agat_exact, T = 0.01 s; the summaries are O(N), the integrator holds O(chunk)
    state); the process's peak before the study is recorded beside it."""
    code = ("import resource, warnings; warnings.simplefilter('ignore')\n"
            "from tests.conftest import spec_for\nfrom pipeline import families\n"
            "from pipeline.sim.batch import BatchSettings, simulate_batch\n"
            "spec = spec_for('experiment=s2_run1', 'controller=agat_exact', 'horizon=0.01')\n"
            "fam = families.FAMILIES['s2']\nloop = fam.build(spec)\n"
            "simulate_batch(loop, fam.basin_initial_states(spec, 1, 2, 1.0)[0], BatchSettings(horizon=0.01))\n"
            "before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
            "x0, _ = fam.basin_initial_states(spec, 1, 100000, 1.0)\n"
            "simulate_batch(loop, x0, BatchSettings(horizon=0.01, rtol=1e-8, atol=1e-10))\n"
            "print(before, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")

    def run():
        out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True)
        before, after = map(int, out.stdout.split()[-2:])
        return after / 1024, before / 1024

    mib, before = benchmark.pedantic(run, rounds=1, iterations=1)
    row(benchmark, "peak memory of a process running a 10⁵-state study", mib, 1024.0, "MiB", None,
        peak_before_study_mib=before)
