"""Tests that run LAMMPS (the [md] extra); skipped with a reason when it is missing."""
import math
from pathlib import Path


import numpy as np
import pytest

from contactlaws import archive
from cntatomistic import adapter
from cntatomistic.structures import A_CC

OK, WHY = adapter.lammps_available()
pytestmark = [pytest.mark.lammps,
              pytest.mark.skipif(not OK, reason=f"LAMMPS extra missing: {WHY}")]

DATA = Path(__file__).parent / "data"
L_A, L_Z = 3 * A_CC, math.sqrt(3) * A_CC


def test_adapter_quiet_instance_has_the_styles():
    lmp = adapter.new_lammps()
    try:
        for style in ("rebo", "airebo", "kolmogorov/crespi/full", "lebedeva/z", "lj/smooth/linear"):
            assert lmp.has_style("pair", style), style
    finally:
        lmp.close()
    assert (adapter.shipped_potentials_dir() / "CH.rebo").is_file()


@pytest.mark.parametrize("fname,name,kw", [("flat_LJ.nc", "LJ", {}), ("flat_KC.nc", "KC", {}),
                                           ("flat_Lebedeva.nc", "Lebedeva", {}),
                                           ("flat_LJ_airebo.nc", "LJ-AIREBO", {})])
def test_scan_reproduces_committed_dataset(fname, name, kw):
    from cntatomistic.scans import flat_scan

    ref = archive.read(DATA / fname)
    gn = ref.g_n.values[[4, 12, 40]]
    ga = ref.g_a.values[[0, 3, 8, 12]]
    ds = flat_scan(name, g_n=gn, g_a=ga, g_z=ref.g_z.values, **kw)
    want = ref.energy.sel(g_n=gn, g_a=ga).values
    assert np.allclose(ds.energy.values, want, rtol=1e-6, atol=1e-8)  # path of increments differs


@pytest.mark.parametrize("name", ["LJ", "KC", "Lebedeva"])
def test_scan_symmetry_and_periodicity(name):
    """Psi_flat is even in g_a and g_z and periodic with (l_a, l_z) (hexagonal registry)."""
    from cntatomistic.scans import flat_scan

    g = np.array([0.031, 0.0712])
    ga = np.array([-L_A + g[0], -g[0], g[0], L_A - g[0]])
    gz = np.array([-L_Z + g[1], -g[1], g[1], L_Z - g[1], L_Z + g[1]])
    ds = flat_scan(name, g_n=[0.33], g_a=ga, g_z=gz, na=3, nz=5)
    e = ds.energy.values[0]
    assert np.allclose(e, e[2, 2], rtol=1e-9, atol=1e-13), e - e[2, 2]


def test_scan_traction_is_minus_energy_gradient():
    """Energy conservation: tangential traction = -dPsi/dg_a, -dPsi/dg_z (finite differences)."""
    from cntatomistic.scans import flat_scan

    h = 1e-4
    ds = flat_scan("KC", g_n=[0.34], g_a=[0.05 - h, 0.05, 0.05 + h], g_z=[0.02 - h, 0.02, 0.02 + h], na=3, nz=5)
    e = ds.energy.values[0]
    t = ds.traction.values[0, 1, 1]
    assert -(e[2, 1] - e[0, 1]) / (2 * h) == pytest.approx(t[1], rel=1e-4)
    assert -(e[1, 2] - e[1, 0]) / (2 * h) == pytest.approx(t[2], rel=1e-4)


