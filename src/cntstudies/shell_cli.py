"""``shellfe run SCENE.toml -o result.nc`` (rigid master) and ``shellfe walls WALLS.toml -o result.nc``
(every wall deformable, :mod:`cntstudies.walls`): run a nanotube scene and write the archive.

A scene file (:class:`cntstudies.scene.Scene`, the description every fidelity reads) runs at fidelity ``fe``
(``run``) or ``fe-both`` (``walls``), exactly as ``contactlaws compare``; the engines' own configs
(:class:`~cntstudies.shell_scene.SceneConfig`, :class:`~cntstudies.walls.WallsConfig`) are views of a scene
(:func:`cntstudies.shell_configs.fe_config`, ``fe_both_config``) and stay readable for what a two-tube
scene cannot say (more than two walls, registry offsets, engine options)."""
from __future__ import annotations

import argparse
import sys


def _load(loader, path: str, what: str):
    """A validated config, or None after a one-line error on stderr."""
    from pydantic import ValidationError

    try:
        return loader(path)
    except ValidationError as exc:             # one line: field and reason of every error
        why = "; ".join(f"{'.'.join(str(k) for k in e['loc']) or '(top level)'}: {e['msg']}" for e in exc.errors())
        print(f"shellfe: invalid {what} {path}: {why}", file=sys.stderr)
        return None
    except (OSError, ValueError) as exc:
        print(f"shellfe: invalid {what} {path}: {exc}", file=sys.stderr)
        return None


def _target(path: str) -> int | None:
    """2 after a one-line error on stderr when the archive could not be written to ``path``, else None."""
    from contactlaws import archive

    try:
        archive.check_target(path)
    except archive.ArchiveError as exc:
        print(f"shellfe: {exc}", file=sys.stderr)
        return 2
    return None


def main(argv: list[str] | None = None) -> int:
    """The ``shellfe`` command: user errors are one line on stderr and exit 2 (as ``contactlaws``), a run
    with a failed step exits 1 after writing what converged."""
    from contactlaws.archive import package_version

    ap = argparse.ArgumentParser(prog="shellfe", description="isogeometric KL shell engine with contact")
    ap.add_argument("--version", action="version", version=f"%(prog)s {package_version()}")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a scene (TOML) and write a netCDF archive")
    r.add_argument("scene", help="scene TOML file: a scene ([tubes], [law], [loading], [fe]; the file every "
                   "fidelity reads) or the fields of cntstudies.shell_scene.SceneConfig")
    r.add_argument("-o", "--output", required=True, help="output .nc file")
    r.add_argument("--no-progress", "--quiet", dest="no_progress", action="store_true",
                   help="do not show a progress bar")
    w = sub.add_parser("walls", help="run a multi-walled tube with every wall deformable (TOML of WallsConfig)")
    w.add_argument("scene", help="scene TOML file: a scene ([tubes], ...; run at fidelity fe-both) or the fields "
                   "of cntstudies.walls.WallsConfig (any number of walls)")
    w.add_argument("-o", "--output", required=True, help="output .nc file")
    w.add_argument("--no-progress", "--quiet", dest="no_progress", action="store_true",
                   help="do not show a progress bar")
    o = sub.add_parser("obstacle", help="run the shell obstacle course on the documented meshes")
    o.add_argument("--degree", type=int, default=3)
    args = ap.parse_args(argv)
    from contactlaws.archive import recording_warnings

    try:
        with recording_warnings():               # every archive written records the run's warnings
            return _dispatch(args)
    except KeyboardInterrupt:
        print("shellfe: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:                      # output piped into head & co.: the archive is written
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (ValueError, LookupError, TypeError, OSError, RuntimeError, ArithmeticError) as exc:
        print(f"shellfe: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2


def _is_scene_file(path: str) -> bool:
    """A scene file (``[tubes]``: the description every fidelity reads) rather than an engine config."""
    import tomllib

    try:
        with open(path, "rb") as fh:
            return "tubes" in tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError):
        return False                                # the engine loader reports it


def _run_scene_file(args: argparse.Namespace, fidelity: str) -> int:
    """Run a scene file at the shell fidelity ``fidelity`` (``fe`` or ``fe-both``): the same scene, mesh rule
    and result as ``contactlaws compare SCENE -f fidelity``."""
    from contactlaws import archive

    from .errors import SceneError
    from .fidelity import ENGINE_PROGRESS, run
    from .scene import Scene

    try:
        scene = Scene.from_toml(args.scene)
    except SceneError as exc:
        print(f"shellfe: invalid scene {args.scene}: {exc}", file=sys.stderr)
        return 2
    if (err := _target(args.output)) is not None:
        return err
    token = ENGINE_PROGRESS.set(not args.no_progress)
    try:
        ds = run(scene, fidelity)
    finally:
        ENGINE_PROGRESS.reset(token)
    archive.write(ds, args.output)
    out, unit = scene.loading.output, scene.output_units
    v = ds[out].values
    print(f"{args.output}: {scene.describe()}; {fidelity}: {v.size} steps, {out} min {v.min():.6g} max "
          f"{v.max():.6g} [{unit}], {ds.attrs['size']} {ds.attrs['size_kind']}")
    return 0


def _summary(ds, output: str, where: str) -> None:
    main_var = "pullout_force" if "pullout_force" in ds else "twisting_moment"
    if main_var in ds:
        v = ds[main_var].values
        print(f"{output}: {len(v)} converged steps, {main_var} min {v.min():.6g} max {v.max():.6g} "
              f"[{ds[main_var].attrs['units']}]{where}")


def _dispatch(args: argparse.Namespace) -> int:
    if args.cmd in ("run", "walls") and _is_scene_file(args.scene):
        return _run_scene_file(args, "fe" if args.cmd == "run" else "fe-both")
    if args.cmd in ("run", "walls"):
        from contactlaws import archive

        if args.cmd == "run":
            from .shell_scene import load_scene as loader, run_scene as runner
        else:
            from .walls import load_walls as loader, run_walls as runner
        cfg = _load(loader, args.scene, "scene" if args.cmd == "run" else "walls scene")
        if cfg is None:
            return 2
        if (err := _target(args.output)) is not None:
            return err
        ds = runner(cfg, progress=not args.no_progress)
        archive.write(ds, args.output)
        if args.cmd == "run":
            where = (f", slave radius {ds.attrs['slave_radius_relaxed']:.5f} nm, axial strain "
                     f"{ds.attrs['slave_axial_strain']:.3e}")
        else:
            where = (f" per cell of {cfg.resolved()['lengths'][0]:.4f} nm, {ds.attrs['n_walls']} walls, relaxed "
                     f"radii {', '.join(f'{r:.5f}' for r in ds['relaxed_radii'].values)} nm")
        _summary(ds, args.output, where)
        if not int(ds.attrs.get("converged", 0)):
            print(f"shellfe: a step did not converge: {ds.attrs.get('failure')}", file=sys.stderr)
            return 1
        return 0
    if args.cmd == "obstacle":
        from shellfe import obstacle as ob

        for res in (ob.scordelis_lo(16, args.degree), ob.pinched_cylinder(32, 64, args.degree),
                    ob.hemisphere(16, 64, args.degree)):
            print(f"{res.name:18s} {res.elements} dofs {res.n_dofs:6d} value {res.value:.6g} "
                  f"reference {res.reference:.6g} ratio {res.ratio:.4f}")
        return 0
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
