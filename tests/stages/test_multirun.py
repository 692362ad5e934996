"""Sweeps on the existing engine: a 2-job Hydra multirun with the joblib launcher, end to end, then metrics --runs-dir."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_joblib_multirun_two_jobs_then_metrics(tmp_path):
    """`simulate -m hydra/launcher=joblib controller.kp=1,2 horizon=0.5` writes one finished run per override set in a
    deterministic folder (results/multirun/<run_id>/<override_dirname>), and `metrics --runs-dir` tabulates both."""
    cmd = [sys.executable, "-m", "pipeline.stages.simulate", "-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
           "experiment=s2_run1", "controller=bullo_murray", "controller.kp=1,2", "horizon=0.5", "output_dt=0.01",
           "progress=false", f"results_dir={tmp_path}"]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    sweep = tmp_path / "multirun" / "s2_run1-bullo_murray"
    dirs = sorted(p.parent.name for p in sweep.rglob("meta.json"))
    assert dirs == ["controller.kp=1,horizon=0.5,output_dt=0.01", "controller.kp=2,horizon=0.5,output_dt=0.01"]
    for d in dirs:
        meta = json.loads((sweep / d / "meta.json").read_text())
        assert meta["status"] == "ok" and meta["config"]["controller"]["kp"] in (1, 2)
    out = tmp_path / "summary"
    proc = subprocess.run([sys.executable, "-m", "pipeline.stages.metrics", "--runs-dir", str(sweep), "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert set(json.loads((out / "metrics.json").read_text())) == set(dirs)


def test_slurm_launcher_config_composes():
    """conf/hydra/launcher/slurm.yaml composes with the submitit plugin (target: the SLURM launcher)."""
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["hydra/launcher=slurm"], return_hydra_config=True)
    assert cfg.hydra.launcher._target_.endswith("SlurmLauncher")
    assert cfg.hydra.launcher.timeout_min == 60


def test_submitit_local_launcher_runs_the_jobs(tmp_path):
    """The submitit launcher (the engine behind hydra/launcher=slurm), in its local mode: two jobs run as separate
    processes and each writes a finished run into its override folder."""
    cmd = [sys.executable, "-m", "pipeline.stages.simulate", "-m", "hydra/launcher=submitit_local", "experiment=s2_run1",
           "controller=bullo_murray", "controller.kp=1,2", "horizon=0.2", "output_dt=0.01", "progress=false",
           f"results_dir={tmp_path}"]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    sweep = tmp_path / "multirun" / "s2_run1-bullo_murray"
    metas = sorted(sweep.rglob("meta.json"))
    assert [m.parent.name for m in metas] == ["controller.kp=1,horizon=0.2,output_dt=0.01",
                                              "controller.kp=2,horizon=0.2,output_dt=0.01"]
    assert all(json.loads(m.read_text())["status"] == "ok" for m in metas)
