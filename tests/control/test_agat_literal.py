"""The literal reading of Theorem 1 (``controller.variant = literal``): thm11 with its printed signs *and* the
example's printed error maps and tensors. Each printed term is written out here from the LaTeX (tests/control/printed.py
for the tensors, thm11 and eq. 125 below) and compared with the kernels, term by term, then the assembled system."""
import numpy as np
import pytest

from pipeline.control import error_maps as em
from pipeline.control.agat_embedded import AgatGains, agat_control, law_system
from pipeline.control.navigation import LinearNavigation
from pipeline.geometry import lissajous, sphere

from . import printed

GAINS = AgatGains(kp=3.7, f_diss=-4.0)
EIN2 = "...ijk,...j,...k->...i"


def s2_states(n, seed):
    """Random states on TS² with |⟨γ, γ_r⟩| < 0.9 (the printed tensors are finite there)."""
    rng = np.random.default_rng(seed)
    q, qr = rng.normal(size=(2, n, 3))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    qr /= np.linalg.norm(qr, axis=-1, keepdims=True)
    v = sphere.project_tangent(q, rng.normal(size=(n, 3)))
    vr = sphere.project_tangent(qr, rng.normal(size=(n, 3)))
    ar = rng.normal(size=(n, 3))
    keep = np.abs(np.einsum("ni,ni->n", q, qr)) < 0.9
    return q[keep], v[keep], qr[keep], vr[keep], ar[keep]


def liss_states(n, seed):
    """States on TL: γ = ψ1(t), γ̇ = w ψ1'(t), the reference likewise, angle between γ and γ_r away from 0 and π."""
    rng = np.random.default_rng(seed)
    t, tr = rng.uniform(0, 2 * np.pi, size=(2, n))
    w, wr = rng.normal(size=(2, n, 1))
    q, qr = lissajous.psi1(t), lissajous.psi1(tr)
    v, vr = w * lissajous.dpsi1(t), wr * lissajous.dpsi1(tr)
    ar = lissajous.ddpsi1(tr)
    beta = np.linalg.norm(np.cross(q, qr), axis=-1) / np.linalg.norm(q, axis=-1) / np.linalg.norm(qr, axis=-1)
    keep = beta > 0.2
    return q[keep], v[keep], qr[keep], vr[keep], ar[keep]


def hat(x):
    z = np.zeros(x.shape[:-1])
    return np.stack([np.stack([z, -x[..., 2], x[..., 1]], -1), np.stack([x[..., 2], z, -x[..., 0]], -1),
                     np.stack([-x[..., 1], x[..., 0], z], -1)], -2)


def eq125_projector(q):
    """Eq. ``125`` verbatim: P_{D_q} = −q̂² (at any q, unit or not)."""
    return -hat(q) @ hat(q)


def liss_projector(q):
    """Orthogonal projector onto T_qL = ker Dh(q), h = (x²+y²+z²−2xyz−1, 4x²y−2xz−y) (the text before ``geod1``)."""
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    J = np.stack([np.stack([2 * x - 2 * y * z, 2 * y - 2 * x * z, 2 * z - 2 * x * y], -1),
                  np.stack([8 * x * y - 2 * z, 4 * x**2 - 1, -2 * x], -1)], -2)
    return np.eye(3) - np.swapaxes(J, -1, -2) @ np.linalg.solve(J @ np.swapaxes(J, -1, -2), J)


