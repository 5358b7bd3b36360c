"""Numerical soundness of the rigid fidelities at the extremes (issue: fidelity ladder).

Each scene either gives a finite, consistent result (both slave choices agree,
closed form equals quadrature, the force is periodic) or stops with a clear
message; none gives NaN silently.
"""
import warnings

import numpy as np

from contactlaws import archive
import pytest

from cntstudies import fidelity
from contactlaws.interface import GapError
from cntstudies.scene import Scene


def _scene(inner, outer, **kw):
    data = {"name": "s", "tubes": {"inner": inner, "outer": outer}}
    data.update(kw)
    return Scene.from_dict(data)


EXTREMES = {
    "high curvature (9,0)@(18,0)": _scene([9, 0], [18, 0]),
    "chiral angle near 0: (20,1)@(40,2)": _scene([20, 1], [40, 2], tubes={"inner": [20, 1], "outer": [40, 2]}),
    "chiral angle near 30 deg: (16,15)@(32,30)": _scene([16, 15], [32, 30]),
    "very large gap (10,0)@(60,0)": _scene([10, 0], [60, 0]),
    "long tube, 1 um": _scene([26, 0], [35, 0], tubes={"inner": [26, 0], "outer": [35, 0], "length": 1000.0}),
    "long sliding path, 40 periods": _scene([26, 0], [35, 0], loading={"stop": 40 * 0.4191, "steps": 400}),
    "many small steps": _scene([26, 0], [35, 0], loading={"stop": 0.01, "steps": 2000}),
    "a few large steps": _scene([26, 0], [35, 0], loading={"stop": 4.191, "steps": 3}),
    "twist through several turns": _scene([15, 15], [20, 20], loading={"mode": "twist", "stop": 20.0, "steps": 40}),
    "KC law": _scene([26, 0], [35, 0], law={"parameters": "KC"}),
    "Lebedeva law": _scene([26, 0], [35, 0], law={"parameters": "Lebedeva"}),
    "multishell law": _scene([15, 15], [20, 20], law={"name": "multishell", "parameters": "KC-scan-K5"}),
}


#: scenes whose rigid force (or moment) vanishes: by the lattice symmetry (the paper's Cases 2-3 argument) or,
#: for the 1.9 nm gap, because the corrugation decays exponentially with the gap (Eq. Psif)
ZERO_BY_SYMMETRY = {"chiral angle near 0: (20,1)@(40,2)", "chiral angle near 30 deg: (16,15)@(32,30)",
                    "very large gap (10,0)@(60,0)", "twist through several turns"}


@pytest.mark.parametrize("name", list(EXTREMES))
def test_rigid_fidelities_are_finite_and_consistent(name):
    scene = EXTREMES[name]
    out = scene.loading.output
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # no hidden warning either
        a = fidelity.run(scene, "analytical")
        r = fidelity.run(scene, "rigid")
        r_in = fidelity.run(scene.with_changes(rigid={"slave": "inner"}), "rigid")
    for ds in (a, r, r_in):
        assert np.all(np.isfinite(ds[out].values))
        assert archive.list_of(ds, "warnings") == []
    # the interaction energy is non-zero in every scene: the consistency check is never zero against zero
    E = r["interaction_energy"].values
    assert np.abs(E).min() > 1e-3
    np.testing.assert_allclose(a["interaction_energy"].values, E, rtol=1e-9)
    if name in ZERO_BY_SYMMETRY:
        # zero to round-off of the energy, stated as such
        assert np.abs(r[out].values).max() <= 1e-12 * np.abs(E).max()
        assert np.abs(a[out].values).max() <= 1e-12 * np.abs(E).max()
        return
    amp = float(np.ptp(r[out].values))
    assert amp > 1e-3                                   # a real curve is being compared
    np.testing.assert_allclose(a[out].values, r[out].values, atol=1e-9 * amp)
    np.testing.assert_allclose(r_in[out].values, r[out].values, atol=1e-9 * amp)


def test_compressed_walls_warn_and_the_warning_is_recorded():
    # r_out - r_in = 0.28 nm < 0.29 nm: outside the conservative range (Sec. model_limit)
    scene = _scene([26, 0], [35, 0], tubes={"inner": [26, 0], "outer": [35, 0], "radii": [1.0013, 1.2813]})
    with pytest.warns(fidelity.FidelityWarning, match="below 0.29 nm"):
        ds = fidelity.run(scene, "rigid")
    assert "not conservative" in archive.list_of(ds, "warnings")[0]
    assert np.all(np.isfinite(ds.pullout_force.values))


def test_compressed_walls_can_be_refused():
    scene = _scene([26, 0], [35, 0], tubes={"inner": [26, 0], "outer": [35, 0], "radii": [1.0013, 1.2813]},
                   law={"below_limit": "error"})
    with pytest.raises(GapError, match="below 0.29 nm"):
        fidelity.run(scene, "rigid")


def test_long_path_force_is_periodic():
    ds = fidelity.run(EXTREMES["long sliding path, 40 periods"], "rigid")
    P = ds.pullout_force.values
    np.testing.assert_allclose(P[:200], P[200:400], atol=1e-12)    # 20 unit cells later: the same forces


def test_interpenetrating_walls_stop_with_a_clear_message():
    with pytest.raises(Exception, match="must exceed"):
        _scene([26, 0], [35, 0], tubes={"inner": [26, 0], "outer": [35, 0], "radii": [1.3, 1.2]})