def test_rigid_tube_scan_zigzag_is_periodic_and_conservative():
    from cntatomistic.tubes import rigid_tube_scan

    u = np.linspace(0.0, L_A, 97)
    ds = rigid_tube_scan(inner=(26, 0), outer=(35, 0), cells=2, potential="LJ", steps=u)
    archive.validate(ds)
    P = ds.pullout_force.values
    E = ds.interaction_energy.values
    assert E[0] == pytest.approx(E[-1], rel=1e-10)                        # period l_a (force period l_a / 2)
    assert np.allclose(P[:49], P[48:], atol=1e-9 * np.abs(P).max())
    # P = dPi/du: compare with the energy's finite differences in the middle of the steps
    fd = np.gradient(E, u)
    assert np.allclose(fd[2:-2], P[2:-2], atol=0.01 * np.abs(P).max())
    assert np.abs(ds.twisting_moment.values).max() < 1e-8


@pytest.mark.parametrize("intralayer", ["rebo", "airebo"])
def test_tube_statics_runs_and_balances(intralayer):
    from cntatomistic.tubes import tube_statics

    u = np.linspace(0.0, 0.06, 4)
    ds = tube_statics(inner=(10, 0), outer=(19, 0), cells=3, potential="LJ", steps=u, ftol=1e-5,
                      intralayer=intralayer)
    archive.validate(ds)
    assert ds.attrs["atoms"] == 3 * 4 * (10 + 19)
    P = ds.pullout_force.values
    assert np.abs(P).max() > 0.01
    # reaction on the prescribed ring equals the interlayer force on the inner tube at a minimum
    assert np.allclose(ds.reaction.values, P, atol=0.01 * np.abs(P).max())
    # and the derivative of the minimized total energy (midpoint differences, O(h^2))
    E = ds.total_energy_change.values
    mid = np.diff(E) / np.diff(u)
    assert np.allclose(mid, 0.5 * (P[1:] + P[:-1]), atol=0.05 * np.abs(P).max())


def test_finite_tube_statics_twist_loads_the_ends():
    from cntatomistic.tubes import tube_statics

    ds = tube_statics(inner=(10, 0), outer=(19, 0), cells=3, intralayer="airebo", mode="twist",
                      steps=[0.0, 0.01], ftol=1e-5, periodic=False)
    assert ds.attrs["loaded_atoms"] > 0 and ds.attrs["held_atoms"] > 0
    assert "finite tubes" in ds.attrs["method"]
    assert ds.phi.attrs["units"] == "rad" and ds.twisting_moment.attrs["units"] == "nN nm"


def test_distributed_loading_holds_the_centres_of_mass_of_a_short_tube_in_a_long_one():
    """The shell engine's load: the walls' relative centre-of-mass displacement prescribed by a stiff spring, every
    atom free, the inner tube centred in a longer outer one. The spring's pull equals the interlayer force on the
    inner tube at a minimum, the walls sit where the step puts them, and the energy's slope is the force."""
    from cntatomistic.tubes import tube_statics

    u = np.linspace(0.0, 0.06, 7)
    ds = tube_statics(inner=(10, 0), outer=(19, 0), cells=4, outer_cells=8, intralayer="airebo", steps=u,
                      ftol=1e-5, periodic=False, loading="distributed")
    L_in, L_out = ds.wall_length.values
    assert L_out == pytest.approx(2 * L_in) and ds.attrs["loaded_atoms"] == 0 == ds.attrs["held_atoms"]
    P = ds.pullout_force.values
    assert np.abs(P).max() > 0.01
    np.testing.assert_allclose(ds.reaction.values, P, atol=0.01 * np.abs(P).max())
    np.testing.assert_allclose(ds.u_measured.values, u, atol=1e-5)        # P / spring: 1e-6 nm
    work = np.concatenate([[0.0], np.cumsum(0.5 * (P[1:] + P[:-1]) * np.diff(u))])    # trapezoid, 0.01 nm
    np.testing.assert_allclose(ds.total_energy_change.values, work, atol=0.03 * np.ptp(work))
    with pytest.raises(ValueError, match="outer_cells"):
        tube_statics(inner=(10, 0), outer=(19, 0), cells=4, outer_cells=8, steps=[0.0])


