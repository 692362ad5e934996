"""Shared fixtures: compose a run from conf/ (Hydra compose API, no files written) and simulate it in memory."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


def compose_plain(overrides: list[str]) -> dict:
    """The resolved config of ``python -m pipeline.simulate <overrides>`` as plain containers."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from pipeline.config import to_plain

    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
    return to_plain(cfg)


def simulate_in_memory(overrides: list[str]):
    """(spec, loop, result, u, columns) of one run, nothing written."""
    from pipeline.config import run_spec
    from pipeline.families import FAMILIES
    from pipeline.integrate import simulate

    spec = run_spec(compose_plain(overrides))
    fam = FAMILIES[spec.family]
    x0, _ = fam.initial_state(spec)
    loop = fam.build(spec)
    res = simulate(loop, x0, spec.horizon, spec.output_dt, spec.solver, spec.controller.u_max)
    u = loop.control(res.t, res.x)
    return spec, loop, res, u, fam.observables(spec, res.t, res.x, u)


_CACHE: dict = {}


@pytest.fixture(scope="session")
def so3_run():
    """so3_run(experiment, controller) → cached in-memory run (spec, loop, result, u, columns)."""

    def get(experiment: str, controller: str):
        key = (experiment, controller)
        if key not in _CACHE:
            _CACHE[key] = simulate_in_memory([f"experiment={experiment}", f"controller={controller}"])
        return _CACHE[key]

    return get


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)
