"""Walls that respond as their own lattice (fe.walls = "lattice", cntstudies.lattice_stiffness): the sublattices,
the lattice's Hessian, the walls' blocks, and the rung against the committed statics."""
import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from cntatomistic import adapter
from cntatomistic.structures import nanotube
from cntstudies.lattice_stiffness import choose_inner_mesh, inner_meshes, mesh_fits, sublattice_signs

OK, WHY = adapter.lammps_available()
needs_lammps = [pytest.mark.lammps, pytest.mark.skipif(not OK, reason=f"LAMMPS extra missing: {WHY}")]
RECORDS = Path(__file__).resolve().parents[2] / "benchmarks" / "results" / "validation"


@pytest.mark.parametrize("n, m", [(10, 0), (6, 6), (8, 4)])
def test_the_two_sublattices_alternate_along_every_bond(n, m):
    from cntstudies.lattice_walls import wall_neighbours

    x, geo = nanotube(n, m, 3, 0.1397)
    L = 3 * geo.axial_period
    sign = sublattice_signs(x, L)
    nb = wall_neighbours(x, L)
    assert set(np.unique(sign)) == {-1.0, 1.0} and sign.sum() == 0
    assert np.all(sign[nb] == -sign[:, None])


def test_a_mesh_must_leave_the_atoms_more_dofs_than_the_two_fields():
    assert mesh_fits(90, 216) and not mesh_fits(120, 216)
    assert mesh_fits(120, 216, 60) and not mesh_fits(190, 216, 16)
    assert list(inner_meshes(6, 18, 3))[:4] == [None, (6, 9), (6, 5), (4, 5)]     # around first, then along


def _shell_model(walls, n_axial, n_circ):
    from cntstudies.walls import WallsConfig

    return WallsConfig(walls=walls, a_cc=0.1397, interaction="atoms",
                       mesh={"degree": 3, "n_axial": n_axial, "n_circ": n_circ}).engine_model()


def test_the_inner_field_takes_the_finest_mesh_its_atoms_can_see():
    inner, system = choose_inner_mesh(_shell_model([(15, 15), (20, 20)], 6, 20))
    assert inner is None                                                     # 540 atoms carry both fields
    assert system.n_dofs == 2 * sum(m.space.n_dofs for m in system.models)
    assert choose_inner_mesh(_shell_model([(15, 15), (20, 20)], 13, 20))[0] == (13, 10)   # too many for both
    assert choose_inner_mesh(_shell_model([(10, 0), (19, 0)], 6, 12))[0] == (6, 6)        # 200 atoms
    for walls, n_axial, n_circ in (([(10, 0), (19, 0)], 6, 18),        # the field around overlaps the sublattices'
                                   ([(6, 6), (11, 11)], 4, 30)):       # 30 elements around 12 atoms
        with pytest.raises(ValueError, match="singular"):
            choose_inner_mesh(_shell_model(walls, n_axial, n_circ))


@pytest.mark.parametrize("intralayer", ["airebo", "rebo"])
@pytest.mark.lammps
@pytest.mark.skipif(not OK, reason=f"LAMMPS extra missing: {WHY}")
def test_the_coloured_tube_hessian_is_the_force_derivative(intralayer):
    """H v against central differences of LAMMPS forces along a random v, to 0.1 %; the rigid translations and the
    rotation about the axis cost nothing (to 1e-4 of a typical stiffness): the soft modes need the whole reach."""
    from cntatomistic.materials import EV_PER_A2_TO_N_PER_M, _pair, single_tube, tube_hessian
    from cntatomistic.polish import ForceProbe
    from cntatomistic.runner import LammpsSession

    x, H = tube_hessian(6, 6, 9, 0.1397, intralayer)
    assert H.shape == (3 * len(x), 3 * len(x)) and abs(H - H.T).max() < 1e-9 * abs(H).max()
    rng = np.random.default_rng(0)
    v = rng.standard_normal(3 * len(x))
    with LammpsSession(single_tube(6, 6, 9, 0.1397), _pair(intralayer)) as S:
        S.cmd("min_style cg", "minimize 0.0 1e-10 20000 200000")
        probe = ForceProbe(S, rotation_free=False)
        h = 1e-3                                             # A
        fd = -(probe.raw(h * v) - probe.raw(-h * v)) / (2 * h) * EV_PER_A2_TO_N_PER_M
    assert np.linalg.norm(H @ v - fd) < 1e-3 * np.linalg.norm(fd)
    typical = np.linalg.norm(H @ v) / np.linalg.norm(v)
    rigid = [np.tile(np.eye(3)[a], len(x)) for a in range(3)] + [np.c_[0 * x[:, 0], -x[:, 2], x[:, 1]].ravel()]
    for t in rigid:
        assert np.linalg.norm(H @ t) < 1e-4 * typical * np.linalg.norm(t)


