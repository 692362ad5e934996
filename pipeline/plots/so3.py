"""Figures of the SO(3) runs (paper figures ``fig7``–``fig10``): entries of R(t), ‖u(t)‖ of both laws, error and ‖u‖."""
from __future__ import annotations

from . import style
from .labels import SO3_LABELS as LAW_LABELS


def figures(run_id: str, meta: dict, traj) -> dict:
    """Per run: error (log) and ‖u‖ (log) against t."""
    ctrl = run_id.split("-", 1)[1]
    return {"error_effort": style.error_effort_figure({LAW_LABELS.get(ctrl, ctrl): style.series(meta, traj)})}


def entries_figure(series: dict, entries=((1, 1), (1, 2))):
    """Paper figures ``fig7``/``fig8``: entries (1,1) and (1,2) of R(t), reference and each controlled trajectory.
    ``series``: {label: (meta, traj)}; the reference is taken from the first run."""
    fig, axes = style.figure(len(entries), height_in=1.0 + 0.9 * len(entries))
    colors = [style.SYS_COLOR, style.ALT_COLOR, "tab:purple"]
    with style.plt.rc_context(style.STYLE):
        first = next(iter(series.values()))[1]
        for ax, (i, j) in zip(axes, entries):
            ax.plot(first["t"], first[f"R_ref_{i}{j}"], color=style.REF_COLOR, label="reference")
            for (label, (meta, traj)), c in zip(series.items(), colors):
                ax.plot(traj["t"], traj[f"R_{i}{j}"], color=c, label=label, linestyle="-" if c == colors[0] else "--")
                style.mark_end(ax, meta["t_end"], meta["status"])
            ax.set_ylabel(f"$R_{{{i}{j}}}$")
        axes[0].legend(loc="best", frameon=False, ncol=1)
        axes[-1].set_xlabel(r"$t$ [s]")
        fig.align_ylabels(axes)
    return fig


def effort_figure(series: dict):
    """Paper figures ``fig9``/``fig10``: ‖u(t)‖₂ of both laws (linear scale). ``series``: {label: (meta, traj)}."""
    fig, axes = style.figure(1, height_in=2.0)
    colors = [style.SYS_COLOR, style.ALT_COLOR, "tab:purple"]
    with style.plt.rc_context(style.STYLE):
        for (label, (meta, traj)), c in zip(series.items(), colors):
            axes[0].plot(traj["t"], traj["u_norm"], color=c, label=label)
            style.mark_end(axes[0], meta["t_end"], meta["status"])
        axes[0].set_ylabel(r"$\|u\|_2$")
        axes[0].set_xlabel(r"$t$ [s]")
        axes[0].legend(loc="upper right", frameon=False)
    return fig


def group_figures(runs: dict) -> dict:
    """Per experiment: ``<exp>_entries`` (fig7–fig8), ``<exp>_effort`` (fig9 for so3_ic1, fig10 for so3_ic2) and
    ``<exp>_compare`` (error and ‖u‖ on log scales)."""
    by_exp: dict[str, dict] = {}
    for run_id, (meta, traj) in runs.items():
        exp, ctrl = run_id.split("-", 1)
        by_exp.setdefault(exp, {})[LAW_LABELS.get(ctrl, ctrl)] = (meta, traj)
    out = {}
    for exp, series in by_exp.items():
        series = dict(sorted(series.items()))
        out[f"{exp}_entries"] = entries_figure(series)
        out[f"{exp}_effort"] = effort_figure(series)
        out[f"{exp}_compare"] = style.error_effort_figure(
            {lab: style.series(m, tr) for lab, (m, tr) in series.items()})
    return out
