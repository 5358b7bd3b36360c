"""The ``contactlaws`` command line.

::

    contactlaws list [--json]                        laws, parameter sets, variants, plugins
    contactlaws evaluate LAW --gn 0.3:0.6:31 ...     evaluate on a grid -> netCDF
    contactlaws verify [LAW ...] [--json]            run the verification kit
    contactlaws rigid PAIR --u 0:0.4191:25 ...       rigid-tube pull-out / twisting -> netCDF
    contactlaws paper [-o DIR]                       the paper's model-side results (main job)

Errors are printed as one line (``contactlaws: error: ...``) with exit code 2. All columns state their units.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import tables
from .figures import FIGURES
from .figures import add_arguments as add_figure_arguments

EXIT_ERROR = 2


class CLIError(Exception):
    """An error with a message meant for the user."""


def parse_grid(text: str, name: str) -> np.ndarray:
    """``"start:stop:num"`` (inclusive linspace), ``"a,b,c"`` or a single number."""
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            if num < 1:
                raise ValueError
            return np.linspace(start, stop, num)
        return np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise CLIError(f"--{name}: expected 'start:stop:num', a comma list or a number, got {text!r}") from None


def parse_fields(items: Sequence[str] | None) -> dict[str, float]:
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep:
            raise CLIError(f"--field: expected NAME=VALUE, got {item!r}")
        try:
            out[key.strip()] = float(value)
        except ValueError:
            raise CLIError(f"--field {key}: value {value!r} is not a number") from None
    return out


def _law(args: argparse.Namespace):
    import contactlaws

    return contactlaws.get_law(args.law, parameters=args.parameters, variants=tuple(args.variant or ()),
                               below_limit=args.below_limit)


def _add_law_options(p: argparse.ArgumentParser, default_law: str | None = "mgs2024") -> None:
    if default_law is None:
        p.add_argument("law", help="law name (see 'contactlaws list')")
    else:
        p.add_argument("--law", default=default_law, help="law name (default: %(default)s)")
    p.add_argument("--parameters", "-p", default=None,
                   help="parameter set name (e.g. LJ, KC, Lebedeva) or a TOML/JSON parameter file")
    p.add_argument("--variant", "-v", action="append", help="variant to apply (repeatable): curvature, strain")
    p.add_argument("--below-limit", default="warn", choices=("warn", "error", "ignore"),
                   help="what to do for normal gaps below the conservative limit 0.29 nm (default: warn)")


# -- commands -------------------------------------------------------------------
def cmd_recommend(args: argparse.Namespace) -> int:
    import contactlaws

    recs = contactlaws.registry().recommendations
    if args.potential is None:
        for name, r in sorted(recs.items()):
            print(f"{name:<12} law {r.law} set {r.parameter_set}, material {r.material} set {r.material_set}")
        return 0
    r = contactlaws.recommend(args.potential)
    if args.json:
        print(json.dumps(r.to_dict(), indent=2))
        return 0
    print(f"atomistic potential {r.potential}: law {r.law!r}, parameter set {r.parameter_set!r}, variants "
          f"{list(r.variants)}; shell material {r.material!r} set {r.material_set!r}\n  calibrated on: {r.source}\n"
          f"  accuracy: {r.accuracy}\n  as a scene: [law] name = \"{r.law}\", parameters = \"{r.parameter_set}\"; "
          f"[fe] material = \"{r.material_set}\"; [tubes] radii = \"predicted\" (plugin {r.plugin})")
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    import contactlaws

    info = contactlaws.describe()
    if args.json:
        print(json.dumps(info, indent=2, default=str))
        return 0
    print("laws:")
    for name, d in info["laws"].items():
        print(f"  {name:<12} {d['description']}  [plugin {d['plugin']}, default set {d['default_parameter_set']}]")
    print("parameter sets:")
    for name, d in info["parameter_sets"].items():
        print(f"  {name:<22} {d['description'] or d['source']}")
    print("variants:")
    for name, d in info["variants"].items():
        print(f"  {name:<12} {d['description']}  [plugin {d['plugin']}]")
    print("plugins:")
    for name, d in info["plugins"].items():
        print(f"  {name:<12} {d['module']} ({d['distribution'] or 'not installed as a distribution'}): "
              f"{len(d['laws'])} laws, {len(d['parameter_sets'])} parameter sets, {len(d['variants'])} variants")
    if info["problems"]:
        print("problems:")
        for p in info["problems"]:
            print(f"  {p}")
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    import xarray as xr

    from contactlaws import archive

    law = _law(args)
    gn, ga, gz = parse_grid(args.gn, "gn"), parse_grid(args.ga, "ga"), parse_grid(args.gz, "gz")
    fields = parse_fields(args.field)
    missing = [f for f in law.required_fields if f not in fields]
    if missing:
        raise CLIError(f"law {law.name!r} with variants {list(law.variants)} needs --field for {missing}")
    G = np.stack(np.meshgrid(gn, ga, gz, indexing="ij"), axis=-1)
    ev = law.evaluate(G, args.order, **{k: v for k, v in fields.items() if k in law.required_fields})
    dims = ("g_n", "g_a", "g_z")
    data: dict[str, Any] = {"energy": (dims, ev.energy)}
    if args.order >= 1:
        data["traction"] = (dims + ("component",), ev.traction)
    if args.order >= 2:
        data["tangent"] = (dims + ("component", "component2"), ev.tangent)
    coords: dict[str, Any] = {"g_n": gn, "g_a": ga, "g_z": gz}
    if args.order >= 1:
        coords["component"] = ("component", ["n", "a", "z"], {"units": "1", "long_name": "gap component"})
    if args.order >= 2:
        coords["component2"] = ("component2", ["n", "a", "z"], {"units": "1", "long_name": "gap component"})
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(archive.provenance("law", law, order=args.order, fields=fields))
    archive.annotate(ds)
    path = archive.write(ds, args.output)
    print(f"wrote {path}: energy [nN/nm]" + (", traction [nN/nm^2]" if args.order >= 1 else "")
          + (", tangent [nN/nm^3]" if args.order >= 2 else "") + f" on {G.shape[:-1]} gaps")
    return 0


def cmd_verify(args: argparse.Namespace) -> int:
    import contactlaws
    from contactlaws.verification import verify_law, verify_registered

    if args.parameters or args.variant:
        if len(args.law) != 1:
            raise CLIError("--parameters/--variant need exactly one law")
        report: Any = verify_law(contactlaws.get_law(args.law[0], parameters=args.parameters,
                                                     variants=tuple(args.variant or ())), seed=args.seed)
    else:
        report = verify_registered(args.law or None, seed=args.seed)
    print(report.to_json(indent=2) if args.json else str(report))
    return 0 if report.passed else 1


def cmd_rigid(args: argparse.Namespace) -> int:
    from contactlaws import archive
    from contactlaws.nanotube import PAPER_CASE_DATA, PAPER_CASES, parse_pair
    from contactlaws.rigid import RigidTubes, scan

    law = _law(args)
    pair = parse_pair(args.pair)
    case = next((k for k, v in PAPER_CASES.items() if v == pair), None)
    if args.length is not None:
        length = args.length
    elif case is not None:
        length = PAPER_CASE_DATA[case]["unit_cells"] * pair.axial_period
    else:
        period = pair.axial_period or 1.0
        length = period * max(1, round(10.0 / period))
    kw: dict[str, Any] = {}
    if args.relaxed:
        if case is None:
            raise CLIError("--relaxed uses Table cnt_geo_after_relax and applies to the paper's cases only")
        kw = {"r_inner": PAPER_CASE_DATA[case]["r_inner_relaxed"], "r_outer": PAPER_CASE_DATA[case]["r_outer_relaxed"]}
    model = RigidTubes(pair, law, length, args.slave, **kw)
    u, phi = parse_grid(args.u, "u"), parse_grid(args.phi, "phi")
    if args.degrees:
        phi = np.radians(phi)
    t0 = time.perf_counter()
    ds = scan(model, u, phi, method=args.method)
    elapsed = time.perf_counter() - t0
    path = archive.write(ds, args.output) if args.output else None     # saved before anything is printed
    print(f"# {pair}  slave {args.slave}  L = {length:.4f} nm  gap = {model.gap:.4f} nm  method {args.method}  "
          f"({elapsed:.3f} s)")
    print(f"# {'u [nm]':>12} {'phi [rad]':>12} {'P [nN]':>14} {'M [nN nm]':>14} {'Pi [nN nm]':>14}")
    for i, uu in enumerate(u):
        for j, pp in enumerate(phi):
            print(f"  {uu:12.6f} {pp:12.6f} {ds.pullout_force.values[i, j]:14.6e} "
                  f"{ds.twisting_moment.values[i, j]:14.6e} {ds.interaction_energy.values[i, j]:14.6e}")
    if path:
        print(f"wrote {path}")
    return 0


def cmd_paper(args: argparse.Namespace) -> int:
    """The paper's model-side results on built-in defaults, as archives in ``args.output`` (:mod:`.paper`)."""
    from .paper import main_job

    return main_job(Path(args.output), fe=not args.no_fe)


