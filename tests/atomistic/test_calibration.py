"""Calibration (contactlaws.calibration): synthetic recovery, generic path, committed LAMMPS data."""
import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import contactlaws
from contactlaws import archive
from contactlaws.calibration import (CalibrationError, calibrate_mgs2024, energy_data, fit_law, fit_range_sensitivity,
                                     psit, stacking_summary)

DATA = Path(__file__).parent / "data"
A = 0.1397
PAPER = {"LJ": dict(p01=5.8646, g01=0.3376, p02=4.404e6, g02=1.875e-2),
         "KC": dict(p01=5.6448, g01=0.3410, p02=3.306e4, g02=3.140e-2),
         "Lebedeva": dict(p01=4.9625, g01=0.3460, p02=3.985e4, g02=3.160e-2)}


def law_grid(law, gn=None):
    gn = np.round(np.arange(0.29, 1.2001, 0.01), 6) if gn is None else gn
    ga = np.arange(13) * 3 * A / 24
    gz = np.arange(3) * math.sqrt(3) * A / 4
    G = np.stack(np.meshgrid(gn, ga, gz, indexing="ij"), axis=-1)
    e = law.evaluate(G, order=0).energy
    ds = xr.Dataset({"energy": (("g_n", "g_a", "g_z"), e, {"units": "nN/nm", "long_name": "Psi"})},
                    coords={"g_n": ("g_n", gn, {"units": "nm", "long_name": "g_n"}),
                            "g_a": ("g_a", ga, {"units": "nm", "long_name": "g_a"}),
                            "g_z": ("g_z", gz, {"units": "nm", "long_name": "g_z"})})
    return ds


def test_psit_registry_values():
    assert psit(np.array(0.0), np.array(0.0), A) == pytest.approx(3.0)
    assert psit(np.array(A), np.array(0.0), A) == pytest.approx(-1.5)
    assert psit(np.array(1.5 * A), np.array(0.0), A) == pytest.approx(-1.0)
    assert psit(np.array(3 * A / 8), np.array(math.sqrt(3) * A / 4), A) == pytest.approx(0.0, abs=1e-14)


@pytest.mark.parametrize("name", ["LJ", "KC", "Lebedeva"])
def test_two_stage_recovers_law_parameters(name):
    law = contactlaws.get_law("mgs2024", name, below_limit="ignore")
    base = "KC" if name == "LJ" else "LJ"   # start from another set
    r = calibrate_mgs2024(law_grid(law), base=base, psi2_range=(0.29, 0.6))
    for k, v in PAPER[name].items():
        assert r.values[k] == pytest.approx(v, rel=1e-6), k
    assert float(r.overall_errors.abs_error.max()) < 1e-9
    s1 = r.stages[0].summary()
    assert s1["max_abs_error"] < 1e-10 and s1["fit_range_nm"] == [0.29, 1.0]


def test_two_stage_log_residuals_and_fit_psi1_reference():
    law = contactlaws.get_law("mgs2024", "KC", below_limit="ignore")
    r = calibrate_mgs2024(law_grid(law), psi2_residual="log", psi1_reference="fit", base="LJ")
    for k, v in PAPER["KC"].items():
        assert r.values[k] == pytest.approx(v, rel=1e-5)


def test_generic_fit_recovers_and_flat_point_list():
    law = contactlaws.get_law("mgs2024", "Lebedeva", below_limit="ignore")
    ds = law_grid(law).stack(point=("g_n", "g_a", "g_z")).reset_index("point")
    r = fit_law("mgs2024", ds, fields=("p01", "g01", "p02", "g02"), base="LJ", gn_range=(0.29, 0.8),
               starts="registered")
    for k, v in PAPER["Lebedeva"].items():
        assert r.values[k] == pytest.approx(v, rel=1e-6)
    assert r.fitted_fields == ("p01", "g01", "p02", "g02")


