"""Samplers of initial states for basin studies (library; the seed comes from the config and is recorded by the stage).

- S²: positions uniform on S² (normalised standard Gaussians in R³, by rotation invariance of the Gaussian); tangent
  velocities isotropic Gaussian in T_qS² with standard deviation ``std`` per tangent coordinate, obtained by
  projecting a standard Gaussian in R³ onto T_qS² (the projection of an isotropic Gaussian onto a plane is isotropic
  in that plane, with the same per-coordinate std);
- SO(3): Haar-uniform rotations (uniform unit quaternions), body angular velocities isotropic Gaussian;
- the Lissajous curve L: positions uniform in arc length (the arc-length function inverted by Newton), tangent
  speeds Gaussian along the unit tangent.

Shapes: ``(n, 3)`` (``(n, 3, 3)`` for rotations). One seed (``numpy.random.default_rng(seed)``) drives a whole study.
"""
from __future__ import annotations

import numpy as np

from ..geometry import lissajous, so3, sphere


def uniform_sphere(rng: np.random.Generator, n: int) -> np.ndarray:
    """n points uniform on S², shape ``(n, 3)`` (zero vectors, probability 0, are redrawn)."""
    x = rng.standard_normal((n, 3))
    r = np.linalg.norm(x, axis=1)
    while np.any(r < 1e-12):  # pragma: no cover - probability 0
        bad = r < 1e-12
        x[bad] = rng.standard_normal((int(bad.sum()), 3))
        r = np.linalg.norm(x, axis=1)
    return x / r[:, None]


def tangent_gaussian(rng: np.random.Generator, q: np.ndarray, std: float) -> np.ndarray:
    """Isotropic Gaussian tangent vectors at the points q ``(n, 3)``, per-coordinate std ``std``, shape ``(n, 3)``."""
    return sphere.project_tangent(q, std * rng.standard_normal(q.shape))


def s2_initial_states(seed: int, n: int, velocity_std: float) -> tuple[np.ndarray, np.ndarray]:
    """(γ(0), γ̇(0)) for n system initial states, drawn from ``numpy.random.default_rng(seed)``."""
    rng = np.random.default_rng(seed)
    q = uniform_sphere(rng, n)
    return q, tangent_gaussian(rng, q, velocity_std)


def so3_initial_states(seed: int, n: int, omega_std: float) -> tuple[np.ndarray, np.ndarray]:
    """(R(0), Ω(0)) for n system initial states, ``(n, 3, 3)`` and ``(n, 3)``, from ``default_rng(seed)``."""
    rng = np.random.default_rng(seed)
    R = so3.random_rotation(rng, (n,))
    return R, omega_std * rng.standard_normal((n, 3))


def uniform_arc_length(rng: np.random.Generator, n: int, newton_steps: int = 30) -> np.ndarray:
    """n parameters t of ψ1 whose points ψ1(t) are uniform in arc length on L: t = S⁻¹(s), s ~ U[0, LENGTH), by
    Newton on S(t) − s (S' = |ψ1'| > 0), shape ``(n,)``."""
    s = rng.uniform(0.0, lissajous.LENGTH, n)
    t = s / lissajous.LENGTH * lissajous.TWO_PI
    for _ in range(newton_steps):
        t = np.clip(t - (lissajous.arc_length(t) - s) / lissajous.speed(t), 0.0, lissajous.TWO_PI)
    return t


def lissajous_initial_states(seed: int, n: int, speed_std: float) -> tuple[np.ndarray, np.ndarray]:
    """(γ(0), γ̇(0)) on TL: γ(0) uniform in arc length, γ̇(0) = s ψ1'(t)/|ψ1'(t)| with s ~ N(0, speed_std²);
    ``(n, 3)`` each, from ``default_rng(seed)``."""
    rng = np.random.default_rng(seed)
    t = uniform_arc_length(rng, n)
    tangent = lissajous.dpsi1(t) / lissajous.speed(t)[:, None]
    return lissajous.psi1(t), (speed_std * rng.standard_normal(n))[:, None] * tangent
