r"""SO(3) experiments (section "AGAT for an SMS on a Lie group", Remark 1, figures ``fig7``–``fig10``): a rigid body
with inertia 𝕀 (config group ``inertia``) tracking a free ("dummy") rigid body with inertia 𝕀_d.

State layout, shape ``(..., 24)``: x = (R row-major 9, Ω 3, R_r row-major 9, v_r 3).
System     (``dynliegrp``): Ṙ = RΩ̂, Ω̇ = 𝕀⁻¹((𝕀Ω) × Ω) + u, u = 𝕀⁻¹τ from ``thm2eqn`` (law ``agat_lie``) or ``132``
           (law ``bullo_murray``).
Reference: Ṙ_r = R_r v̂_r, v̇_r = 𝕀_d⁻¹((𝕀_d v_r) × v_r).
Rotations are re-orthogonalised (nearest rotation, SVD) after every accepted step by ``project``.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..config import ConfigError, RunSpec, matrix, vector
from ..control import agat_lie, bullo_murray
from ..control.agat_lie import LieGains
from ..geometry import so3
from ..integrate import ClosedLoop
from ..rigid_body import angular_acceleration
from .common import apply_policy, vector_columns

LAWS = ("agat_lie", "bullo_murray")
SYMMETRY_TOL = 1e-12

CONTROLS = {"agat_lie": agat_lie.agat_lie_control, "bullo_murray": bullo_murray.bullo_murray_control}
LYAPUNOV = {"agat_lie": agat_lie.lyapunov, "bullo_murray": bullo_murray.lyapunov}
"""Each law's own Lyapunov function: K_pψ(R_rRᵀ) + ½⟨η, 𝕀η⟩ (agat_lie), K_pψ(R_rᵀR) + ½⟨v_e, 𝕀v_e⟩ (bullo_murray)."""


@dataclass(frozen=True)
class Inertia:
    name: str
    matrix: tuple  # 3×3 as nested tuples (hashable, frozen)

    @property
    def array(self) -> np.ndarray:
        return np.array(self.matrix, dtype=float)


@dataclass(frozen=True)
class SO3Experiment:
    name: str
    ref_inertia: tuple  # 3×3
    ref_R0: tuple  # 3×3
    ref_momentum0: tuple  # 𝕀_d v_r(0)
    sys_R0: tuple
    sys_momentum0: tuple  # 𝕀 Ω(0)


def _spd(key: str, M: np.ndarray, raw) -> np.ndarray:
    if np.max(np.abs(M - M.T)) > SYMMETRY_TOL:
        i, j = np.unravel_index(np.argmax(np.abs(M - M.T)), M.shape)
        raise ConfigError(key, raw, f"not symmetric (entry ({i + 1},{j + 1}) = {M[i, j]:g} but ({j + 1},{i + 1}) = "
                          f"{M[j, i]:g})", "an inertia matrix must be symmetric; see conf/inertia/")
    eig = np.linalg.eigvalsh(M)
    if eig.min() <= 0:
        raise ConfigError(key, raw, f"not positive definite (eigenvalues {np.round(eig, 6).tolist()})",
                          "an inertia matrix must be positive definite")
    return M


def parse_inertia(node) -> Inertia:
    """The ``inertia`` config node {name, matrix} → Inertia, checked symmetric positive definite."""
    if not isinstance(node, Mapping) or node.get("matrix") is None:
        raise ConfigError("inertia", node, "no inertia selected for an SO(3) run", "pass inertia=default, see conf/inertia/")
    raw = node.get("matrix")
    M = _spd("inertia.matrix", matrix("inertia.matrix", raw, 3), raw)
    return Inertia(name=str(node.get("name", "custom")), matrix=tuple(map(tuple, M.tolist())))


