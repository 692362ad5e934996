"""The law gain on L, |t_Eᵀ d1E t_γ| (``lissajous_loop.law_gain_k``), the quantity whose vanishing — a fold of d1E
restricted to L — is the Lissajous breakdown mechanism that the basin batches record.

Independent reference: E(γ, γ_r) = ψ1(π − θ) with θ the angle between γ and γ_r (eq. ``confige``), so along L
(γ = ψ1(τ), arc length s) d1E t_γ = dE/ds = −ψ1'(π − θ) dθ/ds and t_E = ±ψ1'(π − θ)/|ψ1'(π − θ)|: the gain is
|ψ1'(π − θ)| |dθ/dτ| / |ψ1'(τ)|. θ(τ) is computed from ψ1 and arccos only, its derivative by central differences."""
import numpy as np
import pytest
from scipy.optimize import brentq

from pipeline.families import lissajous as fam
from pipeline.sim.batch import BatchSettings, simulate_batch
from pipeline.analysis.basin import BETA_TOL, FOLD_GAIN, breakdown_mechanism


def _psi1(t):
    t = np.asarray(t, dtype=float)
    return np.stack([np.cos(t), np.sin(2 * t), np.sin(3 * t)], axis=-1)


def _speed(t):
    return np.sqrt(np.sin(t) ** 2 + 4 * np.cos(2 * t) ** 2 + 9 * np.cos(3 * t) ** 2)


def _theta(tau, qr):
    q = _psi1(tau)
    return np.arccos(np.clip(q @ qr / (np.linalg.norm(q, axis=-1) * np.linalg.norm(qr)), -1, 1))


def _dtheta(tau, qr, h=1e-6):
    return (_theta(tau + h, qr) - _theta(tau - h, qr)) / (2 * h)


def _gain_closed_form(tau, qr):
    return _speed(np.pi - _theta(tau, qr)) * np.abs(_dtheta(tau, qr)) / _speed(tau)


@pytest.mark.parametrize("tau_r", [0.0, 0.7, 2.5])
def test_gain_equals_closed_form_along_L(tau_r):
    """At 200 points of L away from γ ∥ γ_r: the kernel's gain equals |ψ1'(π − θ)| |dθ/ds| to 1e-6 (the central
    difference's error)."""
    qr = _psi1(tau_r)
    tau = np.linspace(0.0, 2 * np.pi, 200, endpoint=False) + 0.013
    keep = np.abs(np.sin(_theta(tau, qr))) > 0.05
    got = fam.law_gain(_psi1(tau[keep]), np.broadcast_to(qr, (keep.sum(), 3)))
    np.testing.assert_allclose(got, _gain_closed_form(tau[keep], qr), rtol=1e-6, atol=1e-7)


def test_gain_vanishes_where_the_angle_to_the_reference_is_stationary():
    """For γ_r = ψ1(0) = (1, 0, 0): at every τ* with dθ/dτ(τ*) = 0 (found by brentq on the central difference, away
    from τ = 0, π) the kernel's gain is < 1e-7 — a fold of d1E — while it is > 1e-2 at τ* ± 0.05."""
    qr = _psi1(0.0)
    grid = np.linspace(0.05, 2 * np.pi - 0.05, 4000)
    d = _dtheta(grid, qr)
    roots = [brentq(lambda s: _dtheta(s, qr), a, b, xtol=1e-14)
             for a, b, da, db in zip(grid[:-1], grid[1:], d[:-1], d[1:]) if da * db < 0]
    roots = [r for r in roots if abs(np.sin(_theta(r, qr))) > 0.05]
    assert len(roots) >= 2  # L is not star-shaped about the line of (1, 0, 0): θ turns along it
    for r in roots:
        assert fam.law_gain(_psi1(r), qr) < 1e-7, r
        for side in (-0.05, 0.05):
            assert fam.law_gain(_psi1(r + side), qr) > 1e-2


def test_gain_is_not_finite_where_E_is_not_differentiable():
    """γ = γ_r (β = 0, the diagonal): the tensors of eq. ``confige`` carry 1/β, the gain is not finite."""
    q = _psi1(1.1)
    assert not np.isfinite(fam.law_gain(q, q))


def test_batch_records_the_gain_and_the_mechanism_follows_it(make_spec):
    """The batch's gain_min/gain_end on L (run-2 reference and gains): gain_min ≤ gain_end for every row, gain_end of a
    row that ran to the horizon equals the kernel gain at the end state of the single run (to 1e-5, the batch and the
    single run share the stepping core); and ``breakdown_mechanism`` labels exactly the breakdown rows — ``fold`` iff
    the gain at breakdown is below FOLD_GAIN."""
    spec = make_spec("experiment=lissajous_run2", "controller=agat_exact", "horizon=3.0", "controller.u_max=1e4")
    x0, _ = fam.basin_initial_states(spec, 7, 24, 1.0)
    out = simulate_batch(fam.build(spec), x0, BatchSettings(horizon=3.0, u_max=1e4, rtol=1e-8, atol=1e-10))
    g_min, g_end = out["gain_min"], out["gain_end"]
    assert np.all(g_min[np.isfinite(g_end)] <= g_end[np.isfinite(g_end)])
    names = np.asarray(["converged", "breakdown", "not_converged"], dtype=object)[out["outcome"]]
    mech = breakdown_mechanism(names, g_end, out["beta_end"])
    assert set(mech[names != "breakdown"]) <= {""}
    assert all(m in ("fold", "cap", "nondifferentiable") for m in mech[names == "breakdown"])
    assert np.array_equal(mech == "nondifferentiable", (names == "breakdown") & (g_end >= FOLD_GAIN) & (out["beta_end"] < BETA_TOL))
    assert np.array_equal(mech == "fold", (names == "breakdown") & (g_end < FOLD_GAIN))
    from pipeline.sim.integrate import simulate
    ok = np.flatnonzero(out["status"] == 0)[:3]
    for i in ok:
        res = simulate(fam.build(spec), x0[i], 3.0, 0.01, spec.solver, 1e4)
        qr, _, _ = fam.reference(spec.experiment.reference, res.t[-1])
        assert abs(fam.law_gain(res.x[-1, 0:3], qr) - g_end[i]) < 1e-5
