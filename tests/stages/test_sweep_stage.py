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
    assert "commit" in summary["provenance"]["code"] and "platform" not in summary["provenance"]
    for rec in summary["laws"].values():
        assert abs(sum(v["fraction"] for v in rec["fractions"].values()) - 1) < 1e-12
        for v in rec["fractions"].values():
            assert v["wilson95"][0] <= v["fraction"] <= v["wilson95"][1]
    assert "states/s" in proc.stdout  # through Hydra's job logger (hydra/job_logging=stdout)


def test_two_shards_on_submitit_merge_into_the_unsharded_study(tmp_path):
    """A study split as a Hydra multirun over sweep.shard=0,1 of sweep.shards=2 on the submitit launcher (local mode,
    the engine behind hydra/launcher=slurm), then sweep_merge: the same outcomes table (row for row, every column)
    and the same summary (per-law fractions, Wilson intervals, |u| quantiles, the grid) as the study run at once."""
    common = ["sweep.n=5", "sweep.horizon=1.0", "sweep.laws=[bullo_murray,agat_exact]", "sweep.grid.n=3",
              "sweep.grid.laws=[bullo_murray]", "sweep.grid.kp=[1.0]", "sweep.grid.f_diss=[-1.0,-4.0]",
              "progress=false"]
    whole = subprocess.run([sys.executable, "-m", "pipeline.stages.sweep", *common, f"results_dir={tmp_path / 'a'}"],
                           cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert whole.returncode == 0, whole.stderr[-2000:]
    sharded = subprocess.run([sys.executable, "-m", "pipeline.stages.sweep", "-m", "hydra/launcher=submitit_local",
                              *common, "sweep.shards=2", "sweep.shard=0,1", f"results_dir={tmp_path / 'b'}"],
                             cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert sharded.returncode == 0, sharded.stderr[-2000:]
    shard_dirs = sorted(p.parent for p in (tmp_path / "b" / "multirun").rglob("summary.json"))
    assert len(shard_dirs) == 2
    merged = subprocess.run([sys.executable, "-m", "pipeline.stages.sweep_merge", "--shards",
                             str(tmp_path / "b" / "multirun" / "s2_basin"), "--out", str(tmp_path / "merged")],
                            cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert merged.returncode == 0, merged.stderr[-2000:]
    a = pd.read_parquet(tmp_path / "a" / "sweeps" / "s2_basin" / "outcomes.parquet")
    b = pd.read_parquet(tmp_path / "merged" / "outcomes.parquet")
    parts = [pd.read_parquet(d / "outcomes.parquet") for d in shard_dirs]
    assert sorted(len(p) for p in parts) == [2 * 2 + 1 * 2, 3 * 2 + 2 * 2]  # 2 laws × 5 → 2 + 3, 2 cells × 3 → 1 + 2
    pd.testing.assert_frame_equal(a, b)
    sa = json.loads((tmp_path / "a" / "sweeps" / "s2_basin" / "summary.json").read_text())
    sb = json.loads((tmp_path / "merged" / "summary.json").read_text())
    assert sb["merged_from"] == 2 and sb["shards"] == 1
    for key in ("laws", "grid", "n", "seed", "family", "u_max"):
        assert sa[key] == sb[key], key
    drop = lambda cfg: {k: v for k, v in cfg.items() if k != "results_dir"}  # noqa: E731 - the two runs' folders
    assert drop(sa["config"]) == drop(sb["config"])


def test_merge_refuses_an_incomplete_set_of_shards(tmp_path):
    """One shard of two → one line naming the missing shard, exit 2, nothing written."""
    run = subprocess.run([sys.executable, "-m", "pipeline.stages.sweep", "sweep.n=4", "sweep.horizon=0.5",
                          "sweep.grid=null", "sweep.laws=[bullo_murray]", "sweep.shards=2", "sweep.shard=1",
                          "progress=false", f"results_dir={tmp_path}"], cwd=ROOT, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    merged = subprocess.run([sys.executable, "-m", "pipeline.stages.sweep_merge", "--shards", str(tmp_path / "sweeps"),
                             "--out", str(tmp_path / "merged")], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert merged.returncode == 2
    lines = [ln for ln in merged.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "shards [1] found" in lines[0]
    assert not (tmp_path / "merged").exists()