def parse_experiment(node: Mapping) -> SO3Experiment:
    ref = node.get("reference") or {}
    sys_ = node.get("system") or {}
    ref_I = matrix("experiment.reference.inertia", ref.get("inertia"), 3)
    _spd("experiment.reference.inertia", ref_I, ref.get("inertia"))

    def m(key, v):
        return tuple(map(tuple, matrix(key, v, 3).tolist()))

    return SO3Experiment(
        name=str(node.get("name")),
        ref_inertia=tuple(map(tuple, ref_I.tolist())),
        ref_R0=m("experiment.reference.R0", ref.get("R0")),
        ref_momentum0=vector("experiment.reference.momentum0", ref.get("momentum0"), 3),
        sys_R0=m("experiment.system.R0", sys_.get("R0")),
        sys_momentum0=vector("experiment.system.momentum0", sys_.get("momentum0"), 3),
    )


def split(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """x ``(..., 24)`` → (R ``(..., 3, 3)``, Ω ``(..., 3)``, R_r ``(..., 3, 3)``, v_r ``(..., 3)``)."""
    x = np.asarray(x)
    lead = x.shape[:-1]
    return (x[..., 0:9].reshape(lead + (3, 3)), x[..., 9:12], x[..., 12:21].reshape(lead + (3, 3)), x[..., 21:24])


def join(R, omega, R_ref, v_ref) -> np.ndarray:
    lead = np.shape(omega)[:-1]
    return np.concatenate([np.reshape(R, lead + (9,)), omega, np.reshape(R_ref, lead + (9,)), v_ref], axis=-1)


def project(x: np.ndarray) -> np.ndarray:
    """Both attitudes replaced by their nearest rotations (SVD polar factor); velocities unchanged."""
    R, w, Rr, vr = split(np.asarray(x, dtype=float))
    return join(so3.nearest_rotation(R), w, so3.nearest_rotation(Rr), vr)


def drift(x: np.ndarray) -> np.ndarray:
    """max(‖RᵀR − I‖_F, ‖R_rᵀR_r − I‖_F), shape ``(...)``."""
    R, _, Rr, _ = split(np.asarray(x))
    return np.maximum(so3.orthogonality_defect(R), so3.orthogonality_defect(Rr))


def _rotation(policy: str, key: str, R0) -> tuple[np.ndarray, list]:
    A = np.asarray(R0, dtype=float)
    det = float(np.linalg.det(A))
    if det <= 0:
        raise ConfigError(key, A.tolist(), f"det = {det:.6g} ≤ 0: not near any rotation (a reflection or singular)",
                          "give a matrix with det +1; initial_state_policy=project only fixes rounding")
    R = so3.nearest_rotation(A)
    note = apply_policy(policy, key, A, R, "is not a rotation (RᵀR ≠ I)")
    return R, [note] if note else []


def initial_state(spec: RunSpec) -> tuple[np.ndarray, list[dict]]:
    """x0 under ``initial_state_policy``: Ω(0) = 𝕀⁻¹(𝕀Ω)(0), v_r(0) = 𝕀_d⁻¹(𝕀_d v_r)(0); rotations checked."""
    e: SO3Experiment = spec.experiment
    policy = spec.initial_state_policy
    R, n1 = _rotation(policy, "experiment.system.R0", e.sys_R0)
    Rr, n2 = _rotation(policy, "experiment.reference.R0", e.ref_R0)
    omega = np.linalg.solve(spec.inertia.array, np.asarray(e.sys_momentum0))
    v_ref = np.linalg.solve(np.asarray(e.ref_inertia), np.asarray(e.ref_momentum0))
    return join(R, omega, Rr, v_ref), n1 + n2


def gains(spec: RunSpec) -> LieGains:
    c = spec.controller
    if c.p is None:
        raise ConfigError("controller.p", None, "the SO(3) laws need P (diagonal)", "set controller.p=[p1,p2,p3]")
    f = c.f_diss
    f = (f,) * 3 if isinstance(f, float) else tuple(f)
    if len(f) != 3:
        raise ConfigError("controller.f_diss", list(f), "expected a number or 3 numbers (diagonal) on SO(3)")
    return LieGains.diagonal(c.kp, c.p, f)


def vector_field(spec: RunSpec):
    """(t, x) ↦ (ẋ, u) with x ``(..., 24)``: the one closed-loop vector field of the single-run and batch paths."""
    I = spec.inertia.array
    Id = np.asarray(spec.experiment.ref_inertia)
    g = gains(spec)
    law = CONTROLS[spec.controller.law]

    def field(t, x):
        R, w, Rr, vr = split(np.asarray(x))
        dvr = angular_acceleration(Id, vr)
        u = law(g, I, R, w, Rr, vr, dvr)
        return join(R @ so3.hat(w), angular_acceleration(I, w, u), Rr @ so3.hat(vr), dvr), u

    return field


def build(spec: RunSpec) -> ClosedLoop:
    field = vector_field(spec)
    return ClosedLoop(rhs=lambda t, x: field(t, x)[0], control=lambda t, x: field(t, x)[1], project=project,
                      drift=drift)


def batch_system(spec: RunSpec):
    """The same closed loop for ``pipeline.batch``: states ``(N, 24)``, both attitudes re-orthogonalised (nearest
    rotation) after every accepted step — the projection the single-run path uses."""
    from ..batch import BatchSystem

    return BatchSystem(vector_field=vector_field(spec), project=project,
                       error=lambda x: tracking_error(*split(x)[0::2]), dim=24)


def basin_initial_states(spec: RunSpec, seed: int, n: int, velocity_std: float) -> tuple[np.ndarray, dict]:
    """x0 ``(n, 24)`` for a basin study: R(0) Haar-uniform on SO(3), Ω(0) isotropic Gaussian (std ``velocity_std``
    per body axis, rad/s), with the experiment's reference state; and descriptive columns (initial angle = rotation
    angle of R_rᵀR, initial relative speed = |Ω − Ad_{R⁻¹R_r} v_r|)."""
    from ..sampling import so3_initial_states

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref0, _ = initial_state(spec)
    R, w = so3_initial_states(seed, n, velocity_std)
    _, _, Rr, vr = split(ref0)
    Rr, vr = np.broadcast_to(Rr, R.shape), np.broadcast_to(vr, w.shape)
    x0 = join(R, w, Rr, vr)
    Rf = R.reshape(n, 9)
    cols = {"sample": np.arange(n), **{f"R0_{i + 1}{j + 1}": Rf[:, 3 * i + j] for i in range(3) for j in range(3)},
            **vector_columns("Omega0", w), "initial_angle": tracking_error(R, Rr),
            "initial_rel_speed": np.linalg.norm(bullo_murray.velocity_error(R, w, Rr, vr), axis=1)}
    return x0, cols


def tracking_error(R: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    """Rotation angle of R_rᵀR (DESIGN "Tracking error"), shape ``(...)``."""
    return so3.rotation_angle(so3.transpose(R_ref) @ R)


def _matrix_columns(prefix: str, M: np.ndarray) -> dict:
    return {f"{prefix}_{i + 1}{j + 1}": M[:, i, j] for i in range(3) for j in range(3)}


def observables(spec: RunSpec, t: np.ndarray, x: np.ndarray, u: np.ndarray, drift: np.ndarray) -> dict:
    """Columns of trajectory.parquet for an SO(3) run (K grid points; arrays ``(K,)``).

    ``drift`` is the integrator's max ‖RᵀR − I‖ (R and R_r) before projection (``SimResult.drift``).
    """
    R, w, Rr, vr = split(x)
    I = spec.inertia.array
    g = gains(spec)
    eta = agat_lie.error_velocity(R, w, vr)
    cols = {"t": t}
    cols.update(_matrix_columns("R", R))
    cols.update(_matrix_columns("R_ref", Rr))
    for name, arr in (("Omega", w), ("v_ref", vr), ("u", u), ("eta", eta)):
        cols.update(vector_columns(name, arr))
    cols.update(
        error=tracking_error(R, Rr),
        u_norm=np.linalg.norm(u, axis=-1),
        lyapunov=LYAPUNOV[spec.controller.law](g, I, R, w, Rr, vr),
        psi_E=agat_lie.psi(g.P, agat_lie.error_map(R, Rr)),
        drift=drift,
    )
    return cols


LAW_LABELS = {"agat_lie": "proposed (thm2eqn)", "bullo_murray": "Bullo–Murray (132)"}


def figures(run_id: str, meta: dict, traj) -> dict:
    """Per run: error (log) and ‖u‖ (log) against t."""
    from .. import plotting

    ctrl = run_id.split("-", 1)[1]
    return {"error_effort": plotting.error_effort_figure({LAW_LABELS.get(ctrl, ctrl): plotting.series(meta, traj)})}


def entries_figure(series: dict, entries=((1, 1), (1, 2))):
    """Paper figures ``fig7``/``fig8``: entries (1,1) and (1,2) of R(t), reference and each controlled trajectory.
    ``series``: {label: (meta, traj)}; the reference is taken from the first run."""
    from .. import plotting

    plt = plotting.plt
    fig, axes = plotting.figure(len(entries), height_in=1.0 + 0.9 * len(entries))
    colors = [plotting.SYS_COLOR, plotting.ALT_COLOR, "tab:purple"]
    with plt.rc_context(plotting.STYLE):
        first = next(iter(series.values()))[1]
        for ax, (i, j) in zip(axes, entries):
            ax.plot(first["t"], first[f"R_ref_{i}{j}"], color=plotting.REF_COLOR, label="reference")
            for (label, (meta, traj)), c in zip(series.items(), colors):
                ax.plot(traj["t"], traj[f"R_{i}{j}"], color=c, label=label, linestyle="-" if c == colors[0] else "--")
                plotting.mark_end(ax, meta["t_end"], meta["status"])
            ax.set_ylabel(f"$R_{{{i}{j}}}$")
        axes[0].legend(loc="best", frameon=False, ncol=1)
        axes[-1].set_xlabel(r"$t$ [s]")
        fig.align_ylabels(axes)
    return fig


def effort_figure(series: dict):
    """Paper figures ``fig9``/``fig10``: ‖u(t)‖₂ of both laws (linear scale). ``series``: {label: (meta, traj)}."""
    from .. import plotting

    plt = plotting.plt
    fig, axes = plotting.figure(1, height_in=2.0)
    colors = [plotting.SYS_COLOR, plotting.ALT_COLOR, "tab:purple"]
    with plt.rc_context(plotting.STYLE):
        for (label, (meta, traj)), c in zip(series.items(), colors):
            axes[0].plot(traj["t"], traj["u_norm"], color=c, label=label)
            plotting.mark_end(axes[0], meta["t_end"], meta["status"])
        axes[0].set_ylabel(r"$\|u\|_2$")
        axes[0].set_xlabel(r"$t$ [s]")
        axes[0].legend(loc="upper right", frameon=False)
    return fig


def group_figures(runs: dict) -> dict:
    """Per experiment: ``<exp>_entries`` (fig7–fig8), ``<exp>_effort`` (fig9 for so3_ic1, fig10 for so3_ic2) and
    ``<exp>_compare`` (error and ‖u‖ on log scales)."""
    from .. import plotting

    by_exp: dict[str, dict] = {}
    for run_id, (meta, traj) in runs.items():
        exp, ctrl = run_id.split("-", 1)
        by_exp.setdefault(exp, {})[LAW_LABELS.get(ctrl, ctrl)] = (meta, traj)
    out = {}
    for exp, series in by_exp.items():
        series = dict(sorted(series.items()))
        out[f"{exp}_entries"] = entries_figure(series)
        out[f"{exp}_effort"] = effort_figure(series)
        out[f"{exp}_compare"] = plotting.error_effort_figure(
            {lab: plotting.series(m, tr) for lab, (m, tr) in series.items()})
    return out
