"""The fidelity ladder: one scene, many models, with the measured cost of each.

Fidelities (cheapest first):

==============  ==========================================================  ============
name            model                                                       size
==============  ==========================================================  ============
``analytical``  closed form for rigid tubes (:mod:`contactlaws.analytical`)   Fourier terms
``rigid``       quadrature over the rigid slave (:mod:`contactlaws.rigid`)    quadrature points
``fe``          shell FE slave, rigid master (:mod:`shellfe`)                 degrees of freedom
``fe-both``     every wall a shell FE, no rigid master (:mod:`shellfe.walls`) degrees of freedom
``atomistic``   LAMMPS molecular statics (:mod:`cntatomistic`)        atoms
==============  ==========================================================  ============

Every runner returns a curve in the archive schema (``pullout_force(u)`` or
``twisting_moment(phi)``) with the attributes ``fidelity``, ``simplifications``
(what the model left out because the scene did not ask for it), ``size`` and
``size_kind``. :func:`run` adds the cost (``wall_time_s``, ``peak_memory_mib``);
:func:`compare` runs several fidelities into one dataset along ``fidelity``
with errors against a reference; :func:`auto` picks the cheapest model that
meets a tolerance.

Peak memory is measured with ``tracemalloc`` (Python and NumPy allocations) in
process, or as the peak resident set of a fresh child process with
``isolate=True`` (which also counts LAMMPS and other native memory).
"""
from __future__ import annotations

import contextvars
import importlib
import json
import math
import sys
import threading
import time
import tracemalloc
import warnings
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
import xarray as xr

from contactlaws import analytical, archive, rigid  # noqa: F401  (imported here, not inside the timed runs)
from contactlaws.interface import GapError
from .scene import Scene

#: The fidelities in order of increasing cost, and where their runners live.
RUNNERS: dict[str, str] = {
    "analytical": "cntstudies.fidelity:run_analytical",
    "rigid": "cntstudies.fidelity:run_rigid",
    "fe": "cntstudies.fidelity:run_fe",
    "fe-both": "cntstudies.fidelity:run_fe_both",
    "atomistic": "cntstudies.fidelity:run_atomistic",
}
ORDER = tuple(RUNNERS)


#: whether the engines show a progress bar over their load steps (set by compare/auto with progress=True)
ENGINE_PROGRESS: contextvars.ContextVar[bool] = contextvars.ContextVar("engine_progress", default=False)


class FidelityUnavailable(RuntimeError):
    """A fidelity cannot model this scene (or its backend is not installed)."""


class FidelityWarning(UserWarning):
    """A warning raised inside a fidelity run (also recorded in the result's ``warnings``)."""


def _runner(fidelity: str) -> Callable[..., xr.Dataset]:
    if fidelity not in RUNNERS:
        raise ValueError(f"unknown fidelity {fidelity!r}; known: {', '.join(ORDER)}")
    module, _, name = RUNNERS[fidelity].partition(":")
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        raise FidelityUnavailable(f"fidelity {fidelity!r} needs module {module!r}: {exc}") from None
    fn = getattr(mod, name, None)
    if fn is None:
        raise FidelityUnavailable(f"fidelity {fidelity!r}: {module}.{name} does not exist (not implemented yet)")
    return fn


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
        r_in, r_out = scene.tubes.resolved_radii
        geometry = dict(tube_pair=str(scene.tubes.pair), length_nm=scene.tubes.resolved_length,
                        r_inner_nm=r_in, r_outer_nm=r_out)
    else:
        geometry = dict(g_n_nm=scene.bilayer.g_n, direction=str(scene.bilayer.direction),
                        offset_nm=list(scene.bilayer.offset))
    ds.attrs.update(archive.provenance(
        fidelity, law, scene=scene.name, scene_json=scene.model_dump_json(), **geometry,
        simplifications=json.dumps(list(simplifications)), size=int(size), size_kind=size_kind, **attrs))
    return archive.annotate(ds)


def _run_flat(scene: Scene, fidelity: str) -> xr.Dataset:
    """A flat rigid bilayer: the law itself along the path is exact (no quadrature needed)."""
    law = scene.law_instance()
    s = scene.path_values()
    b = scene.bilayer
    ev = law.evaluate(b.gaps(s), 1)
    t_s = ev.traction[:, 1] * math.cos(b.angle) + ev.traction[:, 2] * math.sin(b.angle)
    simp = ["flat rigid sheets: the law along the path is exact (no mesh, no quadrature)",
            "flat scene: no curvature correction", "law evaluated to order 1"]
    return curve_dataset(scene, s, t_s, fidelity, law, simp, size=s.size, size_kind="law evaluations",
                         energy=ev.energy)


