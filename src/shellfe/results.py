"""A solved load path as a labeled dataset: the one place where a :class:`~shellfe.solve.PathResult` becomes
an :class:`xarray.Dataset` (:meth:`PathResult.to_dataset`); callers add their own outputs along the same
load coordinate."""
from __future__ import annotations

import json
from typing import Any

import numpy as np
import xarray as xr


def path_dataset(res: Any, coord: str, values: np.ndarray, max_iter: int, force_units: str = "1",
                 coord_attrs: dict | None = None) -> xr.Dataset:
    """Per converged step along ``coord`` (its first ``len(res.steps)`` ``values``): the Newton diagnostics
    (iterations, kept-tangent corrections, negative pivots, shifted iterations, factorizations, evaluations,
    final residual and residual history per ``iteration`` [``force_units``], assembly and solve time [s])."""
    steps = res.steps
    n = len(steps)
    hist = np.full((n, max_iter + 1), np.nan)
    for k, st in enumerate(steps):
        hist[k, :len(st.residuals)] = st.residuals[:max_iter + 1]
    ds = xr.Dataset(coords={coord: np.asarray(values, float)[:n], "iteration": np.arange(max_iter + 1)})
    if coord_attrs:
        ds[coord].attrs.update(coord_attrs)
    ds["iteration"].attrs.update(units="1", long_name="Newton iteration")

    def add(name, data, units, long_name, dims=(coord,)):
        ds[name] = (dims, data)
        ds[name].attrs.update(units=units, long_name=long_name)

    add("newton_iterations", np.asarray([st.iterations for st in steps], int), "1",
        "Newton iterations of the (last sub-)step")
    add("kept_tangent_corrections", np.asarray([st.reused for st in steps], int), "1",
        "corrections of the step made with a tangent kept from an earlier state (0: fresh tangents only)")
    add("negative_pivots", np.asarray([st.negative_pivots for st in steps], int), "1",
        "negative eigenvalues of the last reduced tangent factorized in the step (0: stable; -1: unknown or no "
        "iteration)")
    add("tangent_shifts", np.asarray([len(st.shifts) for st in steps], int), "1",
        "Newton iterations with a shifted (indefinite) tangent")
    add("factorizations", np.asarray([st.factorizations for st in steps], int), "1",
        "sparse LU factorizations in the step (shift search included)")
    add("final_residual", np.asarray([st.residuals[-1] for st in steps], float), force_units,
        "norm of the free-dof residual at convergence")
    add("residual_history", hist, force_units, "free-dof residual norm per Newton iteration", (coord, "iteration"))
    add("time_assembly", np.asarray([st.time_assembly for st in steps], float), "s", "wall time in assembly per step")
    add("time_solve", np.asarray([st.time_solve for st in steps], float), "s",
        "wall time in the sparse solve per step")
    return ds


def failure_record(info: Any) -> str:
    """The record of a step that did not converge (JSON): load value, message, residual history, step lengths,
    tangent shifts, negative pivots, factorizations and evaluations; "" for None."""
    if info is None:
        return ""
    return json.dumps({"s": info.s, "message": info.message, "residuals": info.residuals,
                       "step_lengths": info.step_lengths, "shifts": info.shifts,
                       "negative_pivots": info.negative_pivots, "factorizations": info.factorizations,
                       "evaluations": info.evaluations})
