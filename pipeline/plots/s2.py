"""Figures of the S² runs (paper figures ``fig1``–``fig6``): coordinates, a 3-D view on the sphere, error and |u|."""
from __future__ import annotations

from . import style


def figures(run_id: str, meta: dict, traj) -> dict:
    """Per run: coordinates (paper fig1–fig3 / fig4–fig6), a 3-D view on the sphere, error and |u| against t."""
    return style.embedded_run_figures(run_id, meta, traj, style.sphere_figure, "sphere3d",
                                         "tracking error [rad]")


def group_figures(runs: dict) -> dict:
    """Per experiment: error and |u| of every controller in one figure (``<experiment>_compare``)."""
    return style.compare_by_experiment(runs)