# -- the built-in fidelities -------------------------------------------------------
def _rigid_model(scene: Scene):
    from contactlaws.rigid import RigidTubes

    r_in, r_out = scene.tubes.resolved_radii
    return RigidTubes(scene.tubes.pair, scene.law_instance(), scene.tubes.resolved_length, scene.rigid.slave,
                      r_inner=r_in, r_outer=r_out)


def _uphi(scene: Scene, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    zeros = np.zeros_like(values)
    return (values, zeros) if scene.loading.mode == "pullout" else (zeros, values)


def _rigid_simplifications(scene: Scene) -> list[str]:
    out = ["rigid tubes: no deformation, gap uniform along the axis (one axial point times the length)"]
    if scene.outputs.fields:
        out.append("no surface fields (rigid fidelities give only integrated force and moment)")
    else:
        out.append("no field output (not requested)")
    return out


def run_analytical(scene: Scene) -> xr.Dataset:
    """Closed form (App. D generalized); needs a law with a Fourier form."""
    from contactlaws.analytical import ClosedFormUnavailable, closed_form

    if scene.kind == "bilayer":
        return _run_flat(scene, "analytical")
    model = _rigid_model(scene)
    values = scene.path_values()
    try:
        res = closed_form(model, *_uphi(scene, values))
        modes = model.law.fourier_modes(np.asarray(model.gap))
    except ClosedFormUnavailable as exc:
        raise FidelityUnavailable(str(exc)) from None
    simp = _rigid_simplifications(scene) + ["law evaluated once per tube (order 0), no quadrature"]
    return curve_dataset(scene, values, res[scene.loading.output], "analytical", model.law, simp,
                         size=len(modes[2]), size_kind="Fourier terms", energy=res["interaction_energy"])


def run_rigid(scene: Scene) -> xr.Dataset:
    """Quadrature over the rigid slave surface (order-1 law evaluations)."""
    if scene.kind == "bilayer":
        return _run_flat(scene, "rigid")
    model = _rigid_model(scene)
    values = scene.path_values()
    res = model.evaluate(*_uphi(scene, values), n_circ=scene.rigid.n_circ)
    simp = _rigid_simplifications(scene) + ["law evaluated to order 1 (traction; no tangent needed)"]
    return curve_dataset(scene, values, res[scene.loading.output], "rigid", model.law, simp,
                         size=int(res["n_circ"]), size_kind="quadrature points", energy=res["interaction_energy"],
                         n_circ=int(res["n_circ"]))


def _check_fe_scene(scene: Scene, fidelity: str) -> None:
    """What every shell FE fidelity needs of a scene (tubes, the engine, a path from rest, a named set)."""
    if scene.kind != "tubes":
        raise FidelityUnavailable("the shell FE models tube pairs; flat bilayer scenes are rigid or atomistic")
    try:
        import shellfe  # noqa: F401
    except ImportError as exc:
        raise FidelityUnavailable(f"fidelity {fidelity!r} needs the shell engine (shellfe): {exc}") from None
    if scene.loading.start != 0.0:
        raise FidelityUnavailable("the shell FE load path starts at the relaxed state: loading.start must be 0")
    if not isinstance(scene.law.parameters, str):
        raise FidelityUnavailable("the shell FE scene takes a registered parameter set name (law.parameters)")


#: Newton's relative residual tolerance of the shell fidelities as a fraction of ``fe.tolerance``: 0.01 x 0.5 %
#: = 5e-5 converges every Case 1-2 load step in one correction and moves the force by 1e-6 of its amplitude
#: against rtol = 1e-8 (2e-5 for the high-curvature (9,0)@(18,0); measured): far inside fe.tolerance
NEWTON_RTOL_PER_TOLERANCE = 0.01


def newton_for(scene: Scene) -> dict[str, float]:
    """Newton settings of a scene's shell run: ``rtol`` from the accuracy the scene asks for."""
    return {"rtol": min(1e-4, NEWTON_RTOL_PER_TOLERANCE * scene.fe.tolerance)}


def fe_config(scene: Scene, **overrides: Any):
    """The :class:`cntstudies.shell_scene.SceneConfig` of a scene (slave deformable, master rigid)."""
    _check_fe_scene(scene, "fe")
    from cntstudies.shell_scene import SceneConfig

    fe = scene.fe
    mesh = fe.fixed_mesh()
    r_in, r_out = scene.tubes.resolved_radii
    n_axial = mesh["n_axial"] if (mesh["n_axial"] + mesh["degree"]) % 2 == 1 else mesh["n_axial"] + 1  # centre row
    params = scene.law.parameters
    variants = tuple(scene.law.variants) if scene.law.variants is not None else ("curvature",)
    data = dict(name=scene.name, inner=scene.tubes.inner, outer=scene.tubes.outer, slave=fe.slave,
                length=scene.tubes.resolved_length, master_radius=r_out if fe.slave == "inner" else r_in,
                reference_gap=scene.tubes.pair.gap, law=scene.law.name, law_parameters=params, variants=variants,
                material_parameters=fe.material,
                mesh={"degree": mesh["degree"], "n_axial": n_axial, "n_circ": mesh["n_circ"]},
                loading={"kind": scene.loading.mode, "max": float(scene.path_values()[-1]),
                         "n_steps": scene.loading.steps},
                fields_at=tuple(scene.outputs.field_steps) if scene.outputs.fields else (), progress=False)
    if fe.periodic:
        # cell: fe.cell_length (checked by the engine) or its default, whole periods >= 2 nm
        data.update(periodic=True, length=fe.cell_length, mesh={**data["mesh"], "n_axial": mesh["n_axial"]})
    data["newton"] = newton_for(scene)
    data.update(fe.options)
    data.update(overrides)
    try:
        return SceneConfig(**data)
    except ValueError as exc:
        if not fe.periodic:
            raise
        raise FidelityUnavailable(f"fe cannot model this periodic cell (fe.cell_length): {exc}") from None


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
                        newton_iterations=json.dumps(ds["newton_iterations"].values.tolist()),
                        slave_axial_strain=float(ds.attrs.get("slave_axial_strain", math.nan)),
                        slave_radius_relaxed=float(ds.attrs.get("slave_radius_relaxed", math.nan)),
                        force_resolution=_force_resolution(ds, scale),
                        **{k: ds.attrs[k] for k in ("wall_time_path_s", "evaluations") if k in ds.attrs})
    for name in ds.data_vars:
        if name.startswith(("pressure_step", "t1_step", "t2_step", "g_n_step")):
            res[name] = ds[name]
    return res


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


