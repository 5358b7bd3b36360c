"""fe-both with walls that interact through their own atoms (fe.interaction = "atoms", cntstudies.lattice_walls),
against the committed LAMMPS records of the validation suite (benchmarks/results/validation)."""
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from cntstudies.lattice_walls import pair_potential, wall_points
from cntstudies.runners_base import FidelityUnavailable
from cntstudies.scene import Scene
from contactlaws.nanotube import TubePair

RECORDS = Path(__file__).resolve().parents[1] / "benchmarks" / "results" / "validation"
A_CC = 0.1397                                     # AIREBO's bond, as the LJ-inside-AIREBO statics


def _record(name):
    return json.loads((RECORDS / name).read_text())


def _scene(label, inner, outer, **fe):
    md = _record(f"{label}--md_statics.json")
    return Scene.from_dict({"name": label, "tubes": {"inner": inner, "outer": outer, "unit_cells": md["cells"],
                                                     "radii": "unrelaxed"},
                            "law": {"name": "multishell", "parameters": "LJ-AIREBO-K3C", "below_limit": "ignore"},
                            "loading": {"mode": "pullout", "points": md["u"]},
                            "fe": {"material": "AIREBO", "periodic": True, "interaction": "atoms", **fe}}), md


@pytest.mark.parametrize("label, inner, outer", [("z26-35", (26, 0), (35, 0)), ("a15-20", (15, 15), (20, 20))])
def test_rigid_pair_sums_are_the_rigid_lammps_tubes(label, inner, outer):
    """Ideal tubes at their chirality radii: the embedded atoms' pull-out force is LAMMPS' (AIREBO's LJ) on the same
    rigid tubes, at the four load points."""
    from shellfe.bspline import BSplineBasis1D
    from shellfe.embedded import EmbeddedCloud, EmbeddedPairTerm
    from shellfe.geometry import Cylinder
    from shellfe.space import ShellSpace

    rec = _record(f"{label}--rigid_lammps.json")
    L = rec["lengths"][0]
    pair = TubePair.from_indices(inner, outer, A_CC)
    clouds = []
    for t, R in zip(wall_points([inner, outer], A_CC, L), (pair.inner.radius, pair.outer.radius)):
        space = ShellSpace(BSplineBasis1D(3, 4, 0.0, L, "periodic"), BSplineBasis1D(3, 8, 0.0, 2 * math.pi, "periodic"),
                           Cylinder(R))
        clouds.append(EmbeddedCloud(space, t))
    term = EmbeddedPairTerm(*clouds, pair_potential("LJ-AIREBO"), L)
    q = [np.zeros(c.space.n_dofs) for c in clouds]
    P = [term.evaluate(*q, (u, 0.0), (0.0, 0.0), 1)["frame_a"][0] for u in rec["u"]]
    amp = max(rec["pullout_force"]) - min(rec["pullout_force"])
    assert np.allclose(P, rec["pullout_force"], atol=2e-4 * amp)


@pytest.mark.parametrize("label, inner, outer", [("z26-35", (26, 0), (35, 0)), ("a15-20", (15, 15), (20, 20))])
def test_finite_rigid_pair_sums_have_no_end_effect_and_airebo_has_one(label, inner, outer):
    """Finite ideal tubes (the inner one centred in a longer outer one): the atoms' pair sums give the periodic
    force at every load point, to 1e-6 of it; LAMMPS' AIREBO on the same rigid tubes adds +64 % (a15-20) and
    +1.1 % (z26-35) at the ends: AIREBO's LJ is not a pair potential at the open ends (with lj/smooth/linear the
    same rigid tubes' end effect is +1.2 %; docs/validation.md)."""
    from shellfe.bspline import BSplineBasis1D
    from shellfe.embedded import EmbeddedCloud, EmbeddedPairTerm
    from shellfe.geometry import Cylinder
    from shellfe.space import ShellSpace

    fin = _record(f"{label}--rigid_lammps_finite_centred.json")
    per = _record(f"{label}--rigid_lammps.json")
    pair = TubePair.from_indices(inner, outer, A_CC)
    clouds = []
    for t, R, L in zip(wall_points([inner, outer], A_CC, fin["lengths"], periodic=False),
                       (pair.inner.radius, pair.outer.radius), fin["lengths"]):
        assert -L / 2 - 1e-9 <= t[:, 0].min() and t[:, 0].max() < L / 2          # centred on the open wall
        space = ShellSpace(BSplineBasis1D(3, 8, -L / 2, L / 2, "open"),
                           BSplineBasis1D(3, 8, 0.0, 2 * math.pi, "periodic"), Cylinder(R))
        clouds.append(EmbeddedCloud(space, t))
    term = EmbeddedPairTerm(*clouds, pair_potential("LJ-AIREBO"), None)
    q = [np.zeros(c.space.n_dofs) for c in clouds]
    P = np.array([term.evaluate(*q, (u, 0.0), (0.0, 0.0), 1)["frame_a"][0] for u in fin["u"]])
    amp = np.ptp(per["pullout_force"])
    assert np.allclose(P, per["pullout_force"], atol=1e-6 * amp + 1e-9)
    assert np.ptp(fin["pullout_force"]) / amp - 1 > 0.01                      # AIREBO's ends


