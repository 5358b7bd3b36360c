"""The fidelity ladder: one scene, many models, with the measured cost of each.

Fidelities (cheapest first):

==============  =============================================================  ==================
name            model                                                          size
==============  =============================================================  ==================
``analytical``  closed form for rigid tubes (:mod:`contactlaws.analytical`)    Fourier terms
``rigid``       quadrature over the rigid slave (:mod:`contactlaws.rigid`)     quadrature points
``fe``          shell FE slave, rigid master (:mod:`shellfe`)                  degrees of freedom
``fe-both``     every wall a shell FE, no rigid master (:mod:`shellfe.walls`)  degrees of freedom
``atomistic``   LAMMPS molecular statics (:mod:`cntatomistic`)                 atoms
==============  =============================================================  ==================

Every runner returns a curve in the archive schema (``pullout_force(u)`` or ``twisting_moment(phi)``) with the
attributes ``fidelity``, ``simplifications`` (what the model left out because the scene did not ask for it),
``size`` and ``size_kind``. :func:`run` adds the cost (``wall_time_s``, ``peak_memory_mib``); :func:`compare` runs
several fidelities into one dataset along ``fidelity`` with errors against a reference; :func:`auto` picks the
cheapest model that meets a tolerance.

Peak memory: ``tracemalloc`` (Python and NumPy allocations) in process, or the peak resident set of a fresh child
process with ``isolate=True`` (which also counts LAMMPS and other native memory).
"""
from __future__ import annotations

import contextvars
import importlib
import importlib.util
import json
import math
import threading
import time
import tracemalloc
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import xarray as xr

from contactlaws import analytical, archive, rigid  # noqa: F401  (imported here, not inside the timed runs)
from contactlaws.interface import GapError
from . import lattice_stiffness
from .runners_base import FidelityUnavailable, FidelityWarning, curve_dataset  # noqa: F401
from .runners_md import _run_flat_atomistic, run_atomistic  # noqa: F401
from .runners_rigid import _rigid_model, _rigid_simplifications, _run_flat, _uphi, run_analytical, run_rigid  # noqa: F401
from .runners_rigid import AliasingWarning, check_path_aliasing  # noqa: F401
from .scene import Scene
from .fidelities import CAPABILITIES, RUNNERS, Capabilities, capabilities, order, register_fidelity  # noqa: F401
from .shell_configs import NEWTON_RTOL_PER_TOLERANCE, _check_fe_scene, fe_both_config, fe_config, newton_for  # noqa: F401

#: whether the engines show a progress bar over their load steps (set by compare/auto with progress=True)
ENGINE_PROGRESS: contextvars.ContextVar[bool] = contextvars.ContextVar("engine_progress", default=False)


def _runner(fidelity: str) -> Callable[..., xr.Dataset]:
    if fidelity not in RUNNERS:
        raise ValueError(f"unknown fidelity {fidelity!r}; known: {', '.join(order())}")
    module, _, name = RUNNERS[fidelity].partition(":")
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        raise FidelityUnavailable(f"fidelity {fidelity!r} needs module {module!r}: {exc}") from None
    fn = getattr(mod, name, None)
    if fn is None:
        raise FidelityUnavailable(f"fidelity {fidelity!r}: {module}.{name} does not exist (not implemented yet)")
    return fn


def _run_engine(run: Callable[..., xr.Dataset], cfg: Any, scene: Scene, what: str) -> xr.Dataset:
    """Run a shell engine under the scene's below-limit policy (the engine builds its own law
    instance); a non-converged run raises with the engine's failure record."""
    from contactlaws.interface import ConservativeRangeWarning

    with warnings.catch_warnings():
        policy = scene.law.below_limit
        if policy != "warn":
            warnings.simplefilter(policy, ConservativeRangeWarning)
        try:
            ds = run(cfg, progress=ENGINE_PROGRESS.get())
        except ConservativeRangeWarning as exc:
            raise GapError(str(exc)) from None
    if not int(ds.attrs.get("converged", 0)):
        raise RuntimeError(f"{what} did not converge: {ds.attrs.get('failure', '')[:300]}")
    return ds


def run_fe(scene: Scene) -> xr.Dataset:
    """Shell FE slave, rigid master (the paper's Sec. 5-6 model), via :func:`cntstudies.shell_scene.run_scene`;
    ``fe.mesh = "auto"``: on the coarsest mesh that meets ``fe.tolerance`` (:func:`run_auto_mesh`)."""
    check_path_aliasing(scene)
    if scene.fe.mesh == "auto":
        return run_auto_mesh(scene, "fe")
    return _run_fe_fixed(scene)