def _scene(args: argparse.Namespace):
    from .scene import Scene

    import re

    pair = re.fullmatch(r"\s*\(\s*(\d+)\s*,\s*(\d+)\s*\)\s*@\s*\(\s*(\d+)\s*,\s*(\d+)\s*\)\s*", args.scene)
    if args.scene.lower().startswith("case") and args.scene[4:].isdigit():
        scene = Scene.paper_case(int(args.scene[4:]), args.mode or "pullout")
    elif pair:                                  # a new pair from its chiralities, about 10 nm long
        n1, m1, n2, m2 = (int(x) for x in pair.groups())
        scene = Scene.from_dict({"name": f"cnt{n1}-{m1}_cnt{n2}-{m2}", "tubes": {"inner": (n1, m1), "outer": (n2, m2)},
                                 "loading": {"mode": args.mode or "pullout"}})
    else:
        scene = Scene.from_toml(args.scene)
    if getattr(args, "calibrated", None):     # the law, set and walls calibrated to an atomistic potential
        import contactlaws

        r = contactlaws.recommend(args.calibrated)
        scene = scene.with_changes(law={"name": r.law, "parameters": r.parameter_set, "variants": list(r.variants)},
                                   fe={"material": r.material_set}, tubes={"radii": "predicted"})
    changes: dict[str, dict] = {}
    for item in getattr(args, "set", None) or []:
        key, sep, value = item.partition("=")
        section, dot, field = key.partition(".")
        if not sep or not dot or not field:
            raise CLIError(f"--set: expected SECTION.FIELD=VALUE (e.g. fe.periodic=true), got {item!r}")
        try:
            parsed = json.loads(value)
        except json.JSONDecodeError:
            parsed = value                      # a bare string, e.g. fe.material=DFT
        changes.setdefault(section, {})[field] = parsed
    if changes:
        try:
            scene = scene.with_changes(**changes)
        except Exception as exc:                # pydantic names the field and the reason
            raise CLIError(f"--set: {exc}") from None
    return scene


