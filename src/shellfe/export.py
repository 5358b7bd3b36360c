"""Deformed shells as meshes for ParaView and other viewers (optional extra ``[mesh]``: meshio).

:func:`surface_mesh` samples one shell on a parameter grid and returns a :class:`meshio.Mesh` of
quadrilaterals over the deformed surface (positions [nm]) with the displacement [nm] and any fields given on
the same grid as point data; :func:`walls_mesh` puts every wall of a :class:`~shellfe.walls.WallSystem` into one
mesh (cell data ``wall``), each in the frame of its rigid motion. ``meshio.write(path, mesh)`` then writes VTU,
XDMF (with h5py) and the other formats meshio knows.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .assemble import ShellModel


def _meshio():
    try:
        import meshio
    except ImportError as exc:
        raise ImportError("mesh export needs meshio: pip install 'graphene-contact[mesh]'") from exc
    return meshio


def grid(model: ShellModel, n1: int, n2: int) -> tuple[np.ndarray, np.ndarray]:
    """The parameter grid of :func:`surface_mesh`: ``n1`` values over the first direction (ends included) and
    ``n2`` over the second (a periodic direction without its repeated end), as 1D arrays."""
    b1, b2 = model.space.basis1, model.space.basis2
    t1 = np.linspace(b1.a, b1.b, n1, endpoint=b1.kind != "periodic")
    t2 = np.linspace(b2.a, b2.b, n2, endpoint=b2.kind != "periodic")
    return t1, t2


def _quads(n1: int, n2: int, wrap1: bool, wrap2: bool) -> np.ndarray:
    i, j = np.meshgrid(np.arange(n1 if wrap1 else n1 - 1), np.arange(n2 if wrap2 else n2 - 1), indexing="ij")
    ip, jp = (i + 1) % n1, (j + 1) % n2
    idx = lambda a, b: a * n2 + b                                        # noqa: E731
    return np.stack([idx(i, j), idx(ip, j), idx(ip, jp), idx(i, jp)], -1).reshape(-1, 4)


def surface_mesh(model: ShellModel, q: np.ndarray, n1: int = 33, n2: int = 64,
                 fields: Mapping[str, np.ndarray] | None = None, offset: np.ndarray | None = None,
                 rotation: np.ndarray | None = None):
    """A :class:`meshio.Mesh` of the deformed shell ``x = X + u(q)`` on the ``n1 x n2`` grid of :func:`grid`:
    points [nm], quadrilateral cells, point data ``displacement`` [nm] and ``fields`` (arrays of shape
    ``(n1, n2)`` on that grid, e.g. contact pressure [nN/nm^2]). ``rotation`` (3, 3) and ``offset`` (3,) [nm]
    place the shell by a rigid motion ``x -> R x + offset``."""
    meshio = _meshio()
    if n1 < 2 or n2 < 2:
        raise ValueError(f"n1 and n2 must be at least 2 (got {n1}, {n2})")
    t1, t2 = grid(model, n1, n2)
    T1, T2 = np.meshgrid(t1, t2, indexing="ij")
    t = np.stack([T1.ravel(), T2.ravel()], -1)
    X = model.space.surface.evaluate(t).X
    u = model.space.displacement_at(np.asarray(q, float), t)
    x = X + u
    if rotation is not None:
        x = x @ np.asarray(rotation, float).T
    if offset is not None:
        x = x + np.asarray(offset, float)
    point_data = {"displacement": u}
    for name, f in (fields or {}).items():
        f = np.asarray(f, float)
        if f.shape[:2] != (n1, n2):
            raise ValueError(f"field {name!r} has shape {f.shape}; the grid is ({n1}, {n2})")
        point_data[name] = f.reshape(n1 * n2, *f.shape[2:])
    wrap1 = model.space.basis1.kind == "periodic"
    wrap2 = model.space.basis2.kind == "periodic"
    return meshio.Mesh(x, [("quad", _quads(n1, n2, wrap1, wrap2))], point_data=point_data)


def walls_mesh(system, q: np.ndarray, s: float = 0.0, n_per_element: int = 4):
    """Every wall of a :class:`~shellfe.walls.WallSystem` at load ``s`` in one :class:`meshio.Mesh` (each wall
    in its frame: the prescribed rigid motion of wall 0 included), with point data ``displacement`` [nm] and
    cell data ``wall`` (0 innermost)."""
    meshio = _meshio()
    points, cells, disp, wall = [], [], [], []
    base = 0
    for k, (model, (u_ax, alpha)) in enumerate(zip(system.models, system.frames(s))):
        b1, b2 = model.space.basis1, model.space.basis2
        n1 = b1.n_elements * n_per_element + 1
        n2 = b2.n_elements * n_per_element
        c, sn = np.cos(alpha), np.sin(alpha)
        R = np.array([[1.0, 0.0, 0.0], [0.0, c, -sn], [0.0, sn, c]])
        m = surface_mesh(model, q[system.sl(k)], n1, n2, rotation=R, offset=np.array([u_ax, 0.0, 0.0]))
        points.append(m.points)
        cells.append(m.cells[0].data + base)
        disp.append(m.point_data["displacement"])
        wall.append(np.full(len(m.cells[0].data), k))
        base += len(m.points)
    return meshio.Mesh(np.concatenate(points), [("quad", np.concatenate(cells))],
                       point_data={"displacement": np.concatenate(disp)}, cell_data={"wall": [np.concatenate(wall)]})
