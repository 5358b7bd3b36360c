"""Calibration to the reference's own potentials (plugin contactlaws-reference), recommendations, predicted radii."""
import json

import numpy as np
import pytest

import contactlaws as cl
from contactlaws import MaterialSpec, Recommendation, Registry, hookimpl
from contactlaws.recommend import check_recommendation

pytest.importorskip("contactlaws_reference")
from contactlaws_reference import calibrate  # noqa: E402


def test_the_reference_plugin_registers_its_sets_materials_and_recommendations():
    reg = cl.registry()
    assert not [p for p in reg.problems if p.plugin == "reference"]
    assert {("mgs2024", "LJ-AIREBO"), ("multishell", "LJ-AIREBO-K1"), ("multishell", "LJ-AIREBO-K3")} <= set(
        reg.parameter_sets)
    sets = reg.materials["graphene"].parameter_sets
    assert {"REBO+LJ", "DFT", "AIREBO", "REBO"} <= set(sets)                 # the paper's sets are kept
    r = cl.recommend("LJ-AIREBO")
    assert check_recommendation(r, reg) == [] and r.material_set == "AIREBO" and r.parameter_set == "LJ-AIREBO-K3C"
    law = cl.get_law(r.law, r.parameter_set, variants=r.variants)
    assert "AIREBO" in law.provenance()["parameter_set"]
    with pytest.raises(LookupError, match="LJ-AIREBO"):
        cl.recommend("Tersoff")


def test_the_committed_sets_are_the_fits_of_the_committed_scan(same_shells):
    one, many = calibrate.fits()
    got = cl.get_law("mgs2024", "LJ-AIREBO").parameters.model_dump()
    # the refit's last digits follow the LAPACK / scipy build (3e-11 between builds): 1e-8 is far below the scan's
    # own precision and far above that noise
    for k, v in calibrate.mgs2024_values(one).items():
        assert got[k] == pytest.approx(v, rel=1e-8)
    k3 = cl.get_law("multishell", "LJ-AIREBO-K3").parameters
    assert k3.p01 == pytest.approx(many.parameters.p01, rel=1e-8) and len(k3.shells) == calibrate.SHELLS
    same_shells(k3, many.parameters)


def test_the_one_shell_set_is_the_papers_law():
    one, _ = calibrate.fits()
    g = np.column_stack([np.linspace(0.3, 0.5, 9), np.linspace(0, 0.3, 9), np.linspace(0, 0.2, 9)])
    a = cl.get_law("mgs2024", "LJ-AIREBO", below_limit="ignore").evaluate(g, 1)
    b = one.law(below_limit="ignore").evaluate(g, 1)
    np.testing.assert_allclose(a.energy, b.energy, rtol=1e-8, atol=1e-14)         # the fit's digits: see above
    np.testing.assert_allclose(a.traction, b.traction, rtol=1e-8, atol=1e-12)


def test_the_fit_follows_the_scan_where_the_tubes_are():
    """Within the corrugation fit range the one- and three-shell sets follow the LJ-in-AIREBO scan's corrugation
    to 7 % of its largest value per gap (0.30-0.40 nm; the residual is the non-exponential tail, not noise)."""
    one, many = calibrate.fits()
    assert many.corrugation_rms < one.corrugation_rms and many.corrugation_max_rel < 0.08
    assert one.rank_ok and many.rank_ok


def test_the_measured_shell_constants_are_recorded_with_their_fits():
    consts = json.loads(calibrate.SHELL_CONSTANTS.read_text())
    for intra in ("airebo", "rebo"):
        c = consts[intra]
        lam, mu = c["values"]["lam"], c["values"]["mu"]
        assert c["nu"] == pytest.approx(lam / (lam + 2 * mu), rel=1e-3)
        assert 240 < c["E_2d_N_per_m"] < 320 and 0.1 < c["values"]["c_b"] < 0.3 and c["bending_rms_N_per_m"] < 2e-3
    rebo = consts["rebo"]                       # about REBO's own lattice: Lu & Huang (2009) give 243 N/m, 0.397
    assert rebo["values"]["c_b"] == pytest.approx(0.2243, abs=0.01)              # REBO's 1.4 eV (Lu et al. 2009)
    assert rebo["E_2d_N_per_m"] == pytest.approx(243.0, rel=0.05) and rebo["nu"] == pytest.approx(0.397, abs=0.02)


