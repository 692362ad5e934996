"""Paper-sized panels: one subfigure of the paper each, drawn at the size it is printed at (issue 16).

The paper sets its coordinate and 3-D figures as three subfigures of width ``0.15\\textwidth`` in one column, and its
SO(3) figures as two of ``0.18\\textwidth``; IEEEtran's ``\\textwidth`` is 516 pt, so a panel is 77.4 pt = 1.075 in
(``SUBFIG_15_IN``) or 92.9 pt = 1.29 in (``SUBFIG_18_IN``) wide. The column-width figures of ``style`` would be shrunk
to a third there and become unreadable, so these are drawn at the panel's size with fonts that read at 1:1 (5–6 pt
ticks and labels, the paper's own subfigure captions name the coordinate). ``pipeline.stages.paper`` enlarges each
panel's PDF by 1/scale so that the source's own ``\\includegraphics[scale=…]`` prints it at exactly this size.
"""
from __future__ import annotations

import numpy as np

from . import style

TEXTWIDTH_IN = 516 / 72.27  # IEEEtran journal \textwidth: 516 TeX points
SUBFIG_15_IN = 0.15 * TEXTWIDTH_IN
SUBFIG_18_IN = 0.18 * TEXTWIDTH_IN
TICKS = {"labelsize": 5, "length": 2.0, "width": 0.4, "pad": 1.5}
PANEL_STYLE = {**style.STYLE, "font.size": 6, "axes.labelsize": 6, "legend.fontsize": 4.5, "lines.linewidth": 0.8,
               "axes.linewidth": 0.4, "axes.labelpad": 1.0, "grid.linewidth": 0.3}
LEGEND_ABOVE = {"loc": "lower left", "bbox_to_anchor": (0.0, 1.0), "ncol": 2, "frameon": False, "handlelength": 1.2,
                "columnspacing": 0.6, "handletextpad": 0.4, "borderaxespad": 0.1, "borderpad": 0.0}
# The three views of a 3-D panel row (elevation, azimuth in degrees): oblique, from above (+z), from the front (−y).
VIEWS_3D = {"oblique": (25.0, -60.0), "top": (90.0, -90.0), "front": (0.0, -90.0)}


def _panel(width_in: float, height_in: float, projection: str | None = None):
    """A figure that, saved with ``style.STYLE``'s tight bounding box and its padding, is at most ``width_in`` wide."""
    pad = 2 * style.STYLE["savefig.pad_inches"] + 0.005
    with style.plt.rc_context(PANEL_STYLE):
        fig = style.plt.figure(figsize=(width_in - pad, height_in - pad), layout="constrained")
        fig.get_layout_engine().set(w_pad=0.01, h_pad=0.01)
        ax = fig.add_subplot(projection=projection)
        ax.tick_params(**TICKS)
    return fig, ax


def coordinate_panels(t, ref, sys, status: str, t_end: float, labels=("x", "y", "z")) -> dict:
    """Paper subfigures fig1–fig6 / liss11–liss23: ``{"panel_<x|y|z>": Figure}``, one coordinate of the reference
    (blue) and the system (red) against t each. ``ref``, ``sys``: (n, 3)."""
    ref, sys = np.asarray(ref), np.asarray(sys)
    out = {}
    for i, lab in enumerate(labels):
        fig, ax = _panel(SUBFIG_15_IN, 0.95)
        with style.plt.rc_context(PANEL_STYLE):
            ax.plot(t, ref[:, i], color=style.REF_COLOR)
            ax.plot(t, sys[:, i], color=style.SYS_COLOR)
            style.mark_end(ax, t_end, status, fontsize=4.5, inside=True)
            ax.set_ylabel(f"${lab}$")
            ax.set_xlabel(r"$t$ [s]")
        out[f"panel_{lab}"] = fig
    return out


def view_panels(draw_scene, views: dict = VIEWS_3D) -> dict:
    """The paper's rows of three 3-D subfigures: ``{"panel_3d_<view>": Figure}``, the scene ``draw_scene(ax)`` seen
    from each (elevation, azimuth) of ``views``, without axes (the note under the paper's figure names the views)."""
    out = {}
    for name, (elev, azim) in views.items():
        fig, ax = _panel(SUBFIG_15_IN, SUBFIG_15_IN, projection="3d")
        with style.plt.rc_context(PANEL_STYLE):
            ax.set_box_aspect((1, 1, 1), zoom=1.3)
            draw_scene(ax)
            ax.view_init(elev=elev, azim=azim)
            ax.set_axis_off()
        out[f"panel_3d_{name}"] = fig
    return out


def sphere_view_panels(ref, sys) -> dict:
    """``view_panels`` of both paths on the unit sphere (reference blue, system red; dots mark the starts)."""
    def scene(ax):
        style.draw_unit_sphere(ax, n=12, linewidth=0.2)
        for path, c in ((np.asarray(ref), style.REF_COLOR), (np.asarray(sys), style.SYS_COLOR)):
            ax.plot(path[:, 0], path[:, 1], path[:, 2], color=c, linewidth=0.5)
            ax.plot(*path[0], "o", color=c, markersize=2)
    return view_panels(scene)


def entry_panels(series: dict, entries=((1, 1), (1, 2))) -> dict:
    """Paper subfigures fig7/fig8: ``{"panel_R<ij>": Figure}``, entry (i, j) of R(t) of the reference and of each
    controlled trajectory. ``series``: {label: (meta, traj)}; the reference is taken from the first run."""
    colors = [style.SYS_COLOR, style.ALT_COLOR, "tab:purple"]
    first = next(iter(series.values()))[1]
    out = {}
    for i, j in entries:
        fig, ax = _panel(SUBFIG_18_IN, 1.05)
        with style.plt.rc_context(PANEL_STYLE):
            ax.plot(first["t"], first[f"R_ref_{i}{j}"], color=style.REF_COLOR, label="ref.")
            for (label, (meta, traj)), c in zip(series.items(), colors):
                ax.plot(traj["t"], traj[f"R_{i}{j}"], color=c, label=label, linestyle="-" if c == colors[0] else "--")
                style.mark_end(ax, meta["t_end"], meta["status"], fontsize=4.5, inside=True)
            ax.set_ylabel(f"$R_{{{i}{j}}}$")
            ax.set_xlabel(r"$t$ [s]")
            ax.legend(**LEGEND_ABOVE)
        out[f"panel_R{i}{j}"] = fig
    return out


def effort_panel(series: dict):
    """Paper subfigure fig9 / fig10: ‖u(t)‖₂ of each law (the paper's linear scale; log where the values span more
    than ``style.DECADES_LOG`` decades). ``series``: {label: (meta, traj)}."""
    colors = [style.SYS_COLOR, style.ALT_COLOR, "tab:purple"]
    fig, ax = _panel(SUBFIG_18_IN, 1.05)
    with style.plt.rc_context(PANEL_STYLE):
        for (label, (meta, traj)), c in zip(series.items(), colors):
            ax.plot(traj["t"], traj["u_norm"], color=c, label=label)
            style.mark_end(ax, meta["t_end"], meta["status"], fontsize=4.5, inside=True)
        style.log_if_decades(ax, [tr["u_norm"] for _, tr in series.values()])
        ax.set_ylabel(r"$\|u\|_2$")
        ax.set_xlabel(r"$t$ [s]")
        ax.legend(**LEGEND_ABOVE)
    return fig

