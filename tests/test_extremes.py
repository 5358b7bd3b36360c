"""Extremes: huge tangential gaps, the whole normal range, the conservative limit, bad input."""
from __future__ import annotations

import math
import warnings
from fractions import Fraction

import numpy as np
import pytest

import contactlaws
from contactlaws import ConservativeRangeWarning, GapError, OrderError


@pytest.fixture(scope="module")
def lj():
    return contactlaws.get_law("mgs2024", "LJ")


def exact_phase(x: float, period: float) -> float:
    """2 pi (x mod period) / period with the reduction done exactly in rationals."""
    r = Fraction(float(x)) % Fraction(float(period))
    return 2 * math.pi * float(r / Fraction(float(period)))


def reference_psit_tbar(ga, gz, la, lz):
    A = np.array([exact_phase(x, la) for x in ga])
    Z = np.array([exact_phase(x, lz) for x in gz])
    psit = np.cos(2 * A) + 2 * np.cos(A) * np.cos(Z)                        # Eq. (Psit)
    tbar = np.column_stack([4 * np.pi / la * (np.sin(2 * A) + np.sin(A) * np.cos(Z)),   # Eq. (btaz)
                            4 * np.pi / lz * np.cos(A) * np.sin(Z)])
    return psit, tbar


def naive_psit_tbar(ga, gz, la, lz):
    """What a straightforward implementation of Eq. (Psit) computes (no exact reduction)."""
    psit = np.cos(4 * np.pi * ga / la) + 2 * np.cos(2 * np.pi * ga / la) * np.cos(2 * np.pi * gz / lz)
    A, Z = 2 * np.pi * ga / la, 2 * np.pi * gz / lz
    tbar = np.column_stack([4 * np.pi / la * (np.sin(2 * A) + np.sin(A) * np.cos(Z)),
                            4 * np.pi / lz * np.cos(A) * np.sin(Z)])
    return psit, tbar


# PsiT is O(1) and tbar O(4 pi / l) ~ 30 /nm; the law's error is ~4e-15, a naive
# cos(4 pi g / l) loses ~5e-11 at |g| = 1e4 nm (phase error ~ eps * 4 pi g / l).
TOL_PSIT = 1e-13


def _big_gaps(n=60, seed=1):
    r = np.random.default_rng(seed)
    ga = np.concatenate([[1e4, -1e4, 9999.9, 1e4 - 1e-3], r.uniform(-1e4, 1e4, n)])
    gz = np.concatenate([[1e4, 1e4, -3333.3, -1e4], r.uniform(-1e4, 1e4, n)])
    return ga, gz


def _errors(lj, psit, tbar, ga, gz):
    la, lz = lj.lattice_periods
    gn = np.full(len(ga), 0.3)       # Psi_2 is large here (9e-3 nN/nm), so the corrugation is visible
    ev = lj.evaluate(np.column_stack([gn, ga, gz]), 1)
    psi1, psi2 = lj.psi1(gn)[0], lj.psi2(gn)[0]
    e_psit = np.abs((ev.energy - psi1) / psi2 - psit).max()
    e_tbar = (np.abs(ev.traction[:, 1:] / psi2[:, None] - tbar) / np.array([4 * np.pi / la, 4 * np.pi / lz])).max()
    return e_psit, e_tbar


def test_tangential_gaps_up_to_1e4_keep_full_accuracy(lj):
    la, lz = lj.lattice_periods
    ga, gz = _big_gaps()
    e_psit, e_tbar = _errors(lj, *reference_psit_tbar(ga, gz, la, lz), ga, gz)
    assert e_psit < TOL_PSIT and e_tbar < TOL_PSIT, (e_psit, e_tbar)


def test_the_tolerance_catches_a_naive_implementation(lj):
    la, lz = lj.lattice_periods
    ga, gz = _big_gaps()
    ref_psit, ref_tbar = reference_psit_tbar(ga, gz, la, lz)
    nv_psit, nv_tbar = naive_psit_tbar(ga, gz, la, lz)
    assert np.abs(nv_psit - ref_psit).max() > 10 * TOL_PSIT
    assert (np.abs(nv_tbar - ref_tbar) / np.array([4 * np.pi / la, 4 * np.pi / lz])).max() > 10 * TOL_PSIT
    # ... while near the origin the naive form is as good (the problem is the large argument)
    small = np.linspace(-1, 1, 30)
    s_psit, _ = naive_psit_tbar(small, small[::-1], la, lz)
    assert np.abs(s_psit - reference_psit_tbar(small, small[::-1], la, lz)[0]).max() < TOL_PSIT


def test_exact_multiples_of_the_period_are_exact(lj):
    la, lz = lj.lattice_periods
    k = np.array([1, 7, 1000, 23860])            # 23860 l_a ~ 1e4 nm
    g = np.column_stack([np.full(4, 0.34), k * la, k * lz])
    np.testing.assert_allclose(lj.energy(g), lj.energy([0.34, 0, 0]), rtol=1e-13)


