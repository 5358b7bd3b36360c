"""Structure builders (no LAMMPS needed)."""
import math

import numpy as np
import pytest

from cntatomistic.structures import A_CC, coaxial_tubes, flat_bilayer, nanotube
from contactlaws.nanotube import Nanotube as TubeGeometry

PAPER_TUBES = [  # Table cnt_geo: (n, m), unit cells, R [nm], L [nm]
    ((26, 0), 24, 1.0013, 10.0584), ((35, 0), 24, 1.3479, 10.0584),
    ((15, 15), 42, 1.0005, 10.1626), ((20, 20), 42, 1.3340, 10.1626),
    ((21, 9), 3, 1.0269, 11.1751), ((28, 12), 3, 1.3691, 11.1751)]


def _periodic_neighbours(x, period, k=4):
    from scipy.spatial import cKDTree

    xx = x.copy()
    # unroll onto (axial, arc length) is not needed: 3D distances with axial images
    images = np.concatenate([xx + [s * period, 0, 0] for s in (-1, 0, 1)])
    d, _ = cKDTree(images).query(xx, k=k)
    return d


@pytest.mark.parametrize("chir,cells,R,L", PAPER_TUBES)
def test_tube_geometry_matches_table_cnt_geo(chir, cells, R, L):
    x, geo = nanotube(*chir, cells)
    assert geo.radius == pytest.approx(R, abs=6e-5)
    assert cells * geo.axial_period == pytest.approx(L, abs=6e-5)
    assert x.shape == (cells * geo.atoms_per_cell, 3)
    assert np.allclose(np.hypot(x[:, 1], x[:, 2]), geo.radius)
    d = _periodic_neighbours(x, cells * geo.axial_period)
    # every atom has exactly three neighbours at (nearly) a_cc: chord of the rolled bond
    assert np.all(d[:, 1:4] < A_CC * 1.0001) and np.all(d[:, 1:4] > A_CC * 0.99)
    assert np.all(d[:, 0] == 0.0)


def test_tube_periods_of_the_paper():
    # Sec. s:go: l1 = 3 a_cc, l2 = sqrt(3) a_cc, l3 = 3 sqrt(79) a_cc
    assert TubeGeometry(26, 0).axial_period == pytest.approx(3 * A_CC)
    assert TubeGeometry(15, 15).axial_period == pytest.approx(math.sqrt(3) * A_CC)
    assert TubeGeometry(21, 9).axial_period == pytest.approx(3 * math.sqrt(79) * A_CC)
    assert TubeGeometry(10, 0).chiral_angle == 0.0
    assert TubeGeometry(10, 10).chiral_angle == pytest.approx(math.pi / 6)


def test_coaxial_tubes_types_and_errors():
    s = coaxial_tubes([(26, 0), (35, 0)], 2)
    assert s.n_atoms == 2 * (104 + 140)
    assert set(s.types) == {1, 2} and np.all(s.molecules == s.types)
    assert s.periodic == (True, False, False)
    with pytest.raises(ValueError, match="different lengths"):
        coaxial_tubes([(26, 0), (20, 20)], 2)
    with pytest.raises(ValueError, match="innermost first"):
        coaxial_tubes([(35, 0), (26, 0)], 2)
    with pytest.raises(ValueError, match="0 <= m <= n"):
        nanotube(3, 5, 1)
    with pytest.raises(ValueError, match="cells"):
        nanotube(5, 5, 0)


def _registry_counts(s):
    """Top atoms right above a bottom atom / above a hexagon centre (xy, periodic)."""
    from scipy.spatial import cKDTree

    L = np.array([s.box[0, 1], s.box[1, 1]])
    bot = s.positions[s.types == 1, :2]
    top = s.positions[s.types == 2, :2] % L
    d, _ = cKDTree(bot, boxsize=L).query(top)
    return int(np.sum(d < 1e-6)), int(np.sum(np.abs(d - A_CC) < 1e-6)), d