def fe_both_config(scene: Scene, **overrides: Any):
    """The :class:`cntstudies.walls.WallsConfig` of a scene: both tubes deformable shells.

    Periodic scenes use a cell (``fe.cell_length`` or the engine's default); finite ones put the
    inner tube (length ``tubes.length``) inside an outer wall longer by
    ``2 (u_max + 1 nm)``, so that every integrated point keeps a partner (the
    finite analogue of the paper's infinite rigid master); the inner wall is
    then the integrated one.
    """
    _check_fe_scene(scene, "fe-both")
    from cntstudies.walls import WallsConfig

    params = scene.law.parameters
    fe = scene.fe
    variants = tuple(scene.law.variants) if scene.law.variants is not None else ("curvature",)
    u_max = float(np.max(np.abs(scene.path_values())))
    data = dict(name=scene.name, walls=(scene.tubes.inner, scene.tubes.outer), law=scene.law.name,
                law_parameters=params, variants=variants, material_parameters=fe.material,
                mesh=fe.fixed_mesh(),
                loading={"kind": scene.loading.mode, "max": float(scene.path_values()[-1]),
                         "n_steps": scene.loading.steps}, integration=fe.integration, progress=False,
                fields_at=tuple(scene.outputs.field_steps) if scene.outputs.fields else ())
    data["newton"] = newton_for(scene)
    if fe.periodic:
        data.update(periodic=True, length=fe.cell_length)
    else:
        L = scene.tubes.resolved_length
        extra = 2.0 * ((u_max if scene.loading.mode == "pullout" else 0.0) + 1.0)
        data.update(periodic=False, lengths=(L, L + extra), integration="inner")
    data.update(fe.options)
    data.update(overrides)
    try:
        return WallsConfig(**data)
    except ValueError as exc:
        raise FidelityUnavailable(f"fe-both cannot model this scene: {exc}") from None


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
    simp = ["both walls deformable shells at their chirality radii, relaxed together (no rigid master)",
            f"integration over the {cfg.integration} wall" + (" (symmetric two-half-pass)" if cfg.integration ==
                                                               "both" else ""),
            "exact contact tangent (law tangent and the curvature terms Psi_,g d2g/dy2 of the radial pairing)",
            f"Newton residual tolerance rtol = {newton_for(scene)['rtol']:.2g} (0.01 x fe.tolerance)",
            "surface fields on the integrated wall's quadrature grid at the requested steps" if scene.outputs.fields
            else "no field output (not requested)"]
    if cell_note:
        simp.append(cell_note)
    else:
        simp.append(f"finite inner tube inside an outer wall {geo['lengths'][1] - geo['lengths'][0]:.3f} nm longer")
    radii = ds.attrs.get("relaxed_radii", "[NaN, NaN]")
    radii = json.loads(radii) if isinstance(radii, str) else radii
    res = curve_dataset(scene, ds[var].values, scale * ds[out].values, "fe-both", scene.law_instance(), simp,
                         size=int(ds.attrs["n_dofs"]), size_kind="degrees of freedom",
                         energy=scale * ds["interaction_energy"].values,
                         newton_iterations=json.dumps(ds["newton_iterations"].values.tolist()),
                         integration=cfg.integration, r_inner_relaxed=float(radii[0]),
                         r_outer_relaxed=float(radii[1]), force_resolution=_force_resolution(ds, scale),
                         **{k: ds.attrs[k] for k in ("wall_time_relax_s", "wall_time_path_s", "evaluations")
                            if k in ds.attrs})
    for name in ds.data_vars:
        if name.startswith(("pressure_step", "t1_step", "t2_step", "g_n_step")):
            res[name] = ds[name]
    return res