def test_zigzag_pair_predicts_the_flexible_statics():
    """z10-19 (inner radius 0.39 nm): amplitude within 3 % and relaxed gap within 0.0005 nm of the LAMMPS statics
    (measured: -2.2 %, +0.0001 nm on this mesh)."""
    from cntstudies import fidelity

    sc, md = _scene("z10-19", (10, 0), (19, 0), n_axial=6, n_circ=20)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = fidelity.run(sc, "fe-both")
    u, P = ds.u.values, ds.pullout_force.values
    at = [P[np.argmin(abs(u - x))] for x in md["u"]]
    amp, amp_md = max(at) - min(at), max(md["pullout_force"]) - min(md["pullout_force"])
    assert abs(amp / amp_md - 1) < 0.03
    assert np.sign(at[1]) == np.sign(md["pullout_force"][1])
    gap = float(ds.attrs["r_outer_relaxed"]) - float(ds.attrs["r_inner_relaxed"])
    assert gap == pytest.approx(md["relaxed_gap"], abs=5e-4)
    assert any("no contact law" in str(x) for x in ds["simplifications"].values)


def test_what_the_atoms_interaction_refuses():
    from cntstudies import fidelity

    sc, _ = _scene("z10-19", (10, 0), (19, 0), n_axial=6, n_circ=20)
    with pytest.raises(FidelityUnavailable, match="rigid master"):
        fidelity.run(sc, "fe")
    with pytest.raises(FidelityUnavailable, match="whole axial periods"):  # finite: the default outer length is not
        fidelity.run(sc.with_changes(fe={"periodic": False}), "fe-both")  # whole periods (give fe.options.lengths)
    with pytest.raises(FidelityUnavailable, match="contact fields"):
        fidelity.run(sc.with_changes(outputs={"fields": True, "field_steps": [0]}), "fe-both")
    with pytest.raises(ValueError, match="pair_potential must be one of"):
        pair_potential("Tersoff")
    with pytest.raises(FidelityUnavailable, match="KC's normals"):
        fidelity.run(sc.with_changes(fe={"periodic": False, "pair_potential": "KC-REBO"}), "fe-both")
    with pytest.raises(ValueError, match="whole number"):
        wall_points([(10, 0)], A_CC, 1.0)
    with pytest.raises(ValueError, match="one length per wall"):
        wall_points([(10, 0), (19, 0)], A_CC, [1.0])