class _ExpLaw(contactlaws.ContactLaw):
    """A third-party law with other parameters: Psi = -w exp(-(g_n - d)^2 / s^2) + c PsiT(g)."""

    description = "test law"

    def _evaluate(self, gap, order, fields):
        from contactlaws_paper.law import registry_potential

        P = self.parameters
        gn = gap[..., 0]
        x = (gn - P.d) / P.s
        g1 = np.exp(-x * x)
        e2 = P.c * np.exp(-gn / 0.03)
        T, tbar, dtbar = registry_potential(gap[..., 1], gap[..., 2], 3 * A, math.sqrt(3) * A, max(order, 1))
        e = -P.w * g1 + e2 * T
        if order == 0:
            return contactlaws.LawEvaluation(0, e)
        t = np.empty(gap.shape)
        t[..., 0] = -2 * P.w * x / P.s * g1 + e2 / 0.03 * T
        t[..., 1:] = e2[..., None] * tbar
        if order == 1:
            return contactlaws.LawEvaluation(1, e, t)
        k = np.empty(gap.shape + (3,))
        k[..., 0, 0] = -2 * P.w / P.s**2 * g1 * (1 - 2 * x * x) - e2 / 0.03**2 * T
        k[..., 0, 1:] = k[..., 1:, 0] = -(e2 / 0.03)[..., None] * tbar
        k[..., 1:, 1:] = e2[..., None, None] * dtbar
        return contactlaws.LawEvaluation(2, e, t, k)


class _ExpParams(contactlaws.LawParameters):
    w: contactlaws.PositiveFinite = contactlaws.quantity("nN/nm", "well depth")
    d: contactlaws.PositiveFinite = contactlaws.quantity("nm", "well position")
    s: contactlaws.PositiveFinite = contactlaws.quantity("nm", "well width")
    c: contactlaws.Finite = contactlaws.quantity("nN/nm", "corrugation amplitude", default=0.0)


@pytest.fixture
def third_party_law():
    reg = contactlaws.Registry()
    reg.add_law(contactlaws.LawSpec("explaw", _ExpLaw, _ExpParams, "test"), plugin="test", strict=True)
    old = contactlaws.registry()
    contactlaws.reset_registry(reg)
    yield "explaw"
    contactlaws.reset_registry(old)


def test_generic_fit_of_a_third_party_law(third_party_law):
    truth = dict(w=0.3, d=0.34, s=0.08, c=2.0e3)
    law = _ExpLaw(_ExpParams(**truth), below_limit="ignore")
    ds = law_grid(law)
    r = fit_law("explaw", ds, base=dict(w=0.2, d=0.35, s=0.1, c=1.0e3))
    for k, v in truth.items():
        assert r.values[k] == pytest.approx(v, rel=1e-6), k
    r.register("fitted-test")
    assert "fitted-test" in contactlaws.available_parameter_sets("explaw")
    again = contactlaws.get_law("explaw", "fitted-test", below_limit="ignore")
    assert again.parameters.w == pytest.approx(0.3)
    # fit only some fields, keep the others
    r2 = fit_law("explaw", ds, fields=["w", "d"], base=dict(w=0.2, d=0.35, s=0.08, c=2.0e3))
    assert r2.values["s"] == 0.08 and r2.values["w"] == pytest.approx(0.3, rel=1e-8)
    with pytest.raises(CalibrationError, match="not in the parameter model"):
        fit_law("explaw", ds, fields=["p01"], base=truth)


def test_bad_input_is_named():
    law = contactlaws.get_law("mgs2024", "LJ", below_limit="ignore")
    ds = law_grid(law)
    with pytest.raises(CalibrationError, match="psi1_range"):
        calibrate_mgs2024(ds, psi1_range=(0.5, 0.3))
    with pytest.raises(CalibrationError, match="PsiT = 0"):
        calibrate_mgs2024(ds.isel(g_z=[0]))
    with pytest.raises(CalibrationError, match="psi2_residual"):
        calibrate_mgs2024(ds, psi2_residual="squared")
    with pytest.raises(CalibrationError, match="no variable"):
        energy_data(ds.rename(energy="psi"))
    with pytest.raises(CalibrationError, match="units"):
        energy_data(ds.assign(energy=ds.energy.assign_attrs(units="eV")))
    with pytest.raises(CalibrationError, match=r"shape \(N, 4\)"):
        energy_data(np.zeros((3, 3)))
    with pytest.raises(CalibrationError, match="does not exist"):
        energy_data("no/such/file.nc")


