"""REPORT.md pieces: a basin study's verdict line states the counts and the Wilson interval of its summary."""
from pipeline.analysis.basin import summarise
from pipeline.stages.report import basin_verdict


def test_basin_verdict_reports_counts_interval_and_step_limited_rows():
    rec = summarise([0, 0, 1, 2, 2], [1.0, 2.0, float("inf"), 3.0, 4.0], [float("nan")] * 5,
                    [False, False, False, True, False])
    line = basin_verdict("s2_basin", "agat_exact", rec)
    lo, hi = rec["fractions"]["converged"]["wilson95"]
    assert "converged from 2 of 5" in line and f"[{lo:.4g}, {hi:.4g}]" in line
    assert "breakdown 1, step_limited 1, not converged within the horizon 1" in line
