"""Shared fixtures: compose the project's Hydra configs into typed specs (no Hydra app, no I/O)."""
from __future__ import annotations

import warnings
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from pipeline.config import run_spec, to_plain

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"


def spec_for(*overrides: str):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=list(overrides))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_spec(to_plain(cfg))


@pytest.fixture
def make_spec():
    return spec_for
