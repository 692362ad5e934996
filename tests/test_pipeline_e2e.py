"""End to end, the pipeline's wiring — not its numbers, which the other tests check: in a fresh copy of the repository
with a small pipeline of its own (conf/pipeline.yaml: the nine runs the paper's figures need, three families; the
three basin studies at 24 states, grids of two cells; the tune stage at 4 trials for one run of each family;
horizons of 1 s), `make reproduce`'s command
(``python -m pipeline.stages.reproduce``: dvc.yaml's written stages, the two branches at once, then the rest) runs
every stage once and produces every declared output — runs, metrics, tables, figures, basin studies and their
figures, the report and the paper —, a second `dvc repro` has nothing to do, and a forced `dvc repro --force`
rewrites every output and dvc.lock byte-identically (issue 13: no timing, host or dirty flag inside any of them).

The copy lives in a fixed folder per checkout (``E2E``, in the system's temporary folder), made anew each time. It
loads its kernels from this checkout's numba cache — the directory named by its own kernel sources, which are this
checkout's (``pipeline._numba_cache_dir``; numba files them by their place in the package,
``pipeline.kernels._cache_by_package_path``) —
so ``make test`` compiles them once, in its ``kernels`` step, not a second time in here (≈ 80 s of CPU in a fresh
clone). Compiling from cold is tested apart: ``tests/test_kernel_cache.py``, ``tests/test_kernels_cache_lock.py``."""
import contextlib
import fcntl
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import yaml

from pipeline import _numba_cache_dir

from .conftest import REPO

E2E = Path(tempfile.gettempdir()) / f"agat-e2e-{hashlib.sha1(str(REPO).encode()).hexdigest()[:10]}"
RUNS = ["s2_run1-agat_exact", "s2_run1-bullo_murray", "s2_run2-agat_exact", "lissajous_run1-agat_exact",
        "lissajous_run2-agat_exact", "so3_ic1-agat_lie", "so3_ic1-bullo_murray", "so3_ic2-agat_lie",
        "so3_ic2-bullo_murray"]
"""The paper's figures need these (conf/paper.yaml): the paper stage refuses a map with a figure missing."""
SWEEPS = {"s2_basin": 'sweep.n=24 sweep.max_steps=null sweep.grid.n=4 "sweep.grid.kp=[1.0,10.0]" '
                      '"sweep.grid.f_diss=[-4.0,-10.0]"',
          "so3_basin": 'sweep.n=24 sweep.max_steps=null sweep.grid.n=4 "sweep.grid.kp=[1.0]" "sweep.grid.f_diss=[-3.5,-10.0]"',
          "lissajous_basin": "sweep.n=24"}
HORIZON = 1.0


def _tracked_files():
    out = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout
    return [p for p in out.decode().split("\0") if p]


@contextlib.contextmanager
def _fresh_copy():
    """E2E/repo with the tracked files (no figures/, results/, dvc.lock) and the small pipeline, committed. One test
    session at a time per checkout (a lock next to it)."""
    E2E.mkdir(parents=True, exist_ok=True)
    with open(E2E / "lock", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            pytest.skip(f"another test session uses {E2E}")
        copy = E2E / "repo"
        if copy.exists():
            shutil.rmtree(copy)
        for rel in _tracked_files():
            src = REPO / rel
            if not src.is_file() or rel.startswith(("figures/", "results/")) or rel == "dvc.lock":
                continue
            dst = copy / rel
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)
        listed = yaml.safe_load((REPO / "conf" / "pipeline.yaml").read_text())["runs"]
        (copy / "conf" / "pipeline.yaml").write_text(yaml.safe_dump(
            {"runs": {r: listed[r] for r in RUNS}, "sweeps": {s: {"args": a} for s, a in SWEEPS.items()}},
            sort_keys=False))
        for f in [*(copy / "conf" / "experiment").glob("*.yaml"), *(copy / "conf" / "sweep").glob("*.yaml"),
                  *(copy / "conf" / "tune").glob("*.yaml")]:
            f.write_text(re.sub(r"^horizon: .*$", f"horizon: {HORIZON}", f.read_text(), flags=re.M))
        # the tune stage at a toy budget (tests/stages/test_tune.py): 4 trials, a population of 2, a family's first run
        for f in (copy / "conf" / "tune").glob("*.yaml"):
            text = re.sub(r"^(\s+)n_trials: .*$", r"\1n_trials: 4", f.read_text(), flags=re.M)
            text = re.sub(r"^(\s+)experiments: \[(\w+),.*\]", r"\1experiments: [\2]", text, flags=re.M)
            f.write_text(re.sub(r"^(\s+)population_size: .*$", r"\1population_size: 2", text, flags=re.M))
        git = ["git", "-c", "user.email=ci@example.invalid", "-c", "user.name=ci"]
        subprocess.run(git + ["init", "-q"], cwd=copy, check=True)
        subprocess.run(git + ["add", "-A"], cwd=copy, check=True)
        subprocess.run(git + ["commit", "-qm", "copy"], cwd=copy, check=True)
        yield copy


