"""Rigid-tube pull-out and twisting: quadrature vs closed form vs energy derivative (App. D)."""
import math

import numpy as np
import pytest

import contactlaws as cl
from contactlaws import archive
from contactlaws.analytical import ClosedFormUnavailable, closed_form, pmax_case1, surviving_harmonics
from contactlaws.nanotube import TubePair
from contactlaws.rigid import RigidTubes, scan

LAW = cl.get_law("mgs2024", "LJ", variants=("curvature",))
L_A = 3 * 0.1397


def test_case1_pmax_reproduces_appendix_d1():
    model = RigidTubes.paper_case(1, LAW)
    u_peak = L_A / 8                      # -sin(4 pi u / l_a) = -1
    for method in ("quadrature", "closed-form"):
        P = float(scan(model, u_peak, method=method)["pullout_force"].squeeze())
        assert -P == pytest.approx(1.7235, rel=1e-3)
    psi2 = LAW.base.psi2(np.array(model.gap))[0]
    assert psi2 == pytest.approx(7.7435e-4, rel=1e-3)
    assert pmax_case1(psi2, model.length, model.pair.mean_radius, L_A) == pytest.approx(1.7235, rel=1e-3)


@pytest.mark.parametrize("slave", ["inner", "outer"])
def test_case1_shape_and_period(slave):
    model = RigidTubes.paper_case(1, LAW, slave)
    u = np.linspace(0.0, L_A, 25)
    res = model.evaluate(u)
    pmax = -model.evaluate(L_A / 8)["pullout_force"]
    np.testing.assert_allclose(res["pullout_force"], -pmax * np.sin(4 * math.pi * u / L_A), atol=1e-12)
    shifted = model.evaluate(u + L_A / 2)["pullout_force"]         # period l_a / 2
    np.testing.assert_allclose(shifted, res["pullout_force"], atol=1e-12)


@pytest.mark.parametrize("case", [1, 2, 3])
def test_force_and_moment_are_energy_derivatives(case):
    model = RigidTubes.paper_case(case, LAW, "inner", relaxed=True)
    u0, phi0, h = 0.0731, 0.0123, 1e-5
    r = model.evaluate(u0, phi0)
    dP = (model.evaluate(u0 + h, phi0)["interaction_energy"] - model.evaluate(u0 - h, phi0)["interaction_energy"]) / (2 * h)
    dM = (model.evaluate(u0, phi0 + h)["interaction_energy"] - model.evaluate(u0, phi0 - h)["interaction_energy"]) / (2 * h)
    scale = 1.7 * model.length / 10.0
    assert abs(r["pullout_force"] - dP) < 1e-6 * scale
    assert abs(r["twisting_moment"] - dM) < 1e-6 * scale


@pytest.mark.parametrize("case", [2, 3])
def test_cases_2_and_3_give_zero_force_and_moment(case):
    model = RigidTubes.paper_case(case, LAW)
    u = np.linspace(0, 4.0, 17)
    phi = np.linspace(0, 0.6, 5)
    U, PHI = np.meshgrid(u, phi, indexing="ij")
    for slave in ("inner", "outer"):
        res = RigidTubes.paper_case(case, LAW, slave).evaluate(U, PHI)
        assert np.abs(res["pullout_force"]).max() < 1e-12        # vs 1.72 nN in case 1
        assert np.abs(res["twisting_moment"]).max() < 1e-12
    assert surviving_harmonics(model) == []


@pytest.mark.parametrize("pair", [((10, 0), (18, 0)), ((8, 2), (16, 4)), ((12, 12), (17, 17)),
                                  ((26, 0), (35, 0))])
def test_quadrature_matches_closed_form_and_both_slaves_agree(pair):
    tubes = TubePair.from_indices(*pair)
    u = np.linspace(-0.3, 0.5, 9)
    phi = np.array([0.0, 0.2, 2.5, 7.0])                 # includes rotations beyond pi
    U, PHI = np.meshgrid(u, phi, indexing="ij")
    results = []
    for slave in ("inner", "outer"):
        m = RigidTubes(tubes, LAW, 9.3, slave, r_inner=tubes.inner.radius + 0.002, r_outer=tubes.outer.radius - 0.001)
        q, c = m.evaluate(U, PHI), closed_form(m, U, PHI)
        for key in ("interaction_energy", "pullout_force", "twisting_moment"):
            np.testing.assert_allclose(q[key], c[key], atol=1e-11 * max(1.0, np.abs(c[key]).max()))
        results.append(q)
    for key in ("interaction_energy", "pullout_force", "twisting_moment"):
        np.testing.assert_allclose(results[0][key], results[1][key], atol=1e-11 * max(1.0, np.abs(results[0][key]).max()))


