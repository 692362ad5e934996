"""Issue 13, item 5: each Hydra app has its own help, stages log through Hydra's job logger."""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _help(stage: str) -> str:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", f"pipeline.stages.{stage}", "--help"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


@pytest.mark.parametrize("stage,own,foreign", [("simulate", {"experiment", "controller", "solver", "inertia"},
                                                 {"sweep"}),
                                                ("sweep", {"sweep"}, {"experiment", "controller", "solver", "inertia"})])
def test_help_lists_only_the_apps_own_groups(stage, own, foreign):
    """The groups section of `--help` names the groups this app composes and none of the other app's."""
    text = _help(stage)
    section = text.split("== Configuration groups", 1)[1].split("== Config ", 1)[0]
    listed = set(re.findall(r"^(\w+)\s", section, flags=re.M))
    assert listed == own, listed
    assert not listed & foreign