def _scene(label, inner, outer, **fe):
    from cntstudies.scene import Scene

    md = json.loads((RECORDS / f"{label}--md_statics.json").read_text())
    return Scene.from_dict({"name": label, "tubes": {"inner": inner, "outer": outer, "unit_cells": md["cells"],
                                                     "radii": "unrelaxed"},
                            "law": {"name": "multishell", "parameters": "LJ-AIREBO-K3C", "below_limit": "ignore"},
                            "loading": {"mode": "pullout", "points": md["u"]},
                            "fe": {"material": "AIREBO", "periodic": True, "interaction": "atoms", **fe}}), md


@pytest.mark.lammps
@pytest.mark.skipif(not OK, reason=f"LAMMPS extra missing: {WHY}")
def test_lattice_walls_halve_the_shell_walls_error_on_an_armchair_pair():
    """a15-20 on a 6 x 20 mesh: the Kirchhoff-Love walls with atoms are 19 % high (record); walls that respond as
    their lattice to second order are within 12 % at the statics' load points (measured +5.2 %), phase right, gap
    within 2e-4 nm."""
    from cntstudies import fidelity

    sc, md = _scene("a15-20", (15, 15), (20, 20), walls="lattice", mesh="fixed", degree=3, n_axial=6, n_circ=20)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = fidelity.run(sc, "fe-both")
    shell = json.loads((RECORDS / "a15-20--fe-both__atoms.json").read_text())
    u, P = ds.u.values, ds.pullout_force.values
    at = [P[np.argmin(abs(u - x))] for x in md["u"]]
    amp, amp_md = max(at) - min(at), max(md["pullout_force"]) - min(md["pullout_force"])
    P_shell = np.asarray(shell["pullout_force"])
    u_shell = np.asarray(shell["u"])
    amp_shell = np.ptp([P_shell[np.argmin(abs(u_shell - x))] for x in md["u"]])
    assert abs(amp / amp_md - 1) < 0.12
    assert abs(amp / amp_md - 1) < 0.6 * abs(amp_shell / amp_md - 1)
    assert np.sign(at[1]) == np.sign(md["pullout_force"][1])
    gap = float(ds.attrs["r_outer_relaxed"]) - float(ds.attrs["r_inner_relaxed"])
    assert gap == pytest.approx(md["relaxed_gap"], abs=2e-4)
    assert int(ds.attrs["size"]) == 2 * 2 * 3 * 6 * 20          # two walls, each its shell and its inner field


def test_lattice_walls_are_refused_where_they_cannot_be_built():
    from cntstudies.walls import WallsConfig

    with pytest.raises(ValueError, match="wall_model = 'lattice' needs interaction = 'atoms'"):
        WallsConfig(walls=[(15, 15), (20, 20)], wall_model="lattice")
    with pytest.raises(ValueError, match="periodic"):
        WallsConfig(walls=[(15, 15), (20, 20)], interaction="atoms", periodic=False, wall_model="lattice")
