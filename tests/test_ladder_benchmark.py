"""The ladder benchmark's bookkeeping: model list, records, errors, table, --from-results."""
import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_ladder.py"
spec = importlib.util.spec_from_file_location("bench_ladder", PATH)
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)


def test_parse_mesh_and_cells():
    assert bench.parse_mesh("16x64") == (16, 64)
    with pytest.raises(Exception):
        bench.parse_mesh("16-64")
    assert bench.parse_cells(["3:1", "2t:14"]) == {("pullout", 3): 1, ("twist", 2): 14}
    with pytest.raises(Exception):
        bench.parse_cells(["4:1"])


def test_models_list_every_fidelity():
    m = bench.models([(4, 16), (8, 32)], [(4, 16)])
    assert list(m) == ["analytical", "rigid", "fe 4x16", "fe 8x32", "fe-both 4x16", "md rigid", "md statics"]
    assert m["fe-both 4x16"] == ("fe-both", {"fe": {"n_axial": 4, "n_circ": 16, "periodic": True}})
    assert "md statics" not in bench.models([(4, 16)], [], md_statics=False)
    assert "md rigid" not in bench.models([(4, 16)], [], md=False)


def test_path_is_one_force_period():
    s1 = bench.scene_for(1, "pullout", 8)
    assert s1.path_values()[-1] == pytest.approx(s1.tubes.pair.axial_period / 2)
    assert s1.path_values().size == 9
    s3 = bench.scene_for(3, "twist", 4)
    assert s3.path_values()[-1] == pytest.approx(s3.tubes.pair.torque_period)
    assert bench.scene_for(1, "pullout", 8, full_period=True).path_values()[-1] == pytest.approx(
        s1.tubes.pair.axial_period)


def test_md_box_reduction_scales_to_paper_length():
    scene = bench.scene_for(3, "pullout", 4)
    ch, scale, cells = bench.md_changes(scene, "md statics", {"atomistic": {"relax": True}}, 1, "pullout")
    assert (scale, cells) == (3.0, 1)
    assert ch["tubes"]["length"] == pytest.approx(scene.tubes.pair.axial_period)
    assert ch["atomistic"]["options"]["ftol"] == bench.MD_FTOL["pullout"]
    reduced = scene.with_changes(**ch)
    assert round(reduced.tubes.resolved_length / reduced.tubes.pair.axial_period) == 1
    ch, scale, cells = bench.md_changes(scene, "md rigid", {"atomistic": {"relax": False}}, 1, "pullout")
    assert scale == 1.0 and cells == 3 and "tubes" not in ch


def test_unavailable_or_failing_fidelity_is_recorded_and_the_rest_runs(tmp_path, monkeypatch):
    from cntstudies import fidelity

    def unavailable(scene):
        raise fidelity.FidelityUnavailable("not implemented yet")

    def out_of_memory(scene):
        raise MemoryError("Not enough memory to perform factorization.")

    scene = bench.scene_for(2, "pullout", 4)
    monkeypatch.setattr(fidelity, "run_fe_both", unavailable)
    rec = bench.run_model(scene, "fe-both 4x16", "fe-both", {"fe": {"n_axial": 4, "n_circ": 16}}, 2, "pullout")
    assert rec["status"] == "unavailable: not implemented yet"
    monkeypatch.setattr(fidelity, "run_fe_both", out_of_memory)
    rec2 = bench.run_model(scene, "fe-both 8x32", "fe-both", {"fe": {"n_axial": 8, "n_circ": 32}}, 2, "pullout")
    assert rec2["status"].startswith("failed: MemoryError")
    ok = bench.run_model(scene, "rigid", "rigid", {}, 2, "pullout")
    assert ok["status"] == "ok" and len(ok["curve"]) == 5 and ok["size_kind"] == "quadrature points"
    for r in (rec, rec2, ok):
        bench.write_record(tmp_path, r)
    assert {r["model"] for r in bench.load_records(tmp_path)} == {"fe-both 4x16", "fe-both 8x32", "rigid"}
    table = bench.format_tables(bench.summarize(bench.load_records(tmp_path)))
    assert "unavailable: not implemented yet" in table and "failed: MemoryError" in table


def _rec(model, fid, curve, size=1, case=2, mode="pullout", status="ok", **kw):
    r = dict(case=case, mode=mode, model=model, fidelity=fid, status=status, values=list(range(len(curve))),
             curve=list(curve), units="nN", wall_time_s=1.0, size=size, size_kind="atoms")
    r.update(kw)
    return r


