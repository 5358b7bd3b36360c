"""What every fidelity runner shares: its errors and the standard curve dataset (archive schema)."""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import xarray as xr

from contactlaws import archive

from .scene import Scene


class FidelityUnavailable(RuntimeError):
    """A fidelity cannot model this scene (or its backend is not installed)."""


class FidelityWarning(UserWarning):
    """A warning raised inside a fidelity run (also recorded in the result's ``warnings``)."""


def curve_dataset(scene: Scene, values: np.ndarray, output: np.ndarray, fidelity: str, law: Any,
                  simplifications: Sequence[str], size: int, size_kind: str,
                  energy: np.ndarray | None = None, **attrs: Any) -> xr.Dataset:
    """The standard curve of a scene at one fidelity (archive schema)."""
    var = scene.loading.variable
    data = {scene.loading.output: ((var,), np.asarray(output, dtype=float))}
    if energy is not None:
        data["interaction_energy"] = ((var,), np.asarray(energy, dtype=float))
    ds = xr.Dataset(data, coords={var: np.asarray(values, dtype=float)})
    if energy is not None and scene.kind == "bilayer":
        ds = ds.rename({"interaction_energy": "energy"})
    geometry: dict[str, Any] = {}
    if scene.tubes is not None:
        r_in, r_out = scene.resolved_radii
        geometry = dict(tube_pair=str(scene.tubes.pair), length_nm=scene.tubes.resolved_length,
                        r_inner_nm=r_in, r_outer_nm=r_out)
    else:
        geometry = dict(g_n_nm=scene.bilayer.g_n, direction=str(scene.bilayer.direction),
                        offset_nm=list(scene.bilayer.offset))
    ds.attrs.update(archive.provenance(
        fidelity, law, scene=scene.name, scene_json=scene.model_dump_json(), **geometry,
        size=int(size), size_kind=size_kind, **attrs))
    ds = archive.with_list(ds, "simplifications", list(simplifications), dim="simplification",
                           long_name="simplifications the fidelity applied to the scene")
    return archive.annotate(ds)
