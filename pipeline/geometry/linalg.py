"""Stacked small-vector algebra shared by the geometry and control modules: every function broadcasts over leading
axes (vectors ``(..., m)``)."""
from __future__ import annotations

import numpy as np


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """⟨a, b⟩ over the last axis, ``(..., m)``, ``(..., m)`` → ``(...)``."""
    return np.einsum("...i,...i->...", a, b)


def outer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a bᵀ, ``(..., m)``, ``(..., n)`` → ``(..., m, n)``."""
    return a[..., :, None] * b[..., None, :]
