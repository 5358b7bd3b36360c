"""Scenes, the fidelity ladder (compare, auto, cost) and studies (in process and on dask)."""
import json
import math

import numpy as np
import pytest

from contactlaws import archive
from cntstudies import fidelity
from cntstudies import ladder
from cntstudies.scene import Scene, SceneError
from cntstudies.study import combine, run_study

SCENE_TOML = """
name = "case1-pullout"
[tubes]
inner = [26, 0]
outer = [35, 0]
radii = "relaxed"
[law]
parameters = "KC"
[loading]
mode = "pullout"
steps = 12
"""


def test_scene_from_toml_and_defaults(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENE_TOML)
    sc = Scene.from_toml(path)
    assert sc.tubes.resolved_length == pytest.approx(10.0584, abs=1e-4)
    assert sc.tubes.resolved_radii == (1.0036, 1.3466)
    p = sc.path_values()
    assert p.size == 13 and p[-1] == pytest.approx(3 * 0.1397)
    assert sc.law_instance().variants == ("curvature",)           # tubes default to the curved law
    assert Scene.paper_case(2, "twist").path_values()[-1] == pytest.approx(math.radians(6.0))


@pytest.mark.parametrize("data, match", [
    ({"tubes": {"inner": [35, 0], "outer": [26, 0]}}, "wider"),
    ({"tubes": {"inner": [26, 0], "outer": [35, 0], "unit_cells": 3, "length": 2.0}}, "not both"),
    ({"tubes": {"inner": [10, 0], "outer": [19, 0], "radii": "relaxed"}}, "paper cases only"),
    ({"tubes": {"inner": [26, 0], "outer": [35, 0]}, "loading": {"steps": 0}}, "loading.steps"),
    ({"tubes": {"inner": [26, 0], "outer": [35, 0]}, "fe": {"n_circ": 2}}, "fe.n_circ"),
    ({"tubes": {"inner": [26, 0], "outer": [35, 0]}, "colour": "red"}, "colour"),
])
def test_scene_errors_name_the_field(data, match):
    with pytest.raises(SceneError, match=match):
        Scene.from_dict(data)


def test_compare_records_cost_errors_and_failures(monkeypatch):
    def broken(scene):
        raise fidelity.FidelityUnavailable("no engine here")

    import cntstudies.fidelity as mod

    monkeypatch.setattr(mod, "run_broken", broken, raising=False)
    monkeypatch.setitem(mod.RUNNERS, "fe", "cntstudies.fidelity:run_broken")
    sc = Scene.paper_case(1, loading={"steps": 12})
    ds = ladder.compare(sc, ["analytical", "rigid", "fe"], reference="rigid")
    assert list(ds.fidelity.values) == ["analytical", "rigid", "fe"]
    assert ds.status.sel(fidelity="fe").item().startswith("failed: FidelityUnavailable: no engine here")
    assert np.isnan(ds.pullout_force.sel(fidelity="fe")).all()
    assert ds.error_max.sel(fidelity="analytical") < 1e-10            # same physics, two methods
    assert ds.amplitude.sel(fidelity="rigid") > 3.0                   # Case 1 relaxed radii, KC/LJ: nN
    assert (ds.wall_time.sel(fidelity=["analytical", "rigid"]) > 0).all()
    assert (ds.peak_memory.sel(fidelity=["analytical", "rigid"]) > 0).all()
    assert ds.size_kind.sel(fidelity="rigid").item() == "quadrature points"
    simp = archive.list_of(ds, "simplifications", fidelity="rigid")
    assert any("no field output" in s for s in simp)
    archive.validate(ds)


def test_auto_picks_the_coarsest_converged_level(monkeypatch):
    """A fake FE whose output converges like 1/n_circ^2 towards the rigid curve plus a
    deformation part: auto must stop at the first mesh that agrees with its refinement."""
    import cntstudies.fidelity as mod

    def fake_fe(scene):
        ds = mod.run_rigid(scene)
        ds["pullout_force"] = ds["pullout_force"] * (1.1 + 50.0 / scene.fe.n_circ**2)
        ds.attrs["fidelity"] = "fe"
        return ds

    monkeypatch.setattr(mod, "run_fake_fe", fake_fe, raising=False)
    monkeypatch.setitem(mod.RUNNERS, "fe", "cntstudies.fidelity:run_fake_fe")
    sc = Scene.paper_case(1, fe={"n_circ": 8, "n_axial": 4}, loading={"steps": 8})
    best = ladder.auto(sc, 0.005, max_fe_refinements=4)
    trail = json.loads(best.attrs["auto"])
    assert best.attrs["auto_converged"] == 1
    # |P_n - P_2n| = 37.5/n^2 max|P_rigid| (max|P_rigid| ~ 2.09 nN) against 0.005 x amplitude (~4.6 nN):
    # n = 32 gives 0.077 > 0.023, n = 64 gives 0.019 <= 0.023, so 64 is accepted
    assert '"n_circ": 64' in best.attrs["auto_reason"].split(" agrees")[0]
    assert [t["candidate"].split()[0] for t in trail] == ["analytical", "fe", "fe", "fe", "fe", "fe"]
    # when the rigid model already meets the tolerance, the closed form wins
    monkeypatch.setitem(mod.RUNNERS, "fe", "cntstudies.fidelity:run_rigid")
    cheap = ladder.auto(sc, 1e-6)
    assert cheap.attrs["fidelity"] == "analytical" and cheap.attrs["auto_converged"] == 1


