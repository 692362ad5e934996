"""A manifold given as a regular level set M = h⁻¹(0) ⊂ Rᵐ of a submersion h: Rᵐ → Rᵏ (paper, section II B and
eqs. ``geod1``, ``geod2``, ``geodL``).

With J = Dh(q) of shape ``(..., k, m)`` (full row rank k on M):

- tangent space      T_qM = ker J, orthogonal projector P_q = I − Jᵀ(JJᵀ)⁻¹J                      (the paper's P_{D_q});
- free motion        γ̈ = Jᵀλ (``geod1``) with D²h(γ̇, γ̇) + J γ̈ = 0 (``geod2``), so
                     λ = −(JJᵀ)⁻¹ D²h(γ̇, γ̇) and the constraint (normal) acceleration is
                     a_N(q, v) = −Jᵀ(JJᵀ)⁻¹ D²h(q)(v, v);  ∇^D_γ̇ γ̇ = γ̈ − a_N = P_γ γ̈             (``geodL``);
- point projection   Gauss-Newton q ← q − J⁺ h(q), J⁺ = Jᵀ(JJᵀ)⁻¹ (the minimum-norm correction; for a point
                     close to M it converges to the nearest point of M to second order in the distance).

S² is the instance h(q) = |q|² − 1 (``pipeline.geometry.sphere`` keeps its closed forms for speed; the test
tests/geometry/test_embedded.py::test_sphere_is_an_instance shows the two agree). The curve L of the paper is the
instance in ``pipeline.geometry.lissajous``.

Kernels. The formulas above are per-state numba kernels for m = 3, k ∈ {1, 2}. A manifold is named inside kernels
by an integer code (numba cannot cache kernels that take functions as arguments):

    MAN_SPHERE = 0            S² with the closed forms of ``sphere`` (``sphere.SPHERE``)
    MAN_SPHERE_LEVEL_SET = 1  S² = h⁻¹(0), h = |q|² − 1, through the general formulas (``SPHERE_AS_LEVEL_SET``)
    MAN_LISSAJOUS = 2         L = h⁻¹(0) of ``lissajous.h`` (``lissajous.LISSAJOUS``)

and ``tangent_projector_k(man, q, out)``, ``project_tangent_k``, ``constraint_acceleration_k``,
``project_point_k``, ``drift_k`` dispatch on it. Every object with the manifold interface carries its code as
``kernel_code``.

Shapes of the batch API: points and vectors ``(..., m)``; every method broadcasts over leading batch axes.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import sphere as _sphere
from .linalg import dummy, gufunc, kernel

Array = np.ndarray

MAN_SPHERE = _sphere.KERNEL_CODE
MAN_SPHERE_LEVEL_SET = 1
MAN_LISSAJOUS = 2
NEWTON_TOL = 1e-14
NEWTON_MAXITER = 50


# ------------------------------------------------------------------------------------- S² as a level set --
@kernel
def sphere_h_k(q, out):
    """h(q) = |q|² − 1 (k = 1)."""
    out[0] = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - 1.0


@kernel
def sphere_Dh_k(q, out):
    """Dh = 2 qᵀ, out ``(≥1, 3)`` (row 0 written)."""
    for j in range(3):
        out[0, j] = 2.0 * q[j]


@kernel
def sphere_D2h_k(q, out):
    """D²h = 2 I, out ``(≥1, 3, 3)`` (slot 0 written)."""
    for i in range(3):
        for j in range(3):
            out[0, i, j] = 2.0 if i == j else 0.0


# ------------------------------------------------------------------------------------ L as a level set --
# h(x, y, z) = (x² + y² + z² − 2xyz − 1, 4x²y − 2xz − y): the curve of ``pipeline.geometry.lissajous`` (which
# re-exports these kernels as h_k, Dh_k, D2h_k; they live here so that the dispatch below needs no import of it).
@kernel
def lissajous_h_k(q, out):
    """out[:2] = h(q) = (x² + y² + z² − 2xyz − 1, 4x²y − 2xz − y)."""
    x, y, z = q[0], q[1], q[2]
    out[0] = x * x + y * y + z * z - 2.0 * x * y * z - 1.0
    out[1] = 4.0 * x * x * y - 2.0 * x * z - y


@kernel
def lissajous_Dh_k(q, out):
    """out[:2, :] = Dh(q), rows (2x − 2yz, 2y − 2xz, 2z − 2xy) and (8xy − 2z, 4x² − 1, −2x)."""
    x, y, z = q[0], q[1], q[2]
    out[0, 0], out[0, 1], out[0, 2] = 2.0 * x - 2.0 * y * z, 2.0 * y - 2.0 * x * z, 2.0 * z - 2.0 * x * y
    out[1, 0], out[1, 1], out[1, 2] = 8.0 * x * y - 2.0 * z, 4.0 * x * x - 1.0, -2.0 * x


@kernel
def lissajous_D2h_k(q, out):
    """out[:2, :, :] = the Hessians D²h_a (``lissajous.D2h``)."""
    x, y, z = q[0], q[1], q[2]
    out[0, 0, 0] = out[0, 1, 1] = out[0, 2, 2] = 2.0
    out[0, 0, 1] = out[0, 1, 0] = -2.0 * z
    out[0, 0, 2] = out[0, 2, 0] = -2.0 * y
    out[0, 1, 2] = out[0, 2, 1] = -2.0 * x
    out[1, 0, 0] = 8.0 * y
    out[1, 0, 1] = out[1, 1, 0] = 8.0 * x
    out[1, 0, 2] = out[1, 2, 0] = -2.0
    out[1, 1, 1] = out[1, 1, 2] = out[1, 2, 1] = out[1, 2, 2] = 0.0


# ----------------------------------------------------------------------------------------- code dispatch --
@kernel
def codim_k(man):
    """k of the level set with code ``man`` (S²: 1, L: 2)."""
    return 2 if man == MAN_LISSAJOUS else 1


@kernel
def h_k(man, q, out):
    """out[:k] = h(q)."""
    if man == MAN_LISSAJOUS:
        lissajous_h_k(q, out)
    else:
        sphere_h_k(q, out)


@kernel
def Dh_k(man, q, out):
    """out[:k, :] = Dh(q)."""
    if man == MAN_LISSAJOUS:
        lissajous_Dh_k(q, out)
    else:
        sphere_Dh_k(q, out)


@kernel
def D2h_k(man, q, out):
    """out[:k, :, :] = D²h(q)."""
    if man == MAN_LISSAJOUS:
        lissajous_D2h_k(q, out)
    else:
        sphere_D2h_k(q, out)


@kernel
def _normal_solve(J, k, r0, r1):
    """(JJᵀ)⁻¹ (r0, r1) for J ``(k, 3)``, k ∈ {1, 2} (Cramer's rule on the 2 × 2 Gram matrix); returns 2 numbers
    (the second is 0 for k = 1)."""
    g00 = J[0, 0] * J[0, 0] + J[0, 1] * J[0, 1] + J[0, 2] * J[0, 2]
    if k == 1:
        return r0 / g00, 0.0
    g01 = J[0, 0] * J[1, 0] + J[0, 1] * J[1, 1] + J[0, 2] * J[1, 2]
    g11 = J[1, 0] * J[1, 0] + J[1, 1] * J[1, 1] + J[1, 2] * J[1, 2]
    det = g00 * g11 - g01 * g01
    return (g11 * r0 - g01 * r1) / det, (g00 * r1 - g01 * r0) / det


@kernel
def _level_set_project_tangent(man, q, v, out):
    J = np.zeros((2, 3))
    k = codim_k(man)
    Dh_k(man, q, J)
    r0 = J[0, 0] * v[0] + J[0, 1] * v[1] + J[0, 2] * v[2]
    r1 = J[1, 0] * v[0] + J[1, 1] * v[1] + J[1, 2] * v[2]
    l0, l1 = _normal_solve(J, k, r0, r1)
    for j in range(3):
        out[j] = v[j] - (J[0, j] * l0 + J[1, j] * l1)


@kernel
def tangent_projector_k(man, q, out):
    """out = P_q = I − Jᵀ(JJᵀ)⁻¹J, 3 × 3 (column j is P_q e_j)."""
    if man == MAN_SPHERE:
        _sphere.tangent_projector_k(q, out)
        return
    J = np.zeros((2, 3))
    k = codim_k(man)
    Dh_k(man, q, J)
    for j in range(3):
        l0, l1 = _normal_solve(J, k, J[0, j], J[1, j])
        for i in range(3):
            out[i, j] = (1.0 if i == j else 0.0) - (J[0, i] * l0 + J[1, i] * l1)


@kernel
def project_tangent_k(man, q, v, out):
    """out = P_q v = v − Jᵀ(JJᵀ)⁻¹J v; out may alias v."""
    if man == MAN_SPHERE:
        _sphere.project_tangent_k(q, v, out)
    else:
        _level_set_project_tangent(man, q, v, out)


@kernel
def constraint_acceleration_k(man, q, v, out):
    """out = a_N(q, v) = Jᵀλ, λ = −(JJᵀ)⁻¹ D²h(q)(v, v) (``geod1``/``geod2``)."""
    if man == MAN_SPHERE:
        _sphere.constraint_acceleration_k(q, v, out)
        return
    J = np.zeros((2, 3))
    H = np.zeros((2, 3, 3))
    k = codim_k(man)
    Dh_k(man, q, J)
    D2h_k(man, q, H)
    r0 = 0.0
    r1 = 0.0
    for i in range(3):
        for j in range(3):
            r0 += H[0, i, j] * v[i] * v[j]
            r1 += H[1, i, j] * v[i] * v[j]
    l0, l1 = _normal_solve(J, k, r0, r1)
    for j in range(3):
        out[j] = J[0, j] * -l0 + J[1, j] * -l1


@kernel
def project_point_k(man, q, out, tol, maxiter):
    """Gauss-Newton onto h⁻¹(0): out = q, then out ← out − Jᵀ(JJᵀ)⁻¹ h(out) until max |h| ≤ tol (at most
    ``maxiter`` steps). out may alias q. MAN_SPHERE: q/|q|."""
    if man == MAN_SPHERE:
        _sphere.project_point_k(q, out)
        return
    J = np.zeros((2, 3))
    r = np.zeros(2)
    k = codim_k(man)
    for i in range(3):
        out[i] = q[i]
    for _ in range(maxiter):
        h_k(man, out, r)
        worst = 0.0
        for a in range(k):
            worst = max(worst, abs(r[a]))
        if worst <= tol:
            break
        Dh_k(man, out, J)
        l0, l1 = _normal_solve(J, k, r[0], r[1])
        for j in range(3):
            out[j] = out[j] - (J[0, j] * l0 + J[1, j] * l1)


@kernel
def drift_k(man, q, v):
    """(max_a |h_a(q)|, max_a |(Dh(q) v)_a|): the distance of (q, v) from TM (nan if any entry is nan)."""
    J = np.empty((2, 3))
    r = np.empty(2)
    k = codim_k(man)
    h_k(man, q, r)
    Dh_k(man, q, J)
    dh, dv = abs(r[0]), abs(J[0, 0] * v[0] + J[0, 1] * v[1] + J[0, 2] * v[2])
    for a in range(1, k):
        x = abs(r[a])
        y = abs(J[a, 0] * v[0] + J[a, 1] * v[1] + J[a, 2] * v[2])
        dh = x if (x > dh or x != x) else dh
        dv = y if (y > dv or y != y) else dv
    return dh, dv


# --------------------------------------------------------------------------------------------- batch API --
@gufunc("void(int64, float64[:], float64[:], float64[:])", "(),(n),(k)->(k)")
def _h(man, q, _k, out):
    h_k(man, q, out)


@gufunc("void(int64, float64[:], float64[:], float64[:,:])", "(),(n),(k)->(k,n)")
def _Dh(man, q, _k, out):
    Dh_k(man, q, out)


@gufunc("void(int64, float64[:], float64[:], float64[:,:,:])", "(),(n),(k)->(k,n,n)")
def _D2h(man, q, _k, out):
    D2h_k(man, q, out)


@gufunc("void(int64, float64[:], float64[:,:])", "(),(n)->(n,n)")
def _tangent_projector(man, q, out):
    tangent_projector_k(man, q, out)


@gufunc("void(int64, float64[:], float64[:], float64[:])", "(),(n),(n)->(n)")
def _project_tangent(man, q, v, out):
    project_tangent_k(man, q, v, out)


@gufunc("void(int64, float64[:], float64[:], float64[:])", "(),(n),(n)->(n)")
def _constraint_acceleration(man, q, v, out):
    constraint_acceleration_k(man, q, v, out)


@gufunc("void(int64, float64, int64, float64[:], float64[:])", "(),(),(),(n)->(n)")
def _project_point(man, tol, maxiter, q, out):
    project_point_k(man, q, out, tol, maxiter)


@gufunc("void(int64, float64[:], float64[:], float64[:], float64[:])", "(),(n),(n)->(),()")
def _drift(man, q, v, dh, dv):
    dh[0], dv[0] = drift_k(man, q, v)


def level_set_functions(man: int, codim: int):
    """Batch h, Dh, D²h of the level set with kernel code ``man``: ``(..., 3)`` → ``(..., k)``, ``(..., k, 3)``,
    ``(..., k, 3, 3)``."""
    k = dummy(codim)
    return (lambda q: _h(man, q, k)), (lambda q: _Dh(man, q, k)), (lambda q: _D2h(man, q, k))


@dataclass(frozen=True)
class EmbeddedManifold:
    """M = h⁻¹(0) ⊂ Rᵐ with h: ``(..., m)`` → ``(..., k)``, Dh: → ``(..., k, m)``, D²h: → ``(..., k, m, m)``.

    ``D2h(q)[..., a, i, j] = ∂²h_a/∂q_i∂q_j``. The interface (method names) is the one of
    ``pipeline.geometry.sphere.Sphere``, so ``control.agat_embedded.agat_control`` and ``integrate.simulate`` accept either.
    h, Dh, D2h are the batch wrappers of the level set's kernels; the methods run the kernels of ``kernel_code``.
    """

    name: str
    dim_ambient: int
    codim: int
    h: Callable[[Array], Array]
    Dh: Callable[[Array], Array]
    D2h: Callable[[Array], Array]
    kernel_code: int
    newton_tol: float = NEWTON_TOL
    newton_maxiter: int = NEWTON_MAXITER

    # ------------------------------------------------------------------------------------------- constraint --
    def constraint_residual(self, q: Array) -> Array:
        """h(q), shape ``(..., k)`` (zero on M)."""
        return self.h(np.asarray(q, dtype=float))

    # ------------------------------------------------------------------------------------- tangent geometry --
    def tangent_projector(self, q: Array) -> Array:
        """P_q = I − Jᵀ(JJᵀ)⁻¹J, the orthogonal projector onto ker Dh(q) = T_qM; shape ``(..., m, m)``."""
        return _tangent_projector(self.kernel_code, q)

    def project_tangent(self, q: Array, v: Array) -> Array:
        """P_q v = v − Jᵀ(JJᵀ)⁻¹J v, shape ``(..., m)``."""
        return _project_tangent(self.kernel_code, q, v)

    def constraint_acceleration(self, q: Array, v: Array) -> Array:
        """a_N(q, v) = Jᵀλ with λ = −(JJᵀ)⁻¹ D²h(q)(v, v) (``geod1``/``geod2``), shape ``(..., m)``.

        Free motion on M is γ̈ = a_N(γ, γ̇); it keeps ḧ(γ) = D²h(γ̇, γ̇) + Dh γ̈ = 0.
        """
        return _constraint_acceleration(self.kernel_code, q, v)

    # ------------------------------------------------------------------------------------------ projections --
    def project_point(self, q: Array) -> Array:
        """Gauss-Newton onto h⁻¹(0): q ← q − Jᵀ(JJᵀ)⁻¹ h(q) until max |h| ≤ newton_tol (per point). Shape ``(..., m)``.

        Meant for points near M (the integrator's drift, an initial state close to M). A point far from M may land on
        a point of M that is not its nearest; a manifold with a global parametrisation offers a global search
        (``lissajous.nearest_point``).
        """
        return _project_point(self.kernel_code, self.newton_tol, self.newton_maxiter, q)

    def project_state(self, q: Array, v: Array) -> tuple[Array, Array]:
        """(q, v) ↦ (project_point(q), P v at that point): a state of TM. Shapes ``(..., m)``."""
        qn = self.project_point(q)
        return qn, self.project_tangent(qn, v)

    def drift(self, q: Array, v: Array) -> tuple[Array, Array]:
        """Distance of (q, v) from TM: (max_a |h_a(q)|, max_a |(Dh(q) v)_a|), shapes ``(...)``."""
        return _drift(self.kernel_code, q, v)


# ------------------------------------------------------------------------------------------------------ S² --
_sphere_h, _sphere_Dh, _sphere_D2h = level_set_functions(MAN_SPHERE_LEVEL_SET, 1)

SPHERE_AS_LEVEL_SET = EmbeddedManifold(name="S2 (level set)", dim_ambient=3, codim=1, h=_sphere_h, Dh=_sphere_Dh,
                                       D2h=_sphere_D2h, kernel_code=MAN_SPHERE_LEVEL_SET)
"""S² = h⁻¹(0), h(q) = |q|² − 1: the general formulas, for comparison with ``sphere.SPHERE``'s closed forms."""
