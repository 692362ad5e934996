"""The results store as the later stages read it: the list of pinned runs (conf/pipeline.yaml) and one run's files."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import yaml

from . import io


class MissingRun(RuntimeError):
    pass


def pipeline_runs(path: Path = Path("conf/pipeline.yaml")) -> list[str]:
    """The run ids DVC simulates (``runs:`` in conf/pipeline.yaml), in their listed order."""
    return list((yaml.safe_load(path.read_text()) or {}).get("runs", {}))


def load_run(run_dir: Path) -> tuple[dict, pd.DataFrame]:
    """(meta.json, trajectory.parquet) of a finished run; ``MissingRun`` if either is missing."""
    meta_path, traj_path = run_dir / "meta.json", run_dir / "trajectory.parquet"
    if not meta_path.exists() or not traj_path.exists():
        raise MissingRun(
            f"{run_dir}: no finished simulation (meta.json / trajectory.parquet missing); "
            f"run `dvc repro` or `python -m pipeline.stages.simulate experiment=… controller=…` first"
        )
    return io.read_json(meta_path), pd.read_parquet(traj_path)
