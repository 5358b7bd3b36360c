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
