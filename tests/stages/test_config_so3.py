"""SO(3) configs: every SO(3) run composes; both inertia readings are SPD; the printed non-symmetric inertia, a
det −1 initial attitude and (under strict) the rounded 45° rotation are refused with a line naming key and value."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from ..conftest import CONF_DIR, compose_plain

from pipeline.spec import ConfigError
from pipeline.stages.config import run_spec
from pipeline.families import so3 as fam

RUNS = {r: v for r, v in yaml.safe_load((CONF_DIR / "pipeline.yaml").read_text())["runs"].items()}


@pytest.mark.parametrize("run_id", sorted(RUNS))
def test_every_pipeline_run_composes(run_id):
    """Each run of conf/pipeline.yaml (S² and SO(3)) composes into a RunSpec with the conventional run id."""
    item = RUNS[run_id]
    spec = run_spec(compose_plain([f"experiment={item['experiment']}", f"controller={item['controller']}"]))
    assert spec.run_id == run_id
    assert (spec.inertia is None) == (spec.family != "so3")


@pytest.mark.parametrize("reading", ("default", "alt_0p2"))
def test_inertia_readings_are_spd(reading):
    """conf/inertia/<reading>.yaml loads, symmetric positive definite."""
    spec = run_spec(compose_plain(["experiment=so3_ic1", "controller=agat_lie", f"inertia={reading}"]))
    M = spec.inertia.array
    assert np.allclose(M, M.T) and np.linalg.eigvalsh(M).min() > 0


def test_printed_inertia_is_refused():
    """The printed 4&1&1 \\\\ 1 5 & 0.2 & 2 \\\\ 1 & 2 & 6.3 read as rows (4,1,1), (1,5,0.2), (1,2,6.3) is not symmetric."""
    with pytest.raises(ConfigError, match=r"inertia\.matrix.*not symmetric"):
        fam.parse_inertia({"matrix": [[4, 1, 1], [1, 5, 0.2], [1, 2, 6.3]]})
    with pytest.raises(ConfigError, match=r"inertia\.matrix.*positive definite"):
        fam.parse_inertia({"matrix": [[1, 0, 0], [0, -1, 0], [0, 0, 1]]})


def test_ic1_attitude_is_a_rotation():
    """R(0) of initial condition (i) is orthogonal with det +1 (no correction recorded, strict accepts it)."""
    spec = run_spec(compose_plain(["experiment=so3_ic1", "controller=agat_lie", "initial_state_policy=strict"]))
    R0 = np.array(spec.experiment.sys_R0)
    assert np.allclose(R0.T @ R0, np.eye(3), atol=1e-15) and np.isclose(np.linalg.det(R0), 1.0)
    _, corrections = fam.initial_state(spec)
    assert corrections == []


def test_ic2_projected_or_refused():
    """R(0) of (ii) (entries 0.7071): project moves it to the exact rotation and records the change; strict refuses."""
    spec = run_spec(compose_plain(["experiment=so3_ic2", "controller=agat_lie"]))
    with pytest.warns(UserWarning, match="not a rotation"):
        x0, corrections = fam.initial_state(spec)
    R, *_ = fam.split(x0)
    c = np.sqrt(0.5)
    assert np.allclose(R, [[c, c, 0], [-c, c, 0], [0, 0, 1]], atol=1e-15)
    assert len(corrections) == 1 and corrections[0]["key"] == "experiment.system.R0"
    strict = run_spec(compose_plain(["experiment=so3_ic2", "controller=agat_lie", "initial_state_policy=strict"]))
    with pytest.raises(ConfigError, match=r"experiment\.system\.R0.*not a rotation"):
        fam.initial_state(strict)


def test_reflection_refused_even_under_project():
    """An initial attitude with det −1 is refused under initial_state_policy=project too."""
    spec = run_spec(compose_plain(["experiment=so3_ic1", "controller=agat_lie",
                                   "experiment.system.R0=[[1,0,0],[0,1,0],[0,0,-1]]"]))
    with pytest.raises(ConfigError, match=r"det = -1"):
        fam.initial_state(spec)


def test_missing_p_refused():
    """An SO(3) law without controller.p is refused at the config boundary (the family parses its gains there, so the
    check runs before any stage writes)."""
    with pytest.raises(ConfigError, match="controller.p"):
        run_spec(compose_plain(["experiment=so3_ic1", "controller=bullo_murray", "controller.p=null"]))


@pytest.mark.parametrize("overrides, key", [
    (["experiment=s2_run1", "controller.f_diss=[-1,-2,-3]"], "controller.f_diss"),
    (["experiment=lissajous_run2", "controller.f_diss=[-1,-2]"], "controller.f_diss"),
    (["experiment=so3_ic1", "controller=agat_lie", "controller.f_diss=[-1,-2]"], "controller.f_diss"),
])
def test_gains_parsed_by_the_family_at_the_boundary(overrides, key):
    """A gain of the wrong type for the family (a vector F_diss on S² or L, two entries on SO(3)) is a ConfigError
    naming the key, raised by run_spec — not a TypeError inside the family's build."""
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        run_spec(compose_plain(overrides))