def _run_fe_fixed(scene: Scene) -> xr.Dataset:
    from cntstudies.shell_scene import run_scene

    cfg = fe_config(scene)
    ds = _run_engine(run_scene, cfg, scene, "shell FE")
    var, out = scene.loading.variable, scene.loading.output
    scale, cell_note = _cell_scale(scene, cfg.resolved()["length"])
    simp = ["rigid master at its (relaxed) radius: only the slave wall deforms (the paper's model)",
            "the slave starts at its chirality radius and relaxes; tubes.radii sets the master radius only",
            "law evaluated to order 2 (Newton tangent), order 0 in line searches",
            f"Newton residual tolerance rtol = {newton_for(scene)['rtol']:.2g} (0.01 x fe.tolerance)"]
    simp.append("surface fields at the requested steps" if scene.outputs.fields else "no field output (not requested)")
    if cell_note:
        simp.append(cell_note)
    res = curve_dataset(scene, ds[var].values, scale * ds[out].values, "fe", scene.law_instance(), simp,
                        size=int(ds.attrs["n_dofs"]), size_kind="degrees of freedom",
                        energy=scale * ds["interaction_energy"].values,
                        slave_axial_strain=float(ds.attrs.get("slave_axial_strain", math.nan)),
                        slave_radius_relaxed=float(ds.attrs.get("slave_radius_relaxed", math.nan)),
                        force_resolution=_force_resolution(ds, scale),
                        **{k: ds.attrs[k] for k in ("wall_time_path_s", "evaluations") if k in ds.attrs})
    return _with_fields(_with_newton(res, ds, var), ds)


def _with_newton(res: xr.Dataset, ds: xr.Dataset, var: str) -> xr.Dataset:
    """The engine's Newton iterations per load step, a variable along the curve's coordinate."""
    if "newton_iterations" in ds:
        res["newton_iterations"] = (var, ds["newton_iterations"].values.astype(int))
        res["newton_iterations"].attrs.update(ds["newton_iterations"].attrs)
    return res


def _with_fields(res: xr.Dataset, ds: xr.Dataset) -> xr.Dataset:
    """The engine's contact fields (dims ``field_step, theta1, theta2``) and their coordinates, into ``res``."""
    names = [n for n in ds.data_vars if "field_step" in ds[n].dims]
    if not names:
        return res
    grid = {"field_step", "theta1", "theta2"}
    coords = {c: ds[c] for c in ds.coords if ds[c].dims and set(ds[c].dims) <= grid}
    return res.assign_coords(coords).assign({n: ds[n] for n in names})


def _force_resolution(ds: xr.Dataset, scale: float) -> float:
    """What an engine curve resolves: the largest free-dof residual norm [nN] at convergence along its path,
    times the cell scale. Force differences below it are convergence noise, not signal."""
    r = ds["final_residual"].values if "final_residual" in ds else np.zeros(1)
    return float(scale * np.max(r)) if r.size else 0.0


def _cell_scale(scene: Scene, cell: float) -> tuple[float, str]:
    """Factor from a periodic cell to the scene's tube length, and the note saying so."""
    if not scene.fe.periodic:
        return 1.0, ""
    L = scene.tubes.resolved_length
    return L / cell, (f"axially periodic cell of {cell:.4f} nm (infinitely long tubes, no ends, mean axial strain 0); "
                      f"force, moment and energy scaled to the tube length {L:.4f} nm")


def run_fe_both(scene: Scene) -> xr.Dataset:
    """Both tubes deformable (no rigid master, no rigid-master error), via :func:`cntstudies.walls.run_walls`;
    ``fe.mesh = "auto"``: on the coarsest mesh that meets ``fe.tolerance`` (:func:`run_auto_mesh`)."""
    check_path_aliasing(scene)
    if scene.fe.mesh == "auto":
        return run_auto_mesh(scene, "fe-both")
    return _run_fe_both_fixed(scene)


