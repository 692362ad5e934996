"""The tune stage's studies on forked workers (issue 27) under ``make bench``: a reduced tune (one SO(3) experiment,
its three laws, 40 trials each: three studies) with the studies shared out to two processes, against the same stage
with one (``AGAT_WORKERS=1``: the studies one after the other, as before the change), the two alternating in one run.
Both write the same bytes."""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from ..conftest import REPO
from .test_bench_pipeline import _alternate
from .test_bench_targets import row

ARGS = ["so3", "tune.experiments=[so3_ic1]", "hydra.sweeper.n_trials=40"]


def _tune(out: Path, workers: int) -> float:
    env = {k: v for k, v in os.environ.items() if not k.startswith("AGAT_")} | {"AGAT_WORKERS": str(workers)}
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pipeline.stages.tune", *ARGS, f"results_dir={out}"], cwd=REPO, env=env,
                   check=True, capture_output=True)
    return time.perf_counter() - started


def test_bench_tune_studies_on_two_workers(benchmark, tmp_path):
    cur, base = _alternate(benchmark, lambda: _tune(tmp_path / "two", 2), lambda: _tune(tmp_path / "one", 1), 2)
    row(benchmark, "tune stage, 3 studies × 40 trials, 2 workers (baseline: 1, the studies in turn)", cur, base, "s",
        base)
    one, two = (tmp_path / d / "tune" / "so3_ic1" for d in ("one", "two"))
    for name in ("trials_agat_lie.csv", "trials_bullo_murray.csv", "trials_bullo_murray_right.csv", "pareto.csv",
                 "fronts.png"):
        assert (one / name).read_bytes() == (two / name).read_bytes(), name
