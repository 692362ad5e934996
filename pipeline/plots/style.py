"""Figure style and the makers shared by the families' figures: IEEE single-column size, mathtext (no LaTeX install
needed). Pure: functions return matplotlib Figures; ``pipeline.stages.io.save_figure`` writes them (deterministic
PDF/PNG bytes with ``PDF_METADATA``/``PNG_METADATA``)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .labels import controller_label, run_label  # noqa: E402


COLUMN_WIDTH_IN = 3.5  # IEEE single column
REF_COLOR, SYS_COLOR, ALT_COLOR = "tab:blue", "tab:red", "tab:green"
STYLE = {
    "font.size": 8, "axes.labelsize": 8, "axes.titlesize": 8, "legend.fontsize": 7, "xtick.labelsize": 7,
    "ytick.labelsize": 7, "lines.linewidth": 1.0, "axes.grid": True, "grid.alpha": 0.3, "grid.linewidth": 0.5,
    "figure.dpi": 100, "savefig.dpi": 300, "savefig.bbox": "tight", "savefig.pad_inches": 0.02,
    "text.usetex": False, "mathtext.fontset": "cm", "svg.hashsalt": "agat",
}
PNG_METADATA = {"Software": None}
PDF_METADATA = {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None}


def figure(nrows: int = 1, height_in: float = 2.2, sharex: bool = True, **kw):
    """A column-wide figure with nrows stacked axes, laid out by matplotlib's constrained layout (labels, ticks and
    legends outside the axes all fit inside the figure)."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(nrows, 1, figsize=(COLUMN_WIDTH_IN, height_in), sharex=sharex,
                                 squeeze=False, layout="constrained", **kw)
    return fig, axes[:, 0]


DECADES_LOG = 2.0
"""A panel of |u| whose positive values span more than this many decades is drawn on a log axis."""


def log_if_decades(ax, values) -> None:
    """Set the y axis of ``ax`` to log when the positive finite ``values`` span more than DECADES_LOG decades."""
    v = np.concatenate([np.asarray(a, dtype=float).ravel() for a in values]) if len(values) else np.zeros(0)
    v = v[np.isfinite(v) & (v > 0)]
    if v.size and np.log10(v.max() / v.min()) > DECADES_LOG:
        ax.set_yscale("log")


def legend_above(ax, ncol: int = 2, **kw):
    """The axes' legend in a row above it (outside the data area, so it never covers data)."""
    return ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.02, 1.0, 0.1), mode="expand", ncol=ncol,
                     borderaxespad=0.0, frameon=False, **kw)


def legend_below(fig, handles, labels, ncol: int = 3, **kw):
    """One legend for the whole figure, centred below its axes (constrained layout makes room for it)."""
    return fig.legend(handles, labels, loc="outside lower center", ncol=ncol, frameon=False, **kw)


def mark_end(ax, t_end: float, status: str, fontsize: float = 6, inside: bool | None = None) -> None:
    """A dashed vertical line where a run stopped early, labelled with its status. The label sits on the side of the
    line with room for it, so that it stays inside the axes: left of the line if ``inside`` (with a white box: the
    paper-sized panels), right of it if ``inside`` is False, and by default left in the right half of the axes."""
    if status != "ok":
        ax.axvline(t_end, color="k", linestyle="--", linewidth=0.7)
        if inside is None:
            x0, x1 = ax.get_xlim()
            inside = (t_end - x0) > 0.5 * (x1 - x0) if x1 > x0 else True
        ax.annotate(status, (t_end, 1.0), xycoords=("data", "axes fraction"), xytext=(-2 if inside else 2, -8),
                    textcoords="offset points", fontsize=fontsize, ha="right" if inside else "left",
                    bbox={"facecolor": "white", "edgecolor": "none", "pad": 0.3, "alpha": 0.8} if inside else None,
                    annotation_clip=False)


def coordinates_figure(t, ref, sys, status: str, t_end: float, labels=("x", "y", "z"), sys_label="system"):
    """Paper figures fig1–fig6 / liss11–liss23: each coordinate of reference (blue) and system (red) against t."""
    ref, sys = np.asarray(ref), np.asarray(sys)
    fig, axes = figure(len(labels), height_in=1.0 + 0.9 * len(labels))
    with plt.rc_context(STYLE):
        for i, (ax, lab) in enumerate(zip(axes, labels)):
            ax.plot(t, ref[:, i], color=REF_COLOR, label="reference")
            ax.plot(t, sys[:, i], color=SYS_COLOR, label=sys_label)
            ax.set_ylabel(f"${lab}$")
            mark_end(ax, t_end, status)
        legend_above(axes[0], ncol=2)
        axes[-1].set_xlabel(r"$t$ [s]")
        fig.align_ylabels(axes)
    return fig


