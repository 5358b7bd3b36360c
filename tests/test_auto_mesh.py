"""The automatic mesh ladder's logic (``fidelity.run_auto_mesh``) on synthetic engines whose error per
level is known, so that the estimate, the choice and the warnings can be checked exactly (issue 15)."""
from __future__ import annotations

import json
import math
import warnings

import numpy as np

from contactlaws import archive
import pytest
import xarray as xr

from cntstudies import fidelity
from cntstudies.scene import Scene

SCENE = Scene.paper_case(1).with_changes(fe={"periodic": True}, loading={"steps": 8})


def _fake_engine(amplitude, errors, resolution=0.0, probe_resolution=None, fidelity_name="fe-both", scene=None):
    """A fixed-mesh runner: the curve ``amplitude sin(phase) + errors[level] (1 + sin(phase)) / 2`` (the error
    sits at the curve's maximum, none at its minimum) on the ladder's level, identified from the scene's
    mesh; records every call. ``resolution`` (None: not recorded) is the full runs' and, unless
    ``probe_resolution`` is given, the probes' ``force_resolution``."""
    calls = []
    levels = [fidelity.auto_mesh_level(scene or SCENE, fidelity_name, k) for k in range(len(errors))]

    def run(scene):
        mesh = scene.fe.fixed_mesh()
        level = levels.index(mesh)
        opts = scene.fe.options.get("loading")
        if opts:                                   # a probe: the scene's mode, values only, no fields
            assert opts["kind"] == scene.loading.mode and not scene.outputs.fields
        u = np.asarray(opts["values"], float) if opts else scene.path_values()
        phase = 2 * math.pi * u / scene.tubes.pair.axial_period
        y = amplitude * np.sin(phase) + errors[level] * 0.5 * (1 + np.sin(phase))
        calls.append((level, "probe" if opts else "full"))
        var, out = scene.loading.variable, scene.loading.output
        res = probe_resolution if (opts and probe_resolution is not None) else resolution
        attrs = {"size": 100 * 4 ** level}
        if res is not None:
            attrs["force_resolution"] = res
        return archive.with_list(xr.Dataset({out: ((var,), y)}, coords={var: u}, attrs=attrs), "simplifications",
                                 ["engine"], dim="simplification", long_name="simplifications")
    return run, calls


def _run(monkeypatch, engine):
    monkeypatch.setattr(fidelity, "_run_fe_both_fixed", engine)
    return fidelity.run_auto_mesh(SCENE, "fe-both")


def test_the_first_level_that_meets_the_tolerance_is_chosen_with_the_first_order_estimate(monkeypatch):
    amp = 4.0
    errors = [0.1, 0.025, 0.01, 0.004, 0.0016]          # the difference 0 -> 1 fails, 1 -> 2 passes
    amp0 = amp
    engine, calls = _fake_engine(amp / 2, errors)
    ds = _run(monkeypatch, engine)
    sel = json.loads(ds.attrs["mesh_selection"])
    assert sel["met"] and sel["level"] == 1 and sel["chosen"] == fidelity.auto_mesh_level(SCENE, "fe-both", 1)
    assert calls == [(0, "full"), (1, "probe"), (1, "full"), (2, "probe")]
    probes = [lv for lv in sel["levels"] if lv["path"] == "probe"]
    d0, d1 = probes[0]["difference"], probes[1]["difference"]
    assert d0 == pytest.approx(errors[0] - errors[1], rel=1e-9)        # at the curve extremes sin = +-1
    rate = d1 / d0                                                     # observed, inside the clamp
    assert 0.1 < rate < 0.75 and probes[1]["rate"] == pytest.approx(rate, rel=1e-12)
    assert sel["error_estimate"] == pytest.approx(d1 / (1 - rate), rel=1e-12)
    amp = float(ds.pullout_force.max() - ds.pullout_force.min())
    assert sel["relative_error_estimate"] == pytest.approx(sel["error_estimate"] / amp, rel=1e-12)
    assert sel["error_estimate"] <= SCENE.fe.tolerance * amp and ds.attrs["mesh_tolerance_met"] == 1
    # what was chosen and why, recorded
    assert sel["mode"] == "auto" and sel["tolerance"] == SCENE.fe.tolerance and sel["reason"].startswith("level 1 ")
    assert not sel["zero_curve"] and "<= tolerance" in sel["reason"]
    assert [(lv["level"], lv["path"]) for lv in sel["levels"]] == [(0, "full"), (1, "probe"), (1, "full"), (2, "probe")]
    for lv in sel["levels"]:
        assert lv["mesh"] == fidelity.auto_mesh_level(SCENE, "fe-both", lv["level"])
        assert lv["dofs"] == 100 * 4 ** lv["level"] and 0 <= lv["wall_time_s"] < 60
        if lv["path"] == "full":
            assert lv["amplitude"] == pytest.approx(amp0 + errors[lv["level"]], rel=1e-9)
        else:
            assert len(lv["load_values"]) == 2 and lv["difference"] > 0
    assert archive.list_of(ds, "simplifications") == ["engine", f"mesh chosen automatically: {sel['reason']}"]


