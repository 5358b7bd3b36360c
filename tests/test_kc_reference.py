"""KC between REBO walls: the walls' lattice from the law, per-shell corrugation curvature, the KC calibration."""
import numpy as np
import pytest

import contactlaws as cl

pytest.importorskip("contactlaws_reference")
from contactlaws_reference import calibrate  # noqa: E402


def _scene(parameters, **tubes):
    from cntstudies.scene import Scene

    return Scene.from_dict({"tubes": {"inner": (10, 0), "outer": (19, 0), "unit_cells": 4, **tubes},
                            "law": {"name": "multishell", "parameters": parameters, "below_limit": "ignore"},
                            "fe": {"material": "REBO", "periodic": True},
                            "loading": {"mode": "pullout", "steps": 2, "stop": 0.1}})


def test_the_walls_take_the_lattice_of_the_laws_set():
    """A set calibrated at REBO's bond builds its tubes at that bond in every rung; an explicit tubes.a_cc wins."""
    from contactlaws.nanotube import Nanotube, TubePair
    from cntstudies.shell_configs import fe_both_config, fe_config

    kc, lj = _scene("KC-REBO-K5C"), _scene("LJ-AIREBO-K3C")
    a = cl.get_law("multishell", "KC-REBO-K5C").parameters.a_cc
    assert a == calibrate.BOND_LENGTH["rebo"] and kc.tubes.pair.inner.a_cc == a and lj.tubes.pair.inner.a_cc == 0.1397
    assert kc.tubes.a_cc is None                          # resolved from the law, not frozen into the scene:
    assert lj.with_changes(law={"parameters": "KC-REBO-K5C"}).tubes.pair == kc.tubes.pair    # a new law, a new lattice
    assert kc.tubes.pair == TubePair.from_indices((10, 0), (19, 0), a)
    assert kc.tubes.resolved_length == pytest.approx(4 * TubePair.from_indices((10, 0), (19, 0), a).axial_period)
    assert kc.tubes.resolved_length / lj.tubes.resolved_length == pytest.approx(a / 0.1397, rel=1e-12)
    walls = fe_both_config(kc)
    assert walls.a_cc == a and walls.tubes()[0] == Nanotube(10, 0, a)
    assert walls.resolved()["radii"][0] > Nanotube(10, 0, a).radius > Nanotube(10, 0).radius
    assert fe_config(kc).pair() == kc.tubes.pair
    assert _scene("KC-REBO-K5C", a_cc=0.1397).tubes.pair == TubePair.from_indices((10, 0), (19, 0))
    from cntstudies.errors import SceneError
    from cntstudies.scene import Scene

    with pytest.raises(SceneError, match="paper's lattice"):            # Table cnt_geo_after_relax is at 0.1397 nm
        Scene.paper_case(1).with_changes(law={"name": "multishell", "parameters": "KC-REBO-K5C"})
    r_in, r_out = kc.resolved_radii                                        # the cheap rung relaxes them too
    assert abs(r_in - Nanotube(10, 0, a).radius) < 0.01 and abs(r_out - Nanotube(19, 0, a).radius) < 0.01


def test_one_curvature_per_shell_scales_each_shell_and_passes_the_verification_kit():
    from contactlaws.kinematics import RigidCylinder
    from contactlaws.nanotube import TubePair
    from contactlaws.verification import verify_law

    corrected = cl.get_law("multishell", "KC-REBO-K5C", variants=("curvature",), below_limit="ignore")
    assert verify_law(corrected, n_points=60).passed
    law = cl.get_law("multishell", "KC-REBO-K5C", below_limit="ignore")
    b = np.asarray(law.parameters.corrugation_curvature)
    assert b.shape == (5,) and b[1] > b[0] > 0
    pair = TubePair.from_indices((12, 0), (21, 0), law.parameters.a_cc)
    r_i, r_o = pair.inner.radius, pair.outer.radius
    fields = RigidCylinder(radius=r_o, side="outside", reference_gap=r_o - r_i, chiral_angle=0.0).slave_fields(
        np.array([[0.0, r_i, 0.0]]))
    f = law.corrugation_factor(fields)
    np.testing.assert_allclose(f[0], 1.0 - b / (0.5 * (r_i + r_o)) ** 2, rtol=1e-12)
    # each shell's energy term is scaled by its own factor: compare against the flat law shell by shell
    from contactlaws_multishell.law import MultiShellLaw

    g = np.array([[0.34, 0.05, 0.02]])
    flat = MultiShellLaw(law.parameters.model_copy(update={"corrugation_curvature": 0.0}), below_limit="ignore")
    psi2 = flat.psi2(g[:, 0])[0]
    gt = np.stack([g[:, 1], g[:, 2]], -1) @ flat.wavevectors.T
    psit = np.cos(gt) @ flat._shell_matrix
    want = flat.psi1(g[:, 0])[0] + (f * psi2 * psit).sum(-1)
    used = {k: fields[k] for k in law.required_fields}
    np.testing.assert_allclose(law.evaluate(g, 0, **used).energy, want, rtol=1e-12)
    # the factor stops at zero below Rbar = sqrt(b) instead of turning the corrugation over
    tiny = {"mean_curvature": np.array([0.5 / 0.2]), "reference_gap": np.array([0.0])}
    assert law.corrugation_factor(tiny)[0, 1] == 0.0