def error_effort_figure(series: dict, error_label: str = "tracking error [rad]"):
    """Tracking error (log) and |u| (log) against t. ``series``: {label: (t, error, u_norm, status, t_end)}.

    One run: the legend above the axes, a run that stopped early marked by a dashed line with its status. Several
    runs (the compare figures): where each stopped early is a dashed line in its colour and is said in its legend
    entry ("… — breakdown at t = 0.39 s"), not by texts that would pile up where runs stop close together; the legend
    sits below the axes, one entry per row."""
    multi = len(series) > 1
    fig, axes = figure(2, height_in=3.0 + (0.2 * len(series) if multi else 0.0))
    colors = [SYS_COLOR, ALT_COLOR, "tab:purple", "tab:orange"]
    handles = []
    with plt.rc_context(STYLE):
        for (label, (t, err, un, status, t_end)), c in zip(series.items(), colors):
            err = np.where(np.asarray(err) > 0, err, np.nan)
            if multi and status != "ok":
                label = f"{label} — {status} at t = {t_end:.3g} s"
            handles += axes[0].semilogy(t, err, color=c, label=label)
            axes[1].semilogy(t, np.where(np.asarray(un) > 0, un, np.nan), color=c, label=label)
            for ax in axes:
                if not multi:
                    mark_end(ax, t_end, status)
                elif status != "ok":
                    ax.axvline(t_end, color=c, linestyle="--", linewidth=0.7)
        axes[0].set_ylabel(error_label)
        axes[1].set_ylabel(r"$\|u\|$")
        axes[1].set_xlabel(r"$t$ [s]")
        if multi:
            legend_below(fig, handles, [h.get_label() for h in handles], ncol=1)
        else:
            legend_above(axes[0], ncol=1)
        fig.align_ylabels(axes)
    return fig


def axes_3d(title: str = ""):
    """A square 3-D axes with x, y, z labels (for paths on an embedded manifold)."""
    with plt.rc_context(STYLE):
        fig = plt.figure(figsize=(COLUMN_WIDTH_IN, COLUMN_WIDTH_IN), layout="constrained")
        ax = fig.add_subplot(projection="3d")
        ax.set_box_aspect((1, 1, 1), zoom=0.85)  # room for the z label inside the column-wide square
        ax.locator_params(nbins=4)  # tick labels that do not collide at this size
        ax.set_xlabel("$x$")
        ax.set_ylabel("$y$")
        ax.set_zlabel("$z$")
        if title:
            ax.set_title(title)
    return fig, ax


def draw_paths_3d(ax, ref, sys) -> None:
    """Reference (blue) and system (red) paths on a 3-D axes; dots mark the starts."""
    with plt.rc_context(STYLE):
        for path, c, lab in ((ref, REF_COLOR, "reference"), (sys, SYS_COLOR, "system")):
            path = np.asarray(path)
            ax.plot(path[:, 0], path[:, 1], path[:, 2], color=c, label=lab)
            ax.scatter(*path[0], color=c, s=12)
        ax.legend(loc="upper left", frameon=False)


def sphere_figure(ref, sys, title: str = ""):
    """3-D view: both paths on a drawn unit sphere (reference blue, system red; circles mark the starts)."""
    fig, ax = axes_3d(title)
    draw_unit_sphere(ax)
    draw_paths_3d(ax, ref, sys)
    return fig


def draw_unit_sphere(ax, n: int = 24, linewidth: float = 0.3) -> None:
    """A light wireframe of the unit sphere on a 3-D axes (2n meridians, n parallels)."""
    with plt.rc_context(STYLE):
        uu, vv = np.meshgrid(np.linspace(0, 2 * np.pi, 2 * n), np.linspace(0, np.pi, n))
        ax.plot_wireframe(np.cos(uu) * np.sin(vv), np.sin(uu) * np.sin(vv), np.cos(vv), color="0.8",
                          linewidth=linewidth)


def series(meta: dict, traj) -> tuple:
    """One run as an ``error_effort_figure`` series: (t, error, u_norm, status, t_end)."""
    return (traj["t"].to_numpy(), traj["error"].to_numpy(), traj["u_norm"].to_numpy(), meta["status"], meta["t_end"])


def embedded_paths(traj) -> tuple:
    """(reference, system) paths of a run on a curve or surface in R³, each (n, 3)."""
    return (traj[["gamma_ref_x", "gamma_ref_y", "gamma_ref_z"]].to_numpy(),
            traj[["gamma_x", "gamma_y", "gamma_z"]].to_numpy())


def embedded_run_figures(run_id: str, meta: dict, traj, view_3d, name_3d: str, error_label: str) -> dict:
    """The per-run figures of a curve or surface in R³: coordinates of reference and system against t (the paper's
    coordinate figures), a 3-D view (``view_3d(ref, sys, title)``), and error (log) and |u| against t."""
    t = traj["t"].to_numpy()
    ref, sys = embedded_paths(traj)
    return {
        "coordinates": coordinates_figure(t, ref, sys, meta["status"], meta["t_end"]),
        name_3d: view_3d(ref, sys, run_id),
        "error_effort": error_effort_figure({run_label(run_id): series(meta, traj)}, error_label=error_label),
    }


def compare_by_experiment(runs: dict, error_label: str = "tracking error [rad]") -> dict:
    """Per experiment: error and |u| of every controller in one figure, named ``<experiment>_compare``.
    ``runs``: {run_id: (meta, traj)} with run ids ``<experiment>-<controller>``."""
    by_exp: dict[str, dict] = {}
    for run_id, (meta, traj) in runs.items():
        exp, ctrl = run_id.split("-", 1)
        by_exp.setdefault(exp, {})[controller_label(ctrl)] = series(meta, traj)
    return {f"{exp}_compare": error_effort_figure(series, error_label=error_label) for exp, series in by_exp.items()}
