"""The multi-shell registry law (plugins/multishell): K = 1 is the paper's law, shells keep the symmetry."""
import math

import numpy as np
import pytest

import contactlaws as cl
from contactlaws.analytical import closed_form, surviving_harmonics
from contactlaws.rigid import RigidTubes
from contactlaws.verification import verify_law
from contactlaws_multishell import reciprocal_shells

RNG = np.random.default_rng(3)
GAPS = np.stack([RNG.uniform(0.29, 0.8, 200), RNG.uniform(-5, 5, 200), RNG.uniform(-5, 5, 200)], axis=-1)


@pytest.mark.parametrize("name", ["LJ", "KC", "Lebedeva"])
@pytest.mark.parametrize("variants", [(), ("curvature",), ("strain",)])
def test_one_shell_is_the_paper_law(name, variants):
    a = cl.get_law("multishell", f"{name}-K1", variants=variants)
    b = cl.get_law("mgs2024", name, variants=variants)
    fields = {f: RNG.uniform(*cl.FIELDS[f][2], size=len(GAPS)) for f in a.required_fields}
    ea, eb = a.evaluate(GAPS, 2, **fields), b.evaluate(GAPS, 2, **fields)
    np.testing.assert_allclose(ea.energy, eb.energy, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(ea.traction, eb.traction, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ea.tangent, eb.tangent, rtol=1e-11, atol=1e-12)


def test_shells_are_symmetry_orbits_in_increasing_order():
    shells = reciprocal_shells(10)
    norms = [p * p + 3 * q * q for shell in shells for p, q in shell[:1]]
    assert norms == sorted(norms) and norms[:6] == [4, 12, 16, 28, 36, 48]   # |G|^2 ~ 1, 3, 4, 7, 9, 12
    for shell in shells:
        full = set(shell) | {(-p, -q) for p, q in shell}
        assert {((p - 3 * q) // 2, (p + q) // 2) for p, q in full} == full          # 60-degree rotation
        assert {(p, -q) for p, q in full} == full                                   # mirror g_z -> -g_z
        assert all(p * p + 3 * q * q == norms[shells.index(shell)] for p, q in shell)
    assert shells[0] == ((1, -1), (1, 1), (2, 0))       # Eq. (Psit): 2A; A -+ Z


def _random_shell_law(k):
    shells = [{"amplitude": 3.3e4, "decay": 0.0314}] + [
        {"amplitude": float(RNG.choice([-1, 1]) * 10 ** RNG.uniform(3, 6)), "decay": float(RNG.uniform(0.012, 0.03))}
        for _ in range(k - 1)]
    return cl.get_law("multishell", {"p01": 5.6448, "g01": 0.341, "shells": shells})


@pytest.mark.parametrize("k", [2, 3, 5, 8])
def test_verification_kit_passes_for_many_shells(k):
    report = verify_law(_random_shell_law(k), n_points=80)
    assert report.passed, str(report)


def test_second_shell_gives_an_armchair_pull_out_force():
    """Case 2: the first shell averages out around the circumference (App. D.2), the
    axial harmonic b = (0, 4 pi / l_z) of shell 2 survives, with period l_z / 2."""
    law = cl.get_law("multishell", {"p01": 5.6448, "g01": 0.341,
                                    "shells": [{"amplitude": 3.306e4, "decay": 0.0314},
                                               {"amplitude": 2.0e5, "decay": 0.019}]}, variants=("curvature",))
    l_z = math.sqrt(3) * 0.1397
    u = np.linspace(0, l_z, 13)
    forces = []
    for slave in ("inner", "outer"):
        model = RigidTubes.paper_case(2, law, slave)
        q = model.evaluate(u)["pullout_force"]
        np.testing.assert_allclose(q, closed_form(model, u)["pullout_force"], atol=1e-12)
        forces.append(q)
    np.testing.assert_allclose(forces[0], forces[1], atol=1e-12)
    assert np.abs(forces[0]).max() > 1e-6
    np.testing.assert_allclose(RigidTubes.paper_case(2, law).evaluate(u + l_z / 2)["pullout_force"], forces[1], atol=1e-12)
    harm = surviving_harmonics(RigidTubes.paper_case(2, law))
    assert len(harm) == 1 and harm[0]["axial_wavenumber"] == pytest.approx(4 * math.pi / l_z)


def test_shell_parameters_are_validated():
    with pytest.raises(cl.ParameterError, match="shells"):
        cl.get_law("multishell", {"p01": 5.6, "g01": 0.34, "shells": []})
    with pytest.raises(cl.ParameterError, match="decay"):
        cl.get_law("multishell", {"p01": 5.6, "g01": 0.34, "shells": [{"amplitude": 1.0, "decay": -0.01}]})


# -- calibration --------------------------------------------------------------------------
def _synthetic_scan(params, ga_n=12, gz_n=8):
    import xarray as xr

    law = cl.get_law("multishell", params)
    a = 0.1397
    ga = np.arange(ga_n) * (3 * a / ga_n)
    gz = np.arange(gz_n) * (math.sqrt(3) * a / gz_n)
    gn = np.round(np.arange(0.29, 0.6001, 0.01), 4)
    G = np.stack(np.meshgrid(gn, ga, gz, indexing="ij"), axis=-1)
    return xr.Dataset({"energy": (("g_n", "g_a", "g_z"), law.evaluate(G, 0).energy)},
                      coords={"g_n": gn, "g_a": ga, "g_z": gz})


TRUTH = {"p01": 5.6448, "g01": 0.341, "shells": [{"amplitude": 3.306e4, "decay": 0.0314},
                                                  {"amplitude": -5e5, "decay": 0.018},
                                                  {"amplitude": 2e5, "decay": 0.016}]}


def test_multishell_fit_recovers_a_known_law_and_the_error_drops_with_shells():
    from contactlaws_multishell.calibrate import shell_study

    fits = shell_study(_synthetic_scan(TRUTH), 4)
    errors = [f.corrugation_rms for f in fits]
    assert errors[0] > errors[1] > 1e3 * errors[2]          # 3 shells are exact
    P = fits[2].parameters
    assert (P.p01, P.g01) == pytest.approx((5.6448, 0.341), rel=1e-9)
    for got, want in zip(P.shells, TRUTH["shells"]):
        assert got.amplitude == pytest.approx(want["amplitude"], rel=1e-6)
        assert got.decay == pytest.approx(want["decay"], rel=1e-6)


def test_multishell_fit_flags_a_registry_sample_that_cannot_separate_shells():
    from contactlaws_multishell.calibrate import fit_multishell

    fit = fit_multishell(_synthetic_scan(TRUTH, ga_n=2, gz_n=1), 3)
    assert not fit.rank_ok and "rank" in fit.notes[0]


def test_fitted_set_written_as_toml_registers_and_runs(tmp_path):
    from contactlaws_multishell.calibrate import fit_multishell

    fit = fit_multishell(_synthetic_scan(TRUTH), 3, source="synthetic")
    path = fit.write_toml(tmp_path / "fit.toml", "synthetic-K3", "synthetic")
    law = cl.get_law("multishell", str(path))
    assert law.parameter_set == "synthetic-K3" and law.shell_count == 3
    spec = cl.load_parameter_file(path)
    assert "synthetic" in spec.source and "sha256" in spec.source
