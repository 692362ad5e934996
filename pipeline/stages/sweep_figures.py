"""Stage ``sweep_figures``: results/sweeps/<name>/ → <out>/<name>_basin, <name>_peak_u and <name>_grid_<law>
(each .pdf and .png).

    python -m pipeline.stages.sweep_figures --sweep results/sweeps/s2_basin --out results/sweeps/s2_basin/figures
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from ..plots.basin import basin_figure, grid_figure, peak_u_figure
from . import io


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweep", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    d, out = Path(args.sweep), Path(args.out)
    if not (d / "summary.json").exists():
        print(f"error: {d}: no finished study (summary.json missing); run python -m pipeline.stages.sweep first",
              file=sys.stderr)
        return 2
    summary = io.read_json(d / "summary.json")
    table = pd.read_parquet(d / "outcomes.parquet")
    basin = basin_figure(table[table["part"] == "basin"], summary.get("family", "s2"))
    written = io.save_figure(basin, out / f"{summary['name']}_basin")
    written += io.save_figure(peak_u_figure(table[table["part"] == "basin"], summary.get("u_max")),
                             out / f"{summary['name']}_peak_u")
    for law in dict.fromkeys(r["law"] for r in summary["grid"]):
        written += io.save_figure(grid_figure(summary["grid"], law), out / f"{summary['name']}_grid_{law}")
    print(f"wrote {len(written)} files to {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