def test_distributed_twisting_holds_the_walls_relative_rotation():
    """The engine's twisting load: a torsional spring on the walls' linearized relative rotation, every atom free.
    (5,5) in (10,10) is rotationally commensurate (C5 in C10) and has a moment a ring load would bury in its noise.
    The spring's moment equals the interlayer moment on the inner tube, the walls sit at the step, the energy's
    slope is the moment, and the moment is odd about the mirror-symmetric rotation."""
    from cntatomistic.tubes import tube_statics

    phi = np.linspace(0.0, np.pi / 10, 7)            # the moment's period (the pattern's 20-fold harmonic)
    ds = tube_statics(inner=(5, 5), outer=(10, 10), cells=4, intralayer="airebo", mode="twist", steps=phi,
                      ftol=1e-6, loading="distributed")
    M = ds.twisting_moment.values
    assert ds.phi.attrs["units"] == "rad" and ds.attrs["loaded_atoms"] == 0 == ds.attrs["held_atoms"]
    assert np.ptp(M) > 0.01                                                    # nN nm
    np.testing.assert_allclose(ds.reaction.values, M, atol=1e-3 * np.ptp(M))
    np.testing.assert_allclose(ds.phi_measured.values, phi, atol=1e-6)         # M / stiffness: 2e-7 rad
    np.testing.assert_allclose(M[0], M[-1], atol=1e-3 * np.ptp(M))             # periodic
    k = 20.0                                         # M = m0 + a cos(k phi) + b sin(k phi); work = its integral
    A = np.stack([np.ones_like(phi), np.cos(k * phi), np.sin(k * phi)], -1)
    (m0, a, b), *_ = np.linalg.lstsq(A, M, rcond=None)
    assert np.abs(A @ [m0, a, b] - M).max() < 0.03 * np.ptp(M) and abs(m0) < 0.01 * np.ptp(M)
    work = a * np.sin(k * phi) / k + b * (1.0 - np.cos(k * phi)) / k
    np.testing.assert_allclose(ds.total_energy_change.values, work, atol=0.02 * np.ptp(work))
    assert abs(ds.pullout_force.values).max() < 1e-5 * np.ptp(M)             # the axial hold: no pull [nN]


def test_newton_polish_converges_where_cg_is_cut_short():
    """CG cut at 20 iterations leaves the forces far above ftol; the Newton polish (forces only) takes them below
    it, and the loads then equal those of a CG run to full convergence, with the spring's pull balancing the
    interlayer force."""
    from cntatomistic.tubes import tube_statics

    kw = dict(inner=(10, 0), outer=(19, 0), cells=3, intralayer="airebo", steps=[0.0, 0.05], ftol=1e-7,
              loading="distributed", minimizer="cg")
    short = tube_statics(max_iter=20, **kw)                                    # polish: on by default here
    assert short.attrs["newton_polish"].startswith("2 of 3")                 # CG was cut short twice
    fnorm = short.residual_force.sel(norm="2-norm").values
    assert (fnorm <= 1e-7 * 1.602 * 1.001).all() and short.attrs["relaxation_residual_force_nN"][0] <= 1.603e-7
    assert (short.residual_force.sel(norm="max").values <= fnorm).all()
    full = tube_statics(max_iter=20000, polish=False, **kw)
    np.testing.assert_allclose(short.pullout_force.values, full.pullout_force.values, atol=1e-5)     # nN
    np.testing.assert_allclose(short.reaction.values, short.pullout_force.values, atol=1e-6)
    with pytest.raises(ValueError, match="polish needs"):
        tube_statics(inner=(10, 0), outer=(19, 0), cells=3, steps=[0.0], polish=True)


