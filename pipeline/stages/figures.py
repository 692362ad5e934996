"""Stage ``figures``: every figure of every run listed in conf/pipeline.yaml → figures/<run>_<name>.{pdf,png}.

    python -m pipeline.stages.figures

Each family's figure module (``pipeline.plots.FIGURES``) says which figures it draws (``figures(run_id, meta, traj)`` per run and, optionally,
``group_figures(runs)`` across runs of the same family). A run that stopped early is drawn up to where it ended,
with a dashed line and its status.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..plots import FIGURES
from .io import save_figure
from .results import MissingRun, load_run, pipeline_runs


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default="results")
    ap.add_argument("--out", default="figures")
    args = ap.parse_args(argv)
    out = Path(args.out)
    loaded: dict[str, dict] = {}
    try:
        for run_id in pipeline_runs():
            meta, traj = load_run(Path(args.results) / "runs" / run_id)
            loaded.setdefault(meta["family"], {})[run_id] = (meta, traj)
    except MissingRun as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    written = []
    for family_name, runs in loaded.items():
        maker = FIGURES[family_name]
        for run_id, (meta, traj) in runs.items():
            for name, fig in maker.figures(run_id, meta, traj).items():
                written += save_figure(fig, out / f"{run_id}_{name}")
        for name, fig in maker.group_figures(runs).items():
            written += save_figure(fig, out / name)
    print(f"wrote {len(written)} files to {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
