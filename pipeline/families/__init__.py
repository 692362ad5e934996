"""Experiment families: one module per manifold, each wiring geometry + control + dynamics into a closed loop.

A family module provides:
  LAWS                          the controller laws defined on it
  parse_experiment(node)        the ``experiment`` config node → the family's frozen experiment dataclass
  initial_state(spec)           (x0, corrections) under ``initial_state_policy``
  build(spec)                   → ``ClosedLoop``
  observables(spec, t, x, u, drift) → columns of trajectory.parquet; always ``t``, ``error``, ``u_norm``, ``drift``,
                                  ``lyapunov`` plus the family's own
  FIGURES                       the figure makers (see ``pipeline.figures``)
and, for basin studies (``pipeline.sweep``; S² and SO(3)):
  vector_field(spec)            (t, x) ↦ (ẋ, u), broadcasting over a leading batch axis — the one copy of the
                                  closed-loop math, used by ``build`` and ``batch_system`` alike
  batch_system(spec)            → ``pipeline.batch.BatchSystem``
  basin_initial_states(spec, seed, n, velocity_std) → (x0 ``(n, d)``, descriptive columns)
"""
from __future__ import annotations

from . import lissajous, s2, so3

FAMILIES = {"s2": s2, "lissajous": lissajous, "so3": so3}

LAWS = sorted({law for fam in FAMILIES.values() for law in fam.LAWS})
