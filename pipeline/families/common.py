"""Helpers shared by the families: the initial-state policy and column naming."""
from __future__ import annotations

import warnings

import numpy as np

from ..spec import ConfigError

STRICT_TOL = 1e-9
"""Under ``initial_state_policy=strict`` a state farther than this from the manifold / tangent space is refused."""


class InitialStateWarning(UserWarning):
    """An initial state was moved onto the manifold (``initial_state_policy=project``)."""


def apply_policy(policy: str, key: str, given: np.ndarray, used: np.ndarray, what: str) -> dict | None:
    """Compare a given initial value with its projection; refuse (strict) or record and warn (project).

    Returns a correction record ``{key, given, used, distance}`` or None when nothing moved beyond STRICT_TOL.
    """
    given = np.asarray(given, dtype=float)
    used = np.asarray(used, dtype=float)
    dist = float(np.linalg.norm(given - used))
    if dist <= STRICT_TOL:
        return None
    if policy == "strict":
        raise ConfigError(
            key, given.tolist(), f"{what} (distance {dist:.4g} to the projection {np.round(used, 6).tolist()})",
            "fix the value or run with initial_state_policy=project",
        )
    warnings.warn(
        f"{key} = {given.tolist()} {what}; projected to {np.round(used, 10).tolist()} (moved {dist:.4g})",
        InitialStateWarning, stacklevel=2,
    )
    return {"key": key, "given": given.tolist(), "used": used.tolist(), "distance": dist}


def vector_columns(prefix: str, values: np.ndarray, axes: str = "xyz") -> dict[str, np.ndarray]:
    return {f"{prefix}_{a}": values[:, i] for i, a in enumerate(axes[: values.shape[1]])}
