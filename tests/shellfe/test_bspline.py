"""B-spline bases: partition of unity, derivatives, periodic seam continuity, input errors."""
import numpy as np
import pytest

from shellfe import materials
from shellfe.bspline import BSplineBasis1D


@pytest.mark.parametrize("kind", ["open", "periodic"])
@pytest.mark.parametrize("p", [2, 3])
def test_partition_of_unity_and_derivatives(kind, p):
    b = BSplineBasis1D(p, 7, -1.0, 2.5, kind)
    t = np.linspace(-1.0, 2.5, 53)[1:-1]
    d, idx = b.evaluate(t, 2)
    assert np.allclose(d[:, 0].sum(1), 1) and np.allclose(d[:, 1].sum(1), 0, atol=1e-12)
    assert np.all(d[:, 0] >= -1e-14)
    h = 1e-5
    e = b.element_of(t)
    dp, _ = b.evaluate(t + h, 2, e)
    dm, _ = b.evaluate(t - h, 2, e)
    assert np.allclose((dp[:, 0] - dm[:, 0]) / (2 * h), d[:, 1], atol=1e-6 * np.abs(d[:, 1]).max())
    assert np.allclose((dp[:, 1] - dm[:, 1]) / (2 * h), d[:, 2], atol=1e-5 * np.abs(d[:, 2]).max())
    assert idx.max() < b.n_functions


def test_periodic_seam_is_smooth():
    """Values and first p-1 derivatives of every periodic function agree across theta = 0 = 2 pi."""
    b = BSplineBasis1D(3, 8, 0, 2 * np.pi, "periodic")
    eps = 1e-9
    vals = []
    for t in (2 * np.pi - eps, eps):
        d, idx = b.evaluate([t], 2)
        full = np.zeros((3, b.n_functions))
        for k in range(3):
            np.add.at(full[k], idx[0], d[0, k])
        vals.append(full)
    assert np.allclose(vals[0], vals[1], atol=1e-6)


def test_open_interpolates_ends():
    b = BSplineBasis1D(2, 4)
    d, idx = b.evaluate([0.0, 1.0], 0)
    assert d[0, 0, 0] == pytest.approx(1) and idx[0, 0] == 0
    assert d[1, 0, -1] == pytest.approx(1) and idx[1, -1] == b.n_functions - 1


def test_bad_input():
    with pytest.raises(ValueError, match="degree"):
        BSplineBasis1D(0, 4)
    with pytest.raises(ValueError, match="periodic"):
        BSplineBasis1D(3, 3, kind="periodic")
    with pytest.raises(ValueError, match="a < b"):
        BSplineBasis1D(2, 4, 1.0, 0.0)
    with pytest.raises(ValueError, match="outside"):
        BSplineBasis1D(2, 4).element_of(np.array([1.5]))


def test_material_plugin_entry_point(monkeypatch):
    class Plugin:
        @materials.hookimpl
        def shellfe_materials(self):
            return [materials.MaterialSpec("stiff_graphene", materials.SheetMaterial,
                                           {"x10": {"lam": 482.7, "mu": 1314.2, "c_b": 3.54}})]

    class EP:
        name = "stiff"

        def load(self):
            return Plugin()

    monkeypatch.setattr(materials, "_SPECS", None)
    monkeypatch.setattr(materials.md, "entry_points", lambda group: [EP()] if group == materials.ENTRY_POINT_GROUP else [])
    assert "stiff_graphene" in materials.available_materials()
    assert materials.get_material("stiff_graphene", "x10").mu == 1314.2
    monkeypatch.setattr(materials, "_SPECS", None)
