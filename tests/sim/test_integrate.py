"""The single-run integrator: free motion stays on TS² and conserves speed; the control cap is a terminal event."""
import numpy as np

from pipeline.spec import SolverSpec
from pipeline.families import s2
from pipeline.geometry import sphere
from pipeline.sim.integrate import ClosedLoop, output_grid, simulate

DOP853 = SolverSpec("dop853", "DOP853", 1e-10, 1e-12, 0.5, 0.05)


def free_particle_loop():
    def rhs(t, x):
        q, v = x[:3], x[3:]
        return np.concatenate([v, sphere.constraint_acceleration(q, v)])

    def project(x):
        q, v = sphere.project_state(x[..., :3], x[..., 3:])
        return np.concatenate([q, v], axis=-1)

    def drift(x):
        return np.maximum(*sphere.drift(x[..., :3], x[..., 3:]))

    return ClosedLoop(rhs=rhs, control=lambda t, x: np.zeros(np.shape(x)[:-1] + (3,)), project=project, drift=drift)


def test_free_particle_stays_on_sphere_and_keeps_its_speed_for_20_s():
    """Geodesic flow on S² (eq. 130, u = 0): drift ≤ 1e-9 at the steps and on the grid, |γ̇| constant to 1e-9, and
    the path is the great circle exp_q(t v) (closed form) to 1e-7."""
    q0 = np.array([1.0, 0.0, 0.0])
    v0 = np.array([0.0, 2.0, 1.0])
    loop = free_particle_loop()
    res = simulate(loop, np.concatenate([q0, v0]), 20.0, 1e-3, DOP853, u_max=1.0)
    assert res.status == "ok" and res.t[-1] == 20.0
    q, v = res.x[:, :3], res.x[:, 3:]
    assert res.stats["step_drift_max"] <= 1e-9 and np.max(res.drift) <= 1e-9
    assert np.max(loop.drift(res.x)) <= 1e-14  # returned states are projected
    speed = np.linalg.norm(v, axis=1)
    assert np.max(np.abs(speed - np.linalg.norm(v0))) <= 1e-9
    exact = sphere.exp(q0, res.t[:, None] * v0)
    assert np.max(np.abs(q - exact)) < 1e-7


def test_control_cap_ends_run_with_breakdown_at_the_crossing_time():
    """With |u(t)| = e^t (closed form) and u_max = e², the run stops with status breakdown at t_end = 2 (±1e-9)."""
    base = free_particle_loop()
    loop = ClosedLoop(rhs=base.rhs, control=lambda t, x: np.exp(t) * np.ones(np.shape(x)[:-1] + (1,)),
                      project=base.project, drift=base.drift)
    res = simulate(loop, np.array([1.0, 0, 0, 0, 1.0, 0]), 5.0, 1e-3, DOP853, u_max=np.exp(2.0))
    assert res.status == "breakdown"
    assert abs(res.t_end - 2.0) < 1e-9
    assert res.t[-1] <= res.t_end


def test_output_grid_includes_horizon():
    """The grid is k·dt up to and including the horizon."""
    g = output_grid(20.0, 1e-3)
    assert g.size == 20001 and g[0] == 0.0 and abs(g[-1] - 20.0) < 1e-12
    g2 = output_grid(1.0, 0.3)
    assert g2[-1] == 1.0 and np.allclose(g2[:-1], [0, 0.3, 0.6, 0.9])


def test_s2_projection_is_idempotent_and_maps_onto_both_tangent_bundles():
    """s2.project puts system and reference on TS²; a second projection changes nothing."""
    rng = np.random.default_rng(5)
    x = rng.normal(size=12)
    p = s2.project(x)
    assert np.max(s2.drift(p)) < 1e-14
    np.testing.assert_allclose(s2.project(p), p, atol=1e-15)
