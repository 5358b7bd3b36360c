"""The cheap predictive rung: radial relaxation of coaxial walls (contactlaws.relaxation)."""
import math

import numpy as np
import pytest

import contactlaws as cl
from contactlaws.nanotube import TubePair
from contactlaws.relaxation import _Pair, relaxed_radii

MATERIAL = {"lam": 113.761, "mu": 104.617, "c_b": 0.1524}          # graphene, AIREBO (plugin contactlaws-reference)


def _law(name="mgs2024", params="LJ"):
    return cl.get_law(name, params, variants=("curvature",))


def test_the_contact_derivative_is_the_registry_averaged_normal_traction():
    pair = _Pair(_law(), 1.0013, 1.3479, "both", (24, 16), 0.1397)
    for g in (0.32, 0.3466, 0.40):
        h = 1e-6
        e_plus, e_minus = pair(g + h)[0], pair(g - h)[0]
        assert pair(g)[1] == pytest.approx((e_plus - e_minus) / (2 * h), rel=1e-6)


def test_the_relaxed_state_is_an_equilibrium_and_lowers_the_energy():
    p = TubePair.from_indices((26, 0), (35, 0))
    r = relaxed_radii([p.inner.radius, p.outer.radius], _law(), MATERIAL)
    assert r.energy < r.energy_reference and r.iterations > 0
    law = _law()
    for k in range(2):                  # the energy is stationary in each radius (central differences)
        h = 1e-6
        def total(dr):
            radii = r.radii.copy()
            radii[k] += dr
            hoop, c_b = MATERIAL["lam"] + 2 * MATERIAL["mu"], MATERIAL["c_b"]
            r0 = r.reference_radii
            E = 0.5 * ((radii / r0) ** 2 - 1)
            wall = np.sum(2 * math.pi * r0 * (0.5 * hoop * E**2 + 0.5 * c_b * ((radii - r0) / r0**2) ** 2))
            return wall + _Pair(law, r0[0], r0[1], "both", (24, 16), 0.1397)(radii[1] - radii[0])[0]
        assert abs(total(h) - total(-h)) / (2 * h) < 1e-6 * abs(total(0.0))
    # the walls attract: the gap closes from the chirality gap 0.3466 nm towards the flat equilibrium (0.3366 nm)
    assert 0.3366 < r.gaps[0] < p.gap


def test_stiffer_walls_relax_less_and_the_slave_does_not_matter():
    p = TubePair.from_indices((10, 0), (19, 0))
    soft = relaxed_radii([p.inner.radius, p.outer.radius], _law(), MATERIAL)
    stiff = relaxed_radii([p.inner.radius, p.outer.radius], _law(), {**MATERIAL, "mu": 10 * MATERIAL["mu"]})
    assert abs(stiff.gaps[0] - p.gap) < abs(soft.gaps[0] - p.gap)
    # the curvature correction makes the energy the same whichever wall is the slave (S R_s = Rbar, Sec. 3.2):
    # one slave, the other, or half each give one relaxation
    for one in ("inner", "outer"):
        r = relaxed_radii([p.inner.radius, p.outer.radius], _law(), MATERIAL, integration=one)
        np.testing.assert_allclose(r.radii, soft.radii, atol=1e-8)
    flat = cl.get_law("mgs2024", "LJ")                                  # without it they differ
    a, b = (relaxed_radii([p.inner.radius, p.outer.radius], flat, MATERIAL, integration=w) for w in ("inner", "outer"))
    assert abs(a.gaps[0] - b.gaps[0]) > 1e-5


def test_three_walls_relax_together():
    radii = [TubePair.from_indices((10, 0), (19, 0)).inner.radius, TubePair.from_indices((10, 0), (19, 0)).outer.radius,
             TubePair.from_indices((19, 0), (28, 0)).outer.radius]
    r = relaxed_radii(radii, _law(), MATERIAL)
    assert r.radii.shape == (3,) and np.all(np.diff(r.radii) > 0.33) and r.to_dict()["gaps_nm"] == r.gaps.tolist()


@pytest.mark.parametrize("radii,match", [([1.0], "increasing"), ([1.3, 1.0], "increasing"), ([0.0, 1.0], "positive")])
def test_bad_radii_are_refused(radii, match):
    with pytest.raises(ValueError, match="reference_radii"):
        relaxed_radii(radii, _law(), MATERIAL)