def _plugin(**hooks):
    class P:
        pass
    for name, fn in hooks.items():
        setattr(P, name, staticmethod(hookimpl(fn)))
    return P


def test_a_second_plugin_adds_material_sets_but_cannot_take_a_set_or_change_the_model():
    base = _plugin(contactlaws_materials=lambda: [MaterialSpec("sheet2", "m:A", {"x": {"lam": 1, "mu": 1, "c_b": 1}})])
    more = _plugin(contactlaws_materials=lambda: [MaterialSpec("sheet2", "m:A", {"y": {"lam": 2, "mu": 2, "c_b": 2}})])
    clash = _plugin(contactlaws_materials=lambda: [MaterialSpec("sheet2", "m:A", {"x": {"lam": 3, "mu": 3, "c_b": 3}})])
    other = _plugin(contactlaws_materials=lambda: [MaterialSpec("sheet2", "m:B", {"z": {"lam": 4, "mu": 4, "c_b": 4}})])
    reg = Registry(entry_points=[], plugins=[("base", base), ("more", more), ("clash", clash), ("other", other)])
    assert sorted(reg.materials["sheet2"].parameter_sets) == ["x", "y"]
    assert reg.materials["sheet2"].parameter_sets["x"]["lam"] == 1
    assert [p.plugin for p in reg.problems] == ["clash", "other"]
    assert "taken" in str(reg.problems[0]) and "another model" in str(reg.problems[1])


def test_a_recommendation_naming_what_is_not_registered_is_reported():
    bad = _plugin(contactlaws_recommendations=lambda: [Recommendation("X", "nolaw", "s", "graphene", "AIREBO")])
    reg = Registry(entry_points=[], plugins=[("bad", bad)])
    assert "X" not in reg.recommendations and "law 'nolaw' is not registered" in str(reg.problems[0])


def test_predicted_radii_need_no_md_and_are_recorded():
    from cntstudies import fidelity
    from cntstudies.scene import Scene

    sc = Scene.from_dict({"tubes": {"inner": (17, 0), "outer": (26, 0), "unit_cells": 4, "radii": "predicted"},
                          "law": {"name": "mgs2024", "parameters": "LJ-AIREBO"}, "fe": {"material": "AIREBO"},
                          "loading": {"mode": "pullout", "steps": 4, "stop": 0.2}})
    r_in, r_out = sc.resolved_radii
    assert 0.3380 < r_out - r_in < sc.tubes.pair.gap
    ds = fidelity.run(sc, "rigid")
    assert ds.attrs["r_inner_nm"] == r_in and any("predicted" in s for s in cl.archive.list_of(ds, "simplifications"))
    from cntstudies.errors import SceneError

    with pytest.raises(SceneError, match="material set"):
        sc.with_changes(fe={"material": "nosuch"}).resolved_radii


def test_the_rigid_force_is_linear_in_the_shells():
    import contactlaws
    from contactlaws.analytical import closed_form
    from contactlaws.nanotube import TubePair
    from contactlaws.rigid import RigidTubes

    _, many = calibrate.fits()
    params = many.parameters.model_dump()
    u = np.linspace(0, 0.2, 5)
    cols = calibrate.shell_curves(params, (12, 0), (21, 0), 10.0, u)
    pair = TubePair.from_indices((12, 0), (21, 0))
    law = contactlaws.get_law("multishell", params, variants=("curvature",), below_limit="ignore")
    full = closed_form(RigidTubes(pair, law, 10.0, "outer", r_inner=pair.inner.radius, r_outer=pair.outer.radius),
                       u, 0.0)["pullout_force"]
    np.testing.assert_allclose(cols.sum(axis=0), full, rtol=1e-10, atol=1e-12)


