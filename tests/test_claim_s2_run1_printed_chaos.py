"""Finding (S² run 1, `printed`): after ≈ 5 s the run is chaotic — its late tracking errors depend on the solver
tolerance, so they are not results. Checked: the same run at rtol 1e-8, 1e-10, 1e-12 (atol 100× smaller) gives errors
at 10 s that differ by more than 0.1 rad, while they agree to 1e-6 rad at 2 s; the predictability twin
(``families.run``: the run again at a 100× tighter tolerance) parts by 1e-3 rad between 3 and 9 s, and that
``t_predictable`` is what metrics.json records. A non-chaotic run (s2_run2-agat_printed, 20 s) has none."""
from dataclasses import replace

import numpy as np

from pipeline import families
from pipeline.analysis.run_metrics import run_metrics

from .conftest import spec_for


def _error_at(spec, rtol, when):
    run = families.run(replace(spec, solver=replace(spec.solver, rtol=rtol, atol=rtol / 100)), twin=False)
    return float(np.interp(when, run.result.t, run.columns["error"]))


def test_late_errors_depend_on_the_tolerance_and_t_predictable_marks_it():
    spec = spec_for("experiment=s2_run1", "controller=agat_printed")
    at10 = [_error_at(spec, r, 10.0) for r in (1e-8, 1e-10, 1e-12)]
    at2 = [_error_at(spec, r, 2.0) for r in (1e-8, 1e-10, 1e-12)]
    assert max(at10) - min(at10) > 0.1, at10
    assert max(at2) - min(at2) < 1e-6, at2
    run = families.run(spec)
    rec = run_metrics(run.columns, run.result.status, run.result.t_end, "h", run.result.effort())
    assert 3.0 < rec["t_predictable"] < 9.0, rec["t_predictable"]


def test_a_regular_run_is_predictable_throughout():
    spec = spec_for("experiment=s2_run2", "controller=agat_printed")
    run = families.run(spec)
    rec = run_metrics(run.columns, run.result.status, run.result.t_end, "h", run.result.effort())
    assert run.result.status == "ok" and rec["t_predictable"] is None
    assert np.nanmax(np.abs(run.columns["error"] - run.columns["error_twin"])) < 1e-6
