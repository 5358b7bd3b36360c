"""The shell FE fidelity at the extremes (coarse meshes; slow: run in CI with -m slow).

Each run converges to a finite, consistent result or stops with a clear message.
"""
import warnings

import numpy as np

from contactlaws import archive
import pytest

from cntstudies import fidelity
from cntstudies import ladder
from contactlaws.interface import GapError
from cntstudies.scene import Scene

pytestmark = pytest.mark.slow
COARSE = {"n_axial": 4, "n_circ": 16, "degree": 3}


def _scene(inner, outer, radii="unrelaxed", **kw):
    data = {"name": "fe-extreme", "tubes": {"inner": inner, "outer": outer, "radii": radii}, "fe": COARSE}
    data.update(kw)
    return Scene.from_dict(data)


def test_high_curvature_converges_with_the_rigid_period():
    # the period to 1e-6 needs equilibria to a tight Newton tolerance: the fidelity's default follows
    # fe.tolerance (rtol 5e-5, which moves this force by 2e-5 of itself)
    sc = _scene([9, 0], [18, 0], loading={"steps": 6}, fe={**COARSE, "options": {"newton": {"rtol": 1e-9}}})
    ds = fidelity.run(sc, "fe")
    P = ds.pullout_force.values
    assert np.all(np.isfinite(P)) and np.abs(P).max() > 0.1
    assert abs(P[3]) < 1e-8 * np.abs(P).max()          # u = l_a / 2: a zero of the l_a/2-periodic force
    np.testing.assert_allclose(P[1], P[4], rtol=1e-6)  # and the period l_a / 2
    assert int(ds.newton_iterations.max()) <= 6


def test_many_small_and_a_few_large_load_steps_agree():
    """To the convergence noise the runs record (force_resolution: the largest final residual, 2e-4 nN here,
    5e-5 of the amplitude) at the fidelity's default Newton tolerance, and to 1e-6 nN at a tight one (where
    the kept tangent switches itself off)."""
    small = fidelity.run(_scene([26, 0], [35, 0], loading={"steps": 20, "stop": 0.2095}), "fe")
    large = fidelity.run(_scene([26, 0], [35, 0], loading={"steps": 2, "stop": 0.2095}), "fe")
    noise = max(small.attrs["force_resolution"], large.attrs["force_resolution"])
    assert 0 < noise < 1e-3
    np.testing.assert_allclose(large.pullout_force.values, small.pullout_force.values[::10], atol=noise)
    tight = {**COARSE, "options": {"newton": {"rtol": 1e-9}}}
    small = fidelity.run(_scene([26, 0], [35, 0], loading={"steps": 20, "stop": 0.2095}, fe=tight), "fe")
    large = fidelity.run(_scene([26, 0], [35, 0], loading={"steps": 2, "stop": 0.2095}, fe=tight), "fe")
    np.testing.assert_allclose(large.pullout_force.values, small.pullout_force.values[::10], atol=1e-6)


def test_compressed_walls_warn_or_refuse():
    radii = [1.07, 1.3479]          # master r_in 1.07 nm: initial gap 0.278 nm < 0.29 nm
    with pytest.warns(fidelity.FidelityWarning, match="below 0.29 nm"):
        ds = fidelity.run(_scene([26, 0], [35, 0], radii, loading={"steps": 2}), "fe")
    assert "not conservative" in archive.list_of(ds, "warnings")[0]
    with pytest.raises(GapError, match="below 0.29 nm"):
        fidelity.run(_scene([26, 0], [35, 0], radii, loading={"steps": 2}, law={"below_limit": "error"}), "fe")


def test_fe_of_a_flat_scene_is_refused_clearly():
    sc = Scene.from_dict({"name": "flat", "bilayer": {}, "loading": {"mode": "slide", "steps": 2}})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = ladder.compare(sc, ["analytical", "fe"])
    assert ds.status.sel(fidelity="fe").item().startswith("failed: FidelityUnavailable")


def test_fe_field_map_figure(tmp_path):
    pytest.importorskip("matplotlib")
    from cntstudies.cli import main

    out = tmp_path / "femap.png"
    assert main(["figure", "femap", "--case", "1", "--field", "t1", "--step", "1", "-o", str(out)]) == 0
    assert out.stat().st_size > 10_000
