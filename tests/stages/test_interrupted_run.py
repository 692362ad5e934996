"""Kills and concurrent writers (issue 12, class 7): a simulation killed (SIGKILL) in the middle of writing leaves the
previous run byte-identical and nothing a later stage or DVC would take for a finished run; a second writer of the
same output folder is refused with one line (exit 2) and does not touch the first one's files; every stage removes
the stale temporary files of its own outputs at start."""
import os
import signal
import subprocess
import sys
import textwrap

import pytest

from pipeline.stages import figures, io, metrics, report, simulate

from ..conftest import REPO
from .test_bad_input import VICTIM, run_cli, snapshot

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


def test_sigkill_during_write_keeps_the_previous_run_and_a_second_writer_is_refused(tmp_path):
    results = tmp_path / "results"
    args = ["experiment=s2_run2", "controller=agat_printed", "horizon=0.2", "run_id=r", f"results_dir={results}",
            "progress=false"]
    first = subprocess.run([sys.executable, "-m", "pipeline.stages.simulate", *args], cwd=REPO, capture_output=True,
                           text=True, timeout=300)
    assert first.returncode == 0, first.stderr
    run_dir = results / "runs" / "r"
    before = snapshot(run_dir)

    child = subprocess.Popen([sys.executable, "-c", CHILD, *args], cwd=REPO, stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True)
    try:
        assert child.stdout.readline().strip() == "WRITING"
        staged = [p for p in (results / "runs").iterdir() if io.is_tmp_of(p.name, "r")]
        assert len(staged) == 1, "the new run is written aside, next to the old one"
        second = subprocess.run([sys.executable, "-m", "pipeline.stages.simulate", *args], cwd=REPO,
                                capture_output=True, text=True, timeout=300)
        assert second.returncode == 2, second.stderr
        assert second.stderr.startswith("error: ") and "another process is writing it" in second.stderr
        assert len(second.stderr.strip().splitlines()) == 1
        assert staged[0].exists(), "the second writer must not delete the first one's files"
        os.kill(child.pid, signal.SIGKILL)
    finally:
        child.wait(timeout=30)
    assert snapshot(run_dir) == before, "the previous run is byte-identical after the kill"
    assert staged[0].exists()  # the killed run's leftovers, only under this project's temporary name

    rerun = subprocess.run([sys.executable, "-m", "pipeline.stages.simulate", *args], cwd=REPO, capture_output=True,
                           text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert (run_dir / "trajectory.parquet").is_file() and (run_dir / "meta.json").is_file()
    assert not [p for p in (results / "runs").iterdir() if p.name.startswith(io.TMP_PREFIX)], "stale folder removed"


def test_a_held_lock_refuses_simulate_metrics_figures_and_report(tmp_path, capsys, monkeypatch):
    results = tmp_path / "results"
    code, err = run_cli(simulate.cli, [f"run_id={VICTIM}", "horizon=0.05", "progress=false",
                                       f"results_dir={results}"], capsys, monkeypatch)
    assert code == 0, err
    pipe = tmp_path / "pipeline.yaml"
    pipe.write_text(f"runs:\n  {VICTIM}: {{experiment: s2_run1, controller: agat_exact}}\n")
    assert metrics.main(["--results", str(results), "--pipeline", str(pipe)]) == 0
    before = snapshot(tmp_path)
    cases = [
        (results / "runs" / VICTIM, lambda: run_cli(simulate.cli, [f"run_id={VICTIM}", "horizon=0.05",
                                                                   "progress=false", f"results_dir={results}"],
                                                    capsys, monkeypatch)),
        (results / "tables", lambda: main_of(metrics, ["--results", str(results), "--pipeline", str(pipe)])),
        (tmp_path / "figures", lambda: main_of(figures, ["--results", str(results), "--pipeline", str(pipe),
                                                         "--out", str(tmp_path / "figures")])),
        (results / "REPORT.md", lambda: main_of(report, ["--results", str(results), "--pipeline", str(pipe),
                                                         "--figures", str(tmp_path / "figures")])),
    ]

    def main_of(stage, argv):
        code = stage.main(argv)
        return code, capsys.readouterr().err.strip()

    for out, start in cases:
        capsys.readouterr()
        with io.output_lock(results, out):  # another writer of this output, as far as the stage can tell
            code, err = start()
        assert code == 2, err
        assert err.startswith("error: ") and "another process is writing it" in err and "\n" not in err, err
        assert snapshot(tmp_path) == before


def test_each_stage_removes_stale_temp_files_of_its_own_outputs(tmp_path, capsys, monkeypatch):
    """What a kill -9 during figures/metrics/report leaves (a hidden temp file in a DVC output) is gone after the next
    run of that stage; an unrelated hidden file stays."""
    results = tmp_path / "results"
    code, err = run_cli(simulate.cli, [f"run_id={VICTIM}", "horizon=0.05", "progress=false",
                                       f"results_dir={results}"], capsys, monkeypatch)
    assert code == 0, err
    pipe = tmp_path / "pipeline.yaml"
    pipe.write_text(f"runs:\n  {VICTIM}: {{experiment: s2_run1, controller: agat_exact}}\n")
    figs = tmp_path / "figures"
    stale = [figs / ".agat-tmp-x_coordinates.png@abcd1234.tmp", results / "tables" / ".agat-tmp-metrics.csv@abcd1234.tmp",
             results / "plots" / ".agat-tmp-x.csv@abcd1234.tmp", results / ".agat-tmp-REPORT.md@abcd1234.tmp"]
    unrelated = [figs / ".keep.tmp", results / "tables" / ".notes.tmp"]
    for p in stale + unrelated:
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("x")
    assert metrics.main(["--results", str(results), "--pipeline", str(pipe)]) == 0
    assert figures.main(["--results", str(results), "--pipeline", str(pipe), "--out", str(figs)]) == 0
    assert report.main(["--results", str(results), "--pipeline", str(pipe), "--figures", str(figs)]) == 0
    assert not any(p.exists() for p in stale)
    assert all(p.exists() for p in unrelated)


def test_figures_rendered_by_forked_workers_are_the_bytes_of_one_process(tmp_path):
    """io.save_figures with 2 workers writes the same files, byte for byte, as a single process (the metadata is
    pinned, so the renderer's output depends only on the figure), and leaves no temporary file."""
    import matplotlib.pyplot as plt

    def drawn():
        figs = []
        for k in range(3):
            fig, ax = plt.subplots()
            ax.plot([0, 1, 2], [k, k * k, 1])
            figs.append((f"f{k}", fig))
        return figs

    one, two = tmp_path / "one", tmp_path / "two"
    one.mkdir(), two.mkdir()
    a = io.save_figures(drawn(), one, workers=1)
    b = io.save_figures(drawn(), two, workers=2)
    assert sorted(p.name for p in a) == sorted(p.name for p in b) == sorted(f"f{k}.{e}" for k in range(3)
                                                                             for e in ("pdf", "png"))
    for p in a:
        assert p.read_bytes() == (two / p.name).read_bytes(), p.name
    assert sorted(x.name for x in two.iterdir()) == sorted(p.name for p in b)


def test_a_failing_figure_writer_in_a_worker_is_reported(tmp_path, monkeypatch):
    """An error while a forked worker renders a figure reaches the stage (it is raised by save_figures)."""
    import matplotlib.pyplot as plt

    def broken(fig, stem):
        raise OSError("disk full")

    monkeypatch.setattr(io, "save_figure", broken)
    figs = [(f"f{k}", plt.subplots()[0]) for k in range(2)]
    with pytest.raises(OSError, match="disk full"):
        io.save_figures(figs, tmp_path, workers=2)
