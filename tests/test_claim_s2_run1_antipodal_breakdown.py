"""Finding (S² run 1, `exact`): the designed error dynamics carry the error angle through π, where the error map
(eq. 126) is not differentiable, so the law is singular and the run ends in `breakdown`.

Independent prediction: θ̈ = −K_p sin θ + F_diss θ̇ from θ(0) = 3π/4 (γ(0) = −e_x, γ_r(0) = (1, 0, 1)/√2) and
θ̇(0) = −ċ/sin θ with ċ = ⟨γ̇, γ_r⟩ + ⟨γ, γ̇_r⟩ = −3 reaches π at a time t*; the closed loop's |u| must hit the cap
just before t*.
"""
import numpy as np
from scipy.integrate import solve_ivp

from pipeline import families

from .conftest import spec_for


def test_run1_exact_breaks_down_where_the_scalar_error_pendulum_reaches_pi():
    spec = spec_for("experiment=s2_run1", "controller=agat_exact")
    theta0 = 3 * np.pi / 4
    theta_dot0 = 3.0 / np.sin(theta0)
    kp, f = spec.controller.kp, spec.controller.f_diss
    hit_pi = lambda t, y: y[0] - np.pi  # noqa: E731
    hit_pi.terminal = True
    sol = solve_ivp(lambda t, y: [y[1], -kp * np.sin(y[0]) + f * y[1]], (0, 5), [theta0, theta_dot0],
                    events=hit_pi, rtol=1e-12, atol=1e-12)
    t_star = sol.t_events[0][0]
    run = families.run(spec)
    res, u, cols = run.result, run.u, run.columns
    assert res.status == "breakdown"
    assert t_star - 0.02 < res.t_end <= t_star
    assert cols["error"][-1] > np.pi - 0.05
