"""README promise (issue 23, class 6): Ctrl-C stops a stage with one line on stderr — no KeyboardInterrupt traceback,
not from the stage and not from its forked workers — the process ends by SIGINT as Python's own (exit status 130 in a
shell), and no half-written output is left in place of the previous one. Ctrl-C reaches the whole foreground process
group: the test sends SIGINT to the group of a stage started in a session of its own, while it writes (its lock taken,
its output folder staged)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from pipeline.stages import INTERRUPTED, io
from pipeline.stages.results import REPO

def _as_in_a_terminal() -> None:
    """In the stage's process before it starts: SIGINT handled by default, as in a terminal's foreground job. A
    command started in the background by a shell without job control (``cmd &`` in a script, ``(make test &)``)
    inherits SIGINT ignored, Python then keeps it ignored, and a stage started from there would not see the Ctrl-C
    this test sends (it ran to its end: exit status 0, nothing on stderr)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _env() -> dict:
    """The stage's environment: this one without the pipeline's own variables (a lock holder's name, the cache
    directory a parent chose), which a stage started by hand does not inherit either."""
    return {k: v for k, v in os.environ.items() if not k.startswith("AGAT_")} | {"PYTHONPATH": str(REPO)}


LONG = ["horizon=10000", "output_dt=0.01", "progress=false"]  # several seconds of integration and writing
CASES = [
    ("simulate", ["experiment=s2_run1", "controller=bullo_murray", "run_id=long", *LONG]),
    ("simulate -m", ["-m", "experiment=s2_run1", "controller=bullo_murray", "controller.kp=1,2", *LONG]),
    ("sweep", ["sweep=s2_basin", "sweep.n=400", "sweep.grid=null", "sweep.laws=[bullo_murray]", "sweep.horizon=200",
               "progress=false"]),
]


@pytest.mark.parametrize("what, argv", CASES, ids=[c[0] for c in CASES])
def test_ctrl_c_prints_one_line_and_leaves_no_half_written_output(what, argv, tmp_path):
    module = "pipeline.stages." + what.split()[0]
    env = _env()
    proc = subprocess.Popen([sys.executable, "-m", module, *argv], cwd=tmp_path, env=env, start_new_session=True,
                            preexec_fn=_as_in_a_terminal,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    locks = lambda: list((tmp_path / "results").rglob(io.LOCK_DIR))  # noqa: E731 - beside the output folder
    deadline = time.monotonic() + 600
    while not locks() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    time.sleep(1.0)  # inside the job: the output staged, the integration running
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=600)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in err, err
    assert lines == [INTERRUPTED], (proc.returncode, err)  # an exit status 0 here: SIGINT was not delivered
    assert proc.returncode in (-signal.SIGINT, 128 + signal.SIGINT), (proc.returncode, err)
    staged = [p for p in (tmp_path / "results").rglob(f"{io.TMP_PREFIX}*")]
    assert staged == [], staged  # the parent's staged folders removed on the way out
    finished = [p.parent.name for p in (tmp_path / "results").rglob("meta.json")] + \
               [p.parent.name for p in (tmp_path / "results").rglob("summary.json")]
    assert finished == [], finished  # nothing was finished: no marker of a finished output


def test_ctrl_c_of_a_stage_with_forked_workers_prints_one_line(tmp_path):
    """simulate_runs shares its runs after the first out to forked workers: SIGINT to the group while a worker runs
    is still one line (the workers ignore SIGINT; the parent's pool terminates them); only the first run, done in
    the parent before the workers started, may be finished, and no run folder is half-written."""
    runs = ["so3_ic1-agat_lie", "so3_ic1-bullo_murray", "so3_ic2-agat_lie", "so3_ic2-bullo_murray"]
    env = _env()
    proc = subprocess.Popen([sys.executable, "-m", "pipeline.stages.simulate_runs", *runs, "--workers", "2"],
                            cwd=tmp_path, env=env, start_new_session=True, preexec_fn=_as_in_a_terminal,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    folder = tmp_path / "results" / "runs"
    deadline = time.monotonic() + 600
    while proc.poll() is None and time.monotonic() < deadline and not (
            folder.is_dir() and any(p.name.startswith(tuple(io.tmp_prefix(r) for r in runs[1:]))
                                    for p in folder.iterdir())):
        time.sleep(0.02)
    assert proc.poll() is None, proc.communicate()
    os.killpg(proc.pid, signal.SIGINT)  # a worker's run is staged: the workers are running
    _, err = proc.communicate(timeout=600)
    assert "Traceback" not in err, err
    assert [ln for ln in err.splitlines() if ln.strip()] == [INTERRUPTED], (proc.returncode, err)
    assert proc.returncode in (-signal.SIGINT, 128 + signal.SIGINT), (proc.returncode, err)
    finished = {p.name for p in folder.iterdir() if (p / "meta.json").is_file()}
    assert finished <= {runs[0]}, finished
    assert all(p.name in runs or p.name.startswith(io.TMP_PREFIX) or p.name == io.LOCK_DIR for p in folder.iterdir())
