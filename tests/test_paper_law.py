"""The paper law mgs2024 against the paper's model-side numbers and printed formulas.

Numbers asserted here are those the continuum law itself gives in the paper
(Sec. 4.3 equilibrium separations, PsiT values, App. D.1 Psi_2 and P_max);
MD values it only approximates are compared in docs/paper-numbers.md.
The printed derivatives of Sec. 4.1 (Eqs. p1, p2, btaz and the second
derivatives) are transcribed independently here, checked by finite
differences of the printed energies, and then compared with the law.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import contactlaws
from contactlaws_paper.law import registry_potential

ACC = 0.1397                     # nm, Table potential_param
LA, LZ = 3 * ACC, math.sqrt(3) * ACC
STACKINGS = {"AA": (0.0, 0.0), "AB": (ACC, 0.0), "SP": (1.5 * ACC, 0.0)}

TABLE_FITTING_PARAM = {          # p01 [nN/nm^2], g01 [nm], p02 [nN/nm^2], g02 [nm]
    "LJ": (5.8646, 0.3376, 4.404e6, 1.875e-2),
    "KC": (5.6448, 0.3410, 3.306e4, 3.140e-2),
    "Lebedeva": (4.9625, 0.3460, 3.985e4, 3.160e-2),
}
TABLE_POT_COMP_D0 = {            # d0 AA, AB, SP [nm], Table pot_comp
    "LJ": (0.3394, 0.3366, 0.3370),
    "KC": (0.3580, 0.3307, 0.3343),
    "Lebedeva": (0.3667, 0.3326, 0.3373),
}


@pytest.fixture(scope="module")
def lj():
    return contactlaws.get_law("mgs2024", "LJ")


def pressure(law, gn, ga, gz):
    return float(law.evaluate([gn, ga, gz], 1).traction[0])


def equilibrium(law, ga, gz):
    """Root of p(g_n) (Eq. nor_tract) in [0.3, 0.45] nm."""
    return brentq(lambda g: pressure(law, g, ga, gz), 0.30, 0.45, xtol=1e-14)


# ------------------------------------------------------------------ Sec. 4.3 numbers

@pytest.mark.parametrize("stack, d0", list(zip(STACKINGS, TABLE_POT_COMP_D0["LJ"])))
def test_equilibrium_separations_lj(lj, stack, d0):
    # the paper prints 4 decimals (rounding 5e-5 nm); tolerance 1e-4 nm allows one last-digit step
    d = equilibrium(lj, *STACKINGS[stack])
    assert abs(d - d0) <= 1e-4, (stack, d)


def test_equilibrium_ordering_lj(lj):
    d = {k: equilibrium(lj, *v) for k, v in STACKINGS.items()}
    assert d["AB"] < d["SP"] < d["AA"]


@pytest.mark.parametrize("name", ["KC", "Lebedeva"])
def test_equilibrium_separations_kc_lebedeva(name):
    # Table pot_comp values are MD; the law fitted to that MD lands within 2e-4 nm
    law = contactlaws.get_law("mgs2024", name)
    for stack, d0 in zip(STACKINGS, TABLE_POT_COMP_D0[name]):
        assert abs(equilibrium(law, *STACKINGS[stack]) - d0) <= 2e-4, (name, stack)


@pytest.mark.parametrize("g, expected", [
    ((0.0, 0.0), 3.0), ((ACC, 0.0), -1.5), ((1.5 * ACC, 0.0), -1.0),
    ((3 * ACC / 8, math.sqrt(3) * ACC / 4), 0.0),       # calibration point of Psi_1 (Sec. 4.2)
    ((2 * ACC, 0.0), -1.5), ((-ACC, 0.0), -1.5), ((0.0, LZ / 2), -1.0), ((LA, LZ), 3.0),
])
def test_psit_values(lj, g, expected):
    psit, _, _ = registry_potential(np.array(g[0]), np.array(g[1]), LA, LZ, 0)
    assert float(psit) == pytest.approx(expected, abs=1e-13)
    # and through the public law: PsiT = (Psi - Psi_1) / Psi_2 at g_n = 0.3 nm (Eq. Psif)
    gn = np.array(0.3)
    via_law = (float(lj.energy([0.3, *g])) - lj.psi1(gn)[0]) / lj.psi2(gn)[0]
    assert float(via_law) == pytest.approx(expected, abs=1e-9)


def test_psi2_and_pmax_case1(lj):
    """App. D.1: G_n = 9 l_z / (2 pi) = 0.3466 nm, Psi_2 = 7.7435e-4 nN/nm, P_max = 1.7235 nN."""
    Gn = 9 * LZ / (2 * math.pi)
    assert Gn == pytest.approx(0.3466, abs=5e-5)
    psi2 = float(lj.psi2(np.array(Gn))[0])
    assert psi2 == pytest.approx(7.7435e-4, rel=1e-4)        # printed to 5 digits
    pmax = 2928 * math.sqrt(3) * math.pi * psi2 * ACC
    assert pmax == pytest.approx(1.7235, rel=1e-4)
    # the paper's value belongs to the unrounded G_n: at exactly 0.3466 nm Psi_2 is 7.7405e-4
    # (d ln Psi_2 / d g_n = -1/g02 = -53 /nm amplifies the rounding of 7e-6 nm)
    assert float(lj.psi2(np.array(0.3466))[0]) == pytest.approx(7.7405e-4, rel=1e-4)


# ------------------------------------------------------------------ printed formulas

def paper_psi1(g, p01, g01):           # Eq. (psi1)
    return p01 * g01 * ((g01 / g) ** 10 / 10 - (g01 / g) ** 4 / 4)


def paper_p1(g, p01, g01):             # Eq. (p1)
    return p01 * ((g01 / g) ** 11 - (g01 / g) ** 5)


def paper_dp1(g, p01, g01):            # p_1' after Eq. (p1)
    return -p01 / g01 * (11 * (g01 / g) ** 12 - 5 * (g01 / g) ** 6)


def paper_psi2(g, p02, g02):           # Eq. (psi2)
    return p02 * g02 * np.exp(-g / g02)


def paper_p2(g, p02, g02):             # Eq. (p2) of Sec. 4.1
    return p02 * np.exp(-g / g02)


def paper_dp2(g, p02, g02):            # p_2'
    return -p02 / g02 * np.exp(-g / g02)


def paper_psit(ga, gz):                # Eq. (Psit)
    return np.cos(4 * np.pi * ga / LA) + 2 * np.cos(2 * np.pi * ga / LA) * np.cos(2 * np.pi * gz / LZ)


def paper_tbar(ga, gz):                # Eq. (btaz)
    A, Z = 2 * np.pi * ga / LA, 2 * np.pi * gz / LZ
    return (4 * np.pi / LA * (np.sin(2 * A) + np.sin(A) * np.cos(Z)),
            4 * np.pi / LZ * np.cos(A) * np.sin(Z))


def paper_dtbar(ga, gz):               # the second derivatives after Eq. (btaz)
    A, Z = 2 * np.pi * ga / LA, 2 * np.pi * gz / LZ
    aa = 8 * np.pi**2 / LA**2 * (2 * np.cos(2 * A) + np.cos(A) * np.cos(Z))
    az = -8 * np.pi**2 / (LA * LZ) * np.sin(A) * np.sin(Z)
    zz = 8 * np.pi**2 / LZ**2 * np.cos(A) * np.cos(Z)
    return aa, az, zz


def d(f, x, h):
    """4th-order central difference."""
    return (8 * (f(x + h) - f(x - h)) - (f(x + 2 * h) - f(x - 2 * h))) / (12 * h)


@pytest.fixture(scope="module")
def samples():
    rng = np.random.default_rng(7)
    gn = rng.uniform(0.29, 0.6, 50)
    ga, gz = rng.uniform(-LA, LA, 50), rng.uniform(-LZ, LZ, 50)
    return gn, ga, gz


RTOL_FD = 1e-7   # 4th-order FD with h = 1e-4 nm: truncation ~ (h / 0.019 nm)^4 ~ 1e-9


@pytest.mark.parametrize("name", list(TABLE_FITTING_PARAM))
def test_printed_normal_derivatives_by_fd(samples, name):
    p01, g01, p02, g02 = TABLE_FITTING_PARAM[name]
    g = samples[0]
    h = 1e-4
    for psi, p, dp, a, b in ((paper_psi1, paper_p1, paper_dp1, p01, g01),
                             (paper_psi2, paper_p2, paper_dp2, p02, g02)):
        fd_p = -d(lambda x: psi(x, a, b), g, h)
        np.testing.assert_allclose(p(g, a, b), fd_p, rtol=RTOL_FD, atol=1e-9 * np.abs(fd_p).max())
        fd_dp = d(lambda x: p(x, a, b), g, h)
        np.testing.assert_allclose(dp(g, a, b), fd_dp, rtol=RTOL_FD, atol=1e-9 * np.abs(fd_dp).max())


def test_printed_tangential_derivatives_by_fd(samples):
    _, ga, gz = samples
    h = 1e-5
    ta, tz = paper_tbar(ga, gz)
    np.testing.assert_allclose(ta, -d(lambda x: paper_psit(x, gz), ga, h), rtol=RTOL_FD, atol=1e-8)
    np.testing.assert_allclose(tz, -d(lambda x: paper_psit(ga, x), gz, h), rtol=RTOL_FD, atol=1e-8)
    aa, az, zz = paper_dtbar(ga, gz)
    np.testing.assert_allclose(aa, d(lambda x: paper_tbar(x, gz)[0], ga, h), rtol=RTOL_FD, atol=1e-6)
    np.testing.assert_allclose(az, d(lambda x: paper_tbar(ga, x)[0], gz, h), rtol=RTOL_FD, atol=1e-6)
    np.testing.assert_allclose(az, d(lambda x: paper_tbar(x, gz)[1], ga, h), rtol=RTOL_FD, atol=1e-6)
    np.testing.assert_allclose(zz, d(lambda x: paper_tbar(ga, x)[1], gz, h), rtol=RTOL_FD, atol=1e-6)


def test_fd_check_catches_a_slip():
    """The FD test above has teeth: a factor slip (e.g. 4 pi -> 2 pi) or a power slip fails."""
    ga, gz = np.random.default_rng(8).uniform(-0.4, 0.4, (2, 50))
    slipped = 2 * np.pi / LZ * np.cos(2 * np.pi * ga / LA) * np.sin(2 * np.pi * gz / LZ)
    with pytest.raises(AssertionError):
        np.testing.assert_allclose(slipped, -d(lambda x: paper_psit(ga, x), gz, 1e-5), rtol=RTOL_FD, atol=1e-8)
    g = np.linspace(0.3, 0.6, 20)
    wrong_p1 = 5.8646 * ((0.3376 / g) ** 11 - (0.3376 / g) ** 4)
    with pytest.raises(AssertionError):
        np.testing.assert_allclose(wrong_p1, -d(lambda x: paper_psi1(x, 5.8646, 0.3376), g, 1e-4), rtol=RTOL_FD)


@pytest.mark.parametrize("name", list(TABLE_FITTING_PARAM))
def test_law_equals_printed_formulas(samples, name):
    """Energy (Psif), traction (p2, tc2 with S = 1) and tangent (App. C Eqs. dp, dt) of the law."""
    p01, g01, p02, g02 = TABLE_FITTING_PARAM[name]
    law = contactlaws.get_law("mgs2024", name)
    gn, ga, gz = samples
    ev = law.evaluate(np.column_stack(samples), 2)
    psit = paper_psit(ga, gz)
    ta, tz = paper_tbar(ga, gz)
    aa, az, zz = paper_dtbar(ga, gz)
    psi1, psi2 = paper_psi1(gn, p01, g01), paper_psi2(gn, p02, g02)
    p1, p2, dp1, dp2 = paper_p1(gn, p01, g01), paper_p2(gn, p02, g02), paper_dp1(gn, p01, g01), paper_dp2(gn, p02, g02)
    r = 1e-12
    np.testing.assert_allclose(ev.energy, psi1 + psi2 * psit, rtol=r, atol=1e-14)
    np.testing.assert_allclose(ev.traction[:, 0], p1 + p2 * psit, rtol=r, atol=1e-12)
    np.testing.assert_allclose(ev.traction[:, 1], psi2 * ta, rtol=1e-10, atol=1e-16)
    np.testing.assert_allclose(ev.traction[:, 2], psi2 * tz, rtol=1e-10, atol=1e-16)
    C = ev.tangent
    np.testing.assert_allclose(C[:, 0, 0], dp1 + dp2 * psit, rtol=r, atol=1e-10)
    np.testing.assert_allclose(C[:, 0, 1], -p2 * ta, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(C[:, 0, 2], -p2 * tz, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(C[:, 1, 0], C[:, 0, 1], rtol=0, atol=0)
    np.testing.assert_allclose(C[:, 1, 1], psi2 * aa, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(C[:, 1, 2], psi2 * az, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(C[:, 2, 2], psi2 * zz, rtol=1e-10, atol=1e-14)


# ------------------------------------------------------------------ parameter sets

def test_paper_sets_load_as_in_table_fitting_param():
    paper = sorted(n for (law, n), s in contactlaws.registry().parameter_sets.items() if law == "mgs2024"
                   and s.plugin == "paper")
    assert paper == ["KC", "LJ", "Lebedeva"] and set(paper) <= set(contactlaws.available_parameter_sets("mgs2024"))
    for name, (p01, g01, p02, g02) in TABLE_FITTING_PARAM.items():
        P = contactlaws.get_law("mgs2024", name).parameters
        assert (P.p01, P.g01, P.p02, P.g02, P.a_cc) == (p01, g01, p02, g02, ACC)
    d = contactlaws.describe()["parameter_sets"]
    assert "Table fitting_param" in d["mgs2024:KC"]["source"]
    assert contactlaws.get_law("mgs2024").parameter_set == "LJ"      # default set


def test_sets_differ_as_in_the_table():
    laws = {n: contactlaws.get_law("mgs2024", n) for n in TABLE_FITTING_PARAM}
    g = np.array(0.34)
    psi2 = {n: float(l.psi2(g)[0]) for n, l in laws.items()}
    # KC and Lebedeva are much more corrugated than LJ (Table pot_comp: Delta Psi_AA 15-20 vs 1 meV/atom)
    assert psi2["KC"] > 10 * psi2["LJ"] and psi2["Lebedeva"] > 10 * psi2["LJ"]
    # longer decay length g02 for KC/Lebedeva, larger g01 (zero of p_1) in the order LJ < KC < Lebedeva
    assert laws["LJ"].parameters.g01 < laws["KC"].parameters.g01 < laws["Lebedeva"].parameters.g01
    # equilibrium AA - AB split grows accordingly
    split = {n: equilibrium(l, 0, 0) - equilibrium(l, ACC, 0) for n, l in laws.items()}
    assert split["LJ"] < 0.004 < 0.02 < split["KC"] < split["Lebedeva"]


def test_psi1_calibration_point_is_psi1(lj):
    """At (3 a_cc/8, sqrt(3) a_cc/4) the energy is Psi_1 alone (Sec. 4.2)."""
    gn = np.linspace(0.29, 1.0, 20)
    g = np.column_stack([gn, np.full(20, 3 * ACC / 8), np.full(20, math.sqrt(3) * ACC / 4)])
    np.testing.assert_allclose(lj.energy(g), paper_psi1(gn, 5.8646, 0.3376), rtol=1e-12, atol=1e-15)


def test_docs_paper_numbers_is_up_to_date():
    """docs/paper-numbers.md is what scripts/paper_numbers.py computes from the current law."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("paper_numbers", root / "scripts" / "paper_numbers.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert (root / "docs" / "paper-numbers.md").read_text() == mod.render(), \
        "rerun: python scripts/paper_numbers.py"
