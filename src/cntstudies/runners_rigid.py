"""The rigid fidelities: closed form (:mod:`contactlaws.analytical`) and quadrature (:mod:`contactlaws.rigid`)."""
from __future__ import annotations

import math

import numpy as np
import xarray as xr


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