def test_a_per_shell_curvature_needs_one_value_per_shell_below_one():
    p = cl.get_law("multishell", "KC-REBO-K5C").parameters.model_dump()
    for bad, match in (([0.01, 0.02], "one value per shell"), ([0.0, 2.0, 0, 0, 0], r"\|b\| < 1"), (-0.1, ">= 0")):
        with pytest.raises(cl.ParameterError, match=match):
            cl.get_law("multishell", {**p, "corrugation_curvature": bad})


def test_the_per_shell_fit_recovers_known_curvatures_and_fits_the_kc_tubes(same_shells):
    """On synthetic rigid forces made with known b_k and f_k the amplitude fit returns them; on the committed KC
    tubes it brings every pair within 0.5 % (a single b for all shells leaves 9 %: the armchair pairs' shell 2
    needs b 3.4 times the zigzag pairs' shell 1)."""
    _, many = calibrate.fits(calibrate.KC_REBO)
    cols = calibrate.tube_columns(many, calibrate.KC_REBO)
    b_true, f_true = np.array([0.03, 0.07, 0, 0, 0]), np.array([0.98, 1.1, 1, 1, 1])
    synthetic = [(c, (f_true * (1 - b_true / r**2)) @ c, r) for c, _, r in cols]
    b, f, worst = calibrate.shell_curvature_fit(many, synthetic)
    np.testing.assert_allclose(b[:2], b_true[:2], atol=1e-6)
    np.testing.assert_allclose(f[:2], f_true[:2], atol=1e-6)
    assert worst < 1e-8
    b, f, worst = calibrate.shell_curvature_fit(many, cols)
    assert worst < 0.005 and b[1] > 2.5 * b[0] > 0
    assert calibrate.curvature_fit(many, cols, calibrate.KC_REBO)[2] > 0.05
    committed = cl.get_law("multishell", "KC-REBO-K5C").parameters
    np.testing.assert_allclose(committed.corrugation_curvature, b, rtol=1e-6, atol=1e-12)
    same_shells(committed, {**committed.model_dump(), "shells": calibrate.corrected(many, f, b)["shells"]})


def test_the_kc_sets_are_the_fits_of_the_committed_kc_scan(same_shells):
    """KC's second shell changes sign near 0.345 nm (amid the tubes' gaps): the "auto" fit gives it two
    exponentials and keeps one for the shells of one sign; five shells follow the corrugation to 1 %."""
    one, many = calibrate.fits(calibrate.KC_REBO)
    k5 = cl.get_law("multishell", "KC-REBO-K5").parameters
    assert k5.a_cc == calibrate.BOND_LENGTH["rebo"] and len(k5.shells) == 5
    same_shells(k5, many.parameters)
    assert k5.p01 == pytest.approx(many.parameters.p01, rel=1e-8)
    c2 = many.coefficients[:, 2]
    assert c2.max() > 0 > c2.min() and k5.shells[1].amplitude2 != 0.0 and k5.shells[0].amplitude2 == 0.0
    assert many.corrugation_max_rel < 0.01 < one.corrugation_max_rel
    law = cl.get_law("multishell", "KC-REBO-K5", below_limit="ignore")
    gn = np.array([0.33, 0.36])
    assert np.sign(law.psi2(gn)[0][:, 1]).tolist() == [1.0, -1.0]      # the sign change is in the law


def test_the_kc_recommendation_uses_the_kc_sets_at_rebos_lattice():
    from contactlaws.recommend import check_recommendation

    r = cl.recommend("KC-REBO")
    assert check_recommendation(r, cl.registry()) == [] and r.parameter_set == "KC-REBO-K5C"
    assert r.material_set == "REBO"
    assert cl.registry().materials["graphene"].parameter_sets["REBO"]["lam"] == pytest.approx(111.8, abs=0.5)
