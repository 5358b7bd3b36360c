"""Rigid-tube pull-out amplitudes: the paper's law, the multi-shell law and rigid atomistic scans.

    python examples/multishell/compare_rigid.py [-o results/multishell_rigid.nc]

For each tube pair and interlayer potential (LJ, KC; LAMMPS has no Lebedeva
style for curved sheets) one comparison over the models

* ``paper``      -- mgs2024 with the paper's set (Table fitting_param), rigid quadrature
* ``K1``         -- multishell, one shell fitted to the committed scan (the paper's form, same data)
* ``Kbest``      -- multishell with the registered number of shells, rigid quadrature
* ``MD-rigid``   -- LAMMPS, rigid ideal tubes in an axially periodic box (reference)

all at the unrelaxed chirality radii, over one axial period. Prints amplitude
(max - min) [nN], error against MD-rigid, wall time, and writes one dataset.
"""
from __future__ import annotations

import argparse
import time

import xarray as xr

from contactlaws import archive
from cntstudies import ladder
from cntstudies.scene import Scene

PAIRS = {"case1": ([26, 0], [35, 0]), "case2": ([15, 15], [20, 20]), "case3": ([21, 9], [28, 12]),
         "(10,10)@(15,15)": ([10, 10], [15, 15]), "(18,0)@(27,0)": ([18, 0], [27, 0]),
         "(8,2)@(16,4)": ([8, 2], [16, 4])}
BEST = {"LJ": "LJ-scan-K3", "KC": "KC-scan-K5"}


def models(pot: str) -> dict:
    return {"paper": ("rigid", {"law": {"name": "mgs2024", "parameters": pot}}),
            "K1": ("rigid", {"law": {"name": "multishell", "parameters": f"{pot}-scan-K1"}}),
            "Kbest": ("rigid", {"law": {"name": "multishell", "parameters": BEST[pot]}}),
            "MD-rigid": ("atomistic", {"atomistic": {"potential": pot, "relax": False}})}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="results/multishell_rigid.nc")
    ap.add_argument("--steps", type=int, default=24)
    args = ap.parse_args()
    rows = []
    print(f"{'pair':<16} {'pot':<4} {'model':<9} {'amplitude [nN]':>15} {'err vs MD [nN]':>15} {'rel':>8} {'time [s]':>9}")
    for pname, (inner, outer) in PAIRS.items():
        for pot in ("LJ", "KC"):
            scene = Scene.from_dict({"name": pname.replace("(", "").replace(")", "").replace(",", "-").replace("@", "_"),
                                     "tubes": {"inner": inner, "outer": outer}, "loading": {"steps": args.steps}})
            t0 = time.perf_counter()
            ds = ladder.compare(scene, models(pot), reference="MD-rigid")
            for m in ds.fidelity.values:
                r = ds.sel(fidelity=m)
                print(f"{pname:<16} {pot:<4} {m:<9} {float(r.amplitude):15.4e} {float(r.error_max):15.4e} "
                      f"{float(r.error_rel):8.3f} {float(r.wall_time):9.3f}  {r.status.item() if r.status.item() != 'ok' else ''}")
            rows.append(ds.expand_dims(pair=[pname], potential=[pot])[["amplitude", "error_max", "error_rel",
                                                                        "wall_time", "status"]])
            print(f"#   ({time.perf_counter() - t0:.1f} s)")
    out = xr.combine_nested([[r for r in rows[i:i + 2]] for i in range(0, len(rows), 2)], concat_dim=["pair", "potential"],
                            combine_attrs="override")
    out.attrs.update(archive.provenance("comparison", None, description=__doc__.splitlines()[0]))
    for c in ("pair", "potential"):
        out[c].attrs.update(units="1", long_name=c)
    print(f"wrote {archive.write(archive.annotate(out), args.output)}")


if __name__ == "__main__":
    main()
