"""One scene at several fidelities: :func:`compare` (side by side, with errors against a reference and the cost
of each) and :func:`auto` (the cheapest model that meets a tolerance). The runners are :func:`cntstudies.fidelity.run`."""
from __future__ import annotations

import json
import math
import sys
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import xarray as xr

from contactlaws import archive

from .scene import Scene
from .fidelities import RUNNERS, order
from .fidelity import ENGINE_PROGRESS, _amplitude, run
from .runners_base import FidelityUnavailable


def compare(scene: Scene, fidelities: Iterable[str] | dict[str, tuple[str, dict[str, Any]]] = ("analytical", "rigid"),
            *, reference: str | None = None, isolate: bool = False, progress: bool = False) -> xr.Dataset:
    """Run ``fidelities`` on ``scene`` into one dataset along ``fidelity``.

    ``fidelities`` are fidelity names, or a mapping ``label -> (fidelity,
    scene changes)`` to compare models that differ in more than the fidelity,
    e.g. ``{"paper law": ("rigid", {}), "multishell": ("rigid", {"law":
    {"name": "multishell", "parameters": "LJ-scan-K3"}}), "MD rigid":
    ("atomistic", {"atomistic": {"relax": False}})}``.
    ``reference`` (default: the most expensive fidelity that succeeded) gives
    ``error_max`` [nN or nN nm] = ``max |output - reference|`` over the path and
    ``error_rel`` = error_max / reference amplitude (NaN if that amplitude is
    zero). A fidelity that fails is kept with ``status`` = its error and NaN
    output: nothing is dropped silently.
    """
    specs = dict(fidelities) if isinstance(fidelities, dict) else {f: (f, {}) for f in dict.fromkeys(fidelities)}
    fids = list(specs)
    if not fids:
        raise ValueError("fidelities must name at least one fidelity")
    for label, (f, _) in specs.items():
        if f not in RUNNERS:
            raise ValueError(f"unknown fidelity {f!r} (for {label!r}); known: {', '.join(order())}")
    iterator: Iterable[str] = fids
    token = ENGINE_PROGRESS.set(bool(progress))          # engines show their load steps too
    if progress:
        try:
            from tqdm import tqdm

            iterator = tqdm(fids, desc=scene.name, unit="fidelity")
        except ImportError:
            pass
    try:
        ds = _compare_runs(scene, specs, fids, iterator, isolate, reference)
    finally:
        ENGINE_PROGRESS.reset(token)
    return ds


def _compare_runs(scene, specs, fids, iterator, isolate, reference):
    values = scene.path_values()
    var, out = scene.loading.variable, scene.loading.output
    curves, status, attrs, lists = {}, {}, {}, {"simplifications": {}, "warnings": {}}
    for f in iterator:
        if hasattr(iterator, "set_postfix_str"):
            iterator.set_postfix_str(f)
        fid_name, changes = specs[f]
        try:
            ds = run(scene.with_changes(**changes) if changes else scene, fid_name, isolate=isolate)
            curves[f] = np.interp(values, ds[var].values, ds[out].values) if ds.sizes[var] != values.size \
                or not np.allclose(ds[var].values, values) else ds[out].values
            status[f], attrs[f] = "ok", ds.attrs
            for name, by_fid in lists.items():
                by_fid[f] = archive.list_of(ds, name)
        except (FidelityUnavailable, ValueError, RuntimeError, ArithmeticError) as exc:
            curves[f] = np.full(values.size, np.nan)
            status[f], attrs[f] = f"failed: {type(exc).__name__}: {exc}", {}
    ok = [f for f in fids if status[f] == "ok"]
    if reference is None:
        reference = max(ok, key=lambda f: order().index(specs[f][0])) if ok else fids[-1]
    if reference not in fids:
        raise ValueError(f"reference {reference!r} is not among the fidelities {fids}")
    ref = curves[reference]
    amp_ref = _amplitude(ref)
    unit = scene.output_units
    err = np.array([np.nanmax(np.abs(curves[f] - ref)) if status[f] == "ok" and status[reference] == "ok"
                    else math.nan for f in fids])
    ds = xr.Dataset(
        {
            out: (("fidelity", var), np.stack([curves[f] for f in fids])),
            "amplitude": (("fidelity",), np.array([_amplitude(curves[f]) for f in fids]),
                          {"units": unit, "long_name": "max - min of the output over the path"}),
            "error_max": (("fidelity",), err, {"units": unit, "long_name": f"max |output - {reference}| over the path"}),
            "error_rel": (("fidelity",), err / amp_ref if amp_ref > 0 else np.full(len(fids), math.nan),
                          {"units": "1", "long_name": f"error_max / amplitude of {reference}"}),
            "wall_time": (("fidelity",), np.array([attrs[f].get("wall_time_s", math.nan) for f in fids]),
                          {"units": "s", "long_name": "wall-clock time of the run"}),
            "peak_memory": (("fidelity",), np.array([attrs[f].get("peak_memory_mib", math.nan) for f in fids]),
                            {"units": "1048576 byte", "long_name": "peak memory of the run [MiB]"}),
            "size": (("fidelity",), np.array([attrs[f].get("size", -1) for f in fids]),
                     {"units": "1", "long_name": "model size (see size_kind)"}),
            "size_kind": (("fidelity",), np.array([attrs[f].get("size_kind", "") for f in fids], dtype=object).astype(str),
                          {"units": "1", "long_name": "what size counts"}),
            "status": (("fidelity",), np.array([status[f] for f in fids]).astype(str),
                       {"units": "1", "long_name": "'ok' or the error of the run"}),
        },
        coords={"fidelity": ("fidelity", np.array(fids).astype(str), {"units": "1", "long_name": "model fidelity"}),
                var: values},
    )
    law = None
    try:
        law = scene.law_instance()
    except Exception:  # the law itself may be the reason of failures; they are in status
        pass
    ds.attrs.update(archive.provenance("comparison", law, scene=scene.name, scene_json=scene.model_dump_json(),
                                       reference=reference, fidelities=",".join(fids)))
    ds = archive.with_list(ds, "simplifications", lists["simplifications"], dim="simplification", by="fidelity",
                           long_name="simplifications each fidelity applied (padded with empty text)")
    ds = archive.with_list(ds, "warnings", lists["warnings"], dim="warning", by="fidelity",
                           long_name="the warnings of each run (padded with empty text)")
    return archive.annotate(ds)