# -- the committed LAMMPS datasets ------------------------------------------------------
FILES = ["flat_LJ.nc", "flat_LJ_cut3sigma_shift.nc", "flat_LJ_airebo.nc", "flat_KC.nc", "flat_Lebedeva.nc"]


@pytest.mark.parametrize("fname", FILES)
def test_committed_dataset_schema_and_settings(fname):
    ds = archive.read(DATA / fname)
    archive.validate(ds)
    assert ds.attrs["fidelity"] == "atomistic"
    for key in ("pair_style", "cutoff_angstrom", "box_nm", "potential_files", "lammps_commands", "a_cc_nm"):
        assert key in ds.attrs, key
    files = json.loads(ds.attrs["potential_files"])
    for name, entry in files.items():
        if entry["text"].startswith("(shipped"):
            continue
        assert hashlib.sha256(entry["text"].encode()).hexdigest() == entry["sha256"]
    if "KC" in fname:
        assert "21.84" in files["CC.KC-full.paper"]["text"] and "tap_flag 0" in ds.attrs["potential_note"]
    if "Lebedeva" in fname:
        assert "35.883" in files["CC.Lebedeva.paper"]["text"] and "29.5" not in files["CC.Lebedeva.paper"]["text"]


@pytest.mark.parametrize("fname", FILES)
def test_committed_dataset_physics(fname):
    """Symmetry zeros of the tangential traction, Psi_T structure, traction = -dPsi/dg_n."""
    ds = archive.read(DATA / fname)
    t = ds.traction
    ja = {k: int(np.argmin(np.abs(ds.g_a.values - f * A))) for k, f in (("AA", 0), ("AB", 1), ("SP", 1.5))}
    scale = float(np.abs(t.sel(component="a")).max())
    # t_z vanishes on g_z = 0 and g_z = l_z/2 (mirror lines); t_a vanishes at AA and SP
    assert float(np.abs(t.sel(component="z").isel(g_z=[0, 2])).max()) < 1e-6 * scale + 1e-9
    assert float(np.abs(t.sel(component="a").isel(g_a=[ja["AA"], ja["SP"]], g_z=0)).max()) < 1e-6 * scale + 1e-9
    # energy conservation: p = -dPsi/dg_n (5-point differences on the uniform 0.005 nm part of the grid)
    gn = ds.g_n.values
    h = 0.005
    assert np.allclose(np.diff(gn[:35]), h)
    e = ds.energy.values
    fd = -(-e[4:35] + 8 * e[3:34] - 8 * e[1:32] + e[0:31]) / (12 * h)
    p = t.sel(component="n").values[2:33]
    assert np.max(np.abs(fd - p)) < 2e-3 * np.max(np.abs(p))
    # Psi_flat - Psi_1 is close to Psi_2 PsiT: AA/AB ratio -2, SP/AB 2/3 (Eq. e:Psit), near contact
    i = int(np.argmin(np.abs(gn - 0.34)))
    T0 = e[i, 3, 1]
    rAA = (e[i, ja["AA"], 0] - T0) / (e[i, ja["AB"], 0] - T0)
    rSP = (e[i, ja["SP"], 0] - T0) / (e[i, ja["AB"], 0] - T0)
    assert rAA == pytest.approx(-2.0, rel=0.2)
    assert rSP == pytest.approx(2.0 / 3.0, rel=0.2)


TOL = {"p01": 0.05, "g01": 0.015, "p02": 0.25, "g02": 0.03}


