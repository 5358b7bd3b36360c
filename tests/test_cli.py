"""The contactlaws command line: outputs, archives and one-line errors."""
import json

import numpy as np
import pytest

from contactlaws import archive
from cntstudies.cli import main


def test_list_json(capsys):
    assert main(["list", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert "mgs2024" in info["laws"] and "mgs2024:KC" in info["parameter_sets"]
    assert {"curvature", "strain"} <= set(info["variants"])


def test_evaluate_writes_grid(tmp_path, capsys):
    out = tmp_path / "grid.nc"
    assert main(["evaluate", "mgs2024", "-p", "KC", "--gn", "0.3:0.5:5", "--ga", "0,0.1397", "--gz", "0",
                 "--order", "1", "-o", str(out)]) == 0
    ds = archive.read(out)
    assert ds["energy"].dims == ("g_n", "g_a", "g_z") and ds["traction"].sizes["component"] == 3
    assert ds["energy"].attrs["units"] == "nN/nm" and ds.attrs["parameter_set"] == "KC"
    assert "tangent" not in ds


def test_evaluate_curvature_needs_fields(tmp_path, capsys):
    out = tmp_path / "g.nc"
    assert main(["evaluate", "mgs2024", "-v", "curvature", "-o", str(out)]) == 2
    assert "needs --field" in capsys.readouterr().err
    assert not out.exists()
    assert main(["evaluate", "mgs2024", "-v", "curvature", "--field", "mean_curvature=0.37",
                 "--field", "gaussian_curvature=0", "--field", "reference_gap=0.3466", "-o", str(out)]) == 0


def test_rigid_case1_archive(tmp_path, capsys):
    out = tmp_path / "c1.nc"
    assert main(["rigid", "case1", "--u", "0.052387500:0.052387500:1", "-o", str(out)]) == 0
    ds = archive.read(out)
    assert float(ds.pullout_force.squeeze()) == pytest.approx(-1.7235, rel=1e-3)   # u = l_a / 8
    assert ds.attrs["variants"] == "curvature" and ds.attrs["tube_pair"] == "(26,0)@(35,0)"


def test_rigid_degrees_and_closed_form(capsys):
    assert main(["rigid", "(15,15)@(20,20)", "--u", "0", "--phi", "0:6:4", "--degrees", "--method", "closed-form"]) == 0
    rows = [l.split() for l in capsys.readouterr().out.splitlines() if not l.startswith("#")]
    assert np.allclose([float(r[1]) for r in rows], np.radians([0, 2, 4, 6]), atol=5e-7)
    assert max(abs(float(r[2])) for r in rows) < 1e-12


@pytest.mark.parametrize("argv, message", [
    (["rigid", "(13,2)@(20,4)"], "chiral angles"),
    (["rigid", "case1", "--u", "a:b"], "--u"),
    (["rigid", "case1", "--law", "nope"], "unknown law"),
    (["rigid", "case1", "-p", "XX"], "unknown parameter set"),
    (["evaluate", "mgs2024", "--gn", "-0.1", "-o", "x.nc"], "g_n must be > 0"),
    (["rigid", "(9,0)@(3,0)"], "wider"),
])
def test_errors_are_one_line(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("contactlaws: error:") and message in err and "\n" not in err


def test_verify_single_law_json(capsys):
    assert main(["verify", "mgs2024", "-p", "Lebedeva", "-v", "curvature", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["passed"] is True


def test_paper_main_job_writes_its_archives(tmp_path, capsys):
    assert main(["paper", "-o", str(tmp_path), "--no-fe"]) == 0
    out = capsys.readouterr().out
    assert "verification kit: PASSED" in out and "0.3394" in out
    files = sorted(p.name for p in tmp_path.glob("case*.nc"))
    assert len(files) == 12 and "case1_pullout_analytical.nc" in files
    ds = archive.read(tmp_path / "case1_pullout_rigid.nc")
    amp = float(ds.pullout_force.max() - ds.pullout_force.min())
    assert amp == pytest.approx(2 * 1.7235, rel=2e-3)        # peak-to-peak of App. D.1 (49 samples)


def test_compare_set_changes_scene_fields(capsys, tmp_path):
    out = tmp_path / "cmp.nc"
    assert main(["compare", "case2", "-f", "analytical,rigid", "--set", "loading.steps=3",
                 "--set", "law.parameters=\"KC\"", "--quiet", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "in 3 steps" in text and "mgs2024:KC" in text
    assert archive.read(out).sizes["u"] == 4
    assert main(["compare", "case1", "--set", "fe.no_such_field=1"]) == 2
    assert "fe.no_such_field" in capsys.readouterr().err
    assert main(["compare", "case1", "--set", "fe=1"]) == 2
    assert "SECTION.FIELD=VALUE" in capsys.readouterr().err


def test_an_unwritable_output_is_refused_before_the_run(tmp_path, capsys):
    from cntstudies.shell_cli import main as shellfe_main

    (tmp_path / "d.nc").mkdir()
    assert main(["compare", "case1", "-f", "analytical", "-o", str(tmp_path / "d.nc")]) == 2
    err = capsys.readouterr()
    assert "is a directory" in err.err and "analytical" not in err.out          # nothing ran
    assert shellfe_main(["run", "examples/scenes/case1_pullout.toml", "-o", str(tmp_path / "d.nc")]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_the_archive_is_written_even_when_stdout_is_closed_early(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "c.nc"
    cmd = [sys.executable, "-c", "import sys; from cntstudies.cli import main; sys.exit(main())", "compare", "case1", "-f", "analytical,rigid", "-o", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()                                       # like piping into `head -0`
    proc.wait(timeout=120)
    assert proc.returncode == 0 and out.exists()
    assert archive.read(out).sizes["fidelity"] == 2


def test_both_command_lines_share_one_error_policy_and_report_their_version(tmp_path, capsys):
    from cntstudies.shell_cli import main as shellfe_main

    from contactlaws.archive import package_version

    for cli in (main, shellfe_main):
        with pytest.raises(SystemExit) as exc:
            cli(["--version"])
        assert exc.value.code == 0 and package_version() in capsys.readouterr().out
    bad = tmp_path / "bad.toml"
    for text in ('mesh = {degree = 2, n_axial = 3, n_circ = 4}\n',          # invalid field (n_circ >= 8)
                 'mesh = {degree = 2, n_axial = 3, n_circ = 8}\nmaster_radius = 0.9\n'):   # master inside the slave
        bad.write_text('inner = [26, 0]\nouter = [35, 0]\nlength = 2.0955\nperiodic = true\n' + text)
        rc = shellfe_main(["run", str(bad), "-o", str(tmp_path / "x.nc"), "--quiet"])
        err = capsys.readouterr().err
        assert rc == 2 and err.startswith("shellfe: ") and "Traceback" not in err, err
        assert len(err.strip().splitlines()) == 1, err


def test_every_archive_records_the_run_warnings(tmp_path):
    out = tmp_path / "low.nc"
    assert main(["evaluate", "mgs2024", "--gn", "0.25:0.35:3", "-o", str(out)]) == 0
    rec = archive.list_of(archive.read(out), "run_warnings")
    assert any("is below 0.29 nm" in w and w.startswith("ConservativeRangeWarning") for w in rec), rec
    out2 = tmp_path / "ok.nc"
    assert main(["evaluate", "mgs2024", "--gn", "0.33:0.35:3", "-o", str(out2)]) == 0
    assert "run_warnings" not in archive.read(out2).variables             # nothing to record


def test_a_comparison_keeps_each_fidelity_s_warnings_also_from_python():
    """(20,0)@(27,0): a 0.27 nm gap, below the conservative limit: each fidelity's warning is in the dataset."""
    import warnings as w

    from cntstudies import ladder
    from cntstudies.scene import Scene

    sc = Scene.from_dict({"name": "tight", "tubes": {"inner": [20, 0], "outer": [27, 0]}, "loading": {"steps": 4}})
    with w.catch_warnings():
        w.simplefilter("ignore")
        ds = ladder.compare(sc, ["analytical", "rigid"])
    for f in ("analytical", "rigid"):
        rec = archive.list_of(ds, "warnings", fidelity=f)
        assert any("ConservativeRangeWarning" in m and "below 0.29 nm" in m for m in rec), (f, rec)


def test_the_packages_report_their_version_and_ship_type_hints():
    from pathlib import Path

    import contactlaws
    import shellfe

    assert contactlaws.__version__ == shellfe.__version__ == archive.package_version() != "0+unknown"
    for pkg in (contactlaws, shellfe):
        assert (Path(pkg.__file__).parent / "py.typed").is_file()


def test_log_level_shows_the_newton_steps(capsys):
    """``--log INFO``: one line per converged Newton load step from the engine on stderr; quiet by default."""
    assert main(["--log", "INFO", "compare", "case1", "-f", "fe", "--set", "fe.n_axial=4", "--set", "fe.n_circ=12",
                 "--set", "loading.steps=2", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "shellfe.solve: load step 2 to" in err and "iterations" in err
    assert main(["compare", "case1", "-f", "fe", "--set", "fe.n_axial=4", "--set", "fe.n_circ=12",
                 "--set", "loading.steps=2", "--quiet"]) == 0                 # the default level: quiet
    assert "shellfe.solve" not in capsys.readouterr().err


def test_compare_predicts_a_new_pair_with_the_calibration_of_a_potential(tmp_path, capsys):
    pytest.importorskip("contactlaws_reference")
    out = tmp_path / "pair.nc"
    assert main(["compare", "(12,0)@(21,0)", "--calibrated", "LJ-AIREBO", "-f", "rigid",
                 "--set", "loading.steps=4", "-o", str(out), "--quiet"]) == 0
    ds = archive.read(out)
    scene = json.loads(ds.attrs["scene_json"])
    assert str(ds.status.sel(fidelity="rigid").item()) == "ok" and "LJ-AIREBO-K3C" in ds.attrs["parameter_set"] and scene["tubes"]["inner"] == [12, 0]
    assert scene["tubes"]["radii"] == "predicted" and scene["fe"]["material"] == "AIREBO"
    capsys.readouterr()
    assert main(["compare", "(12,0)@(21,0)", "--calibrated", "Tersoff", "-f", "analytical"]) == 2
    assert "no recommendation" in capsys.readouterr().err
