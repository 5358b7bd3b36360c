"""Atom builders: flat graphene bilayers, nanotubes of any chirality, coaxial tubes.

All lengths in nm (the toolkit's unit); :meth:`Structure.write_data` converts
to Angstrom for LAMMPS (``units metal``, ``atom_style full``). The graphene
lattice has a C-C bond along x: the armchair direction ``e_a`` is x and the
zigzag direction ``e_z`` is y, so the rectangular cell is ``l_a = 3 a_cc`` by
``l_z = sqrt(3) a_cc`` with 4 atoms. A top-sheet shift ``(g_a, g_z) = (0, 0)``
is AA stacking, ``(a_cc, 0)`` AB and ``(1.5 a_cc, 0)`` SP (Fig. stacking).

Nanotubes are rolled from the same lattice (Dresselhaus et al.): chiral
vector ``C_h = n a1 + m a2``, translation ``T = t1 a1 + t2 a2`` with
``t1 = (2m+n)/d_R``, ``t2 = -(2n+m)/d_R``, ``d_R = gcd(2n+m, 2m+n)``;
radius ``R = sqrt(3) a_cc sqrt(n^2+nm+m^2) / (2 pi)``; the tube axis is +e1 (x),
centred on y = z = 0.
"""
from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from contactlaws.nanotube import Nanotube

if TYPE_CHECKING:
    import xarray as xr

#: C-C bond length of the paper (Table potential_param) [nm]
A_CC = 0.1397
#: mass of carbon [g/mol]
CARBON_MASS = 12.011


@dataclass
class Structure:
    """Atoms in a box.

    positions [nm] (N, 3); ``types`` (1-based LAMMPS atom types) and
    ``molecules`` (layer / wall ids, 1-based) per atom; ``box`` [nm] (3, 2)
    lower/upper bounds; ``periodic`` per axis; ``info`` free metadata.
    """

    positions: np.ndarray
    types: np.ndarray
    molecules: np.ndarray
    box: np.ndarray
    periodic: tuple[bool, bool, bool]
    info: dict = field(default_factory=dict)

    @property
    def n_atoms(self) -> int:
        return int(self.positions.shape[0])

    def to_ase(self):
        """The structure as an :class:`ase.Atoms` (optional extra ``[ase]``): carbon atoms at the positions in
        Angstrom with the box's lower corner at the origin, the box as an orthorhombic cell, ``pbc`` from
        ``periodic``; the molecule (layer or wall) ids as ``tags`` and the LAMMPS types as the array
        ``lammps_type``."""
        try:
            from ase import Atoms
        except ImportError as exc:
            raise ImportError("Structure.to_ase needs ASE: pip install 'graphene-contact[ase]'") from exc
        lo = self.box[:, 0]
        atoms = Atoms("C" * self.n_atoms, positions=(self.positions - lo) * 10.0,
                      cell=np.diag((self.box[:, 1] - lo) * 10.0), pbc=self.periodic)
        atoms.set_tags(np.asarray(self.molecules, int))
        atoms.new_array("lammps_type", np.asarray(self.types, int))
        return atoms

    @classmethod
    def from_ase(cls, atoms, info: dict | None = None) -> "Structure":
        """A structure from an :class:`ase.Atoms` with an orthorhombic cell (positions in Angstrom to nm); types
        from the array ``lammps_type`` (else 1), molecules from the tags (else 1)."""
        cell = np.asarray(atoms.cell[:], float)
        if np.abs(cell - np.diag(np.diag(cell))).max() > 1e-9 * max(1.0, np.abs(cell).max()):
            raise ValueError("Structure.from_ase needs an orthorhombic cell (a diagonal cell matrix)")
        n = len(atoms)
        types = atoms.arrays["lammps_type"] if "lammps_type" in atoms.arrays else np.ones(n, int)
        tags = atoms.get_tags()
        molecules = tags if np.any(tags) else np.ones(n, int)
        box = np.stack([np.zeros(3), np.diag(cell) / 10.0], axis=1)
        return cls(np.asarray(atoms.positions, float) / 10.0, np.asarray(types, int), np.asarray(molecules, int), box,
                   tuple(bool(p) for p in atoms.pbc), dict(info or {}))

    def boundary(self) -> str:
        """LAMMPS ``boundary`` argument (non-periodic axes shrink-wrapped, so no atom is lost)."""
        return " ".join("p" if p else "s" for p in self.periodic)

    def write_data(self, path: str | os.PathLike[str]) -> Path:
        """Write a LAMMPS data file (``atom_style full``, Angstrom) atomically."""
        path = Path(path)
        x = self.positions * 10.0
        b = self.box * 10.0
        ntypes = int(self.types.max())
        lines = ["graphene-contact structure (Angstrom)", "", f"{self.n_atoms} atoms", f"{ntypes} atom types", ""]
        for (lo, hi), ax in zip(b, "xyz"):
            lines.append(f"{lo:.10f} {hi:.10f} {ax}lo {ax}hi")
        lines += ["", "Masses", ""] + [f"{t} {CARBON_MASS}" for t in range(1, ntypes + 1)]
        lines += ["", "Atoms # full", ""]
        lines += [f"{i + 1} {int(self.molecules[i])} {int(self.types[i])} 0.0 {p[0]:.10f} {p[1]:.10f} {p[2]:.10f}"
                  for i, p in enumerate(x)]
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", dir=path.parent)
        with os.fdopen(fd, "w") as fh:
            fh.write("\n".join(lines) + "\n")
        os.replace(tmp, path)
        return path