def _run_fe_both_fixed(scene: Scene) -> xr.Dataset:
    from cntstudies.walls import run_walls

    cfg = fe_both_config(scene)
    ds = _run_engine(run_walls, cfg, scene, "shell FE (both walls)")
    var, out = scene.loading.variable, scene.loading.output
    geo = cfg.resolved()
    scale, cell_note = _cell_scale(scene, geo["lengths"][0])
    simp = ["both walls deformable shells at their chirality radii, relaxed together (no rigid master)"]
    if cfg.interaction == "atoms":
        simp += [f"no contact law: each wall carries its ideal lattice's atoms, which interact through the pair potential "
                 f"{cfg.pair_potential} (cntstudies.lattice_walls; exact tangent); each moves with its wall"]
    else:
        two = " (symmetric two-half-pass)" if cfg.integration == "both" else ""
        simp += [f"integration over the {cfg.integration} wall{two}", "exact contact tangent (law tangent and the "
                 "curvature terms Psi_,g d2g/dy2 of the radial pairing)"]
    simp += [f"Newton residual tolerance rtol = {newton_for(scene)['rtol']:.2g} (0.01 x fe.tolerance)",
             "surface fields on the integrated wall's quadrature grid at the requested steps" if scene.outputs.fields
             else "no field output (not requested)"]
    if cell_note:
        simp.append(cell_note)
    else:
        simp.append(f"finite inner tube inside an outer wall {geo['lengths'][1] - geo['lengths'][0]:.3f} nm longer")
    turn = ds["wall_rotation"].sel(wall=0).values if "wall_rotation" in ds else np.zeros(0)
    if scene.loading.mode == "pullout":
        simp.append(_rotation_note(scene.loading.relative_rotation, turn, ds.attrs))
    radii = archive.list_of(ds, "relaxed_radii") or [np.nan, np.nan]
    res = curve_dataset(scene, ds[var].values, scale * ds[out].values, "fe-both", scene.law_instance(), simp,
                         size=int(ds.attrs["n_dofs"]), size_kind="degrees of freedom",
                         energy=scale * ds["interaction_energy"].values,
                          integration=cfg.integration, r_inner_relaxed=float(radii[0]),
                         r_outer_relaxed=float(radii[1]), force_resolution=_force_resolution(ds, scale),
                         **{k: ds.attrs[k] for k in ("wall_time_relax_s", "wall_time_path_s", "evaluations")
                            if k in ds.attrs})
    if turn.size == res.sizes.get(var, -1):
        res["inner_wall_rotation"] = (var, turn, {"units": "rad", "long_name": "the inner wall's turn about the "
                                                  "axis (loading.relative_rotation 'free': where it turned; "
                                                  "'symmetric': the orientation chosen; 'held': 0)"})
    return _with_fields(_with_newton(res, ds, var), ds)


def _rotation_note(rotation: str, turn: np.ndarray, attrs) -> str:
    """The simplification line of the walls' rotation condition (``turn``: the inner wall's per step [rad])."""
    if rotation == "free":
        return ("the walls free to turn (loading.relative_rotation = 'free'): the inner wall turned by up to "
                f"{np.abs(turn).max(initial=0.0):.2g} rad")
    if rotation == "symmetric":
        classes = attrs.get("orientation_classes_rad")
        classes = json.loads(classes) if isinstance(classes, str) else classes
        which = (f"of least energy at each load among the classes {[f'{c:.4g}' for c in np.atleast_1d(classes)]} rad"
                 if classes is not None else "nearest the built one (one class: no torque, or the law's walls)")
        return ("the walls held at a mirror-symmetric orientation (loading.relative_rotation = 'symmetric', "
                f"cntstudies.orientation), {which}: the inner wall at {np.unique(np.round(turn, 6)).tolist()} rad")
    return "the walls' relative rotation held at zero (loading.relative_rotation = 'held')"


#: coarsest element size of the automatic mesh ladder [nm] and its B-spline degree; level k halves the
#: element size in both directions (so 4^k times the dofs)
AUTO_MESH_H0 = 0.8
AUTO_MESH_DEGREE = 3
AUTO_MESH_MAX_LEVEL = 4
#: elements per wave of the pair's registry pattern around the circumference at level 0 (doubled per level), so
#: that the two levels the ladder compares resolve the moire differently: with 8 elements at both of the
#: first two levels CNT(6,6)@(11,11) gave 0.162 nN and they agreed (converged: 0.1353-0.1357 nN at 20-64); at 10
#: and 20 the ladder sees the change and stops at 20. Zigzag pairs, whose force is the rigid term, stay at level 0
#: (Case 1: 4 x 9, 0.3 % from 4 x 18)
AUTO_MESH_ELEMENTS_PER_WAVE = 1
#: finest level when the walls interact through their atoms (``fe.interaction = "atoms"``): 0.2 nm elements resolve
#: waves down to 0.8 nm, where the Kirchhoff-Love wall is already 28 % stiffer than the lattice; finer ones would
#: follow the lattice's own scale with a wall model wrong there (``docs/fidelity.md``)
AUTO_MESH_MAX_LEVEL_ATOMS = 2


