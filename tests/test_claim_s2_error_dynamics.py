"""Claim (Theorem 1 / Lemma lem1, S² experiments): under the `exact` law the error trajectory E(γ, γ_r) obeys the
designed error dynamics errdyn and E_cl = K_p ψ(E) + ½|Ė|² never increases.

Checked on the recorded closed-loop trajectory, independently of the law's formula:
(1) Ë by the chain rule from the recorded states and realised accelerations (γ̈ = −|γ̇|²γ + u, γ̈_r from the dummy
    pendulum) — residual ≤ 1e-8;
(2) with θ = angle(γ, γ_r), E = (sin θ, 0, −cos θ) and errdyn reduces to the scalar pendulum
    θ̈ = −K_p sin θ + F_diss θ̇; we integrate that scalar ODE on its own and compare θ(t);
(3) E_cl steps on the 1 ms grid are ≤ 1e-9 (dE_cl/dt = F_diss |Ė|² ≤ 0).
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pipeline import families
from pipeline.control.agat_embedded import error_acceleration
from pipeline.control.error_maps import S2_ERROR_MAP as EM
from pipeline.control.navigation import HEIGHT_Z
from pipeline.families import s2
from pipeline.geometry import sphere

from .conftest import spec_for

CASES = {  # (experiment, horizon checked): run 1 breaks down at t ≈ 0.39 s, run 2 is checked over its first 4 s
    "s2_run1": 0.35,
    "s2_run2": 4.0,
}


@pytest.fixture(scope="module", params=sorted(CASES))
def exact_run(request):
    exp = request.param
    spec = spec_for(f"experiment={exp}", "controller=agat_exact", f"horizon={CASES[exp]}")
    run = families.run(spec)
    return spec, run.result, run.u, run.columns, run.loop


def test_designed_error_dynamics_hold_along_the_run(exact_run):
    """|P_TE(Ë) − P_TE(−K_p∇ψ(E) + F_diss Ė)| ≤ 1e-8 at every grid point while status is ok."""
    spec, res, u, cols, _ = exact_run
    assert res.status == "ok"
    q, v, qr, vr = s2.split(res.x)
    ar = s2.reference_acceleration(qr, vr, np.asarray(spec.experiment.ref_u))
    a = sphere.constraint_acceleration(q, v) + u
    E = EM.E(q, qr)
    Ed = np.stack([cols["Edot_x"], cols["Edot_y"], cols["Edot_z"]], axis=-1)
    Edd = error_acceleration(EM, q, v, a, qr, vr, ar)
    target = -spec.controller.kp * HEIGHT_Z.grad(E) + spec.controller.f_diss * Ed
    residual = np.linalg.norm(sphere.project_tangent(E, Edd - target), axis=-1)
    assert residual.max() <= 1e-8


def test_error_angle_follows_the_scalar_pendulum(exact_run):
    """θ(t) from the simulation equals the solution of θ̈ = −K_p sin θ + F_diss θ̇ (independent scalar solve)."""
    spec, res, u, cols, _ = exact_run
    theta = cols["error"]
    q, v, qr, vr = s2.split(res.x)
    # θ̇ from Ė = θ̇ (cos θ, 0, sin θ)
    theta_dot0 = cols["Edot_x"][0] * np.cos(theta[0]) + cols["Edot_z"][0] * np.sin(theta[0])
    kp, f = spec.controller.kp, spec.controller.f_diss
    sol = solve_ivp(lambda t, y: [y[1], -kp * np.sin(y[0]) + f * y[1]], (0, res.t[-1]), [theta[0], theta_dot0],
                    t_eval=res.t, rtol=1e-12, atol=1e-12, method="DOP853")
    assert np.max(np.abs(sol.y[0] - theta)) < 1e-6


def test_closed_loop_lyapunov_never_increases(exact_run):
    """E_cl = K_p ψ(E) + ½|Ė|² is non-increasing on the output grid (largest step ≤ 1e-9)."""
    _, _, _, cols, _ = exact_run
    assert np.max(np.diff(cols["lyapunov"])) <= 1e-9


def test_state_stays_on_tangent_bundle(exact_run):
    """Drift target at the default tolerances: ≤ 1e-9 at every step end (before re-projection), and the dense-output
    states on the 1 ms grid within 1e-8 of TS² (interpolation error included)."""
    _, res, _, cols, _ = exact_run
    assert res.stats["step_drift_max"] <= 1e-9
    assert np.max(cols["drift"]) <= 1e-8