def _run(copy, argv):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "AGAT_"))}
    env["NUMBA_CACHE_DIR"] = str(REPO / ".numba_cache" / Path(_numba_cache_dir(str(copy / "pipeline"))).name)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env.pop("DVC_NO_ANALYTICS", None)
    proc = subprocess.run(argv, cwd=copy, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(argv)}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc


@pytest.mark.slow
def test_make_reproduce_of_a_small_pipeline_produces_every_output_and_a_forced_repro_the_same_bytes():
    if shutil.which("git") is None:
        pytest.skip("git not available")
    dvc = [str(Path(sys.executable).parent / "dvc")]
    with _fresh_copy() as copy:
        first = _run(copy, [sys.executable, "-m", "pipeline.stages.reproduce"])  # make reproduce's command
        stages = yaml.safe_load((copy / "dvc.yaml").read_text())["stages"]
        assert [s for s in stages if s.startswith("simulate")] == ["simulate-s2", "simulate-lissajous", "simulate-so3"]
        ran = re.findall(r"Running stage '([^']+)'", first.stdout)
        assert sorted(ran) == sorted(["simulate-s2", "simulate-lissajous", "simulate-so3", "metrics", "figures",
                                      *(f"sweep@{s}" for s in SWEEPS), "sweep_figures", "tune", "report", "paper"]), ran

        for run_id in RUNS:
            for f in ("trajectory.parquet", "meta.json", ".hydra/config.yaml", ".hydra/hydra.yaml"):
                assert (copy / "results" / "runs" / run_id / f).is_file(), (run_id, f)
            assert list((copy / "figures").glob(f"{run_id}_*.pdf")), run_id
            assert list((copy / "figures").glob(f"{run_id}_*.png")), run_id
        assert sorted(p.name for p in (copy / "results" / "runs").iterdir() if p.name != ".agat-locks") == sorted(RUNS)
        assert (copy / "results" / "metrics.json").is_file() and (copy / "results" / "REPORT.md").is_file()
        for ext in ("csv", "md", "tex"):
            assert (copy / "results" / "tables" / f"metrics.{ext}").is_file()
        for sweep in SWEEPS:
            folder = copy / "results" / "sweeps" / sweep
            assert (folder / "outcomes.parquet").is_file() and (folder / "summary.json").is_file(), sweep
            assert list((folder / "figures").glob("*.png")), sweep
        for tuned in yaml.safe_load((copy / "conf" / "tune" / "so3.yaml").read_text())["tune"]["experiments"]:
            assert (copy / "results" / "tune" / tuned / "summary.json").is_file(), tuned
        paper = yaml.safe_load((copy / "conf" / "paper.yaml").read_text())
        for fig in {f for env in paper["environments"] for f in env["panels"].values()}:
            assert (copy / "paper" / "figures" / f"{fig}.pdf").is_file(), fig
        assert (copy / "paper" / "almost-global-tracking.tex").is_file()
        assert not list(copy.rglob("*.tmp")) and not list(copy.rglob(".agat-tmp-*")), "a temporary file was left"

        second = _run(copy, dvc + ["repro"])
        assert "Running stage" not in second.stdout, second.stdout
        assert _run(copy, [sys.executable, "-m", "pipeline.stages.reproduce"]).stdout.strip().endswith(
            "Data and pipelines are up to date.")

        # provenance: every meta.json carries the resolved config, its hash, the code's commit, package versions; the
        # volatile facts (HEAD, dirty flag, host, platform, timing) are in the untracked sidecar results/.volatile/
        metrics = json.loads((copy / "results" / "metrics.json").read_text())
        for run_id in RUNS:
            meta = json.loads((copy / "results" / "runs" / run_id / "meta.json").read_text())
            assert meta["config"]["run_id"] == run_id and meta["config_hash"] == metrics[run_id]["config_hash"]
            assert meta["config"]["horizon"] == HORIZON
            assert len(meta["provenance"]["code"]["commit"]) == 40 and meta["provenance"]["code"]["modified"] is False
            assert meta["provenance"]["packages"]["numpy"] and "platform" not in meta["provenance"]
            assert meta["solver_stats"]["nfev"] > 0 and "wall_s" not in meta["solver_stats"]
            side = json.loads((copy / "results" / ".volatile" / "runs" / f"{run_id}.json").read_text())
            assert side["solver_wall_s"] >= 0 and side["platform"] and len(side["git"]["commit"]) == 40

        def snapshot():
            files = [copy / "dvc.lock", copy / "results" / "metrics.json", copy / "results" / "REPORT.md"]
            for folder in ("results/runs", "results/tables", "results/plots", "figures", "results/sweeps", "paper"):
                files += sorted((copy / folder).rglob("*"))
            return {str(f.relative_to(copy)): f.read_bytes() for f in files if f.is_file()}

        before = snapshot()
        _run(copy, dvc + ["repro", "--force"])
        after = snapshot()
        assert before.keys() == after.keys()
        changed = [k for k in before if before[k] != after[k]]
        assert not changed, f"not byte-identical after dvc repro --force: {changed}"