def test_the_tube_correction_matches_the_rigid_lammps_tubes(same_shells):
    """Shell 1 (along the zigzag tubes' axis) and shell 2 (along the armchair tubes' axis) are scaled to the rigid
    LAMMPS tubes; the flat fit underestimates the armchair force of curved bilayers by a fifth (factor 1.26) and
    is right to 1.5 % for zigzag ones; shell 3 makes under 1 % of any force and keeps its flat value."""
    _, many = calibrate.fits()
    f, worst = calibrate.tube_factors(many)
    assert 0.97 < f[0] < 1.0 and 1.2 < f[1] < 1.3 and f[2] == 1.0 and worst < 0.03
    committed = cl.get_law("multishell", "LJ-AIREBO-K3T").parameters.model_dump()
    want = calibrate.corrected(many, f)
    same_shells(committed, {**committed, "shells": want["shells"]})
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_validation.py"
    spec = importlib.util.spec_from_file_location("bench_validation", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    tubes = {(tuple(i), tuple(o)) for i, o in calibrate.CALIBRATION_TUBES}
    assert not tubes & {(tuple(i), tuple(o)) for _, i, o, _ in bench.PAIRS}   # calibration pairs are not validated


def test_free_radius_interpolates_the_rolled_walls_excess_by_chiral_angle():
    from contactlaws.nanotube import Nanotube, free_radius

    values = {"radius_excess_zigzag": 0.0023, "radius_excess_armchair": 0.0015}
    z, a, c = Nanotube(10, 0), Nanotube(6, 6), Nanotube(21, 9)
    assert free_radius(z, values) == pytest.approx(z.radius + 0.0023 / z.radius, rel=1e-12)
    assert free_radius(a, values) == pytest.approx(a.radius + 0.0015 / a.radius, rel=1e-12)
    assert a.radius + 0.0015 / a.radius < free_radius(Nanotube(6, 6), {**values, "radius_excess_armchair": 0.002})
    assert c.radius + 0.0015 / c.radius < free_radius(c, values) < c.radius + 0.0023 / c.radius
    assert free_radius(z) == z.radius and free_radius(z, {"lam": 1.0}) == z.radius


def test_the_airebo_walls_start_at_their_free_radius_in_every_shell_rung():
    """The measured excess (AIREBO: zigzag walls relax wider than armchair ones) enters the shell configs and the
    radial relaxation; the stripped keys never reach the engine's material."""
    from contactlaws.nanotube import Nanotube, free_radius
    from cntstudies.scene import Scene
    from cntstudies.shell_configs import fe_both_config, fe_config
    from shellfe.materials import get_material

    values = cl.registry().materials["graphene"].parameter_sets["AIREBO"]
    assert values["radius_excess_zigzag"] > values["radius_excess_armchair"] > 0
    assert "radius_excess_zigzag" not in get_material("graphene", "AIREBO").model_dump()
    sc = Scene.from_dict({"tubes": {"inner": (10, 0), "outer": (19, 0), "unit_cells": 4, "radii": "predicted"},
                          "law": {"name": "mgs2024", "parameters": "LJ-AIREBO"}, "fe": {"material": "AIREBO",
                          "periodic": True}, "loading": {"mode": "pullout", "steps": 2, "stop": 0.1}})
    free = [free_radius(Nanotube(10, 0), values), free_radius(Nanotube(19, 0), values)]
    assert fe_both_config(sc).resolved()["radii"] == pytest.approx(free, rel=1e-12)
    assert fe_config(sc).resolved()["slave_radius"] == pytest.approx(free[1], rel=1e-12)     # outer slave
    np.testing.assert_allclose(sc.radial_relaxation().reference_radii, free, rtol=1e-12)
    paper = sc.with_changes(fe={"material": "REBO+LJ"})                 # the paper's sets have no excess
    assert fe_both_config(paper).resolved()["radii"] == pytest.approx([Nanotube(10, 0).radius, Nanotube(19, 0).radius])


def test_the_registry_pattern_sets_the_finest_ring_of_the_automatic_mesh():
    from contactlaws.nanotube import TubePair
    from cntstudies import fidelity
    from cntstudies.scene import Scene

    assert TubePair.from_indices((26, 0), (35, 0)).registry_wavenumber == pytest.approx(9.0)
    assert TubePair.from_indices((15, 15), (20, 20)).registry_wavenumber == pytest.approx(10.0)
    assert TubePair.from_indices((6, 6), (11, 11)).registry_wavenumber == pytest.approx(10.0)
    sc = Scene.from_dict({"tubes": {"inner": (6, 6), "outer": (11, 11)}, "fe": {"periodic": True},
                          "loading": {"mode": "pullout"}})
    for level in (0, 1):
        mesh = fidelity.auto_mesh_level(sc, "fe-both", level)
        assert mesh["n_circ"] >= fidelity.AUTO_MESH_ELEMENTS_PER_WAVE * 2 ** level * 10


def test_the_curvature_corrected_set_passes_the_verification_kit():
    from contactlaws.verification import verify_law

    law = cl.get_law("multishell", "LJ-AIREBO-K3C", variants=("curvature",), below_limit="ignore")
    report = verify_law(law, n_points=60)
    assert report.passed, [str(c) for c in report.checks if not c.passed]


def test_the_corrugation_factor_is_the_pairs_mean_radius_from_either_wall():
    from contactlaws.kinematics import RigidCylinder
    from contactlaws.nanotube import TubePair

    law = cl.get_law("multishell", "LJ-AIREBO-K3C", below_limit="ignore")
    b = law.parameters.corrugation_curvature
    pair = TubePair.from_indices((12, 0), (21, 0))
    r_i, r_o = pair.inner.radius, pair.outer.radius
    for slave, r_s, r_m, side in (("inner", r_i, r_o, "outside"), ("outer", r_o, r_i, "inside")):
        fields = RigidCylinder(radius=r_m, side=side, reference_gap=r_o - r_i, chiral_angle=0.0).slave_fields(
            np.array([[0.0, r_s, 0.0]]))
        assert law.corrugation_factor(fields) == pytest.approx(1.0 - b / (0.5 * (r_i + r_o)) ** 2, rel=1e-12)
    flat = {"mean_curvature": np.zeros(1), "reference_gap": np.full(1, 0.34)}
    g = np.array([[0.34, 0.05, 0.02]])
    uncorrected = law.parameters.model_copy(update={"corrugation_curvature": 0.0})
    from contactlaws_multishell.law import MultiShellLaw

    np.testing.assert_allclose(law.evaluate(g, 2, **flat).traction, MultiShellLaw(uncorrected).evaluate(g, 2).traction)
    assert law.fourier_modes(np.array([0.34])) is None                 # no global Fourier form: per-point factor


def test_the_curvature_fit_halves_the_rigid_tube_error_and_is_the_committed_set():
    _, many = calibrate.fits()
    b, f, worst = calibrate.curvature_fit(many)
    assert 0.005 < b < 0.03 and worst < 0.012 < calibrate.tube_factors(many)[1]
    committed = cl.get_law("multishell", "LJ-AIREBO-K3C").parameters
    assert committed.corrugation_curvature == pytest.approx(b, rel=1e-6)
    for a, want in zip(committed.shells, calibrate.corrected(many, f, b)["shells"]):
        assert a.amplitude == pytest.approx(want["amplitude"], rel=1e-6)
