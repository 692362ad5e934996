"""The predictability twin (``families.run``) has a step budget: a twin that crawls into a singular point of the law at
its tighter tolerance stops there (step_limited) instead of running without end, and its tracking error is NaN
beyond where it stopped."""
import numpy as np

from pipeline.families import TWIN_MIN_STEPS, TWIN_STEP_FACTOR, run

from ..conftest import spec_for


def test_twin_of_a_run_ending_at_a_singular_point_is_step_limited():
    """lissajous_run1_flip under agat_printed breaks down at t ≈ 1.05 s; its twin (100× tighter tolerances) would take
    millions of steps just before that point: it ends within its budget max(1e5, 50 × the run's steps)."""
    r = run(spec_for("experiment=lissajous_run1_flip", "controller=agat_printed"))
    assert r.result.status == "breakdown" and 1.0 < r.result.t_end < 1.1
    budget = max(TWIN_MIN_STEPS, TWIN_STEP_FACTOR * r.result.stats["steps"])
    assert r.twin.stats["steps"] <= budget
    assert r.twin.status in ("step_limited", "breakdown")
    k = int(np.searchsorted(r.result.t, r.twin.t_end, side="right"))
    assert np.all(np.isnan(r.columns["error_twin"][k:]))
