"""Stage ``simulate-<family>``: the pinned paper runs of one experiment family (``runs:`` in conf/pipeline.yaml) in one
process and its workers.

    python -m pipeline.stages.simulate_runs s2_run1-agat_exact s2_run1-agat_printed s2_run2-agat_exact

Each run is exactly ``python -m pipeline.stages.simulate experiment=<e> controller=<c> progress=false``: the same Hydra
composition, the same checks before anything is written (``cli._job``, ``simulate.validate``, ``cli.check_outputs``:
the config, the initial state, the folder ``results/runs/<run_id>/``), the same lock and the same task
(``simulate.job``: the folder written aside and swapped in, meta.json last, the untracked sidecar
``results/.volatile/runs/<run_id>.json``), so the run folders are byte-identical to the single-run command's. What the
runs of a stage share is what a process costs: Python, the imports, Hydra's set-up and the kernels, paid once per
stage instead of once per run (issue 27); the runs after the first are shared out to one forked process per CPU
(``--workers``).

Every run is composed and checked before the first one starts: a bad config stops the stage with one line and exit
status 2, nothing written. A run that fails while it runs leaves its previous folder as it was (``io.staged_dir``);
the other runs still run, and the stage ends with exit status 1 naming the failed runs, so DVC records nothing for it
and the next ``dvc repro`` runs it again. The stage's own wall time goes to ``results/.volatile/stages/<name>.json``.
"""
from __future__ import annotations

import argparse
import copy
import os
import sys
import time
import traceback
from pathlib import Path

from ..spec import ConfigError
from . import io
from .results import PIPELINE, BadInput, fail, pipeline_config

STAGE_PREFIX = "simulate-"
"""dvc.yaml names the stage of the runs of family ``f`` ``simulate-<f>`` (``dvc_stages``)."""


def stage_name(families: list[str]) -> str:
    return STAGE_PREFIX + "+".join(dict.fromkeys(families))


def overrides_of(entry: dict) -> list[str]:
    """The command line of a pinned run, as dvc.yaml ran it when every run was its own stage (the run folder's
    ``.hydra/overrides.yaml`` records it)."""
    return [f"experiment={entry['experiment']}", f"controller={entry['controller']}", "progress=false"]


def plan(run_ids: list[str], listed: dict, planner) -> tuple[list[tuple[str, object, object]], Path]:
    """([(run_id, composed config, checked job)] for every run, results_dir), each composed as Hydra composes
    ``simulate`` (the mode override Hydra adds for a single run included); ``ConfigError`` names the first bad key or
    folder."""
    from hydra.types import RunMode

    from . import cli, simulate
    from .config import results_dir

    out = []
    for run_id in run_ids:
        overrides = overrides_of(listed[run_id])
        try:
            cfg = planner.compose([*overrides, "hydra.mode=RUN"], RunMode.RUN)
            job = cli._job(copy.deepcopy(cfg), overrides, False, 0)
            simulate.validate(job.plain)
        except ConfigError:
            raise
        except Exception as exc:  # Hydra/OmegaConf composition errors: their message, no traceback
            raise ConfigError(run_id, " ".join(overrides), cli.composition_message(exc)) from None
        folder = results_dir(job.plain.get("results_dir")) / "runs" / run_id
        if job.output_dir.resolve() != folder:
            raise ConfigError("run_id", job.plain.get("run_id"), f"conf/pipeline.yaml lists it as {run_id!r}, whose "
                              f"folder is {folder}", "name the run <experiment>-<controller> in conf/pipeline.yaml")
        out.append((run_id, cfg, job))
    return out, cli.check_outputs([job for _, _, job in out], ("runs",), False)


_PLANNED: list = []
"""(planned runs, planner) of ``run_all``, inherited by its forked workers (addressed by index)."""