def thm11_as_printed(T, a, q, v, qr, vr, ar, PE, Pq):
    """thm11 written out: d1E u = P_{D_E}(−K_p dψ(E) + F_diss Ė − d1(d1E)(γ̇,γ̇) + d2(d1E)(γ̇_r,γ̇)
    + d/dt(d2E γ̇_r)), P^⊥_γ u = 0, with Ė = d1E γ̇ + d2E γ̇_r (eq:73) and d/dt(d2E γ̇_r) = d1(d2E)(γ̇, γ̇_r)
    + d2(d2E)(γ̇_r, γ̇_r) + d2E γ̈_r (chain rule), each tensor T[...] as printed. Returns (M, b) = (P_E d1E P_γ, P_E rhs)."""
    Edot = np.einsum("...ij,...j->...i", T["d1E"], v) + np.einsum("...ij,...j->...i", T["d2E"], vr)
    ddt_d2E_vr = (np.einsum(EIN2, T["d1d2E"], v, vr) + np.einsum(EIN2, T["d2d2E"], vr, vr)
                  + np.einsum("...ij,...j->...i", T["d2E"], ar))
    rhs = (-GAINS.kp * a + GAINS.f_diss * Edot - np.einsum(EIN2, T["d1d1E"], v, v)
           + np.einsum(EIN2, T["d2d1E"], vr, v) + ddt_d2E_vr)
    return PE @ T["d1E"] @ Pq, np.einsum("...ij,...j->...i", PE, rhs)


S2_PRINTED_MAP = em.S2_ERROR_MAP_PRINTED
L_PRINTED_MAP = em.LISSAJOUS_ERROR_MAP_PRINTED


@pytest.mark.parametrize("name", ["d1E", "d2E", "d1d1E", "d2d1E", "d2d2E", "d1d2E"])
def test_s2_printed_tensors_are_the_formulas_after_eq126(name):
    """Each S² tensor of the printed map equals the formula printed after eq. 126 (d1E with sqrt(1 − c)), ≤ 1e-12,
    and differs from the corrected map's tensor (so the literal reading really runs the print)."""
    q, _, qr, _, _ = s2_states(300, 0)
    ref = printed.s2_printed_tensors(q, qr)[name]
    got = getattr(S2_PRINTED_MAP, name)(q, qr)
    assert np.max(np.abs(got - ref)) < 1e-12 * (1 + np.max(np.abs(ref)))
    assert np.max(np.abs(got - getattr(em.S2_ERROR_MAP, name)(q, qr))) > 1e-2


def test_s2_printed_map_is_eq126_as_printed():
    """E of the printed map is eq. 126 as printed, (sqrt(1 − c²), 0, {−c}²), not a unit vector."""
    q, _, qr, _, _ = s2_states(300, 1)
    got = S2_PRINTED_MAP.E(q, qr)
    assert np.max(np.abs(got - printed.s2_error_map_printed(q, qr))) < 1e-14
    assert np.max(np.abs(np.linalg.norm(got, axis=-1) - 1)) > 1e-2


@pytest.mark.parametrize("name", ["d1E", "d2E", "d1d1E", "d2d1E", "d2d2E", "d1d2E"])
def test_lissajous_printed_tensors_are_onet_and_twot_as_printed(name):
    """Each L tensor of the printed map equals ``onet``/``twot`` read literally (printed rows 1 substituted into the
    rows 2, 3), ≤ 1e-10 relative; its row 1 of d1E is the printed T1 row; and it differs from the corrected tensor."""
    q, _, qr, _, _ = liss_states(300, 2)
    lit = printed.liss_literal_tensors(q, qr)
    ref = {**lit, "d2d2E": printed.liss_literal_d2d2E(q, qr), "d1d2E": np.swapaxes(lit["d2d1E"], -1, -2)}[name]
    got = getattr(L_PRINTED_MAP, name)(q, qr)
    assert np.max(np.abs(got - ref)) < 1e-10 * (1 + np.max(np.abs(ref)))
    assert np.max(np.abs(got - getattr(em.LISSAJOUS_ERROR_MAP, name)(q, qr))) > 1e-2
    if name == "d1E":
        assert np.max(np.abs(got[..., 0, :] - printed.liss_printed_tensors(q, qr)["d1E_row1"])) < 1e-12
    assert np.array_equal(L_PRINTED_MAP.E(q, qr), em.LISSAJOUS_ERROR_MAP.E(q, qr))  # confige is printed correctly


def s2_printed_all(q, qr):
    return printed.s2_printed_tensors(q, qr)