@pytest.mark.parametrize("shift,on_atom,at_acc", [((0.0, 0.0), 1.0, 0.0), ((A_CC, 0.0), 0.5, 0.5),
                                                   ((1.5 * A_CC, 0.0), 0.0, 0.0)])
def test_bilayer_stackings(shift, on_atom, at_acc):
    s = flat_bilayer(0.34, *shift, na=3, nz=4)
    n = s.info["atoms_per_sheet"]
    assert n == 48 and s.n_atoms == 96
    a, b, d = _registry_counts(s)
    assert a == on_atom * n                 # AA: all on atoms; AB: half; SP: none
    if shift[0] == A_CC:
        assert b == at_acc * n              # AB: the other half above hexagon centres (distance a_cc)
    if shift[0] == 1.5 * A_CC:              # SP: every top atom at a bond midpoint
        assert np.allclose(d, A_CC / 2)
    assert np.allclose(s.positions[s.types == 2, 2], 0.34)


def test_bilayer_bad_input(tmp_path):
    with pytest.raises(ValueError, match="g_n"):
        flat_bilayer(-0.1)
    with pytest.raises(ValueError, match="na"):
        flat_bilayer(0.34, na=0)
    s = flat_bilayer(0.34, na=1, nz=1)
    text = s.write_data(tmp_path / "x.data").read_text()
    assert "8 atoms" in text and "Atoms # full" in text


@pytest.mark.parametrize("chir", [c for c, *_ in PAPER_TUBES] + [(7, 3), (12, 1)])
def test_builder_geometry_agrees_with_contactlaws_nanotube(chir):
    nanotube_mod = pytest.importorskip("contactlaws.nanotube")
    ref = nanotube_mod.Nanotube(*chir)
    geo = TubeGeometry(*chir)
    assert geo.radius == pytest.approx(ref.radius, rel=1e-12)
    assert geo.axial_period == pytest.approx(ref.axial_period, rel=1e-12)
    assert geo.atoms_per_cell == ref.atoms_per_cell
    assert geo.chiral_angle == pytest.approx(ref.chiral_angle, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("n, m", [(6, 0), (5, 5), (6, 2)])
def test_the_tube_builder_agrees_with_ase(n, m):
    """CNT(n, m) from this builder and from ``ase.build.nanotube``: the same atom count, radius and axial period."""
    ase_build = pytest.importorskip("ase.build")
    from cntatomistic.structures import A_CC, nanotube

    xyz, geo = nanotube(n, m, 2)
    ref = ase_build.nanotube(n, m, length=2, bond=10 * A_CC)
    assert len(ref) == len(xyz)
    c = ref.cell[:].diagonal()
    r_ase = np.hypot(ref.positions[:, 0] - c[0] / 2 if c[0] else ref.positions[:, 0],
                     ref.positions[:, 1] - c[1] / 2 if c[1] else ref.positions[:, 1]) / 10.0
    assert np.allclose(r_ase, geo.radius, rtol=1e-6)
    assert np.hypot(xyz[:, 1], xyz[:, 2]) == pytest.approx(geo.radius, rel=1e-12)
    assert c[2] / 10.0 == pytest.approx(2 * geo.axial_period, rel=1e-9)


def test_structures_round_trip_through_ase():
    pytest.importorskip("ase")
    from cntatomistic.structures import Structure, coaxial_tubes

    s = coaxial_tubes([(10, 0), (19, 0)], 2, periodic=True)
    atoms = s.to_ase()
    assert len(atoms) == s.n_atoms and list(atoms.pbc) == [True, False, False]
    assert set(atoms.get_tags()) == {1, 2} and atoms.arrays["lammps_type"].max() == 2
    back = Structure.from_ase(atoms)
    assert np.allclose(back.positions + s.box[:, 0], s.positions, atol=1e-12)
    assert np.allclose(back.box[:, 1] - back.box[:, 0], s.box[:, 1] - s.box[:, 0])
    assert np.array_equal(back.molecules, s.molecules) and np.array_equal(back.types, s.types)
    atoms.set_cell([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    with pytest.raises(ValueError, match="orthorhombic"):
        Structure.from_ase(atoms)
