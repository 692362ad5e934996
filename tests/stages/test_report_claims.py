"""The Claims section of REPORT.md: each claim's verdict is computed from its inputs (change an input, the text
changes), step-limited basin rows are never "not converged", a run still falling is "converging", metrics after
t_predictable are marked not reproducible, and the section comes first in the generated report with links that
resolve."""
import copy
import json
import re
from pathlib import Path

import pytest

from pipeline.stages import report as R

REPO = Path(__file__).resolve().parents[2]
RESULTS = REPO / "results"
SNAPSHOT = Path(__file__).resolve().parent / "data" / "results_7f1f525"
"""The inputs of the claim functions under test: metrics.json and the basin summaries as they were committed at
7f1f525 (40 S² / 100 SO(3) states per law, the S² study with a step budget), frozen so that the expected verdicts
follow from these inputs and not from whatever `make reproduce` last wrote."""


@pytest.fixture(scope="module")
def metrics():
    return json.loads((SNAPSHOT / "metrics.json").read_text())


@pytest.fixture(scope="module")
def summaries():
    return {p.parent.name: json.loads(p.read_text()) for p in sorted((SNAPSHOT / "sweeps").glob("*/summary.json"))}


def test_effort_verdict_follows_the_numbers(metrics):
    text = R.claim_effort(metrics)
    assert "∫|u|² dt: `agat_lie` lower in 3 of 4 (not in so3_ic2_alt0p2" in text
    assert "peak |u|: `bullo_murray` lower in 4 of 4" in text and "no law wins on every norm" in text
    m = copy.deepcopy(metrics)
    for c in R.SO3_CASES:
        m[f"{c}-bullo_murray"]["u_l2sq"] = 0.5 * m[f"{c}-agat_lie"]["u_l2sq"]
    assert "∫|u|² dt: `bullo_murray` lower in 4 of 4" in R.claim_effort(m)
    for c in R.SO3_CASES:
        for key, _ in R.EFFORT_KEYS:
            m[f"{c}-agat_lie"][key] = 0.1 * m[f"{c}-bullo_murray"][key]
    assert "the proposed law is cheaper and more accurate in every case" in R.claim_effort(m)


def test_almost_global_verdict_follows_the_basin_fractions(summaries):
    text = R.claim_almost_global(summaries)
    assert "supported on SO(3) (`agat_lie` 100/100)" in text and "not supported on S² (`agat_exact` 0/40)" in text
    assert "27 step_limited rows undecided" in text and "not converged — " not in text.split("agat_printed")[0]
    s = copy.deepcopy(summaries)
    fr = s["so3_basin"]["laws"]["agat_lie"]["fractions"]
    fr["converged"]["count"], fr["breakdown"]["count"] = 60, 40
    fr["converged"]["wilson95"] = [0.5, 0.69]
    assert "not supported on SO(3) (`agat_lie` 60/100)" in R.claim_almost_global(s)


def test_almost_global_names_the_breakdown_mechanisms_where_recorded(summaries):
    """A study with per-row mechanisms (L) gets a sentence with the fold / gain_falling counts of each law and a link
    to its where-on-L figure; a study without them gets none."""
    s = copy.deepcopy(summaries)
    assert "at the fold of d1E itself" not in R.claim_almost_global(s)
    s["s2_basin"]["laws"]["agat_exact"]["breakdown_mechanisms"] = {"fold": 3, "gain_falling": 11,
                                                                    "nondifferentiable": 0, "cap": 2}
    text = R.claim_almost_global(s)
    assert "`agat_exact` 3 at the fold of d1E itself (gain < 0.01), 11 with the gain falling towards it" in text
    assert "s2_basin_breakdown_on_L.png" in text


def test_step_limited_rows_are_never_not_converged(summaries):
    rec = summaries["s2_basin"]["laws"]["agat_exact"]
    k = R.basin_counts(rec)
    assert k["step_limited"] == 27 and k["not_converged"] == 0
    assert "step_limited 27, not converged within the horizon 0" in R.basin_verdict("s2_basin", "agat_exact", rec)