#: coarsest element size of the automatic mesh ladder [nm] and its B-spline degree; level k halves the
#: element size in both directions (so 4^k times the dofs)
AUTO_MESH_H0 = 0.8
AUTO_MESH_DEGREE = 3
AUTO_MESH_MAX_LEVEL = 4


def auto_mesh_level(scene: Scene, fidelity: str, level: int) -> dict[str, int]:
    """Mesh (degree, n_axial, n_circ) of level ``level`` of the automatic ladder for a scene.

    Element size ``h = AUTO_MESH_H0 / 2^level`` [nm] along the axis (over the periodic cell or the
    tube) and around the circumference of the wall that carries ``n_circ`` (the innermost wall for
    ``fe-both``, the slave for ``fe``)."""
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
            "n_circ": max(8, math.ceil(2 * math.pi * radius / h - 1e-9))}


class MeshToleranceWarning(UserWarning):
    """The automatic mesh ladder ended without meeting its tolerance."""


class AliasingWarning(UserWarning):
    """The load path samples the force only where the rigid model's force has no amplitude."""


def check_path_aliasing(scene: Scene) -> str:
    """Warn (and return the message) when the load samples alias the force period: the rigid-tube force at
    the path's samples spans under 1 % of its span on a 16x finer sampling of the same range (e.g. 4 steps
    over one Case 1 axial period all land on zeros of the force). '' when the path resolves it."""
    if scene.kind != "tubes":
        return ""
    vals = scene.path_values()
    fine = np.linspace(vals[0], vals[-1], 16 * (len(vals) - 1) + 1)
    try:
        model = _rigid_model(scene)
        out = scene.loading.output
        coarse_y = model.evaluate(*_uphi(scene, vals))[out]
        fine_y = model.evaluate(*_uphi(scene, fine))[out]
    except (ValueError, GapError, RuntimeError):
        return ""
    span_fine = float(np.max(fine_y) - np.min(fine_y))
    span = float(np.max(coarse_y) - np.min(coarse_y))
    if span_fine > 1e-9 and span < 0.01 * span_fine:
        msg = (f"the {len(vals) - 1} load steps alias the force period: the rigid-tube force spans "
               f"{span:.3g} at the samples but {span_fine:.3g} between them; use more loading.steps")
        warnings.warn(msg, AliasingWarning, stacklevel=3)
        return msg
    return ""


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
        ok = estimate <= tol * amp or (amp < floor and estimate < floor)
        trail.append({"level": level + 1, "mesh": finer, "dofs": int(probe.attrs["size"]), "path": "probe",
                      "load_values": [float(v) for v in values], "difference": diff, "rate": rate,
                      "wall_time_s": time.perf_counter() - t0})
        if ok or level + 1 >= AUTO_MESH_MAX_LEVEL:
            break
        level += 1
        mesh = finer
        t0 = time.perf_counter()
        ds = fixed(scene.with_changes(fe={"mesh": "fixed", **mesh}))
        trail.append({"level": level, "mesh": mesh, "dofs": int(ds.attrs["size"]), "path": "full",
                      "amplitude": _amplitude(ds[out].values), "wall_time_s": time.perf_counter() - t0})
    rel = estimate / amp if amp > 0 else math.inf
    if ok:
        reason = (f"level {level} mesh {mesh['n_axial']}x{mesh['n_circ']} (degree {mesh['degree']}): estimated "
                  f"amplitude error {estimate:.3g} ({rel:.2%}) <= tolerance {tol:g} x amplitude {amp:.4g}")
    else:
        reason = (f"finest ladder level {level} reached without meeting the tolerance: estimated error "
                  f"{estimate:.3g} ({rel:.2%}) > {tol:g} x amplitude {amp:.4g}")
        warnings.warn(f"{fidelity} auto mesh: {reason}", MeshToleranceWarning, stacklevel=2)
    ds.attrs.update(mesh_selection=json.dumps({"mode": "auto", "tolerance": tol, "chosen": mesh, "level": level,
                                               "error_estimate": estimate, "relative_error_estimate": rel,
                                               "met": bool(ok), "reason": reason, "levels": trail}),
                    mesh_error_estimate=estimate, mesh_tolerance_met=int(ok))
    simp = json.loads(ds.attrs["simplifications"]) + [f"mesh chosen automatically: {reason}"]
    ds.attrs["simplifications"] = json.dumps(simp)
    return ds


