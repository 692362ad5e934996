"""Claims of Theorem 2 (thm2) and of Remark 1 (eq. 132) along the recorded runs so3_ic{1,2}-{agat_lie,bullo_murray}:
the proposed law makes the error obey the designed error dynamics errdynlie and its Lyapunov function
K_pψ(E) + ½⟨η, 𝕀η⟩ never increases; the Bullo–Murray law's own Lyapunov function K_pψ(R_rᵀR) + ½⟨v_e, 𝕀v_e⟩ never
increases; the attitudes stay on SO(3)."""
from __future__ import annotations

import numpy as np
import pytest

from pipeline.control.agat_so3 import dpsi
from pipeline.families import so3 as fam
from pipeline.geometry import so3
from pipeline.geometry.rigid_body import angular_acceleration

EXPERIMENTS = ("so3_ic1", "so3_ic2")
LYAP_TOL = 1e-9
"""Allowed increase of a Lyapunov function between grid points (dense-output interpolation noise, ~1e-10)."""


def errdynlie_residual(spec, x, u):
    """|η̇ + ∇^𝔤_η η − 𝕀⁻¹(−K_pμ(E) + F_diss η)| per grid point, from recorded states and controls only.

    η̂ = EᵀĖ and η̇̂ = ĖᵀĖ + EᵀË with E = R_rRᵀ, Ė = Ṙ_rRᵀ + R_rṘᵀ, Ë = R̈_rRᵀ + 2Ṙ_rṘᵀ + R_rR̈ᵀ, Ṙ = RΩ̂,
    R̈ = R(Ω̂² + Ω̂̇) and Ω̇ from the rigid-body equation with the recorded u (no finite differences, no law)."""
    R, w, Rr, vr = fam.split(x)
    I, Id = spec.inertia.array, np.asarray(spec.experiment.ref_inertia)
    g = spec.gains
    dw, dvr = angular_acceleration(I, w, u), angular_acceleration(Id, vr)
    W, Wr = so3.hat(w), so3.hat(vr)
    dR, dRr = R @ W, Rr @ Wr
    ddR, ddRr = R @ (W @ W + so3.hat(dw)), Rr @ (Wr @ Wr + so3.hat(dvr))
    Rt = so3.transpose
    E = Rr @ Rt(R)
    dE = dRr @ Rt(R) + Rr @ Rt(dR)
    ddE = ddRr @ Rt(R) + 2 * dRr @ Rt(dR) + Rr @ Rt(ddR)
    eta = so3.vee(Rt(E) @ dE)
    deta = so3.vee(Rt(dE) @ dE + Rt(E) @ ddE)
    rhs = so3.matvec(np.linalg.inv(I), -g.kp * dpsi(g.P, E) + so3.matvec(g.f_diss, eta))
    return np.linalg.norm(deta + so3.connection(I, eta, eta) - rhs, axis=-1)


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_proposed_law_obeys_errdynlie(so3_run, experiment):
    """Along the agat_lie run the designed error dynamics errdynlie hold: residual ≤ 1e-8 at every grid point."""
    spec, _, res, u, _ = so3_run(experiment, "agat_lie")
    assert res.status == "ok"
    assert np.max(errdynlie_residual(spec, res.x, u)) <= 1e-8


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_bullo_murray_does_not_obey_errdynlie(so3_run, experiment):
    """Contrast: along the Bullo–Murray run the same residual is O(1) — the laws differ by more than the ∇^𝔤_η η term
    Remark 1 names (the error function, transport and velocity error are different)."""
    spec, _, res, u, _ = so3_run(experiment, "bullo_murray")
    assert np.max(errdynlie_residual(spec, res.x, u)) > 1e-2


@pytest.mark.parametrize("experiment", EXPERIMENTS)
@pytest.mark.parametrize("controller", ("agat_lie", "bullo_murray"))
def test_lyapunov_never_increases(so3_run, experiment, controller):
    """The law's own Lyapunov function (column ``lyapunov``) is non-increasing along the run (up to LYAP_TOL), and
    decreases overall."""
    _, _, res, _, cols = so3_run(experiment, controller)
    V = cols["lyapunov"]
    assert np.max(np.diff(V)) <= LYAP_TOL
    assert V[-1] < 1e-2 * V[0]


@pytest.mark.parametrize("experiment", EXPERIMENTS)
@pytest.mark.parametrize("controller", ("agat_lie", "bullo_murray"))
def test_drift(so3_run, experiment, controller):
    """max ‖RᵀR − I‖_F over system and reference ≤ 1e-9 on the output grid."""
    _, _, res, _, cols = so3_run(experiment, controller)
    assert np.max(cols["drift"]) <= 1e-9
