"""Nanotube geometry against Table cnt_geo and Secs. 6.2.1, 6.3.1 of the paper."""
import math

import pytest

from contactlaws.nanotube import (PAPER_CASE_DATA, PAPER_CASES, ChiralityError, Nanotube, TubePair,
                                  parse_pair)

A = 0.1397


@pytest.mark.parametrize("case, r_in, r_out, gap", [(1, 1.0013, 1.3479, 0.3466),
                                                     (2, 1.0005, 1.3340, 0.3335),
                                                     (3, 1.0269, 1.3691, 0.3423)])
def test_table_cnt_geo_radii(case, r_in, r_out, gap):
    pair = PAPER_CASES[case]
    assert pair.inner.radius == pytest.approx(r_in, abs=6e-5)   # table rounds to 1e-4 nm
    assert pair.outer.radius == pytest.approx(r_out, abs=6e-5)
    assert pair.gap == pytest.approx(gap, abs=1e-4)


@pytest.mark.parametrize("case, period", [(1, 3 * A), (2, math.sqrt(3) * A), (3, 3 * math.sqrt(79) * A)])
def test_axial_periods_sec_6_2_1(case, period):
    pair = PAPER_CASES[case]
    assert pair.inner.axial_period == pytest.approx(period, rel=1e-12)
    assert pair.axial_period == pytest.approx(period, rel=1e-12)
    assert pair.commensurate and pair.aligned


@pytest.mark.parametrize("case, length", [(1, 10.0584), (2, 10.1626), (3, 11.1751)])
def test_table_cnt_geo_lengths(case, length):
    pair = PAPER_CASES[case]
    assert PAPER_CASE_DATA[case]["unit_cells"] * pair.axial_period == pytest.approx(length, abs=1e-4)


@pytest.mark.parametrize("case, orders, degrees", [(1, (26, 35), 0.3956), (2, (15, 20), 6.0), (3, (3, 4), 30.0)])
def test_rotational_symmetry_and_torque_period(case, orders, degrees):
    pair = PAPER_CASES[case]
    assert (pair.inner.rotational_order, pair.outer.rotational_order) == orders
    assert math.degrees(pair.torque_period) == pytest.approx(degrees, abs=5e-5)


def test_chiral_angle_and_atoms():
    assert Nanotube(26, 0).chiral_angle == 0.0
    assert Nanotube(15, 15).chiral_angle == pytest.approx(math.pi / 6)
    t = Nanotube(21, 9)
    assert (t.cos_theta, t.sin_theta) == pytest.approx((17 / (2 * math.sqrt(79)), 3 * math.sqrt(3) / (2 * math.sqrt(79))))
    assert Nanotube(10, 10).atoms_per_cell == 40 and Nanotube(10, 0).atoms_per_cell == 40
    # atoms per cell times area per atom equals circumference times period
    for n, m in [(21, 9), (13, 2), (7, 7)]:
        tube = Nanotube(n, m)
        area_per_atom = 3 * math.sqrt(3) / 4 * A**2
        assert tube.atoms_per_cell * area_per_atom == pytest.approx(tube.circumference * tube.axial_period)


def test_incommensurate_pair_has_no_common_period():
    pair = TubePair.from_indices((10, 0), (10, 10))
    assert not pair.commensurate and pair.axial_period is None and not pair.aligned


@pytest.mark.parametrize("bad", [(-1, 0), (3, 5), (0, 0), (2.5, 1), (True, 0)])
def test_invalid_chirality(bad):
    with pytest.raises(ChiralityError):
        Nanotube(*bad)


def test_pair_order_and_parse():
    with pytest.raises(ChiralityError, match="wider"):
        TubePair.from_indices((35, 0), (26, 0))
    assert parse_pair("(26,0)@(35,0)") == PAPER_CASES[1]
    assert parse_pair("case2") == PAPER_CASES[2]
    with pytest.raises(ChiralityError, match="parse"):
        parse_pair("26-0 in 35-0")
