"""The baseline every speed target of the compiled core is measured against, in the same `make bench` run: the
pipeline as it was before the compiled core (numpy broadcasting laws, scipy's DOP853 stepped from Python), taken from
git history — it is not kept in the tree (one source of truth) — and run in a subprocess from a temporary copy.
"""
from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BASELINE_COMMIT = "7f1f525"
"""The last commit before the compiled core (the house move, outputs byte-identical to the pre-move pipeline)."""

PRELUDE = """
import json, sys, time, warnings
warnings.simplefilter("ignore")
import numpy as np
from hydra import compose, initialize_config_dir
from pipeline import families
from pipeline.stages.config import run_spec, to_plain

def spec_for(*overrides):
    from hydra.core.global_hydra import GlobalHydra
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return run_spec(to_plain(compose(config_name="config", overrides=list(overrides))))

def emit(**kw):
    print("BASELINE " + json.dumps(kw))
"""


@functools.lru_cache(maxsize=1)
def baseline_tree() -> Path:
    """pipeline/ and conf/ of BASELINE_COMMIT, unpacked into a temporary folder (once per session)."""
    root = Path(tempfile.mkdtemp(prefix="agat-baseline-"))
    archive = root / "tree.tar"
    try:
        subprocess.run(["git", "archive", "-o", str(archive), BASELINE_COMMIT, "pipeline", "conf"], cwd=REPO,
                       check=True, capture_output=True)
    except (OSError, subprocess.CalledProcessError) as err:
        pytest.skip(f"baseline commit {BASELINE_COMMIT} not available ({err}); a full clone is needed for make bench")
    with tarfile.open(archive) as tar:
        tar.extractall(root, filter="data")
    return root


def baseline(snippet: str, timeout: float = 3600) -> dict:
    """Run ``snippet`` (after PRELUDE; it calls ``emit(...)``) on the baseline tree; returns what it emitted."""
    root = baseline_tree()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "AGAT_"))}
    env["PYTHONPATH"] = str(root)
    code = f"CONF = {str(root / 'conf')!r}\n" + PRELUDE + snippet
    proc = subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True,
                          timeout=timeout)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("BASELINE ")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"baseline snippet failed: {proc.stderr[-2000:]}")
    return json.loads(lines[-1][len("BASELINE "):])