def test_committed_LJ_fit_lands_near_table_fitting_param():
    r = calibrate_mgs2024(DATA / "flat_LJ.nc")
    for k, tol in TOL.items():
        assert r.values[k] == pytest.approx(PAPER["LJ"][k], rel=tol), k
    # Psi_2 itself (p02 and g02 are strongly correlated) within 10 % near contact
    paper = contactlaws.get_law("mgs2024", "LJ")
    ours = r.law_instance()
    for gn in (0.31, 0.3366, 0.36):
        assert ours.psi2(np.array(gn))[0] == pytest.approx(paper.psi2(np.array(gn))[0], rel=0.10)
    # Fig. 5: |Psi_1 error| below the paper's 3e-2 N/m over the fit range
    assert r.stages[0].summary()["max_abs_error"] < 3e-2
    assert r.data_source.endswith("flat_LJ.nc") and r.data_sha256.startswith("file:")


@pytest.mark.parametrize("name", ["KC", "Lebedeva"])
def test_committed_KC_Lebedeva_fits(name):
    """Rigid scans with the paper's constants: Psi_2 (g02) near the table, Psi_1 shifted outwards."""
    r = calibrate_mgs2024(DATA / f"flat_{name}.nc", base=name)
    P = PAPER[name]
    assert r.values["g02"] == pytest.approx(P["g02"], rel=0.05)
    assert r.values["g01"] == pytest.approx(P["g01"], rel=0.015)
    assert r.values["g01"] > P["g01"]     # documented in docs/calibration.md
    assert r.values["p01"] == pytest.approx(P["p01"], rel=0.25)


def test_register_and_toml_roundtrip(tmp_path):
    r = calibrate_mgs2024(DATA / "flat_LJ.nc")
    name = "test-LJ-rigid"
    if name not in contactlaws.available_parameter_sets("mgs2024"):
        r.register(name)
    law = contactlaws.get_law("mgs2024", name)
    assert law.parameters.p01 == pytest.approx(r.values["p01"])
    assert "flat_LJ.nc" in contactlaws.registry().parameter_set("mgs2024", name).source
    path = r.write_toml(tmp_path / "fit.toml", "rigid-LJ")
    spec = contactlaws.load_parameter_file(path)
    assert spec.law == "mgs2024" and spec.values["g02"] == pytest.approx(r.values["g02"], rel=1e-15)
    assert "sha256" in spec.source
    law2 = contactlaws.get_law("mgs2024", str(path))
    assert law2.parameters.g01 == pytest.approx(r.values["g01"])


def test_fit_range_sensitivity_dataset():
    ds = fit_range_sensitivity(DATA / "flat_LJ.nc")
    archive.validate(ds)
    assert ds.sizes["psi1_case"] == 4 and ds.sizes["psi2_case"] == 4
    assert float(ds.g01.max() - ds.g01.min()) < 2e-3       # g01 robust to the range
    assert float(ds.g02.max() / ds.g02.min()) < 1.1


def test_stacking_summary_of_the_paper_law_reproduces_table_pot_comp_separations():
    s = stacking_summary(contactlaws.get_law("mgs2024", "LJ"))
    assert s["d0_AB"] == pytest.approx(0.3366, abs=2e-4)
    assert s["d0_AA"] == pytest.approx(0.3394, abs=2e-4)
    assert s["d0_SP"] == pytest.approx(0.3370, abs=2e-4)


def test_LJ_inside_AIREBO_reproduces_the_paper_LJ_row():
    """The paper's REBO+LJ (AIREBO, LJ cut at 3 sigma) with a Psi_1 range from 0.32 nm gives the
    LJ row of Table fitting_param to < 1 % (p01, g01, g02) and 4 % (p02)."""
    r = calibrate_mgs2024(DATA / "flat_LJ_airebo.nc", psi1_range=(0.32, 1.0))
    P = PAPER["LJ"]
    assert r.values["p01"] == pytest.approx(P["p01"], rel=0.02)
    assert r.values["g01"] == pytest.approx(P["g01"], rel=0.003)
    assert r.values["p02"] == pytest.approx(P["p02"], rel=0.08)
    assert r.values["g02"] == pytest.approx(P["g02"], rel=0.01)
