"""The archives follow CF-1.8 (issue 14): each rule checked on the files the toolkit writes, the units by
UDUNITS itself (cf-units) where it is installed."""
from __future__ import annotations

import netCDF4
import numpy as np
import pytest

from cntstudies import ladder
from cntstudies.scene import Scene
from cntstudies.study import combine, run_study
from contactlaws import archive
from contactlaws.rigid import RigidTubes, scan
import contactlaws


def _archives(tmp_path):
    law = contactlaws.get_law("mgs2024", "LJ", variants=("curvature",))
    paths = [archive.write(scan(RigidTubes.paper_case(1, law), np.linspace(0, 0.42, 5), [0.0, 0.1]),
                           tmp_path / "rigid.nc")]
    sc = Scene.paper_case(1, fe={"n_axial": 4, "n_circ": 12, "degree": 2}, loading={"steps": 3},
                          outputs={"fields": True, "field_steps": [1]})
    paths.append(archive.write(ladder.compare(sc, ["analytical", "rigid", "fe"], reference="rigid"),
                               tmp_path / "compare.nc"))
    from cntstudies import fidelity

    paths.append(archive.write(fidelity.run(sc, "fe"), tmp_path / "fe.nc"))
    cell = sc.with_changes(fe={"periodic": True, "n_axial": 4, "n_circ": 8, "degree": 3})
    paths.append(archive.write(fidelity.run(cell, "fe-both"), tmp_path / "fe_both.nc"))
    run_study([Scene.paper_case(1, loading={"steps": 4})], ["analytical", "rigid"], tmp_path / "study",
              progress=False)
    paths.append(archive.write(combine(tmp_path / "study"), tmp_path / "study.nc"))
    return paths


@pytest.fixture(scope="module")
def archives(tmp_path_factory):
    return _archives(tmp_path_factory.mktemp("cf"))


def test_global_attributes(archives):
    for p in archives:
        with netCDF4.Dataset(p) as nc:
            attrs = nc.__dict__
            assert attrs["Conventions"] == "CF-1.8", p.name
            for key in ("title", "source", "history", "references"):
                assert attrs.get(key), (p.name, key)
            assert "10.1103/PhysRevB.109.035435" in attrs["references"]
            assert "geometry" not in attrs, p.name          # reserved by CF for geometry containers


def test_coordinates_have_no_fill_value_and_text_is_characters_without_units(archives):
    for p in archives:
        with netCDF4.Dataset(p) as nc:
            for name, var in nc.variables.items():
                if name in nc.dimensions:                   # a coordinate variable
                    assert "_FillValue" not in var.ncattrs(), (p.name, name)
                if var.dtype == str or getattr(var.dtype, "kind", "") in "SU":
                    assert var.dtype != str, f"{p.name}:{name} is a variable-length string"
                    assert "units" not in var.ncattrs(), (p.name, name)


def test_every_unit_is_udunits(archives):
    cf_units = pytest.importorskip("cf_units")
    bad = []
    for p in archives:
        with netCDF4.Dataset(p) as nc:
            for name, var in nc.variables.items():
                if "units" in var.ncattrs():
                    try:
                        cf_units.Unit(var.units)
                    except ValueError:
                        bad.append(f"{p.name}:{name} units {var.units!r}")
    assert not bad, "units UDUNITS cannot parse:\n" + "\n".join(bad)


def test_fields_have_a_step_dimension_and_read_back(archives):
    fe = archive.read([p for p in archives if p.name == "fe.nc"][0])
    assert fe["pressure"].dims == ("field_step", "theta1", "theta2") and list(fe.field_step.values) == [1]
    comp = archive.read([p for p in archives if p.name == "compare.nc"][0])
    assert comp.fidelity.dtype.kind == "U" and list(comp.fidelity.values) == ["analytical", "rigid", "fe"]
