"""Claims about the printed initial states of the Lissajous runs: run 1's system state is not on L; ``project``
maps it to the nearest point of L and the tangential velocity (recorded, with a warning); ``strict`` refuses it
with one line; run 2's state is ψ1(1), ψ1'(1) rounded; the printed reference states match the analytic references."""
import warnings
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from pipeline.spec import ConfigError
from pipeline.stages.config import run_spec, to_plain
from pipeline.families import lissajous as fam
from pipeline.families.common import InitialStateWarning
from pipeline.geometry import lissajous as liss

CONF = str(Path(__file__).resolve().parents[1] / "conf")
RUN1_Q0 = np.array([-0.82, 0.9386, 0.9672])  # as printed in the paper
RUN1_V0 = np.array([-1.197, 1.1346, 2.0798])


def _spec(experiment, **over):
    ov = [f"experiment={experiment}", "controller=agat_exact"] + [f"{k}={v}" for k, v in over.items()]
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return run_spec(to_plain(compose("config", overrides=ov)))


def test_run1_printed_state_is_not_on_L():
    """|h(q0)| ≈ 3 for run 1's printed system position (the issue's claim), so it is not a state of TL."""
    assert 2.5 < np.max(np.abs(liss.h(RUN1_Q0))) < 3.5


def test_project_maps_run1_state_onto_L_and_records_it():
    """policy project: x0's position is on L (|h| ≤ 1e-12) and is the nearest point of L to the printed one (no point
    of a dense sample is closer), its velocity is the tangential part of the printed one (Dh v = 0, v − v0 ⟂ T_qL);
    both corrections are recorded and warned about."""
    spec = _spec("lissajous_run1")
    with pytest.warns(InitialStateWarning):
        x0, notes = fam.initial_state(spec)
    q, v = x0[:3], x0[3:]
    assert np.max(np.abs(liss.h(q))) <= 1e-12
    sample = liss.psi1(np.linspace(0, 2 * np.pi, 50000, endpoint=False))
    assert np.linalg.norm(q - RUN1_Q0) <= np.min(np.linalg.norm(sample - RUN1_Q0, axis=1)) + 1e-9
    assert np.max(np.abs(liss.Dh(q) @ v)) <= 1e-12
    tq = np.cross(*liss.Dh(q))
    assert abs((v - RUN1_V0) @ tq) <= 1e-12 * np.linalg.norm(tq)
    assert [n["key"] for n in notes] == ["experiment.system.q0", "experiment.system.v0"]
    np.testing.assert_allclose(notes[0]["given"], RUN1_Q0)
    np.testing.assert_allclose(notes[0]["used"], q)


def test_strict_refuses_run1_state_with_one_line():
    """policy strict: run 1's printed state raises ConfigError naming experiment.system.q0, in one line."""
    spec = _spec("lissajous_run1", initial_state_policy="strict")
    with pytest.raises(ConfigError) as info:
        fam.initial_state(spec)
    assert info.value.key == "experiment.system.q0"
    assert "\n" not in str(info.value) and "not on L" in str(info.value)


def test_one_sign_corrections_of_run1_position_land_near_L():
    """Flipping the sign of exactly one of x, y, z of run 1's printed position gives a point within 1e-4 of L (all
    three do, by the symmetries (x,y,z) ↦ (−x,−y,z), (x,−y,−z), (−x,y,−z)... of h), and the printed one is not."""
    for i in range(3):
        s = np.ones(3)
        s[i] = -1
        assert np.linalg.norm(liss.nearest_point(RUN1_Q0 * s) - RUN1_Q0 * s) < 1e-4
    assert np.linalg.norm(liss.nearest_point(RUN1_Q0) - RUN1_Q0) > 0.5


def test_run1_printed_velocity_is_twice_psi1_prime_at_2_5():
    """The printed velocity of run 1 is 2 ψ1'(2.5) to the printed 4 digits, a tangent vector at ψ1(2.5), which is not
    the (corrected) printed position: the printed position and velocity do not belong to one state."""
    np.testing.assert_allclose(RUN1_V0, 2 * liss.dpsi1(2.5), atol=6e-4)
    assert np.linalg.norm(liss.psi1(2.5) - RUN1_Q0 * np.array([1, -1, 1])) > 0.03


