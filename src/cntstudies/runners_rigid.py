"""The rigid fidelities: closed form (:mod:`contactlaws.analytical`) and quadrature (:mod:`contactlaws.rigid`)."""
from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr

from contactlaws.interface import GapError


from .scene import Scene
from .runners_base import FidelityUnavailable, curve_dataset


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

    r_in, r_out = scene.resolved_radii
    return RigidTubes(scene.tubes.pair, scene.law_instance(), scene.tubes.resolved_length, scene.rigid.slave,
                      r_inner=r_in, r_outer=r_out)


def _uphi(scene: Scene, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    zeros = np.zeros_like(values)
    return (values, zeros) if scene.loading.mode == "pullout" else (zeros, values)


def _rigid_simplifications(scene: Scene) -> list[str]:
    out = ["rigid tubes: no deformation, gap uniform along the axis (one axial point times the length)"]
    if scene.tubes is not None and scene.tubes.radii == "predicted":
        r = scene.radial_relaxation()
        out.append(f"radii predicted by the continuum's radial relaxation ({r.radii[0]:.5f}, {r.radii[1]:.5f} nm from "
                   f"the chirality radii, {r.wall_time * 1e3:.0f} ms; contactlaws.relaxation), no MD input")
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
