"""The paper's figures by name (``contactlaws figure NAME``): :func:`make_figure` builds one from the command
line's options, :func:`add_arguments` declares them; the gallery (``scripts/gallery.py``) calls the same."""
from __future__ import annotations

import argparse
from typing import Any

#: figure names: law figures (pes, paths, sticking, pressure), tube curves (compare), surface maps (map, femap)
FIGURES = ("pes", "paths", "sticking", "pressure", "compare", "map", "femap")


def add_arguments(s: argparse.ArgumentParser) -> None:
    """The options of ``contactlaws figure``."""
    s.add_argument("name", choices=FIGURES)
    s.add_argument("--law", default="mgs2024")
    s.add_argument("--parameters", "-p", default=None)
    s.add_argument("--gn", type=float, default=0.3366, help="normal gap [nm] for pes/paths")
    s.add_argument("--case", type=int, default=1, choices=(1, 2, 3), help="paper case for compare/map")
    s.add_argument("--mode", default="pullout", choices=("pullout", "twist"))
    s.add_argument("--fidelity", default="analytical,rigid", help="fidelities for compare; fe or fe-both for femap")
    s.add_argument("--u", type=float, default=0.0, help="axial displacement [nm] for map")
    s.add_argument("--field", default="pressure", choices=("pressure", "t1", "t2"), help="field for map/femap")
    s.add_argument("--step", type=int, default=3, help="load step (of 12 over one period) for femap")
    s.add_argument("--steps", type=int, default=96, help="load steps of a compare figure of the rigid models")
    s.add_argument("--no-md", dest="md", action="store_false",
                   help="compare: leave out the committed LAMMPS curves of the case (drawn by default)")
    s.add_argument("-o", "--output", default=None, help="image file (default: NAME.png)")


def make_figure(args: argparse.Namespace) -> Any:
    """The matplotlib figure ``args.name`` with the options of :func:`add_arguments`."""
    import contactlaws

    from . import plots

    law = contactlaws.get_law(args.law, parameters=args.parameters, below_limit="ignore")
    if args.name == "pes":
        return plots.energy_surface(law, g_n=args.gn)
    if args.name == "paths":
        return plots.sliding_paths(law, g_n=args.gn)
    if args.name == "sticking":
        return plots.sticking_limit(law)
    if args.name == "pressure":
        return plots.pressure_curves(law)
    from contactlaws.rigid import RigidTubes, surface_fields

    from . import fidelity, ladder
    from .md_reference import reference_curves
    from .scene import Scene

    case = args.case
    scene = Scene.paper_case(case, args.mode, law={"name": args.law, "parameters": args.parameters or "LJ"})
    if args.name == "compare":
        fids = [f.strip() for f in args.fidelity.split(",")]
        rigid_only = not {"fe", "fe-both", "atomistic"} & set(fids)        # fine sampling: the peaks drawn
        comparison = ladder.compare(scene.with_changes(loading={"steps": args.steps}) if rigid_only else scene, fids)
        refs = reference_curves(case, args.mode) if getattr(args, "md", True) else []
        return plots.fidelity_curves(comparison, refs)
    if args.name == "femap":
        fid = args.fidelity if args.fidelity in ("fe", "fe-both") else "fe"
        fe = {"n_axial": 8, "n_circ": 64, "degree": 3}
        if fid == "fe-both":                     # both walls deformable: a periodic cell of the pair
            fe.update(periodic=True, integration="inner")
        fe_scene = scene.with_changes(fe=fe, loading={"steps": 12}, outputs={"fields": True, "field_steps": [args.step]})
        res = fidelity.run(fe_scene, fid)
        fig = plots.surface_map(res.sel(field_step=args.step), args.field)
        fig.axes[0].set_title(f"Case {case} {fid}, {args.field} at step {args.step} "
                              f"(u = {float(res.u[args.step]):.4f} nm)")
        return fig
    model = RigidTubes.paper_case(case, scene.law_instance(), relaxed=True)
    return plots.surface_map(surface_fields(model, u=args.u), args.field, radius=model.slave_radius)
