"""The paper's S² initial states: run 2's system velocity (1, 2, 2) is not tangent at (0, −1, 0).

`project` corrects it to (1, 0, 2) and records the correction; `strict` refuses it with one line naming the key.
"""
import numpy as np
import pytest

from pipeline.spec import ConfigError
from pipeline.families import s2
from pipeline.families.common import InitialStateWarning

from .conftest import spec_for


def test_strict_policy_refuses_run2_naming_the_key_and_value():
    spec = spec_for("experiment=s2_run2", "initial_state_policy=strict")
    with pytest.raises(ConfigError) as err:
        s2.initial_state(spec)
    msg = str(err.value)
    assert "experiment.system.v0" in msg and "[1.0, 2.0, 2.0]" in msg and "\n" not in msg


def test_project_policy_corrects_run2_velocity_and_records_it():
    """v ← (I − qqᵀ)v = (1, 0, 2) for q = (0, −1, 0); the record carries given, used and the distance 2."""
    spec = spec_for("experiment=s2_run2")
    with pytest.warns(InitialStateWarning):
        x0, corrections = s2.initial_state(spec)
    np.testing.assert_allclose(x0[3:6], [1.0, 0.0, 2.0], atol=1e-15)
    assert [c["key"] for c in corrections] == ["experiment.system.v0"]
    assert corrections[0]["given"] == [1.0, 2.0, 2.0] and abs(corrections[0]["distance"] - 2.0) < 1e-12


@pytest.mark.parametrize("exp", ["s2_run1", "s2_run2"])
def test_reference_initial_states_are_on_the_tangent_bundle(exp):
    """The dummy pendulums' initial states as printed lie on TS² (no correction needed): |q| = 1, ⟨q, v⟩ = 0."""
    spec = spec_for(f"experiment={exp}", "initial_state_policy=strict")
    e = spec.experiment
    assert abs(np.linalg.norm(e.ref_q0) - 1) < 1e-15 and abs(np.dot(e.ref_q0, e.ref_v0)) < 1e-14