def test_isolated_run_measures_a_fresh_process():
    sc = Scene.paper_case(3, loading={"steps": 4})
    ds = fidelity.run(sc, "rigid", isolate=True)
    assert ds.attrs["memory_method"].startswith("peak RSS") and ds.attrs["peak_memory_mib"] > 20


def _study_scenes():
    return [Scene.paper_case(c, loading={"steps": 6}) for c in (1, 2)]


def test_study_in_process_writes_skips_and_records_failures(tmp_path, monkeypatch):
    import cntstudies.fidelity as mod

    def flaky(scene):
        if scene.name.startswith("case2"):
            raise RuntimeError("solver diverged at step 3")
        return mod.run_rigid(scene)

    monkeypatch.setattr(mod, "run_flaky", flaky, raising=False)
    monkeypatch.setitem(mod.RUNNERS, "fe", "cntstudies.fidelity:run_flaky")
    outcomes = run_study(_study_scenes(), ["analytical", "fe"], tmp_path, progress=False)
    assert sorted(o.status for o in outcomes) == ["done", "done", "done", "failed"]
    failed = [o for o in outcomes if o.status == "failed"][0]
    assert failed.scene == "case2-pullout" and "diverged" in failed.error
    assert (tmp_path / "case2-pullout__fe.error.json").exists()
    again = run_study(_study_scenes(), ["analytical", "fe"], tmp_path, progress=False)
    assert sorted(o.status for o in again) == ["failed", "skipped", "skipped", "skipped"]
    ds = combine(tmp_path)
    assert ds.status.sel(scene="case2-pullout", fidelity="fe").item().startswith("failed: RuntimeError")
    assert ds.amplitude.sel(scene="case1-pullout", fidelity="analytical") > 3.0
    assert ds.amplitude.sel(scene="case2-pullout", fidelity="analytical") < 1e-12


def test_study_on_a_local_dask_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    import dask

    # threaded in-process workers: runs in worker threads must not start/stop tracemalloc (process-wide;
    # concurrent start/stop segfaulted CPython 3.11 in 1 of 5 runs); the profiler is not needed either
    with dask.config.set({"distributed.worker.profile.enabled": False}), \
            distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                     dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        outcomes = run_study(_study_scenes(), ["analytical", "rigid"], tmp_path, scheduler=client, progress=False)
    assert sorted(o.status for o in outcomes) == ["done"] * 4
    ds = combine(tmp_path)
    np.testing.assert_allclose(ds.amplitude.sel(fidelity="analytical"), ds.amplitude.sel(fidelity="rigid"), atol=1e-10)
    one = next(iter(sorted(tmp_path.glob("*__rigid.nc"))))
    from contactlaws import archive

    assert archive.read(one).attrs["memory_method"].startswith("not measured (run in a worker thread")


def test_labeled_models_compare_laws_on_one_scene():
    """Models may differ in more than the fidelity: the one-shell multishell law with the
    paper's LJ row equals the paper's law, the registered 3-shell fit does not."""
    sc = Scene.paper_case(2, loading={"steps": 8})
    ms = lambda p: {"law": {"name": "multishell", "parameters": p}}  # noqa: E731
    ds = ladder.compare(sc, {"paper": ("rigid", {}), "K1": ("rigid", ms("LJ-K1")),
                               "K3": ("analytical", ms("LJ-scan-K3"))}, reference="paper")
    assert list(ds.fidelity.values) == ["paper", "K1", "K3"]
    assert float(ds.error_max.sel(fidelity="K1")) < 1e-12
    assert float(ds.amplitude.sel(fidelity="K3")) > 0.1          # the armchair harmonic of shell 2
    with pytest.raises(ValueError, match="unknown fidelity 'nope'"):
        ladder.compare(sc, {"x": ("nope", {})})


def _flat(direction="armchair", **kw):
    data = {"name": "flat", "bilayer": {"direction": direction, "offset": [0.0, 0.0]},
            "loading": {"mode": "slide", "steps": 24}}
    data.update(kw)
    return Scene.from_dict(data)


def test_flat_bilayer_scene_is_the_law_along_the_path():
    import contactlaws as cl

    sc = _flat("armchair")
    ds = fidelity.run(sc, "analytical")
    s = ds.s.values
    law = cl.get_law("mgs2024", "LJ")
    ev = law.evaluate(np.stack([np.full_like(s, 0.3366), s, 0 * s], -1), 1)
    np.testing.assert_allclose(ds.sliding_traction.values, ev.traction[:, 1])
    np.testing.assert_allclose(ds.energy.values, ev.energy)
    assert s[-1] == pytest.approx(2 * 3 * 0.1397)                     # two armchair periods by default
    assert any("no curvature correction" in x for x in archive.list_of(ds, "simplifications"))
    assert ds.attrs["variants"] == ""                                  # a flat scene takes the flat law
    oblique = fidelity.run(_flat(math.pi / 6), "rigid")
    assert np.all(np.isfinite(oblique.sliding_traction.values))


