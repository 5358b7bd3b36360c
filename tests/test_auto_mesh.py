"""The automatic mesh ladder's logic (``fidelity.run_auto_mesh``) on synthetic engines whose error per
level is known, so that the estimate, the choice and the warnings can be checked exactly (issue 15)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from contactlaws import fidelity
from contactlaws.scene import Scene

SCENE = Scene.paper_case(1).with_changes(fe={"periodic": True}, loading={"steps": 8})


def _fake_engine(amplitude, errors, resolution=0.0):
    """A fixed-mesh runner: the curve ``(amplitude + errors[level]) sin(2 pi u / l)`` on the
    ladder's level, identified from the scene's mesh; records every call."""
    calls = []
    levels = [fidelity.auto_mesh_level(SCENE, "fe-both", k) for k in range(len(errors))]

    def run(scene):
        mesh = scene.fe.fixed_mesh()
        level = levels.index(mesh)
        opts = scene.fe.options.get("loading")
        u = np.asarray(opts["values"], float) if opts else scene.path_values()
        phase = 2 * math.pi * u / scene.tubes.pair.axial_period
        y = (amplitude + errors[level]) * np.sin(phase)
        calls.append((level, "probe" if opts else "full"))
        var, out = scene.loading.variable, scene.loading.output
        return xr.Dataset({out: ((var,), y)}, coords={var: u},
                          attrs={"size": 100 * 4 ** level, "force_resolution": resolution,
                                 "simplifications": json.dumps([])})
    return run, calls


def _run(monkeypatch, engine):
    monkeypatch.setattr(fidelity, "_run_fe_both_fixed", engine)
    return fidelity.run_auto_mesh(SCENE, "fe-both")


def test_the_first_level_that_meets_the_tolerance_is_chosen_with_the_first_order_estimate(monkeypatch):
    amp = 4.0
    errors = [0.1, 0.025, 0.01, 0.004, 0.0016]          # the difference 0 -> 1 fails, 1 -> 2 passes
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
    assert sel["error_estimate"] <= SCENE.fe.tolerance * float(ds.attrs["mesh_error_estimate"] / sel["relative_error_estimate"])
    assert ds.attrs["mesh_tolerance_met"] == 1


def test_an_unmet_tolerance_stops_at_the_finest_level_and_warns(monkeypatch):
    errors = [0.5 * 0.8 ** k for k in range(fidelity.AUTO_MESH_MAX_LEVEL + 1)]   # slow convergence
    engine, calls = _fake_engine(2.0, errors)
    with pytest.warns(fidelity.MeshToleranceWarning, match="finest ladder level"):
        ds = _run(monkeypatch, engine)
    sel = json.loads(ds.attrs["mesh_selection"])
    assert not sel["met"] and sel["level"] == fidelity.AUTO_MESH_MAX_LEVEL - 1
    assert calls[-1] == (fidelity.AUTO_MESH_MAX_LEVEL, "probe")
    assert [lv["rate"] for lv in sel["levels"] if lv["path"] == "probe"][1:] == pytest.approx(
        [0.75] * (fidelity.AUTO_MESH_MAX_LEVEL - 1))                  # 0.8 observed, clamped to 0.75
    assert ds.attrs["mesh_tolerance_met"] == 0


def test_a_zero_curve_is_accepted_within_its_convergence_noise(monkeypatch):
    noise = [3e-8, 6e-8, 2e-8, 7e-8, 4e-8]
    engine, calls = _fake_engine(0.0, noise, resolution=1e-8)        # amplitude and differences < 10 x noise
    ds = _run(monkeypatch, engine)
    sel = json.loads(ds.attrs["mesh_selection"])
    assert sel["met"] and sel["level"] == 0 and calls == [(0, "full"), (1, "probe")]
    engine, calls = _fake_engine(0.0, noise, resolution=0.0)         # without a noise record: round-off floor only
    with pytest.warns(fidelity.MeshToleranceWarning):
        _run(monkeypatch, engine)
    assert len(calls) > 2