def test_too_few_points_alias_the_circumferential_harmonics():
    """Case 1 has 9-fold circumferential harmonics; 9 points alias them onto the mean."""
    model = RigidTubes.paper_case(1, LAW)
    exact = closed_form(model, 0.05)["interaction_energy"]
    aliased = model.evaluate(0.05, n_circ=9)["interaction_energy"]
    auto = model.evaluate(0.05)
    assert abs(aliased - exact) > 1e-3 * abs(exact)
    assert auto["interaction_energy"] == pytest.approx(exact, rel=1e-13)
    assert auto["n_circ"] >= 32


def test_flat_law_integrates_differently_on_inner_and_outer():
    """Without the curvature correction the two slave choices disagree by R_out / R_in (Sec. 3.2)."""
    flat = cl.get_law("mgs2024", "LJ")
    e_in = RigidTubes.paper_case(1, flat, "inner").evaluate(0.0)["interaction_energy"]
    e_out = RigidTubes.paper_case(1, flat, "outer").evaluate(0.0)["interaction_energy"]
    pair = RigidTubes.paper_case(1, flat).pair
    assert e_out / e_in == pytest.approx(pair.outer.radius / pair.inner.radius, rel=1e-12)


def test_closed_form_needs_a_fourier_form():
    strained = cl.get_law("mgs2024", "LJ", variants=("curvature", "strain"))
    model = RigidTubes.paper_case(1, strained)
    with pytest.raises(ClosedFormUnavailable):
        closed_form(model, 0.0)
    # the quadrature still works (rigid master: unit stretches) and equals the unstrained law
    q = model.evaluate(L_A / 8)["pullout_force"]
    assert q == pytest.approx(RigidTubes.paper_case(1, LAW).evaluate(L_A / 8)["pullout_force"], rel=1e-12)


def test_misaligned_pair_is_refused_clearly():
    with pytest.raises(ValueError, match="chiral angles"):
        RigidTubes(TubePair.from_indices((13, 2), (20, 4)), LAW, 10.0)


def test_scan_dataset_round_trip(tmp_path):
    ds = scan(RigidTubes.paper_case(1, LAW), np.linspace(0, L_A, 5), [0.0, 0.1])
    assert ds["pullout_force"].dims == ("u", "phi")
    assert ds["pullout_force"].attrs["units"] == "nN" and ds["u"].attrs["units"] == "nm"
    assert ds.attrs["law"] == "mgs2024" and ds.attrs["parameter_set"] == "LJ"
    assert ds.attrs["variants"] == "curvature" and ds.attrs["fidelity"] == "rigid"
    path = archive.write(ds, tmp_path / "case1.nc")
    back = archive.read(path)
    np.testing.assert_array_equal(back["pullout_force"].values, ds["pullout_force"].values)
    assert {k: v for k, v in back.attrs.items() if k not in archive.CF_GLOBAL_ATTRIBUTES} == ds.attrs
    assert back.attrs["Conventions"] == "CF-1.8"
    assert archive.attrs_json(back, "parameters")["p02"] == 4.404e6


def test_every_fidelity_refuses_a_misaligned_pair_the_same_way():
    """(15,0)@(12,12): different chiral angles. The closed form, the rigid quadrature and both shell FE
    fidelities refuse it with the same reason (issue 12, class 3), through compare and the engines."""
    from cntstudies import ladder
    from cntstudies.scene import Scene
    from cntstudies.shell_scene import SceneConfig
    from cntstudies.walls import WallsConfig

    sc = Scene.from_dict({"name": "rotated", "tubes": {"inner": [15, 0], "outer": [12, 12], "length": 5.0},
                          "loading": {"steps": 2}})
    ds = ladder.compare(sc, ["analytical", "rigid", "fe", "fe-both"])
    for f in ("analytical", "rigid", "fe", "fe-both"):
        status = str(ds.status.sel(fidelity=f).item())
        assert status.startswith("failed") and "different chiral angles" in status, (f, status)
    with pytest.raises(ValueError, match="different chiral angles"):
        SceneConfig(inner=(15, 0), outer=(12, 12), length=5.0)
    with pytest.raises(ValueError, match="different chiral angles"):
        WallsConfig(walls=((15, 0), (12, 12)), periodic=False, lengths=(5.0, 6.0))
