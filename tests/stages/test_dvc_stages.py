"""dvc.yaml's simulate stages are written from conf/pipeline.yaml (``pipeline.stages.dvc_stages``, run by make
reproduce): a run added there becomes an output of its family's stage, with its config files as params; nothing
outside the marked block changes; a malformed entry is named in one line; dvc.lock loses the entries of stages that
are gone."""
import shutil

import yaml

from pipeline.stages import dvc_stages

from ..conftest import REPO


def _copy(tmp_path):
    shutil.copytree(REPO / "conf", tmp_path / "conf")
    shutil.copy2(REPO / "dvc.yaml", tmp_path / "dvc.yaml")
    return tmp_path / "conf" / "pipeline.yaml", tmp_path / "dvc.yaml"


def _args(pipe, dvc_yaml, *more):
    return ["--pipeline", str(pipe), "--dvc-yaml", str(dvc_yaml), *more]


def _outside_block(text):
    return text.split(dvc_stages.BEGIN)[0] + text.split(dvc_stages.END)[1]


def test_a_run_added_to_the_pipeline_becomes_an_output_of_its_family_stage(tmp_path):
    pipe, dvc_yaml = _copy(tmp_path)
    exp = (tmp_path / "conf" / "experiment" / "s2_run1.yaml").read_text().replace("name: s2_run1", "name: my_run")
    (tmp_path / "conf" / "experiment" / "my_run.yaml").write_text(exp)
    before = dvc_yaml.read_text()
    pipe.write_text(pipe.read_text().replace("runs:\n", "runs:\n  my_run-agat_exact: {experiment: my_run, controller: "
                                             "agat_exact}\n", 1))
    assert dvc_stages.main(_args(pipe, dvc_yaml, "--check")) == 1
    assert dvc_yaml.read_text() == before  # --check writes nothing
    assert dvc_stages.main(_args(pipe, dvc_yaml)) == 0
    after = dvc_yaml.read_text()
    assert _outside_block(after) == _outside_block(before)
    new, old = yaml.safe_load(after)["stages"], yaml.safe_load(before)["stages"]
    assert set(new) == set(old)
    stage = new["simulate-s2"]
    assert stage["cmd"].split()[:4] == ["python", "-m", "pipeline.stages.simulate_runs", "my_run-agat_exact"]
    assert {"results/runs/my_run-agat_exact": {"persist": True}} in stage["outs"]
    assert {"conf/experiment/my_run.yaml": None} in stage["params"]
    assert "runs.my_run-agat_exact" in stage["params"][0]["conf/pipeline.yaml"]
    assert all(new[k] == old[k] for k in new if k != "simulate-s2")
    assert dvc_stages.main(_args(pipe, dvc_yaml, "--check")) == 0


def test_each_family_gets_one_stage_in_the_order_of_the_pipeline(tmp_path):
    pipe, dvc_yaml = _copy(tmp_path)
    pipe.write_text("runs:\n  so3_ic1-agat_lie: {experiment: so3_ic1, controller: agat_lie}\n"
                    "  s2_run1-agat_exact: {experiment: s2_run1, controller: agat_exact}\n"
                    "  so3_ic2-agat_lie: {experiment: so3_ic2, controller: agat_lie}\n")
    assert dvc_stages.main(_args(pipe, dvc_yaml)) == 0
    stages = [k for k in yaml.safe_load(dvc_yaml.read_text())["stages"] if k.startswith("simulate")]
    assert stages == ["simulate-so3", "simulate-s2"]
    so3 = yaml.safe_load(dvc_yaml.read_text())["stages"]["simulate-so3"]
    assert so3["cmd"].split()[3:] == ["so3_ic1-agat_lie", "so3_ic2-agat_lie"]
    assert [next(iter(p)) for p in so3["params"]] == ["conf/pipeline.yaml", "conf/experiment/so3_ic1.yaml",
                                                      "conf/experiment/so3_ic2.yaml", "conf/controller/agat_lie.yaml",
                                                      "conf/solver/dop853.yaml"]


