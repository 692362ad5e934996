"""Shared fixtures: compose the project's real Hydra configs (the same ones the stages use)."""
from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from pipeline.config import run_spec, to_plain

REPO = Path(__file__).resolve().parents[1]
CONF = REPO / "conf"


def compose_plain(overrides: list[str]) -> dict:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=overrides)
    return to_plain(cfg)


def spec_for(*overrides: str):
    return run_spec(compose_plain(list(overrides)))


@pytest.fixture
def compose_spec():
    return spec_for
