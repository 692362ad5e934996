"""End to end: `dvc repro` in a fresh copy of the repository produces every declared output, and a second
`dvc repro` has nothing to do. Horizons are shortened to 1 s in the copy so the test stays fast."""
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from .conftest import REPO


def _tracked_files():
    out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout
    return [p for p in out.decode().split("\0") if p]


@pytest.mark.slow
def test_dvc_repro_in_a_fresh_copy_produces_every_output(tmp_path):
    if shutil.which("git") is None:
        pytest.skip("git not available")
    copy = tmp_path / "repo"
    for rel in _tracked_files():
        src = REPO / rel
        if not src.is_file() or rel.startswith(("figures/", "results/")) or rel == "dvc.lock":
            continue
        dst = copy / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dst)
    for exp in [*(copy / "conf" / "experiment").glob("*.yaml"), *(copy / "conf" / "sweep").glob("*.yaml")]:
        exp.write_text(re.sub(r"^horizon: .*$", "horizon: 1.0", exp.read_text(), flags=re.M))
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    env.pop("DVC_NO_ANALYTICS", None)
    git = ["git", "-c", "user.email=ci@example.invalid", "-c", "user.name=ci"]
    subprocess.run(git + ["init", "-q"], cwd=copy, check=True)
    subprocess.run(git + ["add", "-A"], cwd=copy, check=True)
    subprocess.run(git + ["commit", "-qm", "copy"], cwd=copy, check=True)
    dvc = [str(Path(sys.executable).parent / "dvc")]
    first = subprocess.run(dvc + ["repro"], cwd=copy, env=env, capture_output=True, text=True)
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-3000:]

    runs = yaml.safe_load((copy / "conf" / "pipeline.yaml").read_text())["runs"]
    for run_id in runs:
        for f in ("trajectory.parquet", "meta.json"):
            assert (copy / "results" / "runs" / run_id / f).is_file(), (run_id, f)
        assert list((copy / "figures").glob(f"{run_id}_*.pdf")), run_id
        assert list((copy / "figures").glob(f"{run_id}_*.png")), run_id
    assert (copy / "results" / "metrics.json").is_file()
    for ext in ("csv", "md", "tex"):
        assert (copy / "results" / "tables" / f"metrics.{ext}").is_file()
    sweeps = yaml.safe_load((copy / "conf" / "pipeline.yaml").read_text())["sweeps"]
    assert set(sweeps) >= {"s2_basin", "so3_basin"}
    for sweep in sweeps:
        folder = copy / "results" / "sweeps" / sweep
        assert (folder / "outcomes.parquet").is_file() and (folder / "summary.json").is_file(), sweep
        assert list((folder / "figures").glob("*.png")), sweep
    assert not list(copy.rglob("*.tmp")), "a temporary file was left behind"

    second = subprocess.run(dvc + ["repro"], cwd=copy, env=env, capture_output=True, text=True)
    assert second.returncode == 0
    assert "Running stage" not in second.stdout, second.stdout

    # provenance: every meta.json carries the resolved config, its hash, the code's commit, package versions; the
    # volatile facts (HEAD, dirty flag, host, platform, timing) are in the untracked sidecar results/.volatile/
    metrics = json.loads((copy / "results" / "metrics.json").read_text())
    for run_id in runs:
        meta = json.loads((copy / "results" / "runs" / run_id / "meta.json").read_text())
        assert meta["config"]["run_id"] == run_id and meta["config_hash"] == metrics[run_id]["config_hash"]
        assert len(meta["provenance"]["code"]["commit"]) == 40 and meta["provenance"]["code"]["modified"] is False
        assert meta["provenance"]["packages"]["numpy"] and "platform" not in meta["provenance"]
        assert meta["solver_stats"]["nfev"] > 0 and "wall_s" not in meta["solver_stats"]
        side = json.loads((copy / "results" / ".volatile" / "runs" / f"{run_id}.json").read_text())
        assert side["solver_wall_s"] >= 0 and side["platform"] and len(side["git"]["commit"]) == 40

    # determinism (issue 13): a forced rerun gives byte-identical dvc.lock, runs, metrics, tables, plot exports,
    # summaries, report and figures (no timing, host or dirty flag inside any of them)
    def snapshot():
        files = [copy / "dvc.lock", copy / "results" / "metrics.json", copy / "results" / "REPORT.md"]
        for folder in ("results/runs", "results/tables", "results/plots", "figures", "results/sweeps"):
            files += sorted((copy / folder).rglob("*"))
        return {str(f.relative_to(copy)): f.read_bytes() for f in files if f.is_file() and not f.name.endswith(".log")}

    before = snapshot()
    forced = subprocess.run(dvc + ["repro", "--force"], cwd=copy, env=env, capture_output=True, text=True)
    assert forced.returncode == 0, forced.stderr[-3000:]
    after = snapshot()
    assert before.keys() == after.keys()
    changed = [k for k in before if before[k] != after[k]]
    assert not changed, f"not byte-identical after dvc repro --force: {changed}"
