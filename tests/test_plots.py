"""Figures: they draw the data they are given (matplotlib Agg backend)."""
import numpy as np
import pytest

import contactlaws as cl
from cntstudies.cli import main

pytest.importorskip("matplotlib")
from cntstudies import ladder, plots  # noqa: E402
from contactlaws.rigid import RigidTubes, surface_fields  # noqa: E402
from cntstudies.scene import Scene  # noqa: E402


def test_fidelity_curves_plot_the_comparison_data():
    ds = ladder.compare(Scene.paper_case(1, loading={"steps": 8}), ["analytical", "rigid"])
    fig = plots.fidelity_curves(ds)
    lines = fig.axes[0].get_lines()
    assert [l.get_label() for l in lines] == ["analytical", "rigid"]
    np.testing.assert_allclose(lines[1].get_ydata(), ds.pullout_force.sel(fidelity="rigid"))


def test_pressure_curves_cross_zero_at_the_equilibrium_separations():
    fig = plots.pressure_curves(cl.get_law("mgs2024", "LJ"))
    for line, d0 in zip(fig.axes[0].get_lines(), (0.3394, 0.3366, 0.3370)):
        x, y = line.get_xdata(), line.get_ydata()
        i = np.flatnonzero(np.diff(np.sign(y)))[0]
        assert x[i] <= d0 + 2e-3 and x[i + 1] >= d0 - 2e-3


def test_rigid_surface_fields_have_the_circumferential_interference_pattern():
    model = RigidTubes.paper_case(1, cl.get_law("mgs2024", "LJ", variants=("curvature",)))
    f = surface_fields(model, u=0.05, n_circ=512)
    t1 = f.t1.isel(z=0).values
    spectrum = np.abs(np.fft.rfft(t1 - t1.mean()))
    assert np.argmax(spectrum) == 9              # 2 pi G_n = 9 l_z: nine periods around (App. D.1)
    assert plots.surface_map(f, "t1", radius=model.slave_radius).axes[0].get_xlabel() == "z [nm]"


@pytest.mark.parametrize("name", ["pes", "paths", "sticking", "pressure", "compare", "map"])
def test_figure_command_writes_images(name, tmp_path):
    out = tmp_path / f"{name}.png"
    assert main(["figure", name, "-o", str(out)]) == 0
    assert out.stat().st_size > 10_000


def test_pareto_leaves_out_the_reference_and_plots_cost_against_error():
    ds = ladder.compare(Scene.paper_case(1, loading={"steps": 6}), ["analytical", "rigid"], reference="rigid")
    fig = plots.pareto(ds)
    (line,) = fig.axes[0].get_lines()
    np.testing.assert_allclose(line.get_xdata(), [float(ds.wall_time.sel(fidelity="analytical"))])
    np.testing.assert_allclose(line.get_ydata(), [float(ds.error_max.sel(fidelity="analytical"))])


def test_surface_map_colours_one_sign_fields_by_their_own_range_and_says_when_flat():
    import xarray as xr

    z, th = np.linspace(0, 1, 5), np.linspace(0, 6, 7)
    one_sign = xr.Dataset({"pressure": (("z", "theta"), 0.5 + np.outer(z, np.cos(th)) ** 2)}, coords={"z": z, "theta": th})
    fig = plots.surface_map(one_sign)
    mesh = fig.axes[0].collections[0]
    assert mesh.get_cmap().name == "viridis" and mesh.norm.vmin == pytest.approx(0.5)
    both = one_sign.assign(pressure=one_sign.pressure - 0.9)
    mesh = plots.surface_map(both).axes[0].collections[0]
    assert mesh.get_cmap().name == "RdBu_r" and mesh.norm.vmin == -mesh.norm.vmax
    flat = one_sign.assign(pressure=0.0 * one_sign.pressure + 1e-16)
    assert "round-off" in plots.surface_map(flat).axes[0].get_title()


def test_a_curve_zero_to_round_off_is_drawn_and_stated_as_zero():
    ds = ladder.compare(Scene.paper_case(2, loading={"steps": 4}), ["analytical", "rigid"])   # Case 2: no force
    ax = plots.fidelity_curves(ds).axes[0]
    assert any("zero at every fidelity" in t.get_text() for t in ax.texts)
    assert all(np.all(line.get_ydata() == 0) for line in ax.lines)
    assert "[nN]" in ax.get_ylabel()


def test_the_committed_lammps_curves_are_overlaid_where_the_paper_shows_md():
    from cntstudies.md_reference import reference_curves

    refs = reference_curves(1, "pullout")
    assert {r.model for r in refs} == {"md_rigid", "md_statics"}
    statics = next(r for r in refs if r.model == "md_statics")
    assert statics.units == "nN" and statics.values.shape == statics.curve.shape
    assert 3.9 < statics.curve.max() - statics.curve.min() < 4.2            # 4.03 nN, max - min (docs/atomistic.md)
    ds = ladder.compare(Scene.paper_case(1, loading={"steps": 8}), ["analytical", "rigid"])
    ax = plots.fidelity_curves(ds, refs).axes[0]
    drawn = {l.get_label(): l for l in ax.get_lines()}
    np.testing.assert_array_equal(drawn[statics.label].get_ydata(), statics.curve)
    assert drawn[statics.label].get_linestyle() == "None"                    # markers only: data, not a model
    with pytest.raises(ValueError, match="case"):
        reference_curves(4, "pullout")


def test_a_continuum_zero_under_nonzero_md_is_labelled_zero():
    from cntstudies.md_reference import reference_curves

    ds = ladder.compare(Scene.paper_case(2, "twist", loading={"steps": 4}), ["analytical", "rigid"])
    ax = plots.fidelity_curves(ds, reference_curves(2, "twist")).axes[0]
    labels = [l.get_label() for l in ax.get_lines()]
    assert "rigid (zero to round-off)" in labels and not ax.texts          # the MD moment sets the scale


def test_the_gallery_page_lists_every_figure_it_makes():
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("gallery", root / "scripts" / "gallery.py")
    gallery = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gallery)
    page = (root / "docs" / "gallery.md").read_text()
    for stem, cmd, _ in gallery.ENTRIES:
        assert f"gallery/{stem}.png" in page and f"contactlaws figure {cmd} -o" in page
        assert (root / "docs" / "gallery" / f"{stem}.png").stat().st_size > 5000
