"""The sweep stage: bad config values exit 2 with one line; a tiny study writes outcomes.parquet and summary.json."""
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("override,key", [("sweep.n=0", "sweep.n"), ("sweep.n=-3", "sweep.n"),
                                          ("sweep.velocity_std=0", "sweep.velocity_std")])
def test_invalid_value_is_one_line_exit_2(tmp_path, override, key):
    """sweep.n ≤ 0 (and other bad values) → exit status 2 and a single stderr line naming the key."""
    proc = subprocess.run([sys.executable, "-m", "pipeline.stages.sweep", override, f"results_dir={tmp_path}"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: {key} = ")


def test_tiny_study_writes_outputs_with_provenance(tmp_path):
    """n = 4, two laws, horizon 1 s, no grid: 8 outcome rows with a valid class, and summary.json with the seed, the
    git commit, the config and fractions summing to 1 with Wilson bounds around them."""
    proc = subprocess.run([sys.executable, "-m", "pipeline.stages.sweep", "sweep.n=4", "sweep.horizon=1.0", "sweep.grid=null",
                           "sweep.laws=[bullo_murray,agat_exact]", "progress=false", f"results_dir={tmp_path}"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    d = tmp_path / "sweeps" / "s2_basin"
    table = pd.read_parquet(d / "outcomes.parquet")
    assert len(table) == 8 and set(table["outcome"]) <= {"converged", "breakdown", "not_converged"}
    summary = json.loads((d / "summary.json").read_text())
    assert summary["seed"] == summary["config"]["sweep"]["seed"]
    assert "commit" in summary["provenance"]["git"]
    for rec in summary["laws"].values():
        assert abs(sum(v["fraction"] for v in rec["fractions"].values()) - 1) < 1e-12
        for v in rec["fractions"].values():
            assert v["wilson95"][0] <= v["fraction"] <= v["wilson95"][1]
    assert "states/s" in proc.stderr
