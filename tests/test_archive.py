"""Result archives: round trip, atomic write, schema validation."""
from __future__ import annotations

import os

import numpy as np
import pytest
import xarray as xr

import contactlaws
from contactlaws import archive


def _dataset():
    law = contactlaws.get_law("mgs2024", "KC", variants=("curvature",))
    gn = np.linspace(0.3, 0.5, 7)
    g = np.column_stack([gn, np.full(7, 0.05), np.full(7, -0.02)])
    ev = law.evaluate(g, 1, mean_curvature=0.1, gaussian_curvature=0.0, reference_gap=0.34)
    ds = xr.Dataset(
        {"energy": ("g_n", ev.energy), "traction": (("g_n", "component"), ev.traction),
         "count": ("g_n", np.arange(7, dtype=np.int32))},
        coords={"g_n": gn, "component": ["n", "a", "z"]},
    )
    ds = archive.annotate(ds, units={"component": "1", "count": "1"},
                          long_names={"component": "traction component", "count": "sample index"})
    ds.attrs.update(archive.provenance("closed-form", law=law, sweep={"n": 7, "g_a": 0.05}, verified=True))
    return ds


def test_round_trip_identical(tmp_path):
    ds = _dataset()
    path = archive.write(ds, tmp_path / "sub" / "run.nc")
    assert path.exists() and path.parent.name == "sub"
    back = archive.read(path)
    expected, _ = archive.cf_conventions(ds)          # what a CF-1.8 file holds: ds plus global attributes
    expected.attrs["history"] = back.attrs["history"]
    xr.testing.assert_identical(back, expected)
    assert back.attrs["Conventions"] == "CF-1.8" and "doi:10.1103/PhysRevB.109.035435" in back.attrs["references"]
    for name in ("energy", "traction", "g_n"):
        assert back[name].attrs["units"] == archive.STANDARD_VARIABLES[name][0]
    assert back["traction"].attrs["units"] == "nN/nm^2"
    assert back["traction"].dtype == np.float64 and back["count"].dtype == np.int32
    assert archive.attrs_json(back, "parameters")["p02"] == 3.306e4
    assert archive.attrs_json(back, "parameter_units")["g02"] == "nm"
    assert archive.attrs_json(back, "sweep") == {"n": 7, "g_a": 0.05}
    assert back.attrs["law"] == "mgs2024" and back.attrs["parameter_set"] == "KC"
    assert back.attrs["variants"] == "curvature" and back.attrs["verified"] == 1
    assert back.attrs["schema"] == archive.SCHEMA
    np.testing.assert_array_equal(back["energy"].values, ds["energy"].values)      # bitwise


def _fail_mid_write(monkeypatch, exc):
    real = xr.Dataset.to_netcdf
    seen = []

    def broken(self, path, *args, **kwargs):
        real(self, path, *args, **kwargs)           # a real file appears at the temp path ...
        seen.append(path)
        with open(path, "r+b") as fh:               # ... and is left half-written
            fh.truncate(100)
        raise exc

    monkeypatch.setattr(xr.Dataset, "to_netcdf", broken)
    return seen


@pytest.mark.parametrize("exc", [OSError("disk full"), KeyboardInterrupt()])
def test_atomic_write_keeps_previous_file(tmp_path, monkeypatch, exc):
    target = tmp_path / "run.nc"
    archive.write(_dataset(), target)
    before = target.read_bytes()
    changed = _dataset()
    changed["energy"] = changed["energy"] * 2
    seen = _fail_mid_write(monkeypatch, exc)
    with pytest.raises(type(exc)):
        archive.write(changed, target)
    assert seen and os.path.dirname(seen[0]) == str(tmp_path)   # temp file in the target directory
    assert not os.path.exists(seen[0])                          # removed
    assert target.read_bytes() == before                        # previous file untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]


def test_failed_first_write_leaves_nothing(tmp_path, monkeypatch):
    _fail_mid_write(monkeypatch, OSError("disk full"))
    with pytest.raises(OSError, match="disk full"):
        archive.write(_dataset(), tmp_path / "new.nc")
    assert list(tmp_path.iterdir()) == []


def test_validate_rejects_variables_without_units(tmp_path):
    ds = _dataset()
    ds["mystery"] = ("g_n", np.zeros(7))
    ds["mystery"].attrs["long_name"] = "no units here"
    with pytest.raises(archive.ArchiveError, match="variable 'mystery' has no 'units'"):
        archive.validate(ds)
    with pytest.raises(archive.ArchiveError, match="mystery"):
        archive.write(ds, tmp_path / "x.nc")
    assert not (tmp_path / "x.nc").exists()
    ds["mystery"].attrs["units"] = "1"
    archive.validate(ds)


def test_validate_names_every_problem():
    ds = xr.Dataset({"a": ("x", np.zeros(2)), "b": ("x", np.ones(2))}, coords={"x": [0.0, 1.0]})
    ds["a"].attrs["units"] = "nm"
    with pytest.raises(archive.ArchiveError) as exc:
        archive.validate(ds)
    msg = str(exc.value)
    for part in ("'a' has no 'long_name'", "'b' has no 'units'", "'x' has no 'units'",
                 "no 'fidelity' attribute", "no 'schema' attribute"):
        assert part in msg