def auto_mesh_level(scene: Scene, fidelity: str, level: int) -> dict[str, int]:
    """Mesh (degree, n_axial, n_circ) of level ``level`` of the automatic ladder for a scene.

    Element size ``h = AUTO_MESH_H0 / 2^level`` [nm] along the axis (over the periodic cell or the
    tube) and around the circumference of the wall that carries ``n_circ`` (the innermost wall for
    ``fe-both``, the slave for ``fe``), and at least :data:`AUTO_MESH_ELEMENTS_PER_WAVE` ``2^level`` elements
    per wave of the registry pattern (:attr:`contactlaws.nanotube.TubePair.registry_wavenumber`)."""
    degree = scene.fe.degree or AUTO_MESH_DEGREE
    probe = scene.with_changes(fe={"mesh": "fixed", "degree": degree, "n_axial": degree + 2, "n_circ": 8})
    if fidelity == "fe-both":
        geo = fe_both_config(probe).resolved()
        length, radius = geo["lengths"][0], geo["radii"][0]
    else:
        cfg = fe_config(probe)
        length = cfg.resolved()["length"]
        radius = scene.tubes.pair.inner.radius if cfg.slave == "inner" else scene.tubes.pair.outer.radius
    h = AUTO_MESH_H0 / 2 ** level
    return {"degree": degree, "n_axial": max(degree + 1, math.ceil(length / h - 1e-9)),
            "n_circ": max(8, math.ceil(2 * math.pi * radius / h - 1e-9),
                          math.ceil(AUTO_MESH_ELEMENTS_PER_WAVE * 2 ** level * scene.tubes.pair.registry_wavenumber
                                    - 1e-9))}


class MeshToleranceWarning(UserWarning):
    """The automatic mesh ladder ended without meeting its tolerance."""


def _amplitude(y: np.ndarray) -> float:
    return float(np.nanmax(y) - np.nanmin(y)) if np.any(np.isfinite(y)) else math.nan