def test_a_rigid_inner_tube_keeps_its_built_radius_while_the_outer_one_relaxes():
    from cntatomistic.tubes import tube_statics
    from contactlaws.nanotube import Nanotube

    u = [0.0, 0.05]
    ds = tube_statics(inner=(10, 0), outer=(19, 0), cells=3, intralayer="airebo", steps=u, ftol=1e-5,
                      loading="distributed", rigid_inner=True)
    r_in, r_out = ds.relaxed_radius.values
    assert r_in == pytest.approx(Nanotube(10, 0).radius, abs=1e-9)          # rigid, as built
    assert abs(r_out - Nanotube(19, 0).radius) > 1e-4                       # relaxed
    np.testing.assert_allclose(ds.u_measured.values, u, atol=1e-6)
    assert abs(ds.pullout_force.values[1]) > 0.01
    with pytest.raises(ValueError, match="rigid_inner needs"):
        tube_statics(inner=(10, 0), outer=(19, 0), cells=3, steps=[0.0], rigid_inner=True)


def test_a_rigid_inner_tube_is_twisted_as_a_whole():
    from cntatomistic.tubes import tube_statics
    from contactlaws.nanotube import Nanotube

    phi = [0.0, np.pi / 40]
    ds = tube_statics(inner=(5, 5), outer=(10, 10), cells=4, intralayer="airebo", mode="twist", steps=phi,
                      ftol=1e-6, loading="distributed", rigid_inner=True)
    assert ds.relaxed_radius.values[0] == pytest.approx(Nanotube(5, 5).radius, abs=1e-9)      # rigid, as built
    np.testing.assert_allclose(ds.phi_measured.values, phi, atol=1e-6)
    assert abs(ds.twisting_moment.values[1]) > 1e-3                                          # nN nm


def test_lebedeva_is_refused_for_tubes():
    from cntatomistic.tubes import UnsupportedPotential, rigid_tube_scan, tube_statics

    with pytest.raises(UnsupportedPotential, match="flat sheets only"):
        rigid_tube_scan(case=1, potential="Lebedeva")
    with pytest.raises(UnsupportedPotential, match="flat sheets only"):
        tube_statics(case=1, potential="Lebedeva", steps=[0.0])


def test_missing_extra_gives_install_hint(monkeypatch):
    import builtins

    adapter._import.cache_clear()
    real = builtins.__import__

    def fake(name, *a, **k):
        if name == "lammps":
            raise ImportError("No module named 'lammps'")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", fake)
    try:
        ok, why = adapter.lammps_available()
        assert not ok and "pip install" in why and "[md]" in why
        with pytest.raises(adapter.LammpsUnavailable, match="pip install"):
            adapter.new_lammps()
    finally:
        adapter._import.cache_clear()



def test_the_atomistic_fidelity_keeps_the_references_diagnostics():
    """The atomistic runner returns the reference's own diagnostics with the curve (reaction, CG iterations,
    the other load, atoms, relaxation time), so no caller has to reach into the LAMMPS layer for them."""
    from cntstudies import fidelity
    from cntstudies.scene import Scene

    pair_period = 3 * 0.142                                     # zigzag axial period at a_cc = 0.142 nm (about)
    sc = Scene.from_dict({"name": "small", "tubes": {"inner": [10, 0], "outer": [19, 0], "length": 3 * pair_period},
                          "loading": {"steps": 2, "stop": 0.04}, "atomistic": {"options": {"ftol": 1e-4}}})
    ds = fidelity.run(sc, "atomistic")
    for name in ("pullout_force", "reaction", "min_iterations", "twisting_moment"):
        assert name in ds and ds[name].sizes["u"] == 3, name
    assert np.allclose(ds.reaction.values, ds.pullout_force.values, atol=0.05 * np.abs(ds.pullout_force).max() + 1e-6)
    assert ds.attrs["atoms"] == 3 * 4 * (10 + 19) and ds["cells"].values.tolist() == [3, 3]   # inner, outer
    assert float(ds.attrs["wall_time_relax_s"]) > 0