def test_a_malformed_entry_is_named_and_nothing_is_written(tmp_path, capsys):
    pipe, dvc_yaml = _copy(tmp_path)
    before = dvc_yaml.read_text()
    for entry, expected in (("s2_run1-agat_exact: {experiment: s2_run2, controller: agat_exact}", "s2_run2-agat_exact"),
                            ("s2_run1-agat_exact: s2_run1", "expected {experiment"),
                            ("nope-agat_exact: {experiment: nope, controller: agat_exact}", "nope.yaml")):
        pipe.write_text(f"runs:\n  {entry}\n")
        assert dvc_stages.main(_args(pipe, dvc_yaml)) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and expected in err and err.count("\n") == 1, err
        assert dvc_yaml.read_text() == before


def test_dvc_lock_loses_the_entries_of_stages_that_are_gone(tmp_path):
    pipe, dvc_yaml = _copy(tmp_path)
    lock = tmp_path / "dvc.lock"
    lock.write_text("schema: '2.0'\nstages:\n  simulate@s2_run1-agat_exact:\n    cmd: old\n"
                    "  simulate-s2:\n    cmd: kept\n  simulate-gone:\n    cmd: old\n  metrics:\n    cmd: kept\n")
    assert dvc_stages.main(_args(pipe, dvc_yaml)) == 0
    assert list(yaml.safe_load(lock.read_text())["stages"]) == ["simulate-s2", "metrics"]


def test_the_figures_of_every_listed_study_are_one_stage(tmp_path):
    pipe, dvc_yaml = _copy(tmp_path)
    listed = yaml.safe_load(pipe.read_text())
    pipe.write_text(yaml.safe_dump({"runs": listed["runs"], "sweeps": {"so3_basin": {"args": "sweep.n=3"},
                                                                       "s2_basin": {"args": "sweep.n=4"}}}, sort_keys=False))
    assert dvc_stages.main(_args(pipe, dvc_yaml)) == 0
    stage = yaml.safe_load(dvc_yaml.read_text())["stages"]["sweep_figures"]
    assert stage["cmd"].split()[3:] == ["--sweep", "results/sweeps/so3_basin", "--out", "results/sweeps/so3_basin/figures",
                                        "--sweep", "results/sweeps/s2_basin", "--out", "results/sweeps/s2_basin/figures",
                                        "--summary", dvc_stages.BASIN_SUMMARY]
    # the basin summary of both studies (issue 22): its PDF and PNG, not cached (committed like the other figures)
    assert [next(iter(o)) for o in stage["outs"]] == ["results/sweeps/so3_basin/figures",
                                                      "results/sweeps/s2_basin/figures",
                                                      f"{dvc_stages.BASIN_SUMMARY}.pdf", f"{dvc_stages.BASIN_SUMMARY}.png"]
    assert all(next(iter(o.values()))["cache"] is False for o in stage["outs"])
    assert {"results/sweeps/s2_basin/outcomes.parquet", "results/sweeps/s2_basin/summary.json"} <= set(stage["deps"])


def test_what_runs_leave_beside_the_sources_is_not_a_dependency():
    """A stage depends on its code folders (pipeline/sim …): Python's and numba's caches there (``__pycache__``:
    bytecode, numba's index locks when its cache falls back beside the sources) must not change their hash, or a
    fresh clone would find every stage out of date."""
    import subprocess
    import sys
    from pathlib import Path

    dvc = str(Path(sys.executable).parent / "dvc")
    paths = ["pipeline/sim/__pycache__/core.integrate-78.py311.nbi.lock", "pipeline/geometry/__pycache__/so3.cpython.pyc"]
    proc = subprocess.run([dvc, "check-ignore", *paths], cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.split() == paths, (proc.stdout, proc.stderr)
    proc = subprocess.run([dvc, "check-ignore", "pipeline/sim/core.py"], cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 1, proc.stdout  # the sources are not ignored
