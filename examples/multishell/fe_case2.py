"""Shell FE pull-out of Case 2 with the paper's law and with the multi-shell law.

    python examples/multishell/fe_case2.py [--n-circ 64 --n-axial 16 --steps 12 --material REBO+LJ]

Does the deformation-induced force of the paper's law (zero for rigid tubes,
App. D.2) stay the dominant part, or does the rigid part of the multi-shell law
(its second shell survives the circumferential average) dominate? Prints the
amplitudes of the rigid and FE pull-out forces for both laws and writes the
comparison dataset.
"""
from __future__ import annotations

import argparse

from contactlaws import archive
from cntstudies import ladder
from cntstudies.scene import Scene


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-circ", type=int, default=64)
    ap.add_argument("--n-axial", type=int, default=16)
    ap.add_argument("--degree", type=int, default=3)
    ap.add_argument("--steps", type=int, default=12)
    ap.add_argument("--material", default="REBO+LJ")
    ap.add_argument("--slave", default="outer", choices=("inner", "outer"))
    ap.add_argument("-o", "--output", default="results/multishell_fe_case2.nc")
    args = ap.parse_args()
    fe = {"n_circ": args.n_circ, "n_axial": args.n_axial, "degree": args.degree, "material": args.material,
          "slave": args.slave}
    scene = Scene.paper_case(2, fe=fe, loading={"steps": args.steps})
    ms = {"law": {"name": "multishell", "parameters": "LJ-scan-K3"}}
    models = {"paper rigid": ("rigid", {}), "paper FE": ("fe", {}),
              "multishell rigid": ("rigid", ms), "multishell FE": ("fe", ms)}
    ds = ladder.compare(scene, models, reference="multishell FE", progress=True)
    for m in ds.fidelity.values:
        r = ds.sel(fidelity=m)
        print(f"{m:<17} amplitude {float(r.amplitude):.4e} nN  time {float(r.wall_time):8.2f} s  size {int(r['size'])}"
              f"  {r.status.item()}")
    print(f"wrote {archive.write(ds, args.output)}")


if __name__ == "__main__":
    main()