def auto(scene: Scene, tolerance: float, *, levels: Sequence[Sequence[tuple[str, dict[str, Any]]]] | None = None,
         max_fe_refinements: int = 3, progress: bool = False) -> xr.Dataset:
    """The cheapest model whose output is converged to a relative ``tolerance``.

    ``levels`` are models of increasing richness; each level lists equivalent
    alternatives in order of cost (the first that can run represents it).
    Level *i* is accepted when ``max |out_i - out_{i+1}| <= tolerance * amplitude(out_{i+1})``.
    Default: rigid tubes (``analytical``, else ``rigid``: the same physics, the
    closed form is cheaper), then ``fe`` on its automatic mesh with ``fe.tolerance = tolerance``
    (which climbs its own mesh ladder from the coarsest level with two-level checks, see
    :func:`run_auto_mesh`): rigid is chosen when it agrees with the converged shell, else the
    shell. With an explicit (``fixed``) scene mesh, ``fe`` on that mesh refined by 2 in each
    direction up to ``max_fe_refinements`` times. The trail of decisions is stored in the
    attribute ``auto`` (JSON); a result whose convergence is not established has
    ``auto_converged = 0``.
    """
    if not (tolerance > 0 and math.isfinite(tolerance)):
        raise ValueError(f"tolerance must be a positive relative tolerance, got {tolerance!r}")
    if levels is None:
        levels = [[("analytical", {}), ("rigid", {})]]
        if scene.kind == "tubes" and scene.fe.mesh == "fixed":
            mesh = scene.fe.fixed_mesh()
            levels += [[("fe", {"n_axial": mesh["n_axial"] * 2**k, "n_circ": mesh["n_circ"] * 2**k})]
                       for k in range(max_fe_refinements + 1)]
        elif scene.kind == "tubes":        # the shell on its own tolerance-driven mesh
            levels += [[("fe", {"tolerance": min(tolerance, 0.5)})]]
    token = ENGINE_PROGRESS.set(bool(progress))
    try:
        return _auto_levels(scene, tolerance, levels, progress)
    finally:
        ENGINE_PROGRESS.reset(token)


def _auto_levels(scene, tolerance, levels, progress):
    out = scene.loading.output
    trail: list[dict[str, Any]] = []
    previous: tuple[str, xr.Dataset] | None = None
    for level in levels:
        ds, label = None, ""
        for fid, fe_changes in level:
            sc = scene.with_changes(fe=fe_changes) if fe_changes else scene
            label = f"{fid}{' ' + json.dumps(fe_changes) if fe_changes else ''}"
            if progress:
                print(f"auto: running {label}", file=sys.stderr, flush=True)
            try:
                ds = run(sc, fid)
                break
            except FidelityUnavailable as exc:
                trail.append({"candidate": label, "skipped": str(exc)})
        if ds is None:
            continue
        entry: dict[str, Any] = {"candidate": label, "wall_time_s": ds.attrs["wall_time_s"],
                                 "amplitude": _amplitude(ds[out].values)}
        trail.append(entry)
        if previous is not None:
            prev_label, prev = previous
            diff = float(np.max(np.abs(prev[out].values - ds[out].values)))
            scale = _amplitude(ds[out].values)
            entry["difference_to_previous"] = diff
            if diff <= tolerance * scale:
                prev.attrs.update(auto=json.dumps(trail), auto_converged=1,
                                  auto_reason=f"{prev_label} agrees with {label}: {diff:.3e} <= {tolerance} x {scale:.3e}")
                return prev
        previous = (label, ds)
    if previous is None:
        raise FidelityUnavailable("no candidate fidelity could run this scene")
    label, ds = previous
    if int(ds.attrs.get("mesh_tolerance_met", 0)):
        sel = json.loads(ds.attrs["mesh_selection"])
        ds.attrs.update(auto=json.dumps(trail), auto_converged=1,
                        auto_reason=f"{label} on its automatic mesh ({sel['reason']}); the cheaper levels differ by "
                                    f"more than the tolerance")
        return ds
    ds.attrs.update(auto=json.dumps(trail), auto_converged=0,
                    auto_reason="no two successive levels agreed within the tolerance; richest result returned")
    return ds