def run_auto_mesh(scene: Scene, fidelity: str) -> xr.Dataset:
    """The curve on the coarsest mesh of the ladder (:func:`auto_mesh_level`) that meets ``fe.tolerance``.

    Two-level check: the full curve on level k, then level k+1 at the load values where level k has its
    maximum and minimum (a two-state probe, each solved from the relaxed state). With
    ``d_k = max |y_k - y_{k+1}|`` at the probe and errors contracting by ``r`` per level,
    ``d_k = e_k (1 - r)``: the error of level k is estimated as ``d_k / (1 - r)`` with the observed
    ``r = d_k / d_{k-1}`` (clamped to [0.1, 0.75]) once two differences are known, else ``r = 1/2``
    (first-order convergence, twice the difference), against ``tolerance x amplitude(y_k)``; a
    zero curve (amplitude below 1e-9 or ten times the curves' ``force_resolution``, their convergence
    noise) is accepted when the probe agrees within the same floor. Not met: level k+1's full curve is run and checked
    against level k+2, up to ``AUTO_MESH_MAX_LEVEL``. The result records every level tried, the chosen
    mesh, the estimate and why (attribute ``mesh_selection``, JSON)."""
    fixed = _run_fe_fixed if fidelity == "fe" else _run_fe_both_fixed
    tol = scene.fe.tolerance
    out, mode = scene.loading.output, scene.loading.mode
    trail: list[dict[str, Any]] = []
    diffs: list[float] = []
    level = 0
    atoms = fidelity == "fe-both" and scene.fe.interaction == "atoms"
    max_level, capped = (AUTO_MESH_MAX_LEVEL_ATOMS if atoms else AUTO_MESH_MAX_LEVEL), False
    if atoms and scene.fe.walls == "lattice":        # the inner field needs fewer control points than half the atoms
        max_level = lattice_stiffness.finest_level(fe_both_config(scene), lambda k: auto_mesh_level(scene, fidelity, k), max_level)
    mesh = auto_mesh_level(scene, fidelity, level)
    t0 = time.perf_counter()
    ds = fixed(scene.with_changes(fe={"mesh": "fixed", **mesh}))
    trail.append({"level": level, "mesh": mesh, "dofs": int(ds.attrs["size"]), "path": "full",
                  "amplitude": _amplitude(ds[out].values), "wall_time_s": time.perf_counter() - t0})
    while True:
        y = ds[out].values
        amp = _amplitude(y)
        idx = sorted({int(np.argmax(y)), int(np.argmin(y))})
        values = ds[scene.loading.variable].values[idx]
        finer = auto_mesh_level(scene, fidelity, level + 1)
        if level + 1 > max_level:       # the walls cannot carry a finer mesh (lattice walls): this one, unverified
            capped, ok, relative_ok, diff, estimate = True, False, False, math.nan, math.nan
            break
        options = {**scene.fe.options, "loading": {"kind": mode, "values": tuple(float(v) for v in values)}}
        t0 = time.perf_counter()
        probe = fixed(scene.with_changes(fe={"mesh": "fixed", **finer, "options": options},
                                         outputs={"fields": False, "field_steps": []}))
        yp = probe[out].values
        diff = float(np.max(np.abs(yp - y[idx])))
        diffs.append(diff)
        # error of level k from diff_k = e_k (1 - r): r the observed contraction per level once two
        # differences are known (clamped to [0.1, 0.75]), else 1/2 (first-order convergence)
        rate = min(max(diffs[-1] / diffs[-2], 0.1), 0.75) if len(diffs) >= 2 and diffs[-2] > 0 else 0.5
        estimate = diff / (1.0 - rate)
        # a curve within its own convergence noise (or round-off) is a zero curve: accepted when the probe
        # agrees within that noise
        floor = max(1e-9, 10.0 * max(float(ds.attrs.get("force_resolution", 0.0)),
                                     float(probe.attrs.get("force_resolution", 0.0))))
        relative_ok = estimate <= tol * amp
        ok = relative_ok or (amp < floor and estimate < floor)
        trail.append({"level": level + 1, "mesh": finer, "dofs": int(probe.attrs["size"]), "path": "probe",
                      "load_values": [float(v) for v in values], "difference": diff, "rate": rate,
                      "wall_time_s": time.perf_counter() - t0})
        capped = atoms and not ok and level + 1 >= max_level     # the finest mesh the wall model allows: take it
        if (ok or level + 1 >= max_level) and not capped:
            break
        level += 1
        mesh = finer
        t0 = time.perf_counter()
        ds = fixed(scene.with_changes(fe={"mesh": "fixed", **mesh}))
        trail.append({"level": level, "mesh": mesh, "dofs": int(ds.attrs["size"]), "path": "full",
                      "amplitude": _amplitude(ds[out].values), "wall_time_s": time.perf_counter() - t0})
        if capped:
            amp = _amplitude(ds[out].values)
            break
    rel = estimate / amp if amp > 0 else math.inf
    if ok and relative_ok:
        reason = (f"level {level} mesh {mesh['n_axial']}x{mesh['n_circ']} (degree {mesh['degree']}): estimated "
                  f"amplitude error {estimate:.3g} ({rel:.2%}) <= tolerance {tol:g} x amplitude {amp:.4g}")
    elif capped:
        reason = (f"level {level} mesh {mesh['n_axial']}x{mesh['n_circ']} (degree {mesh['degree']}): the finest the walls' "
                  f"model allows when they interact through their atoms ({AUTO_MESH_H0 / 2 ** level:g} nm elements); "
                  + (f"the coarser level differed from it by {diff:.3g}" if diff == diff else "no finer level to compare")
                  + f", so the tolerance {tol:g} is not verified")
        warnings.warn(f"{fidelity} auto mesh: {reason}", MeshToleranceWarning, stacklevel=2)
    elif ok:                    # accepted as a zero curve: say so, with the floor it was held to
        reason = (f"level {level} mesh {mesh['n_axial']}x{mesh['n_circ']} (degree {mesh['degree']}): a zero curve "
                  f"within convergence noise: amplitude {amp:.3g} and estimated error {estimate:.3g} both below the "
                  f"floor {floor:.3g} (10 x the curves' force_resolution), not the relative tolerance {tol:g}")
    else:
        reason = (f"finest ladder level {level} reached without meeting the tolerance: estimated error "
                  f"{estimate:.3g} ({rel:.2%}) > {tol:g} x amplitude {amp:.4g}")
        warnings.warn(f"{fidelity} auto mesh: {reason}", MeshToleranceWarning, stacklevel=2)
    ds.attrs.update(mesh_selection=json.dumps({"mode": "auto", "tolerance": tol, "chosen": mesh, "level": level,
                                               "error_estimate": estimate, "relative_error_estimate": rel,
                                               "met": bool(ok), "zero_curve": bool(ok and not relative_ok),
                                               "finest_allowed": bool(capped),
                                               "reason": reason, "levels": trail}),
                    mesh_error_estimate=estimate, mesh_tolerance_met=int(ok))
    simp = archive.list_of(ds, "simplifications") + [f"mesh chosen automatically: {reason}"]
    return archive.with_list(ds, "simplifications", simp, dim="simplification",
                             long_name=ds["simplifications"].attrs.get("long_name", "simplifications applied"))