def test_an_atomistic_wall_is_as_compliant_as_the_kirchhoff_love_ring_at_long_waves_and_softer_at_short_ones():
    """benchmarks/diag_wall_compliance.py (docs/validation.md): a radial load p cos(n theta) on a periodic
    CNT(20,20) under AIREBO; n = 2 (wavelength 4.2 nm) follows R^4 / (c_b (n^2 - 1)^2) with the material set's
    c_b, n = 10 (0.84 nm, 3.5 lattice constants) is markedly softer."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "diag_wall_compliance.py"
    spec = importlib.util.spec_from_file_location("diag_wall_compliance", path)
    diag = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(diag)
    rows = {r["mode"]: r for r in diag.atomistic_compliance(20, 20, [2, 10], length=1.0, ftol=1e-7)}
    assert rows[2]["ratio"] == pytest.approx(1.0, abs=0.04)
    assert rows[10]["ratio"] > 1.15
    assert abs(rows[2]["w"]) == pytest.approx(1e-3, rel=0.1)          # the load gives the intended amplitude


def test_pullout_statics_hold_the_walls_rotation_or_leave_it_free():
    """(5,5) in (10,10) (rotationally commensurate): pulled with the walls' rotation free, nothing balances the
    interlayer moment on the inner tube, so it vanishes; held at rest by torsional springs (the paper's FE boundary
    condition), it does not, and the force differs (measured: -0.0077 against 2e-6 nN nm, 3 % in the force). Free,
    the inner wall turns to a symmetric orientation (:mod:`cntatomistic.symmetry`)."""
    from cntatomistic.tubes import tube_statics

    u = [0.0, 0.031, 0.062]
    kw = dict(inner=(5, 5), outer=(10, 10), cells=4, intralayer="airebo", steps=u, ftol=1e-6, loading="distributed")
    free, held = (tube_statics(rotation=r, **kw) for r in ("free", "held"))
    M_free, M_held = free.twisting_moment.values, held.twisting_moment.values
    assert np.abs(M_held).min() > 1e-3 and np.abs(M_free).max() < 1e-3 * np.abs(M_held).min()     # nN nm
    for ds in (free, held):
        np.testing.assert_allclose(ds.reaction.values, ds.pullout_force.values, atol=1e-5)       # the spring's pull
    assert abs(held.pullout_force.values[1] / free.pullout_force.values[1] - 1) > 0.01
    # free, the inner wall settles where a plane of both walls coincides (measured: 2.9995 degrees, class 3 degrees)
    from cntatomistic.symmetry import symmetric_orientations

    period = 2 * math.pi / 10
    gap = [min(abs((t - p + period / 2) % period - period / 2) for p in symmetric_orientations((5, 5), (10, 10), classes=False))
           for t in free.wall_turn.values]
    assert max(gap) < 1e-3 and np.abs(held.wall_turn.values).max() < 1e-4                   # rad
    assert "rotation free" in free.attrs["boundary_conditions"]
    assert "rotation at rest by torsional springs" in held.attrs["boundary_conditions"]
    with pytest.raises(ValueError, match="rotation is for loading='distributed'"):
        tube_statics(inner=(10, 0), outer=(19, 0), cells=3, steps=[0.0], rotation="held")
    with pytest.raises(ValueError, match="'free' or 'held'"):
        tube_statics(rotation="loose", **kw)


def test_the_atomistic_fidelity_leaves_symmetric_walls_free_and_they_settle_on_a_symmetric_orientation():
    """``loading.relative_rotation = "symmetric"`` asks for the walls at their symmetric orientation: the statics
    find it themselves with the rotation free (measured: 2.9995 degrees for (5,5)@(10,10), class 3 degrees)."""
    from cntatomistic.symmetry import symmetric_orientations
    from cntstudies import fidelity
    from cntstudies.scene import Scene

    sc = Scene.from_dict({"name": "sym", "tubes": {"inner": [5, 5], "outer": [10, 10], "unit_cells": 4, "a_cc": 0.1397},
                          "loading": {"points": [0.0, 0.031], "relative_rotation": "symmetric"},
                          "atomistic": {"options": {"box": "scene"}}})
    ds = fidelity.run(sc, "atomistic")
    held = fidelity.run(sc.with_changes(loading={"relative_rotation": "held"}), "atomistic")
    assert np.abs(held.wall_turn.values).max() < 1e-4                                        # rad
    period = 2 * math.pi / 10
    turns = symmetric_orientations((5, 5), (10, 10), 0.1397, classes=False)
    gap = [min(abs((t - p + period / 2) % period - period / 2) for p in turns) for t in ds.wall_turn.values]
    assert max(gap) < 1e-3                                                                   # rad


def test_the_holds_rank_one_terms_are_the_hessian_of_their_springs():
    """The force change a hold adds along a random displacement is minus its rank-one Hessian times it."""
    from cntatomistic.holds import AxialHold, HeldPullout, TwistHold, torsional_stiffness
    from cntatomistic.polish import ForceProbe
    from cntatomistic.potentials import interlayer_potential
    from cntatomistic.runner import LammpsSession
    from cntatomistic.structures import coaxial_tubes

    s = coaxial_tubes([(5, 5), (10, 10)], 2, periodic=True)
    pot = interlayer_potential("LJ-AIREBO")
    rng = np.random.default_rng(1)
    for make in (lambda S: AxialHold(S, 1e4), lambda S: TwistHold(S, torsional_stiffness(S.positions(), 1e4), 1e4),
                 lambda S: HeldPullout(S, torsional_stiffness(S.positions(), 1e4), 1e4)):
        with LammpsSession(s, lambda d: pot.commands(d, [(1, 2)])) as S:
            S.cmd("group inner type 1", "group outer type 2")
            hold = make(S)
            hold.apply(0.01)
            probe = ForceProbe(S)
            v = 1e-3 * rng.standard_normal(3 * S.n)
            with_hold = probe.raw(v) - probe.raw(0 * v)
            hold.release()
            without = probe.raw(v) - probe.raw(0 * v)
            expected = -sum(k * g * (g @ v) for k, g in hold.rank_one())
            np.testing.assert_allclose(with_hold - without, expected, atol=1e-6 * np.abs(expected).max())
            assert np.abs(expected).max() > 1e-3                                     # eV/A: the test can fail


def test_newton_statics_give_the_loads_of_converged_cg():
    """The preconditioned Newton-Krylov minimization (the default with AIREBO) reaches ftol at every step, and its
    loads and relaxed gap equal those of CG run to the same tolerance, on an armchair pair (the hard case)."""
    from cntatomistic.tubes import tube_statics

    kw = dict(inner=(5, 5), outer=(10, 10), cells=6, intralayer="airebo", steps=[0.0, 0.03], ftol=1e-6,
              loading="distributed", max_iter=20000)
    newton = tube_statics(**kw)
    assert newton.attrs["minimizer"].startswith("newton") and "0 fallbacks" in newton.attrs["minimizer"]
    assert (newton.residual_force.sel(norm="2-norm").values <= 1e-6 * 1.6022).all()
    cg = tube_statics(minimizer="cg", **kw)
    np.testing.assert_allclose(newton.pullout_force.values, cg.pullout_force.values, atol=2e-6)       # nN
    np.testing.assert_allclose(newton.reaction.values, newton.pullout_force.values, atol=2e-6)
    assert newton.attrs["relaxed_mean_gap_nm"] == pytest.approx(cg.attrs["relaxed_mean_gap_nm"], abs=1e-7)
    assert abs(newton.pullout_force.values[1]) > 1e-4                                               # a real load
    with pytest.raises(ValueError, match="minimizer='newton' needs"):
        tube_statics(inner=(10, 0), outer=(19, 0), cells=3, steps=[0.0], minimizer="newton")


def test_newton_twisting_statics_give_the_moments_of_converged_cg():
    """Twisting holds both walls' rotations (torsional springs as rank-one terms): Newton without fallback gives
    CG's moments."""
    from cntatomistic.tubes import tube_statics

    kw = dict(inner=(5, 5), outer=(10, 10), cells=4, intralayer="airebo", mode="twist", steps=[0.0, np.pi / 40],
              ftol=1e-6, loading="distributed", max_iter=20000)
    newton = tube_statics(**kw)
    assert "0 fallbacks" in newton.attrs["minimizer"]
    cg = tube_statics(minimizer="cg", **kw)
    M = cg.twisting_moment.values
    assert abs(M[1]) > 1e-3                                                                    # nN nm
    np.testing.assert_allclose(newton.twisting_moment.values, M, atol=1e-6)
    np.testing.assert_allclose(newton.phi_measured.values, cg.phi_measured.values, atol=1e-7)