def run_atomistic(scene: Scene) -> xr.Dataset:
    """LAMMPS molecular statics (``atomistic.relax``) or a rigid atomistic scan, extra ``[md]``."""
    try:
        from cntatomistic.adapter import LammpsUnavailable
        from cntatomistic.tubes import UnsupportedPotential, rigid_tube_scan, tube_statics
    except ImportError as exc:
        raise FidelityUnavailable(f"fidelity 'atomistic' needs the atomistic backend: {exc}") from None
    if scene.kind == "bilayer":
        return _run_flat_atomistic(scene)
    pair = scene.tubes.pair
    period = pair.axial_period
    if period is None:
        raise FidelityUnavailable(f"atomistic tubes need a common axial period; {pair} is incommensurate")
    cells = max(1, round(scene.tubes.resolved_length / period))
    opts = dict(scene.atomistic.options)
    opts.setdefault("periodic", True)
    fn = tube_statics if scene.atomistic.relax else rigid_tube_scan
    try:
        ds = fn(inner=scene.tubes.inner, outer=scene.tubes.outer, cells=cells, potential=scene.atomistic.potential,
                mode=scene.loading.mode, steps=scene.path_values(), **opts)
    except (LammpsUnavailable, UnsupportedPotential) as exc:
        raise FidelityUnavailable(str(exc)) from None
    var, out = scene.loading.variable, scene.loading.output
    simp = [f"{cells} common axial periods ({cells * period:.4f} nm)"
            + (", axially periodic box" if opts["periodic"] else ", finite tubes with open ends"),
            "flexible walls (REBO) minimized at every step" if scene.atomistic.relax
            else "rigid ideal tubes, no relaxation (the counterpart of the rigid quadrature)",
            f"interlayer potential {scene.atomistic.potential}; the scene's continuum law and radii are not used"]
    atoms = int(ds.attrs.get("atoms", ds.attrs.get("n_atoms", -1)))
    timing = {k: float(ds.attrs[k]) for k in ("wall_time_relax_s", "wall_time_per_step_s") if k in ds.attrs}
    res = curve_dataset(scene, ds[var].values, ds[out].values, "atomistic", None, simp, size=atoms,
                        size_kind="atoms", energy=ds["interaction_energy"].values if "interaction_energy" in ds else None,
                        potential=scene.atomistic.potential, relax=int(scene.atomistic.relax), **timing)
    for name in ("wall_time", "min_iterations"):            # per-step cost of the reference, kept
        if name in ds:
            res[name] = ds[name]
    return res


