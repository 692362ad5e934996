"""SO(3) figures: the reproductions of the paper's figures (entries fig7/fig8, ‖u‖ fig9/fig10) show the paper's
window [0, 20 s] of a longer run; the log-scale comparison shows the whole run."""
import numpy as np
import pandas as pd

from pipeline.plots import so3


def _run(T=60.0, dt=0.01):
    t = np.round(np.arange(0, T + dt / 2, dt), 10)
    cols = {"t": t, "error": np.exp(-t / 5), "u_norm": 1 + np.exp(-t)}
    for i, j in ((1, 1), (1, 2)):
        cols[f"R_{i}{j}"] = np.cos(t)
        cols[f"R_ref_{i}{j}"] = np.sin(t)
    return {"status": "ok", "t_end": T}, pd.DataFrame(cols)


def _x_extent(fig):
    return max(float(np.max(line.get_xdata())) for ax in fig.axes for line in ax.get_lines() if len(line.get_xdata()))


def test_paper_figures_keep_the_first_20_s_and_the_comparison_the_whole_run():
    figs = so3.group_figures({"so3_ic1-agat_lie": _run(), "so3_ic1-bullo_murray": _run()})
    assert _x_extent(figs["so3_ic1_entries"]) == so3.PAPER_WINDOW == 20.0
    assert _x_extent(figs["so3_ic1_effort"]) == 20.0
    assert _x_extent(figs["so3_ic1_compare"]) == 60.0