def test_the_atomistic_fidelity_runs_periodic_statics_in_the_shortest_box_and_scales_the_loads():
    """A periodic scene of 10 common periods (4.3 nm) runs in 5 (2.1 nm, twice AIREBO's LJ cutoff): the loads per
    the scene's length equal those of the whole scene's box, and the result says what was run and why."""
    from cntstudies import fidelity
    from cntstudies.scene import Scene
    from contactlaws.nanotube import TubePair

    T = TubePair.from_indices((10, 0), (19, 0), 0.1397).axial_period
    sc = Scene.from_dict({"name": "short", "tubes": {"inner": [10, 0], "outer": [19, 0], "length": 10 * T,
                                                     "a_cc": 0.1397},
                          "loading": {"steps": 1, "stop": 0.05}, "atomistic": {"options": {"ftol": 1e-6}}})
    short = fidelity.run(sc, "atomistic")
    assert short.attrs["atomistic_box_cells"] == 5 and short.attrs["atomistic_load_scale"] == 2.0
    assert short.attrs["atoms"] == 5 * 4 * (10 + 19) and "shortest whole periods" in short.attrs["atomistic_box"]
    whole = fidelity.run(sc.with_changes(atomistic={"options": {"ftol": 1e-6, "box": "scene"}}), "atomistic")
    assert whole.attrs["atoms"] == 10 * 4 * (10 + 19) and whole.attrs["atomistic_load_scale"] == 1.0
    P = whole.pullout_force.values
    assert np.abs(P).max() > 0.1                                                       # nN: a real load
    np.testing.assert_allclose(short.pullout_force.values, P, atol=1e-4 * np.abs(P).max())
    np.testing.assert_allclose(short.reaction.values, whole.reaction.values, atol=1e-4 * np.abs(P).max())
    with pytest.raises(ValueError, match="atomistic.options.box"):
        fidelity.run(sc.with_changes(atomistic={"options": {"box": "half"}}), "atomistic")


def test_the_atomistic_fidelity_converges_airebo_statics_to_1e_6_by_default():
    """Unless the scene says otherwise, relaxed AIREBO statics run to 1e-6 eV/A by Newton (at 1e-4 an armchair
    pair's amplitude is 3.4 % high); the result says so."""
    from cntstudies import fidelity
    from cntstudies.runners_md import DEFAULT_FTOL_AIREBO
    from cntstudies.scene import Scene

    sc = Scene.from_dict({"name": "tight", "tubes": {"inner": [5, 5], "outer": [10, 10], "length": 1.0, "a_cc": 0.1397},
                          "loading": {"steps": 1, "stop": 0.03}})
    ds = fidelity.run(sc, "atomistic")
    assert DEFAULT_FTOL_AIREBO == 1e-6 and ds.attrs["ftol_eV_per_A"] == 1e-6
    assert any("to 1e-06 eV/A" in str(s) for s in ds["simplifications"].values)
    assert ds.attrs["atomistic_box_cells"] == 4                     # the whole scene: shorter than 2 nm
