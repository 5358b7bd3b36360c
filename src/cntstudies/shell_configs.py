"""A scene as the shell engine's scene descriptions: :class:`cntstudies.shell_scene.SceneConfig` (rigid master)
and :class:`cntstudies.walls.WallsConfig` (every wall deformable), with the Newton tolerance the scene asks for."""
from __future__ import annotations

from typing import Any

import numpy as np


from .scene import Scene
from .runners_base import FidelityUnavailable


def _check_fe_scene(scene: Scene, fidelity: str) -> None:
    """What every shell FE fidelity needs of a scene (tubes, the engine, a path from rest)."""
    if scene.kind != "tubes":
        raise FidelityUnavailable("the shell FE models tube pairs; flat bilayer scenes are rigid or atomistic")
    try:
        import shellfe  # noqa: F401
    except ImportError as exc:
        raise FidelityUnavailable(f"fidelity {fidelity!r} needs the shell engine (shellfe): {exc}") from None
    if scene.loading.start != 0.0:
        raise FidelityUnavailable("the shell FE load path starts at the relaxed state: loading.start must be 0")


#: Newton's relative residual tolerance of the shell fidelities as a fraction of ``fe.tolerance``: 0.01 x 0.5 %
#: = 5e-5 converges every Case 1-2 load step in one correction and moves the force by 1e-6 of its amplitude
#: against rtol = 1e-8 (2e-5 for the high-curvature (9,0)@(18,0); measured): far inside fe.tolerance
NEWTON_RTOL_PER_TOLERANCE = 0.01


def newton_for(scene: Scene) -> dict[str, float]:
    """Newton settings of a scene's shell run: ``rtol`` from the accuracy the scene asks for."""
    return {"rtol": min(1e-4, NEWTON_RTOL_PER_TOLERANCE * scene.fe.tolerance)}


def _shared(scene: Scene) -> dict[str, Any]:
    """The fields both shell configs take from a scene, in one place: name, law (name, parameters, variants), lattice,
    shell material, loading, field output, Newton tolerance, no progress bar (the fidelity layer shows its own)."""
    law = scene.law
    return dict(name=scene.name, law=law.name, law_parameters=law.parameters, a_cc=scene.tubes.pair.inner.a_cc,
                variants=tuple(law.variants) if law.variants is not None else ("curvature",),
                material_parameters=scene.fe.material,
                loading={"kind": scene.loading.mode, "max": float(scene.path_values()[-1]),
                         "n_steps": scene.loading.steps},
                fields_at=tuple(scene.outputs.field_steps) if scene.outputs.fields else (),
                newton=newton_for(scene), progress=False)


def _view(cls: type, data: dict[str, Any], scene: Scene, overrides: dict[str, Any], fidelity: str):
    """``cls(**data)`` with the scene's engine options and the caller's overrides on top; a scene the engine
    cannot model is :class:`FidelityUnavailable` with the engine's reason."""
    data.update(scene.fe.options)
    data.update(overrides)
    try:
        return cls(**data)
    except ValueError as exc:
        raise FidelityUnavailable(f"{fidelity} cannot model this scene: {exc}") from None


def fe_config(scene: Scene, **overrides: Any):
    """The :class:`cntstudies.shell_scene.SceneConfig` view of a scene (slave deformable, master rigid at
    ``tubes.radii``): :func:`_shared` plus the pair, the slave, the master radius and the mesh."""
    _check_fe_scene(scene, "fe")
    if scene.fe.interaction != "law":
        raise FidelityUnavailable("fe (rigid master) interacts through the law only; fe.interaction = "
                                  f"{scene.fe.interaction!r} is for fe-both")
    if scene.loading.relative_rotation == "free":
        raise FidelityUnavailable("fe (rigid master) holds the deformable wall's rotation; loading.relative_rotation "
                                  "= 'free' is for fe-both")
    from cntstudies.shell_scene import SceneConfig

    fe = scene.fe
    mesh = fe.fixed_mesh()
    r_in, r_out = scene.resolved_radii
    n_axial = mesh["n_axial"]
    if not fe.periodic and (n_axial + mesh["degree"]) % 2 == 0:
        n_axial += 1                                     # finite tubes: a centre row of control points
    data = _shared(scene)
    data.update(inner=scene.tubes.inner, outer=scene.tubes.outer, slave=fe.slave,
                master_radius=r_out if fe.slave == "inner" else r_in, reference_gap=scene.tubes.pair.gap,
                mesh={"degree": mesh["degree"], "n_axial": n_axial, "n_circ": mesh["n_circ"]})
    if fe.periodic:          # a cell of fe.cell_length (checked by the engine) or its default, whole periods >= 2 nm
        data.update(periodic=True, length=fe.cell_length)
    else:
        data.update(length=scene.tubes.resolved_length)
    return _view(SceneConfig, data, scene, overrides, "fe")


def fe_both_config(scene: Scene, **overrides: Any):
    """The :class:`cntstudies.walls.WallsConfig` view of a scene: :func:`_shared` plus both tubes as deformable
    walls, the mesh and the integrated wall.

    Periodic scenes use a cell (``fe.cell_length`` or the engine's default); finite ones put the
    inner tube (length ``tubes.length``) inside an outer wall longer by
    ``2 (u_max + 1 nm)``, so that every integrated point keeps a partner (the
    finite analogue of the paper's infinite rigid master); the inner wall is
    then the integrated one.
    """
    _check_fe_scene(scene, "fe-both")
    from cntstudies.walls import WallsConfig

    fe = scene.fe
    data = _shared(scene)
    data.update(walls=(scene.tubes.inner, scene.tubes.outer), mesh=fe.fixed_mesh(), integration=fe.integration,
                interaction=fe.interaction, pair_potential=fe.pair_potential, wall_model=fe.walls)
    data["loading"]["relative_rotation"] = scene.loading.relative_rotation
    if fe.periodic:
        data.update(periodic=True, length=fe.cell_length)
    else:
        L = scene.tubes.resolved_length
        u_max = float(np.max(np.abs(scene.path_values()))) if scene.loading.mode == "pullout" else 0.0
        data.update(periodic=False, lengths=(L, L + 2.0 * (u_max + 1.0)), integration="inner")
    return _view(WallsConfig, data, scene, overrides, "fe-both")