# -- measurement ----------------------------------------------------------------------
def run(scene: Scene, fidelity: str, *, isolate: bool = False, trace_memory: bool | None = None) -> xr.Dataset:
    """Run one fidelity and record its cost (``wall_time_s``, ``peak_memory_mib``).

    ``trace_memory`` uses tracemalloc, which slows allocation-heavy runs (it doubled the time of a
    coarse shell FE curve); the default (None) traces the rigid fidelities only. ``isolate=True`` runs
    in a fresh process without tracing and reports the peak resident set instead.
    """
    if isolate:
        return _run_isolated(scene, fidelity)
    untraced = ""
    if trace_memory is None:
        trace_memory = fidelity in ("analytical", "rigid")
        untraced = "not measured (tracemalloc would slow this fidelity down; isolate=True gives the peak RSS)"
    fn = _runner(fidelity)
    declared = CAPABILITIES.get(fidelity)
    why = declared.unsupported(scene) if declared is not None else None
    if why is not None:
        raise FidelityUnavailable(f"fidelity {fidelity!r} {why}")
    # warm up: plugin discovery and first-use imports (xarray loads pandas on its first
    # Dataset) are not part of a model's cost
    scene.law_instance()
    xr.Dataset({"x": ("a", [0.0])}, coords={"a": [0.0]})
    method = "tracemalloc (Python + NumPy)"
    if trace_memory and threading.current_thread() is not threading.main_thread():
        # tracemalloc is process-wide: started and stopped by concurrent runs in worker threads
        # (in-process dask workers) it crashed CPython 3.11 (segfault in another thread's allocation)
        trace_memory = False
        method = "not measured (run in a worker thread; tracemalloc is process-wide)"
    elif not trace_memory:
        method = untraced or "not measured (trace_memory=False)"
    tracing = tracemalloc.is_tracing()
    if trace_memory and not tracing:
        tracemalloc.start()
    if trace_memory:
        tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0] if trace_memory else 0
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            ds = fn(scene)
    finally:
        wall = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1] - base if trace_memory else math.nan
        if trace_memory and not tracing:
            tracemalloc.stop()
    messages = list(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
    for m in messages:  # recorded in the result and shown to the user: never silent
        warnings.warn(f"{fidelity}: {m}", FidelityWarning, stacklevel=2)
    ds.attrs.update(wall_time_s=wall, peak_memory_mib=peak / 2**20, memory_method=method)
    ds = archive.with_list(ds, "warnings", messages, dim="warning", long_name="the warnings of the run")
    if declared is not None:
        ds.attrs["capabilities"] = json.dumps(declared.to_dict())
    return ds


def _child(scene_json: str, fidelity: str):
    import resource

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    ds = run(Scene.model_validate_json(scene_json), fidelity, trace_memory=False)
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    ds.attrs.update(peak_memory_mib=after / 1024.0, memory_method="peak RSS of a fresh process (all native memory)",
                    baseline_memory_mib=before / 1024.0)
    return ds


def _run_isolated(scene: Scene, fidelity: str) -> xr.Dataset:
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn")) as pool:
        return pool.submit(_child, scene.model_dump_json(), fidelity).result()


def __getattr__(name: str):
    """:func:`compare` and :func:`auto` moved to :mod:`cntstudies.ladder` (old path kept for one release)."""
    if name == "ORDER":                    # the fidelities in order of cost, registered ones included
        return order()
    from contactlaws import _moved

    return _moved.moved_name(__name__, name)