def test_an_unmet_tolerance_stops_at_the_finest_level_and_warns(monkeypatch):
    errors = [0.5, 0.3, 0.2, 0.14, 0.09]                   # slow convergence: differences 0.2, 0.1, 0.06, 0.05
    assert len(errors) == fidelity.AUTO_MESH_MAX_LEVEL + 1
    engine, calls = _fake_engine(0.4, errors)
    with pytest.warns(fidelity.MeshToleranceWarning, match="finest ladder level"):
        ds = _run(monkeypatch, engine)
    sel = json.loads(ds.attrs["mesh_selection"])
    assert not sel["met"] and sel["level"] == fidelity.AUTO_MESH_MAX_LEVEL - 1
    assert calls[-1] == (fidelity.AUTO_MESH_MAX_LEVEL, "probe")
    d = np.array([lv["difference"] for lv in sel["levels"] if lv["path"] == "probe"])
    assert d == pytest.approx(-np.diff(errors), rel=1e-9)
    rates = [lv["rate"] for lv in sel["levels"] if lv["path"] == "probe"]
    assert rates == pytest.approx([0.5] + list(np.clip(d[1:] / d[:-1], 0.1, 0.75)), rel=1e-12)
    assert sel["error_estimate"] == pytest.approx(d[-1] / (1 - rates[-1]), rel=1e-12)
    amp = float(ds.pullout_force.max() - ds.pullout_force.min())
    assert amp < 1 and sel["relative_error_estimate"] == pytest.approx(sel["error_estimate"] / amp, rel=1e-12)
    assert sel["reason"].startswith("finest ladder level") and ds.attrs["mesh_tolerance_met"] == 0


@pytest.mark.parametrize("full,probe", [(1e-8, None), (1e-8, 0.0), (0.0, 1e-8)])
def test_a_zero_curve_is_accepted_within_its_convergence_noise(monkeypatch, full, probe):
    """Floor = 10 x the larger force_resolution of the full run and the probe (either one suffices)."""
    noise = [0.95e-7, 0.5e-7, 2e-8, 7e-8, 4e-8]                       # amplitude 0.95e-7 < 1e-7, difference 4.5e-8
    engine, calls = _fake_engine(0.0, noise, resolution=full, probe_resolution=probe)
    ds = _run(monkeypatch, engine)
    sel = json.loads(ds.attrs["mesh_selection"])
    assert sel["met"] and sel["level"] == 0 and calls == [(0, "full"), (1, "probe")]
    # the reason names the criterion that accepted it: not the relative tolerance, which it does not meet
    assert sel["zero_curve"] and "zero curve within convergence noise" in sel["reason"] and "floor" in sel["reason"]
    assert sel["relative_error_estimate"] > SCENE.fe.tolerance


