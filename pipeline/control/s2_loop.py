r"""Closed-loop kernels of the S² tracking family (FAM_S2 = 10) — STUB written by the integrator helper (issue 14).

The family helper replaces this file with the real kernels (same four names and signatures, the contract in
pipeline/control/closed_loop.py): until then every kernel writes zeros / returns 0.0 and the state does not move.
"""
from __future__ import annotations

import numba as nb


@nb.njit(cache=True)
def field(t, x, p, dx, u):
    for i in range(dx.shape[0]):
        dx[i] = 0.0
    for i in range(u.shape[0]):
        u[i] = 0.0


@nb.njit(cache=True)
def project(x, p):
    pass


@nb.njit(cache=True)
def drift(x, p):
    return 0.0


@nb.njit(cache=True)
def error(x, p):
    return 0.0
