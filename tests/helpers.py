"""Test helpers: simulate a configured run in memory (no files) and return its trajectory columns."""
from __future__ import annotations

import warnings

import numpy as np

from pipeline.families import FAMILIES
from pipeline.integrate import simulate


def run_in_memory(spec):
    fam = FAMILIES[spec.family]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        x0, corrections = fam.initial_state(spec)
    loop = fam.build(spec)
    res = simulate(loop, x0, spec.horizon, spec.output_dt, spec.solver, spec.controller.u_max)
    u = np.asarray(loop.control(res.t, res.x))
    return res, u, fam.observables(spec, res.t, res.x, u, res.drift), loop
