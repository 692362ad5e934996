"""Finding (S² run 2, `exact`): the error converges as designed, yet |u| grows without bound and the run ends in
`breakdown` — the minimum-norm law (Remark 1) acts only along P_γ γ_r, the one direction d1E sees, so nothing damps the
*lateral* relative motion. Its relative angular momentum L = θ · v_lat (θ the error angle, v_lat the relative
velocity across the geodesic to γ_r) stays constant, and holding θ on the designed pendulum needs the centripetal
acceleration |u| ≈ v_lat²/θ = L²/θ³ → ∞ as θ → 0.

Checked on the closed loop (u_max lowered to 1e4 so the run ends sooner; the mechanism does not depend on it):
L constant to 5 % over the last second (the small-angle picture), |u|·θ³/L² within 3 % of 1 there and within 0.5 % at the end, and the breakdown happens at θ = (L²/u_max)^(1/3).
"""
import numpy as np

from pipeline import families
from pipeline.families import s2

from .conftest import spec_for


def test_lateral_relative_angular_momentum_is_conserved_and_forces_breakdown():
    spec = spec_for("experiment=s2_run2", "controller=agat_exact", "controller.u_max=1e4")
    run = families.run(spec)
    res, u, cols = run.result, run.u, run.columns
    assert res.status == "breakdown"
    q, v, qr, vr = s2.split(res.x)
    theta = cols["error"]
    toward = qr - np.einsum("ni,ni->n", q, qr)[:, None] * q
    lateral = np.cross(q, toward / np.linalg.norm(toward, axis=1, keepdims=True))
    v_lat = np.einsum("ni,ni->n", v - vr, lateral)
    late = res.t > res.t_end - 1.0
    L = theta[late] * v_lat[late]
    assert np.ptp(L) < 0.05 * np.abs(L).mean()
    ratio = cols["u_norm"][late] * theta[late] ** 3 / L**2
    assert np.all(np.abs(ratio - 1) < 0.03) and abs(ratio[-1] - 1) < 0.005  # → 1 as θ → 0
    theta_break = (np.abs(L).mean() ** 2 / spec.controller.u_max) ** (1 / 3)
    assert abs(theta[-1] - theta_break) < 0.02 * theta_break
    assert theta[-1] < 0.1 * theta[0]  # the error itself did converge until the cap