def liss_printed_all(q, qr):
    lit = printed.liss_literal_tensors(q, qr)
    return {**lit, "d2d2E": printed.liss_literal_d2d2E(q, qr), "d1d2E": np.swapaxes(lit["d2d1E"], -1, -2)}


CASES = {
    # manifold, corrected map (the family's), ψ direction, states, printed tensors, P_{D_E} at the printed E, P_γ
    "s2": (sphere.SPHERE, em.S2_ERROR_MAP, np.array([0.0, 0.0, 1.0]), s2_states, s2_printed_all,
           lambda q, qr: eq125_projector(printed.s2_error_map_printed(q, qr)), eq125_projector),
    "lissajous": (lissajous.LISSAJOUS, em.LISSAJOUS_ERROR_MAP, np.array([1.0, 0.0, 0.0]), liss_states,
                  liss_printed_all, lambda q, qr: liss_projector(em.LISSAJOUS_ERROR_MAP.E(q, qr)), liss_projector),
}


@pytest.mark.parametrize("case", list(CASES))
def test_literal_law_is_thm11_with_the_printed_formulas(case):
    """The literal variant's system (M, b) is thm11 assembled from the printed tensors, printed signs and eq. 125's
    −Ê² at the printed E (S²), ≤ 1e-9 relative; u is its minimum-norm solution and lies in T_γM (P^⊥_γ u = 0)."""
    man, errmap, a, states, tensors, PE_of, Pq_of = CASES[case]
    nav = LinearNavigation(tuple(a))
    q, v, qr, vr, ar = states(300, 3)
    M_ref, b_ref = thm11_as_printed(tensors(q, qr), a, q, v, qr, vr, ar, PE_of(q, qr), Pq_of(q))
    M, b = law_system("literal", GAINS, man, errmap, nav, q, v, qr, vr, ar)
    scale = 1 + np.abs(b_ref).max(axis=-1)
    assert np.max(np.abs(M - M_ref).max(axis=(-1, -2)) / (1 + np.abs(M_ref).max(axis=(-1, -2)))) < 1e-9
    assert np.max(np.abs(b - b_ref).max(axis=-1) / scale) < 1e-9
    u = agat_control("literal", GAINS, man, errmap, nav, q, v, qr, vr, ar)
    u_ref = np.einsum("...ij,...j->...i", np.linalg.pinv(M_ref, rcond=1e-10), b_ref)
    assert np.max(np.abs(u - u_ref).max(axis=-1) / (1 + np.abs(u_ref).max(axis=-1))) < 1e-7
    assert np.max(np.abs(np.einsum("...ij,...j->...i", Pq_of(q), u) - u)) < 1e-9 * (1 + np.abs(u).max())


@pytest.mark.parametrize("case", list(CASES))
def test_literal_and_printed_variants_differ_only_by_the_tensors(case):
    """The printed variant is the same thm11 assembly with the corrected tensors at the corrected E (the mapping
    "printed signs, corrected tensors"); at generic states the two controls differ."""
    man, errmap, a, states, _, _, Pq_of = CASES[case]
    nav = LinearNavigation(tuple(a))
    q, v, qr, vr, ar = states(200, 4)
    T = {n: getattr(errmap, n)(q, qr) for n in ("d1E", "d2E", "d1d1E", "d2d1E", "d2d2E", "d1d2E")}
    E = errmap.E(q, qr)
    PE = eq125_projector(E) if case == "s2" else liss_projector(E)
    M_ref, b_ref = thm11_as_printed(T, a, q, v, qr, vr, ar, PE, Pq_of(q))
    M, b = law_system("printed", GAINS, man, errmap, nav, q, v, qr, vr, ar)
    assert np.max(np.abs(b - b_ref).max(axis=-1) / (1 + np.abs(b_ref).max(axis=-1))) < 1e-9
    u_lit = agat_control("literal", GAINS, man, errmap, nav, q, v, qr, vr, ar)
    u_pr = agat_control("printed", GAINS, man, errmap, nav, q, v, qr, vr, ar)
    assert np.median(np.linalg.norm(u_lit - u_pr, axis=-1)) > 1e-2