def run_one(i: int) -> bool:
    """Run planned job ``i`` as Hydra's ``run`` does (``run_job`` with the composed config); False if it failed."""
    from hydra.core.utils import run_job
    from hydra.types import HydraContext

    from . import cli, simulate

    planned, planner = _PLANNED
    run_id, cfg, _job = planned[i]
    callbacks = cli.hydra_private().callbacks(cfg)
    try:
        callbacks.on_run_start(config=cfg, config_name=planner.config_name)
        ret = run_job(hydra_context=HydraContext(config_loader=planner.loader, callbacks=callbacks),
                      task_function=simulate.job, config=cfg, job_dir_key="hydra.run.dir", job_subdir_key=None,
                      configure_logging=True)
        callbacks.on_run_end(config=cfg, config_name=planner.config_name, job_return=ret)
        ret.return_value  # re-raises the task's exception
    except SystemExit as exc:  # a ConfigError inside the task: its line is printed already
        return exc.code in (0, None)
    except Exception:
        traceback.print_exc()
        print(f"error: {run_id}: the run failed (traceback above); its previous folder is kept", file=sys.stderr)
        return False
    finally:
        sys.stdout.flush()
    return True


def run_all(planned: list[tuple[str, object, object]], planner, workers: int = 1) -> list[str]:
    """Run every planned job; returns the run ids that failed. With ``workers`` > 1 the first run goes first in this
    process (it loads the family's kernels, which the workers then inherit) and the others are shared out to that
    many forked processes: the runs are independent and each writes only its own folder, so the bytes do not depend
    on it."""
    global _PLANNED
    _PLANNED = [planned, planner]
    try:
        ok = [run_one(0), *io.forked_map(run_one, range(1, len(planned)), workers)]
    finally:
        _PLANNED = []
    return [run_id for (run_id, _, _), good in zip(planned, ok) if not good]


def main(argv: list[str] | None = None) -> int:
    started = time.perf_counter()
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="run ids listed under runs: in conf/pipeline.yaml")
    ap.add_argument("--pipeline", default=str(PIPELINE), help="the list of runs (default: <repo>/conf/pipeline.yaml)")
    ap.add_argument("--workers", type=int, help="processes that share the runs (default: $AGAT_WORKERS, else the "
                                                "CPUs this process may use)")
    args = ap.parse_args(argv)
    try:
        if args.workers is None:
            args.workers = io.workers()
        listed = pipeline_config(args.pipeline).get("runs") or {}
        unknown = [r for r in args.runs if r not in listed]
        if unknown:
            raise BadInput(f"{args.pipeline}: lists no run {', '.join(unknown)}; dvc.yaml is out of date with it "
                           f"(`python -m pipeline.stages.dvc_stages` brings it up to date; make reproduce runs it)")
        bad = [r for r in args.runs if not isinstance(listed[r], dict) or
               not all(isinstance(listed[r].get(k), str) for k in ("experiment", "controller"))]
        if bad:
            raise BadInput(f"{args.pipeline}: run {bad[0]}: expected {{experiment: <name>, controller: <name>}}, got "
                           f"{listed[bad[0]]!r}")
    except (BadInput, ConfigError) as err:
        return fail(err)

    from . import cli, simulate
    from .provenance import write_volatile

    planner = cli.Planner(simulate.main, cli.hydra_private().args_parser().parse_args([]), "config")
    try:
        try:
            planned, root = plan(args.runs, listed, planner)
        except ConfigError as err:
            return fail(err)
        outs = [job.output_dir for _, _, job in planned]
        try:
            with io.holding(*outs):
                for out in outs:
                    io.remove_stale(out.parent, [out.name])
                    io.remove_stale(out)
                failed = run_all(planned, planner, args.workers)
        except io.Locked as err:
            return fail(err)
    finally:
        planner.close()
    name = stage_name([job.plain["experiment"]["manifold"] for _, _, job in planned])
    write_volatile(root / "stages" / name, {"runs": args.runs, "failed": failed,
                                            "stage_wall_s": round(time.perf_counter() - started, 3)}, root)
    if failed:
        print(f"error: {len(failed)} of {len(args.runs)} runs failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
