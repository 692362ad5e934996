"""Shared fixtures: compose the project's real Hydra configs (the same ones the stages use) and simulate runs in
memory (nothing written)."""
from __future__ import annotations

import copy
import functools
import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from pipeline import families
from pipeline.stages.config import run_spec, to_plain

REPO = Path(__file__).resolve().parents[1]

# Property tests draw the same examples on every run (`make test` in CI must not depend on luck); to explore new
# random examples: HYPOTHESIS_PROFILE=explore make test  (or pytest --hypothesis-seed=N with that profile).
settings.register_profile("deterministic", derandomize=True, deadline=None)  # no deadline: first calls JIT-compile/load numba kernels
settings.register_profile("explore", derandomize=False, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "deterministic"))
CONF = CONF_DIR = REPO / "conf"


def compose_plain(overrides: list[str]) -> dict:
    """The resolved config of ``python -m pipeline.simulate <overrides>`` as plain containers (a copy: the caller may
    change it)."""
    return copy.deepcopy(_composed(tuple(overrides)))


@functools.lru_cache(maxsize=None)
def _composed(overrides: tuple[str, ...]) -> dict:
    """One Hydra composition per distinct ``overrides`` and test process (≈ 80 ms each; the files of conf/ do not
    change during a session)."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides))
    return to_plain(cfg)


def spec_for(*overrides: str):
    return run_spec(compose_plain(list(overrides)))


def simulate_in_memory(overrides: list[str]):
    """(spec, loop, result, u, columns) of one run, nothing written (``pipeline.families.run``)."""
    run = families.run(spec_for(*overrides))
    return run.spec, run.loop, run.result, run.u, run.columns


def run_simulate(argv: list[str]) -> None:
    """``python -m pipeline.stages.simulate <argv>`` in this process (the Hydra app reads ``sys.argv``)."""
    from pipeline.stages import simulate

    old = sys.argv
    sys.argv = ["pipeline.stages.simulate", *argv]
    try:
        simulate.cli(argv)
    finally:
        sys.argv = old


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
def make_spec():
    return spec_for


LONGEST_FIRST = ("tests/test_pipeline_e2e.py", "tests/stages/test_bad_input.py", "tests/test_readme_commands.py",
                 "tests/stages/test_ctrl_c.py", "tests/stages/test_sweep_stage.py", "tests/sim/test_effort.py")
"""Test files of ≥ 15 s each (``pytest --durations=0``, summed per file; together ≈ 190 of the suite's ≈ 400 s),
longest first. ``make test`` hands whole files to the workers (``--dist loadfile``) in collection order: started
last, the end-to-end test (≈ 100 s then) ran alone on one core while the other idled. Handed out first, the short
files fill in around them (longest-processing-time-first scheduling)."""


def pytest_collection_modifyitems(config, items):
    """The files of ``LONGEST_FIRST`` first, in its order; every other test keeps its place (a stable sort), so every
    xdist worker collects the same order."""
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}

    def key(item):
        path = Path(str(item.fspath)).resolve()
        return rank.get(path.relative_to(REPO).as_posix() if path.is_relative_to(REPO) else "", len(rank))

    items.sort(key=key)
