"""Basin-study figures: the ECDF of peak |u| and the (K_p, F_diss) heatmap show the numbers they are made from."""
import numpy as np
import pandas as pd

from pipeline.plots import basin as sweep_figures


def test_peak_u_ecdf_counts_singular_states_as_never_reached():
    """ECDF of peak |u| per law: it ends at (#finite peaks)/n — a state whose law became singular (peak inf) keeps the
    curve below 1 — and its x values are the sorted finite peaks."""
    table = pd.DataFrame({"law": ["a"] * 4 + ["b"] * 2, "peak_u": [3.0, 1.0, np.inf, 2.0, 5.0, 4.0]})
    fig = sweep_figures.peak_u_figure(table, u_max=10.0)
    lines = {ln.get_label().split(" ")[0]: ln for ln in fig.axes[0].get_lines() if ln.get_label()[0] in "ab"}
    np.testing.assert_array_equal(lines["a"].get_xdata(), [1.0, 2.0, 3.0])
    np.testing.assert_allclose(lines["a"].get_ydata(), [0.25, 0.5, 0.75])
    np.testing.assert_allclose(lines["b"].get_ydata(), [0.5, 1.0])


def test_grid_heatmap_puts_each_fraction_in_its_cell():
    """Cell (row = F_diss index, column = K_p index, both ascending) shows that cell's fraction converged."""
    rows = [{"law": "bm", "kp": kp, "f_diss": fd, "fraction": kp / 10 - fd / 100, "n": 5}
            for kp in (1.0, 4.0) for fd in (-1.0, -10.0)]
    fig = sweep_figures.grid_figure(rows, "bm")
    image = fig.axes[0].get_images()[0].get_array()
    for r in rows:
        i, j = [-10.0, -1.0].index(r["f_diss"]), [1.0, 4.0].index(r["kp"])
        assert image[i, j] == r["fraction"]
    texts = {(round(t.get_position()[1]), round(t.get_position()[0])): t.get_text() for t in fig.axes[0].texts}
    assert texts[(0, 1)] == f"{4.0 / 10 + 0.1:.2f}"