def test_errors_against_md_statics_and_finest_fe():
    recs = [_rec("rigid", "rigid", [0, 1, 0]), _rec("fe 4x16", "fe", [0, 2, 0], size=10),
            _rec("fe 8x32", "fe", [0, 3, 0], size=20), _rec("md statics", "atomistic", [0, 4, 0]),
            _rec("fe-both 4x16", "fe-both", [], status="unavailable: not yet")]
    s = bench.summarize(recs)[(2, "pullout")]
    rows = {r["model"]: r for r in s["rows"]}
    assert s["finest_fe"] == "fe 8x32" and s["reference"] == "md statics"
    assert rows["rigid"]["err_md"] == 3 and rows["rigid"]["err_fe"] == 2
    assert rows["rigid"]["amp_rel_md"] == pytest.approx(-0.75)
    assert rows["md statics"]["err_md"] == 0
    assert math.isnan(rows["fe-both 4x16"]["amplitude"])
    assert [r["model"] for r in s["rows"]] == ["rigid", "fe 4x16", "fe 8x32", "fe-both 4x16", "md statics"]
    text = bench.format_tables(bench.summarize(recs), markdown=True)
    assert "unavailable: not yet" in text and "| md statics |" in text


def test_from_results_runs_nothing(tmp_path, capsys):
    bench.write_record(tmp_path, _rec("rigid", "rigid", [0, 1, 0], case=3))
    bench.write_record(tmp_path, _rec("md statics", "atomistic", [0, 1.5, 0], case=3,
                                      diagnostics={"max_abs_reaction_minus_load": 1e-4, "path_end_minus_start": 0.0}))
    assert bench.main(["--from-results", "--results", str(tmp_path), "--cases", "3"]) == 0
    out = capsys.readouterr().out
    assert "Case 3, pullout" in out and "noise" in out
    assert bench.main(["--from-results", "--results", str(tmp_path / "empty")]) == 1


def test_pareto_figure(tmp_path):
    pytest.importorskip("matplotlib")
    recs = [_rec("rigid", "rigid", [0, 1, 0]), _rec("fe 8x32", "fe", [0, 3, 0], size=20),
            _rec("md statics", "atomistic", [0, 4, 0])]
    path = bench.pareto_figure(bench.summarize(recs), tmp_path / "p.png")
    assert path.stat().st_size > 1000


def test_atomistic_diagnostics_from_a_statics_dataset():
    import xarray as xr

    ds = xr.Dataset({"pullout_force": ("u", np.array([0.0, 1.0, 0.1])), "reaction": ("u", np.array([0.0, 1.1, 0.1])),
                     "load_from_energy": ("u", np.array([0.0, 0.5, 0.0])), "min_iterations": ("u", [1, 2, 3])},
                    coords={"u": [0.0, 0.1, 0.2]}, attrs={"atoms": 10})
    d = bench.atomistic_diagnostics(ds, "pullout", 2.0)
    assert d["max_abs_reaction_minus_load"] == pytest.approx(0.2)
    assert d["path_end_minus_start"] == pytest.approx(0.2)
    assert d["amplitude_from_energy"] == pytest.approx(1.0)
    assert d["cg_iterations"] == [1, 2, 3] and d["atoms"] == 10
    json.dumps(d)


def test_case3_md_statics_runs_a_short_path_of_its_own():
    scene = bench.scene_for(3, "pullout", 8)
    ch, scale, cells = bench.md_changes(scene, "md statics", {"atomistic": {"relax": True}}, None, "pullout", 3)
    assert (scale, cells) == (3.0, 1)
    assert ch["loading"]["stop"] == 0.2 and ch["atomistic"]["options"]["ftol"] == 1e-5
    # steps of the prescribed ring well below the bond length (0.14 nm)
    assert scene.with_changes(**ch).path_values()[1] < 0.05
    recs = [_rec("rigid", "rigid", [0, 1, 0], case=3),
            dict(_rec("md statics", "atomistic", [0, 2, 0], case=3), values=[0.0, 0.1, 0.2])]
    rows = {r["model"]: r for r in bench.summarize(recs)[(3, "pullout")]["rows"]}
    assert math.isnan(rows["rigid"]["err_md"]) and math.isnan(rows["rigid"]["amp_rel_md"])
    assert rows["md statics"]["own_path"] and not rows["rigid"]["own_path"]
    assert "own path" in bench.format_tables(bench.summarize(recs))