def cmd_compare(args: argparse.Namespace) -> int:
    from contactlaws import archive
    from . import ladder

    scene = _scene(args)
    fids = [f.strip() for f in args.fidelity.split(",") if f.strip()]
    ds = ladder.compare(scene, fids, reference=args.reference, isolate=args.isolate, progress=not args.quiet)
    path = archive.write(ds, args.output) if args.output else None     # saved before anything is printed
    print(f"# {scene.describe()}  reference: {ds.attrs['reference']}")
    tables.print_comparison(ds, scene.output_units)
    if path:
        print(f"wrote {path}")
    return 0 if all(str(v) == "ok" for v in ds.status.values) else 1


def cmd_auto(args: argparse.Namespace) -> int:
    from contactlaws import archive
    from . import ladder

    scene = _scene(args)
    ds = ladder.auto(scene, args.tol, progress=not getattr(args, "quiet", False))
    path = archive.write(ds, args.output) if args.output else None     # saved before anything is printed
    print(f"# {scene.describe()}")
    print(f"chosen: {ds.attrs['fidelity']} ({ds.attrs['auto_reason']})")
    for step in json.loads(ds.attrs["auto"]):
        print("  ", json.dumps(step))
    if path:
        print(f"wrote {path}")
    return 0 if ds.attrs["auto_converged"] else 1