def test_a_curve_above_its_noise_floor_or_one_that_changes_is_not_a_zero_curve(monkeypatch):
    for noise in ([1.05e-7, 0.6e-7, 2e-8, 7e-8, 4e-8],            # amplitude just above 10 x resolution
                  [1e-8, 2e-7, 1e-8, 3e-7, 1e-8]):                 # small curve, but the probe differs a lot
        engine, calls = _fake_engine(0.0, noise, resolution=1e-8)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", fidelity.MeshToleranceWarning)
            sel = json.loads(_run(monkeypatch, engine).attrs["mesh_selection"])
        assert len(calls) > 2 and (sel["level"] > 0 or not sel["met"])       # not accepted at level 0
    engine, calls = _fake_engine(0.0, [3e-8, 6e-8, 2e-8, 7e-8, 4e-8], resolution=None)   # no record: 1e-9 floor
    with pytest.warns(fidelity.MeshToleranceWarning):
        _run(monkeypatch, engine)
    engine, calls = _fake_engine(0.0, [0.0] * 5, resolution=None)     # exactly zero: accepted, relative error inf
    ds = _run(monkeypatch, engine)
    sel = json.loads(ds.attrs["mesh_selection"])
    assert sel["met"] and sel["level"] == 0 and math.isinf(sel["relative_error_estimate"])


def test_fe_climbs_its_own_ladder_with_its_own_engine(monkeypatch):
    engine, calls = _fake_engine(2.0, [0.0] * 5, fidelity_name="fe")
    monkeypatch.setattr(fidelity, "_run_fe_fixed", engine)
    monkeypatch.setattr(fidelity, "_run_fe_both_fixed", lambda scene: pytest.fail("fe-both engine called for fe"))
    ds = fidelity.run_auto_mesh(SCENE, "fe")
    assert json.loads(ds.attrs["mesh_selection"])["chosen"] == fidelity.auto_mesh_level(SCENE, "fe", 0)


def test_force_resolution_and_cell_scale():
    ds = xr.Dataset({"final_residual": ("u", [1e-9, 3e-9, 2e-9])})
    assert fidelity._force_resolution(ds, 2.0) == pytest.approx(6e-9, rel=1e-12)
    assert fidelity._force_resolution(xr.Dataset(), 2.0) == 0.0
    assert fidelity._cell_scale(Scene.paper_case(1), 2.0) == (1.0, "")             # a finite tube: no scaling
    f, note = fidelity._cell_scale(SCENE, 2.0955)
    assert f == pytest.approx(SCENE.tubes.resolved_length / 2.0955, rel=1e-12) and "periodic cell" in note


def test_walls_interacting_through_their_atoms_take_the_finest_level_their_model_allows(monkeypatch):
    """fe.interaction = "atoms": the ladder stops at AUTO_MESH_MAX_LEVEL_ATOMS (0.2 nm elements) and, the
    tolerance unmet there, takes that level's full curve with a warning that says so; met earlier, it stops
    as for the law."""
    scene = SCENE.with_changes(fe={"interaction": "atoms"})
    cap = fidelity.AUTO_MESH_MAX_LEVEL_ATOMS
    engine, calls = _fake_engine(0.4, [0.5, 0.3, 0.2, 0.14, 0.09], scene=scene)
    monkeypatch.setattr(fidelity, "_run_fe_both_fixed", engine)
    with pytest.warns(fidelity.MeshToleranceWarning, match="finest the walls' model allows"):
        ds = fidelity.run_auto_mesh(scene, "fe-both")
    sel = json.loads(ds.attrs["mesh_selection"])
    assert sel["level"] == cap and sel["finest_allowed"] and not sel["met"]
    assert calls == [(0, "full"), (1, "probe"), (1, "full"), (2, "probe"), (2, "full")]
    assert float(ds.pullout_force.max() - ds.pullout_force.min()) == pytest.approx(0.8 + 0.2, rel=1e-9)
    engine, calls = _fake_engine(2.0, [0.1, 0.025, 0.01, 0.004, 0.0016], scene=scene)
    monkeypatch.setattr(fidelity, "_run_fe_both_fixed", engine)
    sel = json.loads(fidelity.run_auto_mesh(scene, "fe-both").attrs["mesh_selection"])
    assert sel["met"] and sel["level"] == 1 and not sel["finest_allowed"]