def test_theorem1_s2_verdict_and_mechanisms(metrics):
    obs = {"s2_run1-agat_exact": {"error_end": 3.13, "u_max": 1e6}, "s2_run2-agat_exact": {"error_end": 0.0186}}
    text = R.claim_theorem1_s2(metrics, obs)
    assert "tracks in 0 of 2" in text and "carried over θ = π" in text and "L²/θ³" in text
    assert "../figures/s2_run1-agat_exact_error_effort.png" in text
    m = copy.deepcopy(metrics)
    m["s2_run1-agat_exact"].update(status="ok", t_end=20.0, t_settle=3.0)
    assert "tracks in 1 of 2" in R.claim_theorem1_s2(m, obs)


def test_lissajous_fold_is_read_from_the_gain(metrics):
    o = {"gain_prev": 0.46, "gain_end": 0.053, "t_prev": 0.224, "t_last": 0.234}
    assert "fold of d1E" in R.lissajous_mechanism(metrics["lissajous_run1-agat_exact"], o)
    assert "not the fold" in R.lissajous_mechanism(metrics["lissajous_run1-agat_exact"], dict(o, gain_end=0.4))
    assert "not checked" in R.lissajous_mechanism(metrics["lissajous_run1-agat_exact"], None)
    assert "tracks in 1 of 2" in R.claim_theorem1_lissajous(metrics, {})


def test_converging_is_not_does_not_settle(metrics):
    assert R.trend(metrics["so3_ic1-agat_lie"]) == "converging"  # 0.0635 → 0.0023 rad from 10 s to 20 s
    assert "converging (0.0023 rad at 20 s" in R.verdict("so3_ic1-agat_lie", metrics["so3_ic1-agat_lie"])
    assert R.trend(metrics["s2_run2-agat_printed"]) == "not_settling"  # 1.275 → 1.076 rad
    rec = dict(metrics["so3_ic1-agat_lie"], error_t20=0.04)  # falling only 1.6× over 10 → 20 s
    assert R.trend(rec) == "not_settling" and "does not settle" in R.verdict("x", rec)


def test_metrics_after_t_predictable_are_not_reproducible(metrics):
    rec = dict(metrics["s2_run1-agat_printed"], t_predictable=5.2)
    assert R.reproducible(rec, "error_t5") and not R.reproducible(rec, "error_t10")
    assert R.cell(rec, "error_t20").endswith("(n.r.)") and not R.cell(rec, "error_t2").endswith("(n.r.)")
    assert R.trend(rec) == "unpredictable"
    v = R.verdict("s2_run1-agat_printed", rec)
    assert "chaotic after t_predictable = 5.2 s" in v and "not reproducible" in v and "peak |u|" not in v
    # without the key, or with t_predictable past t_end, everything is reproducible
    assert R.cell(metrics["s2_run1-agat_printed"], "error_t20") == "1.439"
    assert R.reproducible(dict(rec, t_predictable=20.0), "u_l2sq")
    m = copy.deepcopy(metrics)
    m["so3_ic1-agat_lie"]["t_predictable"] = 12.0
    assert "not reproducible in so3_ic1" in R.claim_effort(m)


def test_remark4_verdict_follows_the_s2_basin(metrics, summaries):
    text = R.claim_remark4(metrics, summaries)
    assert "the existing law does on S² what Theorem 1 claims" in text and "40/40" in text
    s = copy.deepcopy(summaries)
    fr = s["s2_basin"]["laws"]["bullo_murray"]["fractions"]
    fr["converged"]["count"], fr["not_converged"]["count"], fr["converged"]["wilson95"] = 2, 38, [0.014, 0.165]
    assert "no clear difference" in R.claim_remark4(metrics, s)


def test_claims_come_first_and_their_links_resolve(monkeypatch):
    monkeypatch.chdir(REPO)
    text = R.build_report(Path("results"), Path("figures"), Path("ERRATA.md"), R.pipeline_runs())
    headings = re.findall(r"^## (.+)$", text, flags=re.M)
    assert headings[0] == "Claims"
    claims = text.split("## Claims", 1)[1].split("\n## ", 1)[0]
    assert claims.count("\n**") >= 6
    links = re.findall(r"\]\(([^)]+\.png)\)", claims)
    assert links and all((RESULTS / link).resolve().exists() for link in links), links