@pytest.mark.parametrize("inner, outer", [((12, 0), (21, 0)), ((12, 12), (17, 17))])
def test_kc_pair_sums_with_normals_are_the_rigid_lammps_kc_tubes(inner, outer):
    """KC (kolmogorov/crespi/full, the paper's constants) between ideal REBO-lattice tubes at their chirality radii,
    each atom's normal the plane through its three neighbours, as LAMMPS takes it: the committed rigid LAMMPS KC
    tubes of the calibration (plugins/reference .../rigid_tubes_KC-REBO.json) at their nine load points, to 1e-4
    of the amplitude."""
    from cntstudies.lattice_walls import kc_potentials, wall_neighbours
    from shellfe.bspline import BSplineBasis1D
    from shellfe.embedded import EmbeddedCloud, EmbeddedPairTerm
    from shellfe.embedded_normals import NormalPairTerm
    from shellfe.geometry import Cylinder
    from shellfe.space import ShellSpace

    data = Path(__file__).resolve().parents[1] / "plugins" / "reference" / "src" / "contactlaws_reference" / "data"
    rec = next(r for r in json.loads((data / "rigid_tubes_KC-REBO.json").read_text())
               if tuple(r["inner"]) == inner and tuple(r["outer"]) == outer)
    a, L = rec["a_cc_nm"], rec["length_nm"]
    pair = TubePair.from_indices(inner, outer, a)
    clouds, nbs = [], []
    for t, R in zip(wall_points([inner, outer], a, L), (pair.inner.radius, pair.outer.radius)):
        space = ShellSpace(BSplineBasis1D(3, 4, 0.0, L, "periodic"), BSplineBasis1D(3, 8, 0.0, 2 * math.pi, "periodic"),
                           Cylinder(R))
        clouds.append(EmbeddedCloud(space, t))
        nbs.append(wall_neighbours(clouds[-1].X, L))
    rep, disp = kc_potentials()
    terms = [NormalPairTerm(*clouds, *nbs, rep, L), EmbeddedPairTerm(*clouds, disp, L)]
    q = [np.zeros(c.space.n_dofs) for c in clouds]
    P = [sum(t.evaluate(*q, (u, 0.0), (0.0, 0.0), 1)["frame_a"][0] for t in terms) for u in rec["u_nm"]]
    want = rec["pullout_force_nN"]
    assert np.allclose(P, want, atol=1e-4 * np.ptp(want))


def test_walls_free_to_turn_leave_no_moment_and_follow_the_registry():
    """CNT(10,10) in CNT(15,15) (five registry waves around): with loading.relative_rotation = "free" the inner
    wall's frame turns until the interaction's moment on it vanishes, as in the statics, which hold only the walls'
    axial separation. Measured (6 x 20): it turns by 1.4e-2 rad, the moment drops from 1.2e-3 to below 1.2e-7 nN nm,
    and the force at a quarter period rises by 10 %. Held at the symmetric orientation ("symmetric", at 1 degree
    there) the force is the free walls' to 0.3 %."""
    from cntstudies.loading import Loading
    from cntstudies.shell_configs import fe_both_config
    from cntstudies.walls import run_walls

    sc, md = _scene("a10-15", (10, 10), (15, 15), n_axial=6, n_circ=20)
    out = {}
    for rotation in ("held", "free", "symmetric"):
        cfg = fe_both_config(sc.with_changes(loading={"points": md["u"][:2], "relative_rotation": rotation}))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out[rotation] = run_walls(cfg)
    whole = out["symmetric"]
    held, free, sym = (out[r].isel(u=-1) for r in ("held", "free", "symmetric"))
    assert float(held.wall_rotation.sel(wall=0)) == 0.0
    assert abs(float(held.twisting_moment)) > 5e-4
    assert abs(float(free.twisting_moment)) < 1e-4 * abs(float(held.twisting_moment))
    assert 5e-3 < float(free.wall_rotation.sel(wall=0)) < 3e-2 and float(free.wall_rotation.sel(wall=1)) == 0.0
    assert float(free.pullout_force / held.pullout_force) > 1.05
    # held at the symmetric orientation of least energy (classes 1 and -2 degrees): the free walls' force within
    # 1 % (measured 0.3 %), an energy between the free walls' (the least) and the held ones'
    classes = json.loads(whole.attrs["orientation_classes_rad"])
    assert sorted(round(math.degrees(c), 9) for c in classes) == [-2.0, 1.0]
    chosen = json.loads(whole.attrs["orientation_chosen"])
    np.testing.assert_allclose(whole.wall_rotation.sel(wall=0).values, np.asarray(classes)[chosen], atol=1e-12)
    assert abs(float(sym.pullout_force / free.pullout_force) - 1) < 0.01
    energy = {r: float(x.interaction_energy + x.strain_energy) for r, x in (("held", held), ("free", free), ("sym", sym))}
    assert energy["free"] <= energy["sym"] + 1e-9 < energy["held"]
    with pytest.raises(ValueError, match="is for pull-out"):
        Loading(mode="twist", relative_rotation="free")
    from cntstudies import fidelity

    with pytest.raises(FidelityUnavailable, match="holds the deformable wall's rotation"):
        fidelity.run(sc.with_changes(fe={"interaction": "law"}, loading={"relative_rotation": "free"}), "fe")
