"""The atomistic fidelity: LAMMPS molecular statics through :mod:`cntatomistic` (optional extra ``[md]``)."""
from __future__ import annotations


import math

import xarray as xr


from .scene import Scene
from .runners_base import FidelityUnavailable, curve_dataset


#: attributes of the LAMMPS runs that the atomistic result keeps (atoms, box, relaxation, tolerance, method, minimizer)
DIAGNOSTIC_ATTRS = ("atoms", "relaxed_mean_gap_nm", "wall_time_relax_s", "ftol_eV_per_A", "method", "minimizer")
#: variables of the LAMMPS runs that the atomistic result keeps: per step (cost, reaction at the held atoms, load
#: from the energy's derivative, the walls' relative turn) and per wall (chirality, cells, built radius, atoms)
DIAGNOSTIC_VARIABLES = ("wall_time", "min_iterations", "reaction", "load_from_energy", "wall_turn", "wall_chirality",
                        "cells", "built_radius", "atoms_per_wall", "relaxed_radius")


#: the variables that scale with the tubes' length: loads and energies (the box's, scaled to the scene's length)
LOADS_PER_LENGTH = ("pullout_force", "twisting_moment", "reaction", "load_from_energy", "interaction_energy",
                    "total_energy_change")


#: the force tolerance [eV/A] of relaxed AIREBO statics unless the scene gives one: at tube_statics' 1e-4 the
#: (15,15)@(20,20) pull-out amplitude is 3.4 % high (0.1001 against 0.0968 nN per 10 nm, the loads not odd in u);
#: at 1e-6 periodic statics minimize by Newton, at 1.4-2 times the cost of CG at 1e-4 on zigzag pairs
#: (docs/fidelity.md); finite tubes keep 1e-4 and CG
DEFAULT_FTOL_AIREBO = 1e-6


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
    scene_cells = max(1, round(scene.tubes.resolved_length / period))
    opts = dict(scene.atomistic.options)
    box = opts.pop("box", "shortest")
    opts.setdefault("periodic", True)
    opts.setdefault("a_cc", pair.inner.a_cc)              # the walls' lattice: the law's (Scene.tubes.a_cc)
    if scene.atomistic.relax:
        opts.setdefault("loading", "distributed")         # the shell engine's load (every atom free)
        if _airebo(scene, opts) and opts["periodic"]:
            opts.setdefault("ftol", DEFAULT_FTOL_AIREBO)  # Newton (cntatomistic.minimize) makes it cheap
    if scene.atomistic.relax and opts["loading"] == "distributed" and scene.loading.mode == "pullout":
        # the walls' turn, as the shell engines'; free statics settle at the symmetric orientation themselves
        opts.setdefault("rotation", {"symmetric": "free"}.get(scene.loading.relative_rotation,
                                                               scene.loading.relative_rotation))
    cells, box_note = _box(scene, scene_cells, period, box, opts)
    fn = tube_statics if scene.atomistic.relax else rigid_tube_scan
    try:
        ds = fn(inner=scene.tubes.inner, outer=scene.tubes.outer, cells=cells, potential=scene.atomistic.potential,
                mode=scene.loading.mode, steps=scene.path_values(), **opts)
    except (LammpsUnavailable, UnsupportedPotential) as exc:
        raise FidelityUnavailable(str(exc)) from None
    var, out = scene.loading.variable, scene.loading.output
    scale = scene_cells / cells
    for name in LOADS_PER_LENGTH:                          # the box's loads per the scene's length
        if name in ds:
            ds[name] = ds[name].copy(data=ds[name].values * scale)
    simp = [box_note + (", axially periodic box" if opts["periodic"] else ", finite tubes with open ends"),
            (f"flexible walls (REBO) minimized at every step to {ds.attrs['ftol_eV_per_A']:g} eV/A")
            if scene.atomistic.relax
            else "rigid ideal tubes, no relaxation (the counterpart of the rigid quadrature)",
            f"interlayer potential {scene.atomistic.potential}; the scene's continuum law and radii are not used"]
    atoms = int(ds.attrs.get("atoms", ds.attrs.get("n_atoms", -1)))
    timing = {k: float(ds.attrs[k]) for k in ("wall_time_relax_s", "wall_time_per_step_s") if k in ds.attrs}
    res = curve_dataset(scene, ds[var].values, ds[out].values, "atomistic", None, simp, size=atoms,
                        size_kind="atoms", energy=ds["interaction_energy"].values if "interaction_energy" in ds else None,
                        potential=scene.atomistic.potential, relax=int(scene.atomistic.relax), **timing)
    # the reference's own diagnostics, kept in the result (no caller has to reach into the engine for them)
    other = "twisting_moment" if scene.loading.mode == "pullout" else "pullout_force"
    for name in (*DIAGNOSTIC_VARIABLES, other):
        if name in ds and name not in res:
            res[name] = ds[name]
    for key in DIAGNOSTIC_ATTRS:
        if key in ds.attrs and key not in res.attrs:
            res.attrs[key] = ds.attrs[key]
    res.attrs.update(atomistic_box_cells=cells, atomistic_load_scale=scale, atomistic_box=box_note)
    return res


def _airebo(scene: Scene, opts: dict) -> bool:
    """Whether the statics run whole-system AIREBO (LJ between the walls, its default intralayer)."""
    return scene.atomistic.potential == "LJ" and opts.get("intralayer", "auto") in ("auto", "airebo")


def _box(scene: Scene, scene_cells: int, period: float, box: str, opts: dict) -> tuple[int, str]:
    """The common periods the statics run in [1] and why. ``box="shortest"`` (default) with a periodic box and
    distributed loading (or a rigid scan): the fewest whole common periods at least ``max(2 nm, 2 x the
    interlayer cutoff)`` long, never more than the scene's; converged periodic statics do not depend on the box
    (docs/validation.md, "The reference's convergence"), and the loads are scaled to the scene's length.
    ``box="scene"``, finite tubes or ring loads (whose held rings would be a larger share of a shorter tube):
    the scene's length."""
    from cntatomistic.potentials import interlayer_potential

    if box not in ("shortest", "scene"):
        raise ValueError(f"atomistic.options.box must be 'shortest' or 'scene', got {box!r}")
    whole = f"the scene's {scene_cells} common axial periods ({scene_cells * period:.4f} nm)"
    ring = scene.atomistic.relax and opts.get("loading") != "distributed"
    if box == "scene" or not opts["periodic"] or ring:
        return scene_cells, whole
    name = "LJ-AIREBO" if _airebo(scene, opts) else scene.atomistic.potential
    reach = 2.0 * interlayer_potential(name).cutoff / 10.0
    shortest = max(2.0, reach)
    cells = min(scene_cells, max(1, math.ceil(shortest / period - 1e-9)))
    if cells == scene_cells:
        return cells, whole
    return cells, (f"{cells} of {whole}, {cells * period:.4f} nm: the shortest whole periods of at least "
                   f"{shortest:.3f} nm (2 nm or twice the interlayer cutoff); loads scaled by {scene_cells}/{cells} "
                   "to the scene's length (converged periodic statics do not depend on the box)")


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
