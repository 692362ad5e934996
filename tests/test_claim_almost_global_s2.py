"""Claim (thm11, section "AGAT on S²"): from the paper's two S² initial states the tracking error converges.

Verdict recorded here: the Theorem-1 law (agat_exact) breaks down (|u| reaches u_max) from the paper's first state
(and, in results/metrics.json, from the second at t ≈ 6.44 s), while the Bullo–Murray PD+FF law of Remark 4
converges from both. The basin study (pipeline.sweep) measures the fractions over sampled initial states.
"""
import pytest

from pipeline.batch import BatchSettings, outcome_names, simulate_batch
from pipeline.families import s2


@pytest.mark.parametrize("experiment,controllers", [("s2_run1", ("agat_exact", "bullo_murray")),
                                                    ("s2_run2", ("bullo_murray",))])
def test_paper_states_agat_exact_breaks_down_bullo_murray_converges(make_spec, experiment, controllers):
    """Batched, T = 20 s: agat_exact → breakdown; bullo_murray → converged (error < 1e-3 from its first dip to T).

    (agat_exact from s2_run2 also breaks down, at t ≈ 6.44 s in both paths, but only after ~40 000 accurate steps
    through |u| ~ 10⁵; it is left to the single-run metrics to keep this test short.)"""
    got = {}
    for ctrl in controllers:
        spec = make_spec(f"experiment={experiment}", f"controller={ctrl}")
        x0, _ = s2.initial_state(spec)
        out = simulate_batch(s2.batch_system(spec), x0[None], BatchSettings(horizon=20.0, rtol=1e-8, atol=1e-10))
        got[ctrl] = outcome_names(out["outcome"])[0]
    expected = {"agat_exact": "breakdown", "bullo_murray": "converged"}
    assert got == {c: expected[c] for c in controllers}
