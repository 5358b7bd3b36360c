"""Variants: curvature correction (Eq. Psic) and strain-adjusted lattice periods (Remark r:strain)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import contactlaws
from contactlaws import GapError

ACC = 0.1397
rng = np.random.default_rng(11)
N = 40
GAPS = np.column_stack([rng.uniform(0.29, 0.6, N), rng.uniform(-1, 1, N), rng.uniform(-1, 1, N)])
CURV = dict(mean_curvature=rng.uniform(-0.6, 0.4, N), gaussian_curvature=rng.uniform(-0.05, 0.1, N),
            reference_gap=rng.uniform(0.3, 0.36, N))
STRETCH = dict(stretch_a=rng.uniform(0.98, 1.02, N), stretch_z=rng.uniform(0.98, 1.02, N))


def law(*variants, pset="LJ"):
    return contactlaws.get_law("mgs2024", pset, variants=variants)


def S_of(H, K, G):
    return 1.0 - H * G + K * G * G / 4.0                    # Eq. (Psic)


def fd_traction(lw, g, fields, h=1e-5):
    out = np.empty(g.shape)
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        out[:, j] = -(lw.energy(g + e, **fields) - lw.energy(g - e, **fields)) / (2 * h)
    return out


def fd_tangent(lw, g, fields, h=1e-5):
    out = np.empty(g.shape + (3,))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        out[:, :, j] = (lw.evaluate(g + e, 1, **fields).traction - lw.evaluate(g - e, 1, **fields).traction) / (2 * h)
    return out


def assert_fd(lw, g, fields):
    ev = lw.evaluate(g, 2, **fields)
    # plain central differences, h = 1e-5 nm: truncation ~ (h/0.019 nm)^2/6 ~ 5e-8 of the scale
    for fd, an in ((fd_traction(lw, g, fields), ev.traction), (fd_tangent(lw, g, fields), ev.tangent)):
        scale = np.abs(an).reshape(len(g), -1).max(axis=1)
        err = np.abs(fd - an).reshape(len(g), -1).max(axis=1) / scale
        assert err.max() < 1e-6, err.max()


# ------------------------------------------------------------------ curvature

def test_curvature_scales_all_orders():
    base, curved = law(), law("curvature")
    assert set(curved.required_fields) == {"mean_curvature", "gaussian_curvature", "reference_gap"}
    S = S_of(CURV["mean_curvature"], CURV["gaussian_curvature"], CURV["reference_gap"])
    a, b = base.evaluate(GAPS, 2), curved.evaluate(GAPS, 2, **CURV)
    np.testing.assert_allclose(b.energy, S * a.energy, rtol=1e-14)
    np.testing.assert_allclose(b.traction, S[:, None] * a.traction, rtol=1e-14)
    np.testing.assert_allclose(b.tangent, S[:, None, None] * a.tangent, rtol=1e-14)
    assert curved.variants == ("curvature",) and curved.parameter_set == "LJ"


def test_curvature_fd_consistent():
    assert_fd(law("curvature"), GAPS, CURV)


def test_cylinder_example_of_sec_3_2():
    """H_in = -1/(2 R_in), H_out = +1/(2 R_out), kappa = 0 give S_in = Rbar/R_in, S_out = Rbar/R_out."""
    curved, base = law("curvature"), law()
    Gn = 0.34
    g = np.array([0.34, 0.05, 0.02])
    for Rbar in (0.8, 1.7, 10.0):
        R_in, R_out = Rbar - Gn / 2, Rbar + Gn / 2
        psi = float(base.energy(g))
        psi_in = float(curved.energy(g, mean_curvature=-1 / (2 * R_in), gaussian_curvature=0.0, reference_gap=Gn))
        psi_out = float(curved.energy(g, mean_curvature=1 / (2 * R_out), gaussian_curvature=0.0, reference_gap=Gn))
        assert psi_in / psi == pytest.approx(Rbar / R_in, rel=1e-13)
        assert psi_out / psi == pytest.approx(Rbar / R_out, rel=1e-13)
        # the same energy per unit length and angle on both walls (Eq. Pic)
        assert psi_in * R_in == pytest.approx(psi_out * R_out, rel=1e-13)
        assert psi_in * R_in == pytest.approx(psi * Rbar, rel=1e-13)


def test_curvature_factor_nonpositive_is_a_clear_error():
    curved = law("curvature")
    with pytest.raises(GapError, match=r"S = 1 - H0 Gn \+ K0 Gn\^2/4 is -?\d.*<= 0"):
        # outer wall with radius below G_n / 2: H = 1/(2 * 0.1), G_n = 0.34 -> S = 1 - 1.7 < 0
        curved.evaluate([0.34, 0, 0], 1, mean_curvature=5.0, gaussian_curvature=0.0, reference_gap=0.34)
    with pytest.raises(GapError, match="<= 0"):
        curved.evaluate([0.34, 0, 0], 0, mean_curvature=4.0, gaussian_curvature=16.0,
                        reference_gap=0.5)        # S = 1 - 2 + 1 = 0 exactly: sphere of radius G_n/2
    with pytest.raises(TypeError, match=r"needs per-point field\(s\) \['mean_curvature'"):
        curved.evaluate([0.34, 0, 0], 0)


# ------------------------------------------------------------------ strain

@pytest.mark.parametrize("lam", [0.98, 1.0, 1.013])
def test_isotropic_strain_equals_law_with_scaled_acc(lam):
    strained = law("strain")
    P = law().parameters.model_dump()
    P["a_cc"] = ACC * lam
    scaled = contactlaws.get_law("mgs2024", P)
    f = dict(stretch_a=np.full(N, lam), stretch_z=np.full(N, lam))
    a, b = strained.evaluate(GAPS, 2, **f), scaled.evaluate(GAPS, 2)
    np.testing.assert_allclose(a.energy, b.energy, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(a.traction, b.traction, rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(a.tangent, b.tangent, rtol=1e-9, atol=1e-12)


def test_anisotropic_strain_periods_and_fd():
    strained = law("strain", pset="KC")
    la, lz = strained.lattice_periods
    f = STRETCH
    assert_fd(strained, GAPS, f)
    e0 = strained.energy(GAPS, **f)
    shifted_a = GAPS + np.column_stack([0 * GAPS[:, 0], f["stretch_a"] * la, 0 * GAPS[:, 0]])
    shifted_z = GAPS + np.column_stack([0 * GAPS[:, 0], 0 * GAPS[:, 0], f["stretch_z"] * lz])
    np.testing.assert_allclose(strained.energy(shifted_a, **f), e0, rtol=1e-12)
    np.testing.assert_allclose(strained.energy(shifted_z, **f), e0, rtol=1e-12)
    # ... and not periodic with the unstretched periods
    assert np.max(np.abs(strained.energy(GAPS + [0, la, 0], **f) - e0)) > 1e-8
    # the corrugation follows PsiT(g_a/lambda_a, g_z/lambda_z) exactly (the law's contract)
    base = law(pset="KC")
    g = GAPS / np.column_stack([np.ones(N), f["stretch_a"], f["stretch_z"]])
    np.testing.assert_allclose(e0, base.energy(g), rtol=1e-13)


def test_strain_rejects_nonpositive_stretch():
    with pytest.raises(GapError, match="stretch"):
        law("strain").evaluate([0.34, 0, 0], 0, stretch_a=0.0, stretch_z=1.0)


# ------------------------------------------------------------------ composition

def test_variants_compose_in_either_order():
    both = law("curvature", "strain")
    other = law("strain", "curvature")
    assert both.variants == ("curvature", "strain") and other.variants == ("strain", "curvature")
    fields = {**CURV, **STRETCH}
    S = S_of(CURV["mean_curvature"], CURV["gaussian_curvature"], CURV["reference_gap"])
    ref = law("strain").evaluate(GAPS, 2, **STRETCH)
    for lw in (both, other):
        ev = lw.evaluate(GAPS, 2, **fields)
        np.testing.assert_allclose(ev.energy, S * ref.energy, rtol=1e-14)
        np.testing.assert_allclose(ev.traction, S[:, None] * ref.traction, rtol=1e-14)
        np.testing.assert_allclose(ev.tangent, S[:, None, None] * ref.tangent, rtol=1e-14)
    assert_fd(both, GAPS, fields)


def test_fields_broadcast():
    curved = law("curvature")
    a = curved.evaluate(GAPS, 1, mean_curvature=0.1, gaussian_curvature=0.0, reference_gap=0.34)
    b = curved.evaluate(GAPS, 1, mean_curvature=np.full(N, 0.1), gaussian_curvature=np.zeros(N),
                        reference_gap=np.full(N, 0.34))
    np.testing.assert_array_equal(a.traction, b.traction)
    with pytest.raises(GapError, match="does not broadcast"):
        curved.evaluate(GAPS, 0, mean_curvature=np.zeros(3), gaussian_curvature=0.0, reference_gap=0.34)
    with pytest.raises(GapError, match="NaN or inf"):
        curved.evaluate(GAPS, 0, mean_curvature=math.nan, gaussian_curvature=0.0, reference_gap=0.34)
