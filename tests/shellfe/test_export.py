"""Deformed shells and contact fields as meshes (meshio) for ParaView."""
from __future__ import annotations

import numpy as np
import pytest

meshio = pytest.importorskip("meshio")

from cntstudies.shell_scene import MeshConfig, SceneConfig, build_scene  # noqa: E402
from cntstudies.walls import WallsConfig  # noqa: E402
from shellfe.export import grid, surface_mesh, walls_mesh  # noqa: E402
from shellfe.tube import surface_fields  # noqa: E402
from shellfe.walls import WallSystem  # noqa: E402


def test_a_deformed_wall_with_its_contact_fields_round_trips_through_vtu(tmp_path):
    cfg = SceneConfig(mesh=MeshConfig(degree=2, n_axial=5, n_circ=16), progress=False)
    model, term, *_ = build_scene(cfg)
    q = np.zeros(model.n_dofs)
    q[1::3] = 0.01                                            # a uniform radial expansion of 0.01 nm
    n1, n2 = 9, 24
    f = surface_fields(model, term, q, (n1, n2))
    t1, t2 = grid(model, n1, n2)
    assert np.allclose(t1, f["theta1"]) and np.allclose(t2, f["theta2"])   # the same grid as the fields
    mesh = surface_mesh(model, q, n1, n2, fields={k: f[k] for k in ("pressure", "t1", "t2", "g_n")})
    assert mesh.points.shape == (n1 * n2, 3) and mesh.cells[0].data.shape == ((n1 - 1) * n2, 4)
    R = model.space.surface.radius
    assert np.allclose(np.hypot(mesh.points[:, 1], mesh.points[:, 2]), R + 0.01, atol=1e-12)
    path = tmp_path / "wall.vtu"
    meshio.write(path, mesh)
    back = meshio.read(path)
    assert np.allclose(back.points, mesh.points)
    assert np.allclose(back.point_data["pressure"], f["pressure"].ravel())
    with pytest.raises(ValueError, match="grid is"):
        surface_mesh(model, q, n1, n2, fields={"p": np.zeros((n1, n2 + 1))})


def test_all_walls_in_one_mesh_in_their_frames(tmp_path):
    cfg = WallsConfig(walls=((26, 0), (35, 0)), mesh={"degree": 2, "n_axial": 4, "n_circ": 8}, integration="inner")
    system = WallSystem(cfg)
    q = np.zeros(system.n_dofs)
    mesh = walls_mesh(system, q, s=0.05, n_per_element=2)
    wall = mesh.cell_data["wall"][0]
    assert set(wall) == {0, 1}
    r = np.hypot(mesh.points[:, 1], mesh.points[:, 2])
    assert np.allclose(sorted(set(np.round(r, 9))), system.geo["radii"])
    meshio.write(tmp_path / "walls.vtu", mesh)
    assert meshio.read(tmp_path / "walls.vtu").points.shape == mesh.points.shape
