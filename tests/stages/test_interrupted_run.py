"""A simulation killed (SIGKILL) in the middle of writing its output leaves nothing a later stage or DVC would take
for a finished run; rerunning it then succeeds and cleans up the temporary file."""
import os
import signal
import subprocess
import sys
import textwrap

from pipeline.stages import metrics

from ..conftest import REPO

CHILD = textwrap.dedent(
    """
    import sys, time
    import pipeline.stages.io as io
    original = io.atomic_write
    def slow(path, write):
        def half_then_hang(tmp):
            write(tmp)
            with open(tmp, "r+b") as f:
                f.truncate(64)          # a half-written file under the temporary name
            print("WRITING", flush=True)
            time.sleep(120)
        return original(path, half_then_hang)
    io.atomic_write = slow
    import runpy
    runpy.run_module("pipeline.stages.simulate", run_name="__main__", alter_sys=True)
    """
)


def test_sigkill_during_write_leaves_no_finished_looking_output(tmp_path):
    results = tmp_path / "results"
    args = ["experiment=s2_run2", "controller=agat_printed", "horizon=0.2", f"results_dir={results}", "progress=false"]
    child = subprocess.Popen([sys.executable, "-c", CHILD, *args], cwd=REPO, stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True)
    try:
        assert child.stdout.readline().strip() == "WRITING"
        os.kill(child.pid, signal.SIGKILL)
    finally:
        child.wait(timeout=30)
    run_dir = results / "runs" / "s2_run2-agat_printed"
    assert not (run_dir / "trajectory.parquet").exists()
    assert not (run_dir / "meta.json").exists()
    assert list(run_dir.glob(".*.tmp")), "the partial file exists only under its temporary name"
    assert metrics.main(["--runs-dir", str(results / "runs")]) == 2  # nothing finished to summarise

    rerun = subprocess.run([sys.executable, "-m", "pipeline.stages.simulate", *args], cwd=REPO, capture_output=True,
                           text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert (run_dir / "trajectory.parquet").is_file() and (run_dir / "meta.json").is_file()
    assert not list(run_dir.glob(".*.tmp"))