def test_annotate_fills_standard_names_only():
    ds = xr.Dataset({"pullout_force": ("u", np.zeros(3)), "other": ("u", np.zeros(3))}, coords={"u": [0., 1., 2.]})
    archive.annotate(ds)
    assert ds["pullout_force"].attrs["units"] == "nN" and ds["u"].attrs["units"] == "nm"
    assert "units" not in ds["other"].attrs


def test_written_archive_honours_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        p = archive.write(_dataset(), tmp_path / "a.nc")
        assert (p.stat().st_mode & 0o777) == 0o644
        os.umask(0o077)
        p2 = archive.write(_dataset(), tmp_path / "b.nc")
        assert (p2.stat().st_mode & 0o777) == 0o600
    finally:
        os.umask(old)


def test_an_unwritable_target_is_refused_before_anything_runs(tmp_path):
    (tmp_path / "dir.nc").mkdir()
    with pytest.raises(archive.ArchiveError, match="is a directory"):
        archive.check_target(tmp_path / "dir.nc")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):                 # running as root: permissions are not enforced
            pytest.skip("root ignores directory permissions")
        with pytest.raises(archive.ArchiveError, match="not writable"):
            archive.check_target(ro / "x.nc")
        with pytest.raises(archive.ArchiveError, match="cannot create its directory"):
            archive.check_target(ro / "sub" / "x.nc")
    finally:
        ro.chmod(0o700)
    assert archive.check_target(tmp_path / "new" / "x.nc").parent.is_dir()


def test_a_killed_writers_temporary_is_removed_by_the_next_write(tmp_path):
    import subprocess
    import sys

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()                                            # a pid that no longer runs
    orphan = tmp_path / f".out.nc.{dead.pid}.tmp"
    orphan.write_bytes(b"x" * 1000)
    live = tmp_path / f".out.nc.{os.getppid()}.tmp"        # a live writer's temporary stays
    live.write_bytes(b"y")
    archive.write(_dataset(), tmp_path / "out.nc")
    assert not orphan.exists() and live.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live.name, "out.nc"])


def test_read_refuses_foreign_and_future_files(tmp_path):
    foreign = tmp_path / "foreign.nc"
    xr.Dataset({"x": ("i", np.arange(3.0))}).to_netcdf(foreign)
    with pytest.raises(archive.ArchiveError, match="is not a graphene-contact-results archive"):
        archive.read(foreign)
    assert archive.read(foreign, check=False)["x"].size == 3
    ds = _dataset()
    ds.attrs["schema_version"] = "2.0"
    future = tmp_path / "future.nc"
    ds.to_netcdf(future)
    with pytest.raises(archive.ArchiveError, match="schema version '2.0'"):
        archive.read(future)
    ds.attrs["schema_version"] = "1.7"                     # a later minor version: readable
    ds.to_netcdf(tmp_path / "minor.nc")
    assert archive.read(tmp_path / "minor.nc").attrs["schema_version"] == "1.7"


def test_lists_are_variables_that_survive_the_file(tmp_path):
    ds = _dataset()
    ds = archive.with_list(ds, "notes", ["first", "second, with a comma"], dim="note", long_name="notes")
    ds = archive.with_list(ds, "residuals", [1.0, 0.5, 1e-9], dim="iteration", units="nN", long_name="residuals")
    ds = archive.with_list(ds, "empty", [], dim="nothing", long_name="an empty list")
    ds.attrs["old_style"] = '["from", "json"]'                  # schema 1.0 archives kept lists as JSON text
    back = archive.read(archive.write(ds, tmp_path / "lists.nc"))
    assert archive.list_of(back, "notes") == ["first", "second, with a comma"]
    assert archive.list_of(back, "residuals") == [1.0, 0.5, 1e-9] and back["residuals"].attrs["units"] == "nN"
    assert archive.list_of(back, "empty") == [] and back.sizes["nothing"] == 0
    assert archive.list_of(back, "old_style") == ["from", "json"] and archive.list_of(back, "absent") == []
    assert "notes" not in back.attrs and back["notes"].dims == ("note",)


def test_lists_by_label_are_padded_and_read_back_per_label(tmp_path):
    ds = xr.Dataset(coords={"fidelity": ("fidelity", ["rigid", "fe"], {"units": "1", "long_name": "fidelity"})},
                    attrs=archive.provenance("comparison"))
    ds = archive.with_list(ds, "warnings", {"rigid": [], "fe": ["W: one", "W: two"]}, dim="warning", by="fidelity",
                           long_name="warnings")
    assert ds["warnings"].dims == ("fidelity", "warning") and ds["warnings"].shape == (2, 2)
    back = archive.read(archive.write(ds, tmp_path / "by.nc"))
    assert archive.list_of(back, "warnings", fidelity="rigid") == []
    assert archive.list_of(back, "warnings", fidelity="fe") == ["W: one", "W: two"]
    replaced = archive.with_list(back, "warnings", {"fe": ["only"]}, dim="warning", by="fidelity", long_name="w")
    assert replaced.sizes["warning"] == 1 and archive.list_of(replaced, "warnings", fidelity="fe") == ["only"]