def exact_psi1(g, p01, g01):
    """Eq. (psi1) and Eq. (p1) in exact rationals (reference for large g_n)."""
    x = Fraction(g01) / Fraction(g)
    psi = Fraction(p01) * Fraction(g01) * (x**10 / 10 - x**4 / 4)
    p = Fraction(p01) * (x**11 - x**5)
    return float(psi), float(p)


@pytest.mark.parametrize("name", ["LJ", "KC", "Lebedeva"])
def test_whole_normal_range_is_finite_and_accurate(name):
    law = contactlaws.get_law("mgs2024", name, below_limit="ignore")
    gn = np.geomspace(0.2, 100.0, 200)
    T = law.tangential_range
    gt = [(0.0, 0.0), (T, T), (-T, T), (T, -T), (0.123, -T)]
    g = np.concatenate([np.column_stack([gn, np.full_like(gn, a), np.full_like(gn, z)]) for a, z in gt])
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        ev = law.evaluate(g, 2)
    for a in (ev.energy, ev.traction, ev.tangent):
        assert np.all(np.isfinite(a))
    P = law.parameters
    for x in (1.0, 10.0, 100.0):     # Psi_2 underflows to exactly 0 beyond ~15 nm: nothing to lose
        psi, p = exact_psi1(x, P.p01, P.g01)
        ev = law.evaluate([x, 0.0, 0.0], 1)
        psi2 = P.p02 * P.g02 * math.exp(-x / P.g02)
        assert float(ev.energy) == pytest.approx(psi + 3 * psi2, rel=1e-13)
        assert float(ev.traction[0]) == pytest.approx(p + 3 * psi2 / P.g02, rel=1e-13)
    assert abs(float(law.energy([100.0, 0, 0]))) < 1e-9


# ------------------------------------------------------------------ conservative limit

def test_warns_below_the_conservative_limit():
    law = contactlaws.get_law("mgs2024", "LJ")
    assert law.conservative_gap_min == 0.29
    with pytest.warns(ConservativeRangeWarning, match=r"0\.2.*below 0\.29 nm.*not conservative"):
        law.evaluate([[0.2, 0, 0], [0.4, 0, 0]], 0)
    with pytest.warns(ConservativeRangeWarning):
        law.evaluate([0.2899, 0, 0], 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        law.evaluate([[0.29, 0, 0], [100.0, 1e4, -1e4]], 2)        # at and above the limit: silent


def test_below_limit_error_and_ignore():
    err = contactlaws.get_law("mgs2024", "LJ", below_limit="error")
    with pytest.raises(GapError, match="below 0.29 nm"):
        err.evaluate([0.25, 0, 0], 0)
    assert np.isfinite(err.energy([0.29, 0, 0]))
    quiet = contactlaws.get_law("mgs2024", "LJ", below_limit="ignore", variants=("curvature",))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        quiet.evaluate([0.2, 0, 0], 2, mean_curvature=0, gaussian_curvature=0, reference_gap=0.34)
    # a variant inherits the setting of its base law
    warned = contactlaws.get_law("mgs2024", "LJ", variants=("strain",))
    with pytest.warns(ConservativeRangeWarning):
        warned.evaluate([0.2, 0, 0], 0, stretch_a=1, stretch_z=1)


# ------------------------------------------------------------------ bad input

@pytest.mark.parametrize("gap, match", [
    ([0.0, 0, 0], r"g_n must be > 0"),
    ([-0.1, 0, 0], r"g_n must be > 0.*-0\.1"),
    ([[0.34, 0, 0], [-1e-12, 0, 0]], r"g_n must be > 0"),
    ([math.nan, 0, 0], r"NaN or inf.*index \(0,\)"),
    ([0.34, math.inf, 0], r"NaN or inf.*index \(1,\)"),
    ([[0.34, 0, 0], [0.34, 0, -math.inf]], r"NaN or inf.*index \(1, 2\)"),
    ([0.34, 0], r"shape \(\.\.\., 3\).*got shape \(2,\)"),
    ([[0.34, 0], [0.3, 0]], r"got shape \(2, 2\)"),
    (0.34, r"got shape \(\)"),
    ("abc", r"numeric array"),
    ([[0.34, 0, 0], [0.3, 0]], r"numeric array"),
])
def test_bad_gaps_raise_gap_error(lj, gap, match):
    with pytest.raises(GapError, match=match):
        lj.evaluate(gap, 0)


def test_order_errors(lj):
    ev = lj.evaluate([0.34, 0, 0], 0)
    with pytest.raises(OrderError, match="order=1 or 2"):
        ev.traction
    with pytest.raises(OrderError, match="order=2"):
        lj.evaluate([0.34, 0, 0], 1).tangent
    with pytest.raises(ValueError, match="order must be 0"):
        lj.evaluate([0.34, 0, 0], 3)


def test_empty_batch(lj):
    ev = lj.evaluate(np.empty((0, 3)), 2)
    assert ev.energy.shape == (0,) and ev.tangent.shape == (0, 3, 3)