def test_run2_printed_state_is_psi1_at_1_rounded():
    """Run 2's printed system state is (ψ1(1), ψ1'(1)) to the printed digits; project moves it by < 1e-3 and
    strict refuses it (it is not exactly on L)."""
    spec = _spec("lissajous_run2")
    np.testing.assert_allclose(spec.experiment.sys_q0, liss.psi1(1.0), atol=5e-4)
    np.testing.assert_allclose(spec.experiment.sys_v0, liss.dpsi1(1.0), atol=5e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        x0, notes = fam.initial_state(spec)
    assert all(n["distance"] < 1e-3 for n in notes)
    with pytest.raises(ConfigError):
        fam.initial_state(_spec("lissajous_run2", initial_state_policy="strict"))


@pytest.mark.parametrize("experiment", ["lissajous_run1", "lissajous_run2"])
def test_printed_reference_state_matches_analytic_reference(experiment):
    """(γ_r(0), γ̇_r(0)) = (1, 0, 0 | 0, 2, 3) as printed, for both analytic references, and γ̇_r, γ̈_r are the exact
    derivatives of γ_r (central differences, step 1e-5, tolerance 1e-8)."""
    spec = _spec(experiment)
    kind = spec.experiment.reference
    q, v, _ = fam.reference(kind, 0.0)
    np.testing.assert_allclose(q, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(v, [0, 2, 3], atol=1e-15)
    t = np.linspace(0.0, 20.0, 41)
    s = 1e-5
    qp, vp, _ = fam.reference(kind, t + s)
    qm, vm, _ = fam.reference(kind, t - s)
    _, v0, a0 = fam.reference(kind, t)
    np.testing.assert_allclose((qp - qm) / (2 * s), v0, atol=1e-8)
    np.testing.assert_allclose((vp - vm) / (2 * s), a0, atol=1e-8)
    assert np.max(np.abs(liss.h(fam.reference(kind, t)[0]))) < 1e-14


def test_flip_reading_is_the_y_flip_of_the_printed_state_and_lies_within_1e_4_of_L():
    """lissajous_run1_flip, the likely intended run 1, derived from the printed numbers (RUN1_Q0, RUN1_V0): each one-sign
    flip of the printed position is as near L (|h| equal by the symmetries of h, < 1e-3; distance to L < 1e-4), and
    the y-flip is the one where the printed velocity is nearly tangent to L (|cos| to T_qL > 0.97, the others < 0.6).
    The experiment's q0 is that flip with the printed velocity; ``project`` moves it < 1e-4 onto L and makes the
    velocity tangent there exactly as for lissajous_run1 (Dh v = 0, v − v0 ⟂ T_qL)."""
    flips = [RUN1_Q0 * np.where(np.arange(3) == i, -1.0, 1.0) for i in range(3)]
    cosines = []
    for f in flips:
        assert np.max(np.abs(liss.h(f))) < 1e-3
        p = liss.nearest_point(f)
        assert np.linalg.norm(p - f) < 1e-4
        tangent = np.cross(*liss.Dh(p))
        cosines.append(abs(tangent @ RUN1_V0) / np.linalg.norm(tangent) / np.linalg.norm(RUN1_V0))
    assert int(np.argmax(cosines)) == 1 and cosines[1] > 0.97 and max(cosines[0], cosines[2]) < 0.6
    flip = flips[1]
    spec = _spec("lissajous_run1_flip")
    np.testing.assert_array_equal(spec.experiment.sys_q0, flip)
    np.testing.assert_array_equal(spec.experiment.sys_v0, RUN1_V0)
    with pytest.warns(InitialStateWarning):
        x0, notes = fam.initial_state(spec)
    q, v = x0[:3], x0[3:]
    assert np.max(np.abs(liss.h(q))) <= 1e-12 and np.linalg.norm(q - flip) < 1e-4
    assert np.max(np.abs(liss.Dh(q) @ v)) <= 1e-12
    tq = np.cross(*liss.Dh(q))
    assert abs((v - RUN1_V0) @ tq) <= 1e-12 * np.linalg.norm(tq)
    assert [n["key"] for n in notes] == ["experiment.system.q0", "experiment.system.v0"]