def cmd_study(args: argparse.Namespace) -> int:
    from .study import combine, load_study, run_study

    path = Path(args.study)
    if not path.is_file():
        raise CLIError(f"study file {str(path)!r} does not exist")
    scenes, fids = load_study(path)
    outcomes = run_study(scenes, fids, args.output, scheduler=args.scheduler, progress=not args.quiet)
    for o in outcomes:
        print(f"  {o.scene:<24} {o.fidelity:<11} {o.status:<8} {o.error}")
    ds = combine(args.output, scenes, fids)
    from contactlaws import archive

    print(f"wrote {archive.write(ds, Path(args.output) / 'study.nc')}")
    return 0 if all(o.status != "failed" for o in outcomes) else 1




def cmd_figure(args: argparse.Namespace) -> int:
    from . import plots
    from .figures import make_figure

    path = plots.save(make_figure(args), args.output or f"{args.name}.png")
    print(f"wrote {path}")
    return 0


# -- entry point ------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    from contactlaws.archive import package_version

    p = argparse.ArgumentParser(prog="contactlaws", description="Interlayer contact laws for graphene and nanotubes.")
    p.add_argument("--version", action="version", version=f"%(prog)s {package_version()}")
    p.add_argument("--log", default="WARNING", choices=("DEBUG", "INFO", "WARNING", "ERROR"),
                   help="log level of the engines (INFO: one line per Newton load step and LAMMPS step, on stderr)")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("recommend", help="the law, parameter set and shell material calibrated to an atomistic potential")
    s.add_argument("potential", nargs="?", default=None, help="e.g. LJ-AIREBO or KC-REBO (default: list them)")
    s.add_argument("--json", action="store_true", help="machine-readable output")
    s.set_defaults(func=cmd_recommend)

    s = sub.add_parser("list", help="list laws, parameter sets, variants and plugins")
    s.add_argument("--json", action="store_true", help="machine-readable output")
    s.set_defaults(func=cmd_list)

    s = sub.add_parser("evaluate", help="evaluate a law on a gap grid and write netCDF")
    _add_law_options(s, default_law=None)
    s.add_argument("--gn", default="0.3:0.6:31", help="normal gaps [nm] (start:stop:num or list)")
    s.add_argument("--ga", default="0", help="armchair gaps [nm]")
    s.add_argument("--gz", default="0", help="zigzag gaps [nm]")
    s.add_argument("--order", type=int, default=2, choices=(0, 1, 2), help="0 energy, 1 +traction, 2 +tangent")
    s.add_argument("--field", action="append", help="per-point field NAME=VALUE (e.g. mean_curvature=0.37)")
    s.add_argument("-o", "--output", required=True, help="netCDF file to write")
    s.set_defaults(func=cmd_evaluate, output_is_file=True)

    s = sub.add_parser("verify", help="run the verification kit (exit 1 if a check fails)")
    s.add_argument("law", nargs="*", help="laws to verify (default: all registered, all sets and variants)")
    s.add_argument("--parameters", "-p", default=None, help="one parameter set (needs one law)")
    s.add_argument("--variant", "-v", action="append", help="variants for --parameters")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--json", action="store_true", help="machine-readable report")
    s.set_defaults(func=cmd_verify)

    s = sub.add_parser("rigid", help="rigid-tube pull-out force and twisting moment")
    s.add_argument("pair", help="tube pair, e.g. '(26,0)@(35,0)' or case1")
    _add_law_options(s)
    s.add_argument("--u", default="0:0.4191:25", help="axial displacements of the inner tube [nm]")
    s.add_argument("--phi", default="0", help="rotations of the inner tube [rad] (see --degrees)")
    s.add_argument("--degrees", action="store_true", help="--phi is in degrees")
    s.add_argument("--slave", default="outer", choices=("inner", "outer"), help="tube integrated as slave")
    s.add_argument("--method", default="quadrature", choices=("quadrature", "closed-form"))
    s.add_argument("--length", type=float, default=None, help="tube length [nm] (default: Table cnt_geo or ~10 nm)")
    s.add_argument("--relaxed", action="store_true", help="radii of Table cnt_geo_after_relax (paper cases)")
    s.add_argument("-o", "--output", default=None, help="netCDF file to write")
    s.set_defaults(func=cmd_rigid, variant_default=("curvature",), output_is_file=True)

    for name, helptext in (("compare", "run a scene at several fidelities into one comparison dataset"),
                           ("auto", "the cheapest fidelity that meets a tolerance")):
        s = sub.add_parser(name, help=helptext)
        s.add_argument("scene", help="scene TOML file, case1/case2/case3, or a pair '(n,m)@(n,m)' (about 10 nm)")
        s.add_argument("--mode", choices=("pullout", "twist"), help="for case1..3 and pairs: pull-out (default) or twist")
        s.add_argument("--calibrated", metavar="POTENTIAL", default=None,
                       help="use the law, set and shell constants calibrated to an atomistic potential and the radii "
                            "the continuum predicts (contactlaws recommend), e.g. LJ-AIREBO")
        s.add_argument("--set", action="append", metavar="SECTION.FIELD=VALUE",
                       help="change a scene field, e.g. --set fe.periodic=true --set loading.steps=8 (repeatable)")
        s.add_argument("-o", "--output", default=None, help="netCDF file to write")
        if name == "compare":
            s.add_argument("--fidelity", "-f", default="analytical,rigid",
                           help="comma list of analytical, rigid, fe, fe-both, atomistic (default: %(default)s)")
            s.add_argument("--reference", default=None, help="fidelity the errors refer to (default: the richest)")
            s.add_argument("--isolate", action="store_true", help="each fidelity in a fresh process (peak RSS)")
            s.add_argument("--quiet", "--no-progress", dest="quiet", action="store_true", help="no progress bar")
            s.set_defaults(func=cmd_compare, output_is_file=True)
        else:
            s.add_argument("--tol", type=float, default=0.01, help="relative tolerance on the output (default: 0.01)")
            s.add_argument("--quiet", "--no-progress", dest="quiet", action="store_true", help="no progress messages")
            s.set_defaults(func=cmd_auto, output_is_file=True)

    s = sub.add_parser("study", help="a sweep over scenes and fidelities (in process or on dask)")
    s.add_argument("study", help="study TOML: fidelities = [...] and [[scenes]] tables")
    s.add_argument("-o", "--output", required=True, help="directory for the results (one file per task)")
    s.add_argument("--scheduler", default=None, help="dask.distributed scheduler address (default: in process)")
    s.add_argument("--quiet", "--no-progress", dest="quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=cmd_study)

    s = sub.add_parser("figure", help="the paper's figures: " + ", ".join(FIGURES))
    add_figure_arguments(s)
    s.set_defaults(func=cmd_figure)

    s = sub.add_parser("paper", help="the paper's model-side results (verification, stackings, Cases 1-3)")
    s.add_argument("-o", "--output", default="results", help="directory for the archives (default: %(default)s)")
    s.add_argument("--no-fe", action="store_true", help="skip the coarse shell FE run of Case 1 (about 10-60 s)")
    s.set_defaults(func=cmd_paper)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from .logconfig import configure_logging

    configure_logging(args.log)
    if getattr(args, "variant_default", None) and args.variant is None:
        args.variant = list(args.variant_default)
    try:
        if getattr(args, "output", None) and getattr(args, "output_is_file", False):
            from contactlaws import archive

            archive.check_target(args.output)        # before the run, not after it
        from contactlaws.archive import recording_warnings

        with recording_warnings():                   # every archive written records the run's warnings
            return int(args.func(args))
    except KeyboardInterrupt:
        print("contactlaws: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:                      # output piped into head & co.: stop quietly
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (CLIError, ValueError, LookupError, TypeError, OSError, RuntimeError, ArithmeticError) as exc:
        print(f"contactlaws: error: {exc}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