def _check_positive(name: str, value: float) -> None:
    if not (isinstance(value, (int, float, np.floating, np.integer)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


def _check_count(name: str, value: int, minimum: int = 1) -> None:
    if not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")


def graphene_sheet(na: int, nz: int, a_cc: float = A_CC) -> np.ndarray:
    """Atoms [nm] (4 na nz, 2) of a periodic sheet of ``na x nz`` rectangular cells
    (``3 a_cc`` along x = armchair, ``sqrt(3) a_cc`` along y = zigzag)."""
    _check_count("na", na)
    _check_count("nz", nz)
    _check_positive("a_cc", a_cc)
    h = math.sqrt(3.0) / 2.0
    basis = np.array([[0.0, 0.0], [1.0, 0.0], [1.5, h], [2.5, h]]) * a_cc
    i, j = np.meshgrid(np.arange(na), np.arange(nz), indexing="ij")
    shifts = np.stack([i.ravel() * 3.0 * a_cc, j.ravel() * 2.0 * h * a_cc], axis=-1)
    return (shifts[:, None, :] + basis[None, :, :]).reshape(-1, 2)


def flat_bilayer(g_n: float, g_a: float = 0.0, g_z: float = 0.0, na: int = 6, nz: int = 10,
                 a_cc: float = A_CC, vacuum: float = 2.0) -> Structure:
    """Two periodic AA-aligned sheets, the top one shifted by ``(g_a, g_z)`` [nm] and
    lifted by ``g_n`` [nm] (Fig. stacking). Bottom: type 1 / molecule 1, top: type 2 /
    molecule 2. The box is ``na*3 a_cc`` by ``nz*sqrt(3) a_cc``, periodic in x and y,
    with ``vacuum`` [nm] above and below (non-periodic z)."""
    _check_positive("g_n", g_n)
    _check_positive("vacuum", vacuum)
    for name, v in (("g_a", g_a), ("g_z", g_z)):
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")
    xy = graphene_sheet(na, nz, a_cc)
    lx, ly = na * 3.0 * a_cc, nz * math.sqrt(3.0) * a_cc
    top = xy + np.array([g_a, g_z])
    top[:, 0] %= lx
    top[:, 1] %= ly
    n = xy.shape[0]
    pos = np.zeros((2 * n, 3))
    pos[:n, :2] = xy
    pos[n:, :2] = top
    pos[n:, 2] = g_n
    box = np.array([[0.0, lx], [0.0, ly], [-vacuum, g_n + vacuum]])
    info = dict(kind="flat_bilayer", na=na, nz=nz, a_cc=a_cc, g_n=g_n, g_a=g_a, g_z=g_z,
                atoms_per_sheet=n, area=lx * ly)
    return Structure(pos, np.repeat([1, 2], n), np.repeat([1, 2], n), box, (True, True, False), info)


def _lattice_vectors(a_cc: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = math.sqrt(3.0) * a_cc
    a1 = a * np.array([math.sqrt(3.0) / 2.0, 0.5])
    a2 = a * np.array([math.sqrt(3.0) / 2.0, -0.5])
    return a1, a2, np.array([a_cc, 0.0])


def nanotube(n: int, m: int, cells: int, a_cc: float = A_CC) -> tuple[np.ndarray, Nanotube]:
    """Atoms [nm] (cells * atoms_per_cell, 3) of an ideal CNT(n, m), ``cells`` axial periods
    long, axis +e1 from x = 0 to ``cells * T``, centred on y = z = 0; and its geometry
    (:class:`contactlaws.nanotube.Nanotube`, the one nanotube class of the toolkit)."""
    geo = Nanotube(n, m, a_cc)
    _check_count("cells", cells)
    a1, a2, b = _lattice_vectors(a_cc)
    d = geo.d_R
    t1, t2 = (2 * m + n) // d, -(2 * n + m) // d
    C = n * a1 + m * a2
    T = t1 * a1 + t2 * a2
    corners = np.array([[0, 0], [n, m], [cells * t1, cells * t2], [n + cells * t1, m + cells * t2]])
    i = np.arange(corners[:, 0].min() - 1, corners[:, 0].max() + 2)
    j = np.arange(corners[:, 1].min() - 1, corners[:, 1].max() + 2)
    I, J = np.meshgrid(i, j, indexing="ij")
    lat = I.ravel()[:, None] * a1 + J.ravel()[:, None] * a2
    pts = np.concatenate([lat, lat + b])
    s = pts @ C / (C @ C)
    t = pts @ T / (T @ T)
    eps = 1e-9
    keep = (s >= -eps) & (s < 1.0 - eps) & (t >= -eps) & (t < cells - eps)
    s, t = s[keep], t[keep]
    expected = geo.atoms_per_cell * cells
    if s.size != expected:  # pragma: no cover - a bug in the builder
        raise RuntimeError(f"CNT({n},{m}) builder found {s.size} atoms, expected {expected}")
    theta = 2.0 * math.pi * s
    R = geo.radius
    xyz = np.stack([t * geo.axial_period, R * np.cos(theta), R * np.sin(theta)], axis=-1)
    order = np.lexsort((theta, xyz[:, 0]))
    return xyz[order], geo


def coaxial_tubes(chiralities: list[tuple[int, int]], cells: list[int] | int, a_cc: float = A_CC,
                  periodic: bool = True, vacuum: float = 2.0, tol: float = 1e-6, centered: bool = False) -> Structure:
    """Coaxial multi-walled tube, innermost first: wall k gets type k+1 and molecule k+1.

    ``cells`` (one per wall or one for all) axial periods; all walls must have the
    same length (within ``tol`` [nm]), unless ``centered`` (finite tubes only): then the walls may differ in
    length and share their axial centre (e.g. a short inner tube inside a longer outer one). With ``periodic``
    the box is periodic along the axis (infinite tubes, no edges); otherwise the tubes are finite with
    ``vacuum`` [nm] at each end of the longest.
    """
    if centered and periodic:
        raise ValueError("centered walls of different lengths need finite tubes (periodic=False)")
    if len(chiralities) < 1:
        raise ValueError("chiralities must list at least one (n, m)")
    cells_list = [cells] * len(chiralities) if isinstance(cells, (int, np.integer)) else list(cells)
    if len(cells_list) != len(chiralities):
        raise ValueError(f"cells has {len(cells_list)} entries for {len(chiralities)} walls")
    walls = [nanotube(n, m, c, a_cc) for (n, m), c in zip(chiralities, cells_list)]
    lengths = [c * g.axial_period for (_, g), c in zip(walls, cells_list)]
    if max(lengths) - min(lengths) > tol and not centered:
        raise ValueError(f"walls have different lengths {lengths} nm; choose cells so that they match")
    radii = [g.radius for _, g in walls]
    if any(r2 <= r1 for r1, r2 in zip(radii, radii[1:])):
        raise ValueError(f"walls must be listed innermost first with increasing radius, got radii {radii} nm")
    L = max(lengths)
    shift = [np.array([(L - l) / 2.0 if centered else 0.0, 0.0, 0.0]) for l in lengths]
    pos = np.concatenate([x + d for (x, _), d in zip(walls, shift)])
    ids = np.concatenate([np.full(len(x), k + 1) for k, (x, _) in enumerate(walls)])
    rmax = radii[-1] + vacuum
    xbox = [0.0, L] if periodic else [-vacuum, L + vacuum]
    box = np.array([xbox, [-rmax, rmax], [-rmax, rmax]])
    info = dict(kind="coaxial_tubes", chiralities=[list(c) for c in chiralities], cells=cells_list,
                radii=radii, length=L, lengths=lengths, periods=[g.axial_period for _, g in walls],
                atoms_per_wall=[len(x) for x, _ in walls], a_cc=a_cc, periodic_axis=periodic)
    return Structure(pos, ids.copy(), ids.copy(), box, (periodic, False, False), info)


def __getattr__(name: str):
    """``TubeGeometry``: now :class:`contactlaws.nanotube.Nanotube` (``period`` is its ``axial_period``); the old
    name is kept for one release, with a warning."""
    if name == "TubeGeometry":
        import warnings

        warnings.warn("cntatomistic.structures.TubeGeometry is contactlaws.nanotube.Nanotube now (its period is "
                      "axial_period)", DeprecationWarning, stacklevel=2)
        return Nanotube
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def structure_variables(ds: xr.Dataset, s, commands: list[str]) -> xr.Dataset:
    """``ds`` with the coaxial structure ``s`` per wall (chirality, axial cells, built radius [nm], atoms), its
    box [nm] and the LAMMPS commands of the run as variables."""
    from contactlaws import archive

    walls = np.arange(len(s.info["chiralities"]))
    ds = ds.assign_coords(wall=("wall", walls, {"units": "1", "long_name": "wall index from the inside out"}))
    ds["wall_chirality"] = ("wall", [f"({n},{m})" for n, m in s.info["chiralities"]],
                            {"units": "1", "long_name": "chirality (n, m) of each wall"})
    ds["cells"] = ("wall", np.asarray(s.info["cells"], int), {"units": "1", "long_name": "axial unit cells of each wall"})
    ds["built_radius"] = ("wall", np.asarray(s.info["radii"], float),
                          {"units": "nm", "long_name": "radius of each wall as built (before relaxation)"})
    ds["atoms_per_wall"] = ("wall", np.asarray(s.info["atoms_per_wall"], int),
                            {"units": "1", "long_name": "atoms of each wall"})
    ds["box"] = (("axis", "bound"), np.asarray(s.box, float), {"units": "nm", "long_name": "simulation box bounds"})
    ds = ds.assign_coords(axis=("axis", ["x", "y", "z"], {"units": "1", "long_name": "Cartesian axis"}),
                          bound=("bound", ["lo", "hi"], {"units": "1", "long_name": "lower or upper bound"}))
    return archive.with_list(ds, "lammps_commands", list(commands), dim="lammps_command",
                             long_name="LAMMPS commands that set up the run")