@pytest.mark.parametrize("data, match", [
    ({"bilayer": {}, "tubes": {"inner": [26, 0], "outer": [35, 0]}, "loading": {"mode": "slide"}}, "exactly one"),
    ({"bilayer": {}}, "'slide'"),
    ({"tubes": {"inner": [26, 0], "outer": [35, 0]}, "loading": {"mode": "slide"}}, "bilayer scenes"),
])
def test_scene_geometry_errors(data, match):
    with pytest.raises(SceneError, match=match):
        Scene.from_dict(data)


@pytest.mark.lammps
def test_flat_bilayer_atomistic_scan_along_zigzag():
    pytest.importorskip("lammps")
    from cntatomistic.adapter import lammps_available

    if not lammps_available()[0]:
        pytest.skip("LAMMPS extra not usable")
    sc = _flat("zigzag", loading={"mode": "slide", "steps": 8})
    ds = ladder.compare(sc, ["analytical", "atomistic"], reference="atomistic")
    # the continuum law fits the LJ MD corrugation to a few percent (Sec. 4.3)
    assert float(ds.error_rel.sel(fidelity="analytical")) < 0.1


def test_fidelities_declare_what_they_model_and_run_refuses_the_rest(monkeypatch):
    """Each fidelity declares its scenes, modes, fields and modules; a scene outside the declaration is refused
    with the reason before the runner starts; a registered third-party fidelity joins the ladder."""
    from cntstudies import fidelities
    from cntstudies.fidelities import Capabilities, register_fidelity

    caps = fidelity.capabilities()
    assert list(caps) == list(fidelity.order())[:len(caps)]
    assert caps["fe"]["scenes"] == ["tubes"] and "slide" not in caps["fe-both"]["modes"] and caps["fe"]["fields"]
    flat = _flat("zigzag", loading={"mode": "slide", "steps": 4})
    with pytest.raises(fidelity.FidelityUnavailable, match="'fe' models tubes scenes, not bilayer"):
        fidelity.run(flat, "fe")
    monkeypatch.setattr(fidelities, "RUNNERS", dict(fidelities.RUNNERS))
    monkeypatch.setattr(fidelities, "CAPABILITIES", dict(fidelities.CAPABILITIES))
    monkeypatch.setattr(fidelity, "RUNNERS", fidelities.RUNNERS)
    monkeypatch.setattr(fidelity, "CAPABILITIES", fidelities.CAPABILITIES)
    import cntstudies.ladder as ladder_mod
    monkeypatch.setattr(ladder_mod, "RUNNERS", fidelities.RUNNERS)
    register_fidelity("rigid-twice", "cntstudies.fidelity:run_rigid",
                      Capabilities(("tubes",), ("pullout",), False, (), "quadrature points", "the rigid runner again"))
    assert fidelity.order()[-1] == "rigid-twice" and fidelity.ORDER[-1] == "rigid-twice"
    with pytest.raises(ValueError, match="already registered"):
        register_fidelity("rigid", "cntstudies.fidelity:run_rigid", Capabilities(("tubes",), ("pullout",), False))
    with pytest.raises(ValueError, match="module:function"):
        register_fidelity("x", "no-colon", Capabilities(("tubes",), ("pullout",), False))
    sc = Scene.paper_case(1, loading={"steps": 6})
    ds = ladder.compare(sc, ["rigid", "rigid-twice"], reference="rigid")
    assert float(ds.error_max.sel(fidelity="rigid-twice")) == 0.0
    twist = Scene.paper_case(1, mode="twist", loading={"steps": 4})
    with pytest.raises(fidelity.FidelityUnavailable, match="walks pullout paths, not twist"):
        fidelity.run(twist, "rigid-twice")
    assert json.loads(fidelity.run(sc, "rigid").attrs["capabilities"])["size_kind"] == "quadrature points"


def test_shell_fidelities_take_a_law_given_by_its_parameters():
    """A scene whose law parameters are a mapping (a fit not registered as a set) runs through the shell
    fidelities like a named set: the same curve as the set it copies."""
    import contactlaws

    values = contactlaws.get_law("mgs2024", "LJ").parameters.model_dump()
    named = Scene.paper_case(1, fe={"n_axial": 4, "n_circ": 12, "degree": 2}, loading={"steps": 3})
    mapped = named.with_changes(law={"name": "mgs2024", "parameters": values})
    a, b = fidelity.run(named, "fe"), fidelity.run(mapped, "fe")
    assert np.allclose(a.pullout_force.values, b.pullout_force.values, rtol=1e-12, atol=1e-12)
