"""Stage ``simulate``: one run = one experiment × one controller.

    python -m pipeline.stages.simulate experiment=s2_run1 controller=agat_exact
    python -m pipeline.stages.simulate experiment=s2_run1 controller.kp=2            # override a gain
    python -m pipeline.stages.simulate -m experiment=s2_run1 controller.kp=1,2,4     # Hydra multirun (a sweep)

Writes into the Hydra output dir (``results/runs/<run_id>/`` for a single run): ``trajectory.parquet`` and, last,
``meta.json`` (resolved config, status, solver statistics, initial-state corrections, provenance). Bad config values
end the run with one line on stderr and exit status 2.
"""
from __future__ import annotations

import sys
import warnings
from pathlib import Path

import hydra
import pandas as pd
from omegaconf import DictConfig

from .. import families
from ..spec import config_hash
from . import io
from .cli import run_hydra, stage_task
from .config import run_spec
from .provenance import provenance


def run(cfg_plain: dict, out_dir: Path, progress: bool = False) -> dict:
    """Simulate one run from a resolved config and write its outputs into ``out_dir``. Returns meta."""
    spec = run_spec(cfg_plain)
    (out_dir / "meta.json").unlink(missing_ok=True)  # meta.json marks a finished run: never leave a stale one
    for stale in out_dir.glob(".*.tmp"):  # temporary files of an interrupted earlier run
        stale.unlink()
    sim = families.run(spec, progress=progress)
    for message in sim.warnings:
        print(f"warning: {message}", file=sys.stderr)
    result = sim.result
    io.write_parquet(out_dir / "trajectory.parquet", pd.DataFrame(sim.columns))
    meta = {
        "run_id": spec.run_id,
        "family": spec.family,
        "status": result.status,
        "t_end": result.t_end,
        "reason": result.reason,
        "solver_stats": result.stats,
        "initial_state_corrections": sim.corrections,
        "config": cfg_plain,
        "config_hash": config_hash(cfg_plain),
        "provenance": provenance(),
    }
    io.write_json(out_dir / "meta.json", meta)
    return meta


def validate(cfg_plain: dict) -> None:
    """Every check that can fail before simulating: the typed spec (family checks included) and the initial-state
    policy."""
    spec = run_spec(cfg_plain)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        families.FAMILIES[spec.family].initial_state(spec)


@hydra.main(config_path="../../conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> None:
    meta = stage_task(cfg, lambda plain, out_dir: run(plain, out_dir, progress=bool(plain.get("progress", True))))
    line = f"{meta['run_id']}: {meta['status']} at t = {meta['t_end']:.4g} s"
    if meta["reason"]:
        line += f" ({meta['reason']})"
    print(line + f"  [{meta['solver_stats']['nfev']} rhs evaluations, {meta['solver_stats']['wall_s']} s]")


if __name__ == "__main__":
    run_hydra(main, validate=validate)
