"""Property-based checks (hypothesis) over law inputs and scene files (issue 12): every input gives either a
clear error that names what is wrong, or a finite result that is the same whichever rigid fidelity computes
it. ``derandomize=True``: the same examples on every machine (CI is reproducible); a wider search is a
change of ``max_examples`` or of that flag."""
from __future__ import annotations

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings                                      # noqa: E402
from hypothesis import strategies as st                                      # noqa: E402

import contactlaws                                                           # noqa: E402
from contactlaws import GapError, LawOutputError                             # noqa: E402
from contactlaws.interface import TangentialRangeWarning                     # noqa: E402
from cntstudies.scene import Scene, SceneError                              # noqa: E402

LAW = contactlaws.get_law("mgs2024", "LJ", variants=("curvature",), below_limit="ignore")
FIELDS = {"mean_curvature": 0.1, "gaussian_curvature": 0.0, "reference_gap": 0.34}
special = st.sampled_from([0.0, -0.0, 1e-300, -1e-12, 1e300, float("nan"), float("inf"), -float("inf")])
number = st.one_of(st.floats(-1e4, 1e4, allow_nan=False), special)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(gaps=st.lists(st.tuples(number, number, number), min_size=1, max_size=6),
       field=st.sampled_from(sorted(FIELDS)), value=number, order=st.sampled_from([0, 1, 2]))
def test_a_law_gives_a_named_error_or_a_finite_result(gaps, field, value, order):
    import warnings

    g = np.array(gaps, float)
    fields = {**FIELDS, field: value}
    try:
        with warnings.catch_warnings():            # as in a run: floating-point overflow warns, then the law's
            warnings.simplefilter("ignore", RuntimeWarning)     # output check refuses the non-finite result
            warnings.simplefilter("ignore", TangentialRangeWarning)            # expected beyond 1e4 nm
            ev = LAW.evaluate(g, order, **fields)
    except (GapError, LawOutputError) as exc:
        msg = str(exc)
        assert "gap" in msg or field in msg or "curvature" in msg, msg
        return
    assert np.all(np.isfinite(ev.energy)) and ev.energy.shape == (len(g),)
    if order >= 1:
        assert np.all(np.isfinite(ev.traction)) and ev.traction.shape == (len(g), 3)
    if order >= 2:
        assert np.all(np.isfinite(ev.tangent)) and ev.tangent.shape == (len(g), 3, 3)


chirality = st.one_of(st.tuples(st.integers(4, 40), st.just(0)),                 # zigzag
                      st.integers(3, 25).map(lambda n: (n, n)),                   # armchair
                      st.tuples(st.integers(-2, 40), st.integers(-2, 40)))        # anything


@settings(max_examples=60, deadline=None, derandomize=True)
@given(inner=chirality, outer=chirality, steps=st.integers(-3, 12),
       mode=st.sampled_from(["pullout", "twist", "slide", "PULLOUT", ""]),
       length=st.one_of(st.none(), st.floats(-5, 30, allow_nan=False)), slave=st.sampled_from(["inner", "outer", "x"]))
def test_a_scene_is_refused_naming_its_field_or_agrees_across_rigid_fidelities(inner, outer, steps, mode, length,
                                                                                 slave):
    data = {"name": "p", "tubes": {"inner": list(inner), "outer": list(outer)},
            "loading": {"mode": mode, "steps": steps}, "fe": {"slave": slave}}
    if length is not None:
        data["tubes"]["length"] = length
    try:
        scene = Scene.from_dict(data)
        scene.path_values()
    except (SceneError, ValueError) as exc:
        msg = str(exc)
        assert any(k in msg for k in ("tubes", "loading", "fe", "inner", "outer", "length", "steps", "mode",
                                      "slave", "chiral")), msg
        return
    if scene.loading.mode != "slide":
        _analytical_equals_rigid(scene)


pair = st.one_of(st.tuples(st.integers(5, 25), st.integers(7, 11)).map(lambda t: ((t[0], 0), (t[0] + t[1], 0))),
                 st.tuples(st.integers(4, 15), st.integers(4, 7)).map(lambda t: ((t[0], t[0]), (t[0] + t[1],) * 2)))


@settings(max_examples=25, deadline=None, derandomize=True)
@given(tubes=pair, steps=st.integers(2, 8), mode=st.sampled_from(["pullout", "twist"]),
       slave=st.sampled_from(["inner", "outer"]))
def test_valid_pairs_agree_across_rigid_fidelities(tubes, steps, mode, slave):
    scene = Scene.from_dict({"name": "q", "tubes": {"inner": list(tubes[0]), "outer": list(tubes[1])},
                             "loading": {"mode": mode, "steps": steps}, "fe": {"slave": slave}})
    _analytical_equals_rigid(scene)


def _analytical_equals_rigid(scene):
    import warnings

    with warnings.catch_warnings():          # tight random pairs warn (below the conservative gap): expected
        warnings.simplefilter("ignore", UserWarning)
        _compare_rigid(scene)


def _compare_rigid(scene):
    from cntstudies import fidelity

    try:
        a = fidelity.run(scene, "analytical", trace_memory=False)
    except (fidelity.FidelityUnavailable, ValueError) as exc:       # a clear refusal (e.g. misaligned lattices)
        assert str(exc)
        with pytest.raises((fidelity.FidelityUnavailable, ValueError)):
            fidelity.run(scene, "rigid", trace_memory=False)
        return
    r = fidelity.run(scene, "rigid", trace_memory=False)
    hypothesis.event("compared analytical and rigid")
    out = scene.loading.output
    ya, yr = a[out].values, r[out].values
    assert np.all(np.isfinite(ya)) and np.all(np.isfinite(yr))
    # relative to the curve, with a floor for curves that vanish by symmetry (armchair pull-out), where the
    # quadrature leaves round-off (5.6e-11 nN seen for (3,3)@(4,4)) and the closed form gives exactly 0
    scale = float(np.abs(ya).max())
    assert np.abs(ya - yr).max() <= 2e-3 * scale + 1e-8
