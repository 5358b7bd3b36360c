"""The walls' mirror and glide planes, and the orientations where they cancel a pair's registry torque (no LAMMPS)."""
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from cntatomistic.structures import nanotube
from cntatomistic.symmetry import symmetric_orientations, wall_planes
from contactlaws.nanotube import Nanotube, common_axial_period

#: carbon-carbon LJ of AIREBO [nN nm], [nm]; a cutoff of 3 sigma
EPS, SIGMA, CUT = 2.84e-3 * 0.1602176634, 0.34, 1.02


@pytest.mark.parametrize("wall", [(5, 5), (15, 15), (10, 0), (19, 0)])
def test_an_achiral_wall_has_2n_planes_half_of_them_glides(wall):
    """Line groups of achiral tubes: n mirror and n glide planes through the axis (Damnjanovic et al.)."""
    n = max(wall)
    L = Nanotube(*wall).axial_period
    planes = wall_planes(*wall, 2 * L)
    assert len(planes) == 2 * (2 * n)                  # the glide by half a period of each is also one of 2 L
    taus = sorted({round(t / L, 6) % 2 for _, t in planes})
    assert taus == [0.0, 0.5, 1.0, 1.5]


def test_a_chiral_wall_has_no_plane_and_no_symmetric_orientation():
    assert wall_planes(6, 3, Nanotube(6, 3).axial_period) == []
    assert symmetric_orientations((6, 3), (10, 5)) == []
    with pytest.raises(ValueError, match="whole axial periods"):
        wall_planes(5, 5, 1.3 * Nanotube(5, 5).axial_period)


def _torque(inner, outer, phi, u, cells):
    """The LJ moment [nN nm] about the axis on the rigid inner wall, turned by ``phi`` and shifted by ``u``."""
    L = cells * common_axial_period([Nanotube(*inner), Nanotube(*outer)])
    xi, _ = nanotube(*inner, round(L / Nanotube(*inner).axial_period))
    xo, _ = nanotube(*outer, round(L / Nanotube(*outer).axial_period))
    c, s = math.cos(phi), math.sin(phi)
    wrap = lambda x: np.where(x % L >= L, 0.0, x % L)     # noqa: E731  (x % L may round up to L)
    xi = np.c_[wrap(xi[:, 0] + u), c * xi[:, 1] - s * xi[:, 2], s * xi[:, 1] + c * xi[:, 2]]
    xo = np.c_[wrap(xo[:, 0]), xo[:, 1:]]
    shift = np.array([0.0, 10.0, 10.0])                    # boxsize needs non-negative coordinates
    ti = cKDTree(xi + shift, boxsize=[L, 1e6, 1e6])
    pairs = ti.sparse_distance_matrix(cKDTree(xo + shift, boxsize=[L, 1e6, 1e6]), CUT, output_type="ndarray")
    d = xi[pairs["i"]] - xo[pairs["j"]]
    d[:, 0] -= L * np.round(d[:, 0] / L)
    r = np.linalg.norm(d, axis=1)
    f = (24 * EPS / r * (2 * (SIGMA / r) ** 12 - (SIGMA / r) ** 6))[:, None] * d / r[:, None]   # on the inner atom
    a = xi[pairs["i"]]
    return float(np.sum(a[:, 1] * f[:, 2] - a[:, 2] * f[:, 1]))


@pytest.mark.parametrize("inner,outer,cells", [((5, 5), (10, 10), 8), ((9, 0), (18, 0), 5)])
def test_the_registry_has_no_torque_at_a_symmetric_orientation_at_any_shift(inner, outer, cells):
    """Each symmetric turn makes a plane of both walls coincide: the rigid LJ moment vanishes there at every axial
    shift (to rounding), and not a quarter of a degree away."""
    phis = symmetric_orientations(inner, outer, classes=False)
    classes = symmetric_orientations(inner, outer)
    assert 2 <= len(classes) < len(phis) or len(classes) == len(phis) == 2
    assert set(classes) <= set(phis)
    assert all(abs(p) <= math.pi / math.lcm(math.gcd(*inner), math.gcd(*outer)) for p in phis)
    shifts = np.linspace(0.0, Nanotube(*inner).axial_period, 5, endpoint=False) + 0.013
    for phi in phis:
        off = max(abs(_torque(inner, outer, phi + math.radians(0.25), u, cells)) for u in shifts)
        on = max(abs(_torque(inner, outer, phi, u, cells)) for u in shifts)
        assert off > 1e-6 and on < 1e-9 * max(off, 1e-3)


def test_orientations_of_a_class_are_related_by_rotation_or_mirror_image():
    """CNT(15,15) in CNT(20,20): planes every 12 and 9 degrees (mirrors) and the glides between them give turns
    every 1.5 degrees; the pair's period is 6 degrees and mirror images through 0.5 degrees pair -1 with 2: two
    classes, -1 and 0.5 degrees (the flexible statics' inner wall sits at 0.5, ``docs/validation.md``)."""
    phis = symmetric_orientations((15, 15), (20, 20))
    assert sorted(round(math.degrees(p), 9) for p in phis) == [-1.0, 0.5]
