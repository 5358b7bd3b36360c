"""How the cost grows: shell FE with tube length and mesh size; rigid fidelities with length.

    python benchmarks/bench_scaling.py [--lengths 10 20 40 80] [--meshes 32 64 128] [--steps 2]

FE (Case 1, rigid master, degree 3): the element size is kept fixed while the tube grows
(n_axial proportional to the length), and the mesh is refined around the circumference at
fixed length. Reported: degrees of freedom, Newton iterations, time per iteration split into
assembly and solve, and the exponent b of time ~ dofs^b from a least-squares fit in log-log.
The rigid fidelities do not depend on the length (one axial point: the gap is uniform along a
rigid tube). More than two walls: the shell engine couples one deformable wall to a rigid
master, so the number of walls is not a parameter of it (see docs/fidelity.md).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from contactlaws import fidelity
from contactlaws.scene import Scene


def fe_costs(scene: Scene) -> dict:
    from shellfe.scene import run_scene

    t0 = time.perf_counter()
    ds = run_scene(fidelity.fe_config(scene), progress=False)
    wall = time.perf_counter() - t0
    it = ds["newton_iterations"].values.sum()
    return {"dofs": int(ds.attrs["n_dofs"]), "iterations": int(it), "wall": wall,
            "assembly_per_it": float(ds["time_assembly"].values.sum() / max(it, 1)),
            "solve_per_it": float(ds["time_solve"].values.sum() / max(it, 1)),
            "converged": int(ds.attrs.get("converged", 0))}


def exponent(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def report_exponents(rows: list[dict]) -> None:
    """Fit only the converged runs (a failed run's timings are not a cost of the model)."""
    ok = [r for r in rows if r["converged"]]
    if len(ok) < 2:
        print("  fewer than two converged runs: no exponent")
        return
    d = [r["dofs"] for r in ok]
    print(f"  exponents vs dofs ({len(ok)} converged runs): assembly "
          f"{exponent(d, [r['assembly_per_it'] for r in ok]):.2f}, solve {exponent(d, [r['solve_per_it'] for r in ok]):.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lengths", type=float, nargs="+", default=[10.0584, 20.1168, 40.2336, 80.4672])
    ap.add_argument("--meshes", type=int, nargs="+", default=[32, 64, 128], help="n_circ at the paper length")
    ap.add_argument("--elements-per-nm", type=float, default=1.6)
    ap.add_argument("--n-circ", type=int, default=48)
    ap.add_argument("--steps", type=int, default=2)
    args = ap.parse_args()
    print("FE, Case 1 pull-out, fixed element size, growing length")
    print(f"  {'L [nm]':>8} {'dofs':>8} {'iters':>6} {'assembly/it [s]':>16} {'solve/it [s]':>13} {'wall [s]':>9}")
    rows = []
    for L in args.lengths:
        n_ax = max(4, int(round(L * args.elements_per_nm)))
        sc = Scene.paper_case(1, tubes={"length": L, "unit_cells": None}, loading={"steps": args.steps,
                              "stop": 0.4191 * args.steps / 24}, fe={"n_axial": n_ax, "n_circ": args.n_circ})
        c = fe_costs(sc)
        rows.append(c)
        print(f"  {L:8.2f} {c['dofs']:8d} {c['iterations']:6d} {c['assembly_per_it']:16.4f} {c['solve_per_it']:13.4f} "
              f"{c['wall']:9.2f}{'' if c['converged'] else '  NOT CONVERGED'}")
    report_exponents(rows)
    print("FE, Case 1 pull-out, paper length, refined circumference")
    rows = []
    for n_c in args.meshes:
        sc = Scene.paper_case(1, loading={"steps": args.steps, "stop": 0.4191 * args.steps / 24},
                              fe={"n_axial": 16, "n_circ": n_c})
        c = fe_costs(sc)
        rows.append(c)
        print(f"  n_circ {n_c:5d} {c['dofs']:8d} {c['iterations']:6d} {c['assembly_per_it']:16.4f} "
              f"{c['solve_per_it']:13.4f} {c['wall']:9.2f}")
    report_exponents(rows)
    print("rigid fidelities, Case 1 (time per 25-point curve)")
    for L in (10.0584, 100.584, 1005.84):
        sc = Scene.paper_case(1, tubes={"length": L, "unit_cells": None})
        t = [float(fidelity.run(sc, f).attrs["wall_time_s"]) for f in ("analytical", "rigid")]
        print(f"  L = {L:8.1f} nm: analytical {t[0]:.4f} s, rigid {t[1]:.4f} s")


if __name__ == "__main__":
    main()
