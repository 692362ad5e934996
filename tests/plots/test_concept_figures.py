"""The paper's concept figures draw what they say (issue 11, item 5): the arrows of ``2transportmaps`` are d1E γ̇ and
d2E γ̇_r at the drawn instants, those of the SO(3) figure the chart image of d1E(ġ). Checked on smooth synthetic
trajectories with known velocities against central finite differences of the error map alone:

    d1E γ̇ = d/ds E(γ(t + s), γ_r(t))|₀,   d2E γ̇_r = d/ds E(γ(t), γ_r(t + s))|₀,
    and their sum d/dt E(γ(t), γ_r(t)) (eq. ``eq:73``);
    SO(3): dφ(d1E(ġ)) = d/ds log(R_r(t) R(t + s)ᵀ)|₀ (φ = log E, E = R_r Rᵀ).
"""
import numpy as np
import pandas as pd
from mpl_toolkits.mplot3d.art3d import Line3DCollection

from pipeline.control.error_maps import S2_ERROR_MAP
from pipeline.geometry import so3
from pipeline.plots import concepts

H = 1e-6


def _gamma(t):  # a curve on S² (not a great circle)
    t = np.asarray(t, dtype=float)
    return np.stack([np.cos(1.3 * t + 2) * np.cos(0.3 * t), np.sin(1.3 * t + 2) * np.cos(0.3 * t), np.sin(0.3 * t)], -1)


def _gamma_r(t):
    t = np.asarray(t, dtype=float)
    return np.stack([np.cos(t) * np.cos(0.5), np.sin(t) * np.cos(0.5), np.sin(0.5) + 0 * t], -1)


def _d(f, t):
    return (f(t + H) - f(t - H)) / (2 * H)


def _s2_traj(t):
    cols = {"t": t}
    for name, arr in (("gamma", _gamma(t)), ("dgamma", _d(_gamma, t)), ("gamma_ref", _gamma_r(t)),
                      ("dgamma_ref", _d(_gamma_r, t))):
        cols.update({f"{name}_{a}": arr[:, i] for i, a in enumerate("xyz")})
    return pd.DataFrame(cols)


def test_transport_arrows_are_the_pushed_forward_velocities():
    """At each drawn instant: d1E γ̇ and d2E γ̇_r equal the finite differences of E in its first / second argument
    along the curves (1e-6), and their sum equals d/dt E(γ(t), γ_r(t)) (eq:73)."""
    t = np.linspace(0.0, 3.0, 301)
    a = concepts.transport_arrows(_s2_traj(t))
    assert a["t"].size == concepts.N_INSTANTS
    E = S2_ERROR_MAP.E
    for k, tk in enumerate(a["t"]):
        fd1 = (E(_gamma(tk + H), _gamma_r(tk)) - E(_gamma(tk - H), _gamma_r(tk))) / (2 * H)
        fd2 = (E(_gamma(tk), _gamma_r(tk + H)) - E(_gamma(tk), _gamma_r(tk - H))) / (2 * H)
        total = (E(_gamma(tk + H), _gamma_r(tk + H)) - E(_gamma(tk - H), _gamma_r(tk - H))) / (2 * H)
        np.testing.assert_allclose(a["d1E_v"][k], fd1, atol=1e-6)
        np.testing.assert_allclose(a["d2E_vr"][k], fd2, atol=1e-6)
        np.testing.assert_allclose(a["d1E_v"][k] + a["d2E_vr"][k], total, atol=1e-6)
        np.testing.assert_allclose(a["E"][k], E(_gamma(tk), _gamma_r(tk)), atol=1e-12)


def _quiver_segments(fig):
    """(label, base, tip) of the shafts of every labelled quiver on the figure's 3-D axes: mplot3d keeps the 3-D
    segments, the n shafts first (each drawn tip → base for pivot 'tail'), then two head segments per arrow."""
    out = []
    for coll in fig.axes[0].collections:
        if isinstance(coll, Line3DCollection) and coll.get_label() and not coll.get_label().startswith("_"):
            segs = np.asarray(coll._segments3d)
            n = len(segs) // 3
            out.append((coll.get_label(), segs[:n, 1], segs[:n, 0]))
    return out


def test_transport_figure_draws_those_arrows_at_E():
    """The figure's two quivers start at E(t_k) (d2E γ̇_r at RADIAL_OFFSET · E(t_k)) and point along s·d1E γ̇ and
    s·d2E γ̇_r with one common scale s (read back from the artists)."""
    traj = _s2_traj(np.linspace(0.0, 3.0, 301))
    a = concepts.transport_arrows(traj)
    fig = concepts.transport_maps_figure({"run_id": "synthetic"}, traj)
    fig.canvas.draw()
    quivers = _quiver_segments(fig)
    assert len(quivers) == 2
    (lab1, b1, t1), (lab2, b2, t2) = quivers
    assert "d}_1E" in lab1 and "d}_2E" in lab2
    np.testing.assert_allclose(b1, a["E"], atol=1e-12)
    np.testing.assert_allclose(b2, concepts.RADIAL_OFFSET * a["E"], atol=1e-12)
    s = np.linalg.norm(t1 - b1, axis=1).max() / np.linalg.norm(a["d1E_v"], axis=1).max()
    np.testing.assert_allclose(t1 - b1, s * a["d1E_v"], atol=1e-9)
    np.testing.assert_allclose(t2 - b2, s * a["d2E_vr"], atol=1e-9)


def _R(t):  # R(t) = R0 exp(t â): body velocity Ω = a
    return so3.exp(np.array([0.4, -0.3, 0.2])) @ so3.exp(np.outer(np.atleast_1d(t), [0.3, -0.6, 0.5]))


def _Rr(t):
    return so3.exp(np.outer(np.atleast_1d(t), [0.1, 0.4, -0.2])) @ so3.exp(np.array([0.5, -1.0, 0.7]))


def test_so3_chart_arrows_are_the_derivative_of_log_along_d1E():
    """At each drawn instant: the arrow equals d/ds log(R_r(t) R(t + s)ᵀ)|₀ (the rotation-vector chart image of
    d1E(ġ), by finite differences of log, independent of J_r⁻¹) to 1e-6, and φ = log(R_r Rᵀ) there."""
    t = np.linspace(0.0, 4.0, 201)
    R, Rr = _R(t), _Rr(t)
    cols = {"t": t, "Omega_x": 0.3 + 0 * t, "Omega_y": -0.6 + 0 * t, "Omega_z": 0.5 + 0 * t}
    for name, M in (("R", R), ("R_ref", Rr)):
        cols.update({f"{name}_{i + 1}{j + 1}": M[:, i, j] for i in range(3) for j in range(3)})
    a = concepts.d1E_chart_arrows(pd.DataFrame(cols))
    for k, tk in enumerate(a["t"]):
        log_E = lambda s: so3.log(_Rr(tk)[0] @ _R(tk + s)[0].T)  # noqa: E731
        np.testing.assert_allclose(a["d1E"][k], (log_E(H) - log_E(-H)) / (2 * H), atol=1e-6)
        np.testing.assert_allclose(a["phi"][k], log_E(0.0), atol=1e-12)
