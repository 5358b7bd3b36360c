"""Energy data for calibration: any scan (dataset, flat list, mapping or array) as :class:`EnergyData` with its
source and hash, the fit-range checks, and the stacking summary of Table pot_comp (meV/atom)."""
from __future__ import annotations

import hashlib
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from . import archive


class CalibrationError(ValueError):
    """Bad calibration input (the message names the argument and the expected range)."""


# -- data ---------------------------------------------------------------------
@dataclass(frozen=True)
class EnergyData:
    """Energy points: ``gaps`` [nm] (N, 3) ordered (g_n, g_a, g_z), ``energy`` [nN/nm] (N,)."""

    gaps: np.ndarray
    energy: np.ndarray
    source: str
    sha256: str
    grid: xr.DataArray | None = None  # the (g_n, g_a, g_z) grid, if the data came as one


def _hash(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest()


def energy_data(data: Any, source: str | None = None, variable: str = "energy") -> EnergyData:
    """Normalize ``data`` (Dataset on a grid or a flat list, mapping, (N, 4) array, or
    a path to an archive) to :class:`EnergyData`."""
    if isinstance(data, EnergyData):
        return data
    if isinstance(data, (str, os.PathLike)):
        path = Path(data)
        if not path.is_file():
            raise CalibrationError(f"data file {str(path)!r} does not exist")
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        out = energy_data(archive.read(path, check=False), source=source or str(path), variable=variable)
        return EnergyData(out.gaps, out.energy, out.source, f"file:{digest}", out.grid)
    if isinstance(data, xr.Dataset):
        if variable not in data:
            raise CalibrationError(f"dataset has no variable {variable!r} (energy per area in nN/nm); "
                                   f"variables: {list(data.data_vars)}")
        units = data[variable].attrs.get("units")
        if units not in (None, "nN/nm", "N/m", "J/m^2"):
            raise CalibrationError(f"variable {variable!r} has units {units!r}; expected nN/nm (= N/m = J/m^2)")
        for c in ("g_n", "g_a", "g_z"):
            if c not in data.coords and c not in data:
                raise CalibrationError(f"dataset lacks coordinate {c!r} [nm]")
            u = data[c].attrs.get("units")
            if u not in (None, "nm"):
                raise CalibrationError(f"coordinate {c!r} has units {u!r}; expected nm")
        src = source or str(data.attrs.get("source", data.attrs.get("method", "in-memory dataset")))
        da = data[variable]
        if set(("g_n", "g_a", "g_z")) <= set(da.dims):
            da = da.transpose("g_n", "g_a", "g_z")
            G = np.stack(np.meshgrid(da.g_n.values, da.g_a.values, da.g_z.values, indexing="ij"), axis=-1)
            gaps, energy, grid = G.reshape(-1, 3), da.values.reshape(-1), da
        elif da.ndim == 1:
            gaps = np.stack([np.broadcast_to(data[c].values, da.shape) for c in ("g_n", "g_a", "g_z")], axis=-1)
            energy, grid = da.values, None
        else:
            raise CalibrationError(f"variable {variable!r} must have dims (g_n, g_a, g_z) or one point dim, "
                                   f"got {da.dims}")
    elif isinstance(data, Mapping):
        try:
            gaps = np.stack([np.asarray(data[c], dtype=float) for c in ("g_n", "g_a", "g_z")], axis=-1)
            energy = np.asarray(data[variable], dtype=float)
        except KeyError as exc:
            raise CalibrationError(f"mapping lacks key {exc} (need g_n, g_a, g_z [nm] and {variable} [nN/nm])") from None
        src, grid = source or "in-memory mapping", None
    else:
        arr = np.asarray(data, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != 4:
            raise CalibrationError(f"array data must have shape (N, 4) with columns g_n, g_a, g_z [nm], "
                                   f"energy [nN/nm]; got {arr.shape}")
        gaps, energy, src, grid = arr[:, :3], arr[:, 3], source or "in-memory array", None
    gaps = np.asarray(gaps, dtype=float)
    energy = np.asarray(energy, dtype=float)
    if gaps.shape[0] != energy.shape[0] or gaps.shape[0] == 0:
        raise CalibrationError(f"need the same positive number of gaps and energies, got {gaps.shape[0]} and {energy.shape[0]}")
    if not (np.all(np.isfinite(gaps)) and np.all(np.isfinite(energy))):
        raise CalibrationError("data contain NaN or inf")
    if np.any(gaps[:, 0] <= 0):
        raise CalibrationError("normal gaps g_n must be > 0 nm")
    return EnergyData(gaps, energy, src, _hash(gaps, energy), grid)


def _check_range(name: str, rng: Sequence[float] | None, data_gn: np.ndarray) -> tuple[float, float]:
    if rng is None:
        return float(data_gn.min()), float(data_gn.max())
    try:
        lo, hi = (float(v) for v in rng)
    except (TypeError, ValueError):
        raise CalibrationError(f"{name} must be a pair (g_n_min, g_n_max) in nm, got {rng!r}") from None
    if not (0.0 < lo < hi):
        raise CalibrationError(f"{name} must satisfy 0 < g_n_min < g_n_max [nm], got ({lo}, {hi})")
    return lo, hi


# -- Table pot_comp ------------------------------------------------------------------
STACKINGS = {"AA": (0.0, 0.0), "AB": (1.0, 0.0), "SP": (1.5, 0.0)}  # (g_a, g_z) in units of a_cc


def _meV_per_atom(e: np.ndarray | float, a_cc: float) -> np.ndarray | float:
    return e * (3.0 * math.sqrt(3.0) / 4.0 * a_cc**2) / 0.1602176634 * 1.0e3


def stacking_summary(source: Any, a_cc: float = 0.1397, gn_window: Sequence[float] = (0.30, 0.40)) -> dict[str, float]:
    """The quantities of Table pot_comp from a grid dataset or a law.

    ``source``: a grid dataset / archive path (energies interpolated in ``g_n`` by a cubic
    spline) or a :class:`contactlaws.ContactLaw`. Returns ``Psi_AB`` [meV/atom] at
    ``d0_AB``, ``dPsi_AA = Psi_AA - Psi_AB`` and ``dPsi_SP = Psi_SP - Psi_AB`` [meV/atom]
    at ``d0_AB``, and the equilibrium separations ``d0_AA, d0_AB, d0_SP`` [nm] (minima in
    ``gn_window``). Energies per atom of one sheet.
    """
    from scipy.interpolate import CubicSpline
    from scipy.optimize import minimize_scalar

    lo, hi = _check_range("gn_window", gn_window, np.array([0.1, 10.0]))
    curves = {}
    if hasattr(source, "evaluate"):
        a_cc = float(getattr(source.parameters, "a_cc", a_cc))
        for k, (fa, fz) in STACKINGS.items():
            curves[k] = (lambda x, fa=fa, fz=fz: float(source.evaluate(np.array([x, fa * a_cc, fz * a_cc]), order=0).energy))
    else:
        grid = energy_data(source).grid
        if grid is None:
            raise CalibrationError("stacking_summary needs a (g_n, g_a, g_z) grid dataset or a law")
        for k, (fa, fz) in STACKINGS.items():
            ja = np.argmin(np.abs(grid.g_a.values - fa * a_cc))
            jz = np.argmin(np.abs(grid.g_z.values - fz * a_cc))
            if abs(grid.g_a.values[ja] - fa * a_cc) > 1e-6 or abs(grid.g_z.values[jz] - fz * a_cc) > 1e-6:
                raise CalibrationError(f"grid lacks the {k} point (g_a, g_z) = ({fa * a_cc:.6g}, {fz * a_cc:.6g}) nm")
            spline = CubicSpline(grid.g_n.values, grid.values[:, ja, jz])
            curves[k] = (lambda x, s=spline: float(s(x)))
    out: dict[str, float] = {}
    for k, f in curves.items():
        r = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7})
        out[f"d0_{k}"] = float(r.x)
    d = out["d0_AB"]
    out["Psi_AB"] = float(_meV_per_atom(curves["AB"](d), a_cc))
    out["dPsi_AA"] = float(_meV_per_atom(curves["AA"](d) - curves["AB"](d), a_cc))
    out["dPsi_SP"] = float(_meV_per_atom(curves["SP"](d) - curves["AB"](d), a_cc))
    return out
