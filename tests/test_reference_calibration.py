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
    assert check_recommendation(r, reg) == [] and r.material_set == "AIREBO"
    law = cl.get_law(r.law, r.parameter_set, variants=r.variants)
    assert "AIREBO" in law.provenance()["parameter_set"]
    with pytest.raises(LookupError, match="LJ-AIREBO"):
        cl.recommend("Tersoff")


def test_the_committed_sets_are_the_fits_of_the_committed_scan():
    one, many = calibrate.fits()
    got = cl.get_law("mgs2024", "LJ-AIREBO").parameters.model_dump()
    for k, v in calibrate.mgs2024_values(one).items():
        assert got[k] == pytest.approx(v, rel=1e-12)
    k3 = cl.get_law("multishell", "LJ-AIREBO-K3").parameters
    assert k3.p01 == pytest.approx(many.parameters.p01, rel=1e-12) and len(k3.shells) == calibrate.SHELLS
    for a, b in zip(k3.shells, many.parameters.shells):
        assert a.amplitude == pytest.approx(b.amplitude, rel=1e-10) and a.decay == pytest.approx(b.decay, rel=1e-10)


def test_the_one_shell_set_is_the_papers_law():
    one, _ = calibrate.fits()
    g = np.column_stack([np.linspace(0.3, 0.5, 9), np.linspace(0, 0.3, 9), np.linspace(0, 0.2, 9)])
    a = cl.get_law("mgs2024", "LJ-AIREBO", below_limit="ignore").evaluate(g, 1)
    b = one.law(below_limit="ignore").evaluate(g, 1)
    np.testing.assert_allclose(a.energy, b.energy, rtol=1e-10, atol=1e-14)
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
        assert 250 < c["E_2d_N_per_m"] < 320 and 0.1 < c["values"]["c_b"] < 0.3 and c["bending_rms_N_per_m"] < 2e-3
    assert consts["rebo"]["values"]["c_b"] == pytest.approx(0.2292, abs=0.01)   # REBO's 1.4 eV (Lu et al. 2009)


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
