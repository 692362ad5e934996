"""Issue 13, item 5: each Hydra app has its own help, stages log through Hydra's job logger."""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _help(stage: str) -> str:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", f"pipeline.stages.{stage}", "--help"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


@pytest.mark.parametrize("stage,own,foreign", [("simulate", {"experiment", "controller", "solver", "inertia"},
                                                 {"sweep"}),
                                                ("sweep", {"sweep"}, {"experiment", "controller", "solver", "inertia"})])
def test_help_lists_only_the_apps_own_groups(stage, own, foreign):
    """The groups section of `--help` names the groups this app composes and none of the other app's."""
    text = _help(stage)
    section = text.split("== Configuration groups", 1)[1].split("== Config ", 1)[0]
    listed = set(re.findall(r"^(\w+)\s", section, flags=re.M))
    assert listed == own, listed
    assert not listed & foreign


def _simulate(args, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "pipeline.stages.simulate", *args, f"results_dir={tmp_path}"], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=600)


def test_multirun_over_controllers_records_its_sweep_folder_and_keeps_other_results(tmp_path):
    """`-m controller=a,b`: each job in multirun/<experiment>-<controller>/<overrides>/, the sweep folder (holding
    multirun.yaml with the swept override) is the one that contains both; the same sweep again is allowed
    (same configs, same results), but a folder holding a finished job with another config is refused with one line
    and left as it was."""
    import json

    args = ["-m", "experiment=s2_run1", "controller=bullo_murray,agat_exact", "horizon=0.2", "output_dt=0.01",
            "progress=false"]
    proc = _simulate(args, tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    sweep = tmp_path / "multirun"
    metas = sorted(str(p.relative_to(sweep)) for p in sweep.rglob("meta.json"))
    assert metas == ["s2_run1-agat_exact/horizon=0.2,output_dt=0.01/meta.json",
                     "s2_run1-bullo_murray/horizon=0.2,output_dt=0.01/meta.json"]
    multirun = (sweep / "multirun.yaml").read_text()
    assert "controller=bullo_murray,agat_exact" in multirun
    assert not list(sweep.glob("*/multirun.yaml"))
    again = _simulate(args, tmp_path)
    assert again.returncode == 0, again.stderr[-2000:]
    meta_path = sweep / metas[0]
    meta = json.loads(meta_path.read_text())
    meta["config"]["controller"]["kp"] = 99.0  # as if the experiment's gain had changed since that sweep
    meta_path.write_text(json.dumps(meta))
    before = meta_path.read_bytes()
    refused = _simulate(args, tmp_path)
    assert refused.returncode == 2
    lines = [ln for ln in refused.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: hydra.sweep.dir = ") and "not overwritten" in lines[0]
    assert meta_path.read_bytes() == before
