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

Shapes: points and vectors ``(..., m)``; every method broadcasts over leading batch axes.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .linalg import dot

Array = np.ndarray


def _mv(A: Array, x: Array) -> Array:
    """(A x)_i = Σ_j A_ij x_j, shapes ``(..., p, q)``, ``(..., q)`` → ``(..., p)``."""
    return (A @ x[..., :, None])[..., 0]


def _quad(H: Array, v: Array) -> Array:
    """H(v, v)_a = Σ_ij H_aij v_i v_j, shapes ``(..., k, m, m)``, ``(..., m)`` → ``(..., k)``."""
    return np.einsum("...aij,...i,...j->...a", H, v, v)


@dataclass(frozen=True)
class EmbeddedManifold:
    """M = h⁻¹(0) ⊂ Rᵐ with h: ``(..., m)`` → ``(..., k)``, Dh: → ``(..., k, m)``, D²h: → ``(..., k, m, m)``.

    ``D2h(q)[..., a, i, j] = ∂²h_a/∂q_i∂q_j``. The interface (method names) is the one of
    ``pipeline.geometry.sphere.Sphere``, so ``control.agat.agat_control`` and ``integrate.simulate`` accept either.
    """

    name: str
    dim_ambient: int
    codim: int
    h: Callable[[Array], Array]
    Dh: Callable[[Array], Array]
    D2h: Callable[[Array], Array]
    newton_tol: float = 1e-14
    newton_maxiter: int = 50

    # ------------------------------------------------------------------------------------------- constraint --
    def constraint_residual(self, q: Array) -> Array:
        """h(q), shape ``(..., k)`` (zero on M)."""
        return self.h(np.asarray(q, dtype=float))

    def _normal_solve(self, J: Array, r: Array) -> Array:
        """(JJᵀ)⁻¹ r for J ``(..., k, m)``, r ``(..., k)`` → ``(..., k)``."""
        G = J @ np.swapaxes(J, -1, -2)
        return np.linalg.solve(G, r[..., None])[..., 0]

    # ------------------------------------------------------------------------------------- tangent geometry --
    def tangent_projector(self, q: Array) -> Array:
        """P_q = I − Jᵀ(JJᵀ)⁻¹J, the orthogonal projector onto ker Dh(q) = T_qM; shape ``(..., m, m)``."""
        J = self.Dh(np.asarray(q, dtype=float))
        G = J @ np.swapaxes(J, -1, -2)
        return np.eye(self.dim_ambient) - np.swapaxes(J, -1, -2) @ np.linalg.solve(G, J)

    def project_tangent(self, q: Array, v: Array) -> Array:
        """P_q v = v − Jᵀ(JJᵀ)⁻¹J v, shape ``(..., m)``."""
        J = self.Dh(np.asarray(q, dtype=float))
        v = np.asarray(v, dtype=float)
        return v - _mv(np.swapaxes(J, -1, -2), self._normal_solve(J, _mv(J, v)))

    def constraint_acceleration(self, q: Array, v: Array) -> Array:
        """a_N(q, v) = Jᵀλ with λ = −(JJᵀ)⁻¹ D²h(q)(v, v) (``geod1``/``geod2``), shape ``(..., m)``.

        Free motion on M is γ̈ = a_N(γ, γ̇); it keeps ḧ(γ) = D²h(γ̇, γ̇) + Dh γ̈ = 0.
        """
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        J = self.Dh(q)
        lam = -self._normal_solve(J, _quad(self.D2h(q), v))
        return _mv(np.swapaxes(J, -1, -2), lam)

    # ------------------------------------------------------------------------------------------ projections --
    def project_point(self, q: Array) -> Array:
        """Gauss-Newton onto h⁻¹(0): q ← q − Jᵀ(JJᵀ)⁻¹ h(q) until max |h| ≤ newton_tol. Shape ``(..., m)``.

        Meant for points near M (the integrator's drift, an initial state close to M). A point far from M may land on
        a point of M that is not its nearest; a manifold with a global parametrisation offers a global search
        (``lissajous.nearest_point``).
        """
        q = np.array(q, dtype=float, copy=True)
        for _ in range(self.newton_maxiter):
            r = self.h(q)
            if np.max(np.abs(r)) <= self.newton_tol:
                break
            J = self.Dh(q)
            q = q - _mv(np.swapaxes(J, -1, -2), self._normal_solve(J, r))
        return q

    def project_state(self, q: Array, v: Array) -> tuple[Array, Array]:
        """(q, v) ↦ (project_point(q), P v at that point): a state of TM. Shapes ``(..., m)``."""
        qn = self.project_point(q)
        return qn, self.project_tangent(qn, np.asarray(v, dtype=float))

    def drift(self, q: Array, v: Array) -> tuple[Array, Array]:
        """Distance of (q, v) from TM: (max_a |h_a(q)|, max_a |(Dh(q) v)_a|), shapes ``(...)``."""
        q = np.asarray(q, dtype=float)
        return np.max(np.abs(self.h(q)), axis=-1), np.max(np.abs(_mv(self.Dh(q), np.asarray(v, dtype=float))),
                                                            axis=-1)


# ------------------------------------------------------------------------------------------------------ S² --
def _sphere_h(q: Array) -> Array:
    return (dot(q, q) - 1.0)[..., None]


def _sphere_Dh(q: Array) -> Array:
    return 2.0 * q[..., None, :]


def _sphere_D2h(q: Array) -> Array:
    return np.broadcast_to(2.0 * np.eye(3), q.shape[:-1] + (1, 3, 3))


SPHERE_AS_LEVEL_SET = EmbeddedManifold(name="S2 (level set)", dim_ambient=3, codim=1, h=_sphere_h, Dh=_sphere_Dh,
                                       D2h=_sphere_D2h)
"""S² = h⁻¹(0), h(q) = |q|² − 1: the general formulas, for comparison with ``sphere.SPHERE``'s closed forms."""