def _run_flat_atomistic(scene: Scene) -> xr.Dataset:
    """A rigid flat-bilayer LAMMPS scan along an armchair or zigzag path."""
    from cntatomistic.adapter import LammpsUnavailable
    from cntatomistic.scans import flat_scan

    b = scene.bilayer
    if b.direction not in ("armchair", "zigzag"):
        raise FidelityUnavailable("atomistic flat scans follow the armchair or zigzag direction only")
    s = scene.path_values()
    g = b.gaps(s)
    along_a = b.direction == "armchair"
    try:
        ds = flat_scan(scene.atomistic.potential, g_n=[b.g_n], g_a=g[:, 1] if along_a else [b.offset[0]],
                       g_z=[b.offset[1]] if along_a else g[:, 2], a_cc=b.a_cc, **scene.atomistic.options)
    except LammpsUnavailable as exc:
        raise FidelityUnavailable(str(exc)) from None
    comp = 1 if along_a else 2
    t = ds["traction"].values[0, :, :, comp].ravel()
    e = ds["energy"].values[0].ravel()
    simp = ["rigid flat sheets (no relaxation), periodic box", f"interlayer potential {scene.atomistic.potential}"]
    return curve_dataset(scene, s, t, "atomistic", None, simp, size=int(ds.attrs.get("atoms_per_sheet", -1)) * 2,
                         size_kind="atoms", energy=e, potential=scene.atomistic.potential)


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
    ds.attrs.update(wall_time_s=wall, peak_memory_mib=peak / 2**20, memory_method=method,
                    warnings=json.dumps(messages))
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


def _amplitude(y: np.ndarray) -> float:
    return float(np.nanmax(y) - np.nanmin(y)) if np.any(np.isfinite(y)) else math.nan


def compare(scene: Scene, fidelities: Iterable[str] | dict[str, tuple[str, dict[str, Any]]] = ("analytical", "rigid"),
            *, reference: str | None = None, isolate: bool = False, progress: bool = False) -> xr.Dataset:
    """Run ``fidelities`` on ``scene`` into one dataset along ``fidelity``.

    ``fidelities`` are fidelity names, or a mapping ``label -> (fidelity,
    scene changes)`` to compare models that differ in more than the fidelity,
    e.g. ``{"paper law": ("rigid", {}), "multishell": ("rigid", {"law":
    {"name": "multishell", "parameters": "LJ-scan-K3"}}), "MD rigid":
    ("atomistic", {"atomistic": {"relax": False}})}``.
    ``reference`` (default: the most expensive fidelity that succeeded) gives
    ``error_max`` [nN or nN nm] = max |output - reference| over the path and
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
            raise ValueError(f"unknown fidelity {f!r} (for {label!r}); known: {', '.join(ORDER)}")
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
    curves, status, attrs = {}, {}, {}
    for f in iterator:
        if hasattr(iterator, "set_postfix_str"):
            iterator.set_postfix_str(f)
        fid_name, changes = specs[f]
        try:
            ds = run(scene.with_changes(**changes) if changes else scene, fid_name, isolate=isolate)
            curves[f] = np.interp(values, ds[var].values, ds[out].values) if ds.sizes[var] != values.size \
                or not np.allclose(ds[var].values, values) else ds[out].values
            status[f], attrs[f] = "ok", ds.attrs
        except (FidelityUnavailable, ValueError, RuntimeError, ArithmeticError) as exc:
            curves[f] = np.full(values.size, np.nan)
            status[f], attrs[f] = f"failed: {type(exc).__name__}: {exc}", {}
    ok = [f for f in fids if status[f] == "ok"]
    if reference is None:
        reference = max(ok, key=lambda f: ORDER.index(specs[f][0])) if ok else fids[-1]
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
                            {"units": "MiB", "long_name": "peak memory of the run"}),
            "size": (("fidelity",), np.array([attrs[f].get("size", -1) for f in fids]),
                     {"units": "1", "long_name": "model size (see size_kind)"}),
            "size_kind": (("fidelity",), np.array([attrs[f].get("size_kind", "") for f in fids], dtype=object).astype(str),
                          {"units": "1", "long_name": "what size counts"}),
            "status": (("fidelity",), np.array([status[f] for f in fids]).astype(str),
                       {"units": "1", "long_name": "'ok' or the error of the run"}),
            "simplifications": (("fidelity",), np.array([attrs[f].get("simplifications", "[]") for f in fids]).astype(str),
                                {"units": "1", "long_name": "JSON list of simplifications applied"}),
            "warnings": (("fidelity",), np.array([attrs[f].get("warnings", "[]") for f in fids]).astype(str),
                         {"units": "1", "long_name": "JSON list of the warnings of the run"}),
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
