"""The measured speed-accuracy trade: Cases 1-3 at every fidelity and several meshes.

    python benchmarks/bench_ladder.py [--cases 1 2 3] [--meshes 8x32 16x64 16x96] [--steps 12]
                                      [--no-md] [--figure pareto.png] [-o results/ladder.nc]

Prints, per case: the pull-out force amplitude (max - min over one axial period) [nN], the
error against the atomistic reference (LAMMPS statics, flexible REBO walls) and against the
finest FE mesh, wall time [s], peak memory [MiB] and model size. The figure is error versus
cost (a Pareto plot). Peak memory is measured by tracemalloc in process.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import xarray as xr

from contactlaws import archive, fidelity
from contactlaws.scene import Scene


def models(meshes: list[tuple[int, int]], md: bool) -> dict:
    out = {"analytical": ("analytical", {}), "rigid": ("rigid", {})}
    for n_ax, n_c in meshes:
        out[f"fe {n_ax}x{n_c}"] = ("fe", {"fe": {"n_axial": n_ax, "n_circ": n_c}})
    if md:
        out["md rigid"] = ("atomistic", {"atomistic": {"relax": False}})
        out["md statics"] = ("atomistic", {"atomistic": {"relax": True}})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--meshes", nargs="+", default=["8x32", "16x64", "16x96"], help="n_axial x n_circ")
    ap.add_argument("--steps", type=int, default=12)
    ap.add_argument("--no-md", action="store_true")
    ap.add_argument("--figure", default=None)
    ap.add_argument("-o", "--output", default="results/ladder.nc")
    args = ap.parse_args()
    meshes = [tuple(int(v) for v in m.split("x")) for m in args.meshes]
    results = []
    for case in args.cases:
        scene = Scene.paper_case(case, loading={"steps": args.steps})
        t0 = time.perf_counter()
        spec = models(meshes, not args.no_md)
        ds = fidelity.compare(scene, spec, reference="md statics" if not args.no_md else list(spec)[-1])
        finest = [k for k in spec if k.startswith("fe")][-1]
        ref_fe = ds.pullout_force.sel(fidelity=finest)
        err_fe = np.abs(ds.pullout_force - ref_fe).max("u")
        print(f"\nCase {case}: {scene.tubes.pair}, {args.steps} steps over one period  "
              f"(reference {ds.attrs['reference']}; {time.perf_counter() - t0:.0f} s)")
        print(f"  {'model':<14} {'amplitude [nN]':>15} {'err vs ref [nN]':>16} {'err vs FE [nN]':>15} "
              f"{'time [s]':>9} {'mem [MiB]':>10} {'size':>8}  kind")
        for f in ds.fidelity.values:
            r = ds.sel(fidelity=f)
            note = "" if r.status.item() == "ok" else "  " + r.status.item()[:70]
            print(f"  {f:<14} {float(r.amplitude):15.5e} {float(r.error_max):16.5e} {float(err_fe.sel(fidelity=f)):15.5e} "
                  f"{float(r.wall_time):9.2f} {float(r.peak_memory):10.1f} {int(r['size']):8d}  {r.size_kind.item()}{note}")
        ds["error_vs_finest_fe"] = err_fe.assign_attrs(units="nN", long_name=f"max |P - P({finest})|")
        results.append(ds[["amplitude", "error_max", "error_vs_finest_fe", "wall_time", "peak_memory", "size",
                           "status"]].expand_dims(case=[case]))
    out = xr.concat(results, dim="case", combine_attrs="override")
    out["case"].attrs.update(units="1", long_name="paper case")
    out.attrs.update(archive.provenance("benchmark", None, steps=args.steps, meshes=args.meshes))
    print(f"\nwrote {archive.write(out, args.output)}")
    if args.figure:
        from contactlaws import plots

        out.attrs["reference"] = results[0].attrs.get("reference", "")
        print(f"wrote {plots.save(plots.pareto(out), args.figure)}")


if __name__ == "__main__":
    main()