def test_a_material_without_constants_and_an_unknown_integration_are_refused():
    with pytest.raises(ValueError, match="c_b"):
        relaxed_radii([1.0, 1.34], _law(), {"lam": 1.0, "mu": 1.0})
    with pytest.raises(ValueError, match="integration"):
        relaxed_radii([1.0, 1.34], _law(), MATERIAL, integration="middle")


def test_the_rung_agrees_with_the_shell_engine_relaxation():
    """fe-both relaxes the same walls with the same law and constants as shells (periodic cell, cubic 4 x 32): its
    mean radii agree with the uniform-breathing relaxation to 3e-4 nm (the FE also deforms with the moire)."""
    pytest.importorskip("shellfe")
    from cntstudies import fidelity
    from cntstudies.scene import Scene

    sc = Scene.from_dict({"tubes": {"inner": (10, 0), "outer": (19, 0), "unit_cells": 24, "radii": "predicted"},
                          "law": {"name": "mgs2024", "parameters": "LJ"}, "loading": {"mode": "pullout", "steps": 1,
                          "stop": 0.02}, "fe": {"periodic": True, "material": "DFT", "degree": 3, "n_axial": 4,
                                                "n_circ": 32}})
    ds = fidelity.run(sc, "fe-both")
    r = sc.radial_relaxation()
    assert ds.attrs["r_inner_relaxed"] == pytest.approx(r.radii[0], abs=3e-4)
    assert ds.attrs["r_outer_relaxed"] == pytest.approx(r.radii[1], abs=3e-4)
    assert r.wall_time < ds.attrs["wall_time_s"]


def test_the_registry_held_at_the_start_of_the_path_opens_a_zigzag_gap():
    """At u = 0 a zigzag pair sits on the maximum of its axial harmonic: averaged over the registry the walls hold
    there (the rigid tubes' samples around the circumference), the repulsive corrugation opens the gap, by
    0.0014 nm with KC's strong corrugation ((17,0)@(26,0)), 0.0003 nm with LJ's; averaged over the whole cell it would not.
    Both walls of the KC rung then agree with fe-both's relaxation to 3e-4 nm (LJ above)."""
    pytest.importorskip("contactlaws_reference")
    pytest.importorskip("shellfe")
    from contactlaws.rigid import RigidTubes
    from cntstudies import fidelity
    from cntstudies.scene import Scene

    law = cl.get_law("multishell", "KC-REBO-K5C", variants=("curvature",), below_limit="ignore")
    material = cl.registry().materials["graphene"].parameter_sets["REBO"]
    pair = TubePair.from_indices((17, 0), (26, 0), law.parameters.a_cc)
    r0 = [pair.inner.radius, pair.outer.radius]
    samples = {s: RigidTubes(pair, law, 1.0, s).registry_samples() for s in ("inner", "outer")}
    assert samples["inner"].shape == (256, 2)
    np.testing.assert_allclose(samples["inner"][:, 0], samples["inner"][0, 0], atol=1e-12)   # the axial phase
    held = relaxed_radii(r0, law, material, registry=[samples])
    cell = relaxed_radii(r0, law, material)
    assert 0.001 < held.gaps[0] - cell.gaps[0] < 0.003                     # measured 0.0014 nm
    with pytest.raises(ValueError, match="one mapping per"):
        relaxed_radii(r0, law, material, registry=[samples, samples])
    sc = Scene.from_dict({"tubes": {"inner": (17, 0), "outer": (26, 0), "unit_cells": 23, "radii": "predicted"},
                          "law": {"name": "multishell", "parameters": "KC-REBO-K5C", "below_limit": "ignore"},
                          "loading": {"mode": "pullout", "steps": 1, "stop": 0.02},
                          "fe": {"periodic": True, "material": "REBO", "degree": 3, "n_axial": 4, "n_circ": 36}})
    ds = fidelity.run(sc, "fe-both")
    r = sc.radial_relaxation()
    assert ds.attrs["r_outer_relaxed"] - ds.attrs["r_inner_relaxed"] == pytest.approx(r.gaps[0], abs=3e-4)
