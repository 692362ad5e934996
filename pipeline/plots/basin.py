"""Figures of a basin study (``results/sweeps/<name>/outcomes.parquet``): outcome over the initial state, the peak-|u|
distribution per law, the fraction converged over the (K_p, F_diss) grid."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..sim.batch import OUTCOMES
from . import style

COLORS = {"converged": "tab:green", "breakdown": "tab:red", "not_converged": "tab:gray"}
AXIS_LABELS = {  # family → (initial angle, initial relative speed), as computed by the family's basin_initial_states
    "s2": (r"initial angle to the reference [rad]", r"$|\dot\gamma - T\dot\gamma_r|(0)$ [rad/s]"),
    "so3": (r"initial angle of $R_r^\top R$ [rad]", r"$|\Omega - \mathrm{Ad}_{R^{-1}R_r} v_r|(0)$ [rad/s]"),
    "lissajous": (r"initial arc distance to the reference", r"$|\dot\gamma - \dot\gamma_r|(0)$"),
}


def basin_figure(table: pd.DataFrame, family: str = "s2"):
    """Outcome over the initial state: initial angle to the reference against initial relative speed, one panel per law."""
    xlabel, ylabel = AXIS_LABELS[family]
    laws = list(dict.fromkeys(table["law"]))
    fig, axes = style.figure(len(laws), height_in=1.0 + 1.3 * len(laws))
    with style.plt.rc_context(style.STYLE):
        for ax, law in zip(axes, laws):
            sub = table[table["law"] == law]
            for name in OUTCOMES:
                pts = sub[sub["outcome"] == name]
                ax.scatter(pts["initial_angle"], pts["initial_rel_speed"], s=2, color=COLORS[name],
                           label=f"{name} ({len(pts)})", rasterized=True)
            ax.set_ylabel(ylabel)
            ax.set_title(law)
            ax.legend(loc="upper right", frameon=False, markerscale=3)
        axes[-1].set_xlabel(xlabel)
    return fig


def peak_u_figure(table: pd.DataFrame, u_max: float | None = None):
    """The peak-|u| distribution per law: empirical CDF of max_t |u(t)| over the sampled states (log x; a law that
    became singular counts at +inf and so never reaches 1), with the control cap marked."""
    laws = list(dict.fromkeys(table["law"]))
    fig, (ax,) = style.figure(1, height_in=2.0)
    with style.plt.rc_context(style.STYLE):
        for law in laws:
            pu = np.sort(table.loc[table["law"] == law, "peak_u"].to_numpy(dtype=float))
            finite = pu[np.isfinite(pu) & (pu > 0)]
            ecdf = np.arange(1, finite.size + 1) / pu.size
            ax.step(finite, ecdf, where="post", label=f"{law} (n = {pu.size})")
        if u_max is not None:
            ax.axvline(u_max, color="k", linestyle="--", linewidth=0.7)
            ax.annotate("u_max", (u_max, 0.02), xytext=(-22, 0), textcoords="offset points", fontsize=6)
        ax.set_xscale("log")
        ax.set_ylim(0, 1.02)
        ax.set_xlabel(r"peak $|u|$ over the run")
        ax.set_ylabel("fraction of initial states")
        ax.legend(loc="center", bbox_to_anchor=(0.5, 0.4), frameon=False)
    return fig


def grid_figure(rows: list[dict], law: str):
    """Fraction converged over the (K_p, F_diss) grid as a heatmap, annotated with the fractions."""
    rows = [r for r in rows if r["law"] == law]
    kps = sorted({r["kp"] for r in rows})
    fds = sorted({r["f_diss"] for r in rows})
    frac = np.full((len(fds), len(kps)), np.nan)
    for r in rows:
        frac[fds.index(r["f_diss"]), kps.index(r["kp"])] = r["fraction"]
    fig, (ax,) = style.figure(1, height_in=2.6)
    with style.plt.rc_context(style.STYLE):
        im = ax.imshow(frac, origin="lower", vmin=0, vmax=1, cmap="viridis", aspect="auto")
        ax.set_xticks(range(len(kps)), [f"{k:g}" for k in kps])
        ax.set_yticks(range(len(fds)), [f"{f:g}" for f in fds])
        ax.set_xlabel(r"$K_p$")
        ax.set_ylabel(r"$F_{diss}$")
        ax.grid(False)
        for (i, j), val in np.ndenumerate(frac):
            ax.text(j, i, f"{val:.2f}", ha="center", va="center", fontsize=6, color="w" if val < 0.6 else "k")
        ax.set_title(f"fraction converged, {law} (n = {rows[0]['n']} per cell)")
        fig.colorbar(im, ax=ax)
    return fig
