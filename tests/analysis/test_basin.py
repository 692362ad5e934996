"""Basin-study summaries: the Wilson score interval and the outcome fractions."""
import numpy as np
import pytest

from pipeline.analysis.basin import Z95, summarise, wilson_interval


@pytest.mark.parametrize("n", [1, 8, 40, 10000])
def test_wilson_at_zero_successes_has_closed_form(n):
    """k = 0: the Wilson interval is [0, z²/(n + z²)] exactly (the lower bound is 0, not a rounding residue)."""
    lo, hi = wilson_interval(0, n)
    assert lo == 0.0
    assert hi == pytest.approx(Z95**2 / (n + Z95**2), rel=1e-12)
    assert wilson_interval(n, n) == (pytest.approx(1 - hi, rel=1e-12), 1.0)


def test_wilson_is_symmetric_and_contains_the_estimate():
    """wilson(k, n) = 1 − reversed wilson(n − k, n), and k/n lies inside, for every k at n = 37."""
    n = 37
    for k in range(n + 1):
        lo, hi = wilson_interval(k, n)
        lo2, hi2 = wilson_interval(n - k, n)
        assert lo == pytest.approx(1 - hi2, abs=1e-12) and hi == pytest.approx(1 - lo2, abs=1e-12)
        assert lo <= k / n <= hi


def test_summary_fractions_sum_to_one_and_ignore_infinite_peaks():
    """Counts per class sum to n; |u| quantiles use the finite peaks only."""
    out = summarise(np.array([0, 1, 1, 2]), np.array([1.0, np.inf, 5.0, 3.0]), np.array([np.nan, 0.1, 0.2, np.nan]),
                    np.array([False, False, False, True]))
    assert sum(v["count"] for v in out["fractions"].values()) == 4
    assert out["fractions"]["breakdown"]["fraction"] == 0.5
    assert out["peak_u_quantiles"]["q50"] == 3.0 and out["step_limited"] == 1


def test_wilson_matches_the_score_interval_formula_and_n0():
    """Independent check of the library call: the Wilson bounds are the roots p of (k/n − p)² = z² p(1 − p)/n (the
    score test at level 95 %), i.e. centre ± half with centre = (k/n + z²/2n)/(1 + z²/n); n = 0 gives (nan, nan)."""
    for n in (1, 5, 37, 1000):
        for k in sorted({0, 1, n // 3, n // 2, n - 1, n}):
            lo, hi = wilson_interval(k, n)
            p, z2 = k / n, Z95**2
            denom = 1 + z2 / n
            centre = (p + z2 / (2 * n)) / denom
            half = Z95 * np.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
            assert lo == pytest.approx(max(0.0, centre - half), abs=1e-12)
            assert hi == pytest.approx(min(1.0, centre + half), abs=1e-12)
            for bound in (lo, hi):
                if 0 < bound < 1:
                    assert (p - bound) ** 2 == pytest.approx(z2 * bound * (1 - bound) / n, rel=1e-9, abs=1e-15)
    assert all(np.isnan(wilson_interval(0, 0)))


def test_mechanism_counts_reach_the_summary_and_the_report(tmp_path):
    """A table with a mechanism column: study_summary counts each mechanism per law over the breakdown rows, and the
    report's basin section prints those counts."""
    import pandas as pd
    from pipeline.analysis.basin import MECHANISMS, study_summary
    from pipeline.stages.report import basin_section
    table = pd.DataFrame({"part": "basin", "law": "agat_exact", "kp": 1.0, "f_diss": -1.0,
                          "outcome": ["breakdown", "breakdown", "breakdown", "converged"],
                          "mechanism": ["fold", "fold", "cap", ""], "peak_u": [1e4, 1e4, 1e4, 3.0],
                          "t_breakdown": [0.1, 0.2, 0.3, float("nan")], "step_limited": False})
    per_law, _ = study_summary(table)
    assert per_law["agat_exact"]["breakdown_mechanisms"] == {"fold": 2, "gain_falling": 0, "nondifferentiable": 0,
                                                              "cap": 1}
    assert set(per_law["agat_exact"]["breakdown_mechanisms"]) == set(MECHANISMS)
    text = "\n".join(basin_section("lissajous_basin", {"n": 4, "laws": per_law}, tmp_path / "none", tmp_path))
    assert "agat_exact: fold 2, gain_falling 0, nondifferentiable 0, cap 1" in text
