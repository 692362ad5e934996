"""Issue 12, class 8: a failed stage must not cost committed outputs. DVC deletes a stage's outputs before running
its command unless they are ``persist: true``; every stage replaces its outputs only after it succeeded, so every
output in dvc.yaml is persistent (recovery, if one is lost anyway: README, "When a stage fails")."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from ..conftest import REPO


def _outs(stage: dict):
    for kind in ("outs", "metrics"):
        for entry in stage.get("do", stage).get(kind, []) or []:
            yield entry if isinstance(entry, str) else next(iter(entry)), entry


def test_every_output_in_dvc_yaml_persists():
    stages = yaml.safe_load((REPO / "dvc.yaml").read_text())["stages"]
    outs = [(name, path, entry) for name, st in stages.items() for path, entry in _outs(st)]
    assert len(outs) >= 8
    for name, path, entry in outs:
        assert isinstance(entry, dict) and entry[path].get("persist") is True, (name, path)


@pytest.mark.skipif(shutil.which("git") is None, reason="git not available")
def test_dvc_repro_metrics_with_runs_missing_keeps_the_committed_outputs(tmp_path):
    copy = tmp_path / "repo"
    tracked = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout.decode()
    for rel in filter(None, tracked.split("\0")):
        if rel.startswith(("figures/", "results/sweeps")) or not (REPO / rel).is_file():
            continue
        (copy / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / rel, copy / rel)
    (copy / "results" / "runs").mkdir(parents=True, exist_ok=True)
    (copy / "results" / "runs" / "s2_run1-agat_exact").mkdir()  # a run folder without its files
    committed = {p: p.read_bytes() for p in [copy / "results" / "metrics.json", *(copy / "results" / "tables").iterdir(),
                                             *(f for f in (copy / "results" / "plots").rglob("*") if f.is_file())]}
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
               PYTHONPATH=str(copy))
    git = ["git", "-c", "user.email=ci@example.invalid", "-c", "user.name=ci"]
    subprocess.run(git + ["init", "-q"], cwd=copy, check=True)
    subprocess.run(git + ["add", "-A"], cwd=copy, check=True)
    subprocess.run(git + ["commit", "-qm", "copy"], cwd=copy, check=True)
    proc = subprocess.run([str(Path(sys.executable).parent / "dvc"), "repro", "-s", "metrics"], cwd=copy, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    assert "no finished simulation" in proc.stdout + proc.stderr, proc.stdout[-2000:] + proc.stderr[-2000:]
    for p, data in committed.items():
        assert p.is_file() and p.read_bytes() == data, p
