"""Cost of the all-walls-deformable shell FE (fidelity fe-both) with the number of walls and the cell length.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_walls.py [--walls 2 3 4 5] [--periods 5 10 20] [--steps 2]

Walls: the zigzag series (26,0), (35,0), (44,0), (53,0), (62,0) (Case 1 and its continuation,
gaps 0.3466 nm), a periodic cell of 5 axial periods (2.0955 nm), cubic elements, the same
element size on every wall (n_circ scaled with the radius), integration over the inner wall of
each pair. The core (wall 0) is pulled out of the others. Cell length: Case 1 with 2 walls and
cells of growing length at fixed element size. Reported: dofs, Newton iterations (relaxation +
steps), time per iteration split into assembly and sparse solve, the core's pull-out force
force peak max|P| per nm of cell (at u = l/8; the peak-to-peak force is twice it), and the exponent b of time per iteration ~ dofs^b (least squares in log-log).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from cntstudies.walls import WallsConfig, run_walls

SERIES = ((26, 0), (35, 0), (44, 0), (53, 0), (62, 0))
PERIOD = 3 * 0.1397


def run(cfg: WallsConfig) -> dict:
    t0 = time.perf_counter()
    ds = run_walls(cfg)
    wall = time.perf_counter() - t0
    it = int(ds["newton_iterations"].values.sum()) + int(ds.attrs["relaxation_iterations"])
    steps_it = max(int(ds["newton_iterations"].values.sum()), 1)
    P = ds["pullout_force"].values
    return {"dofs": int(ds.attrs["n_dofs"]), "iterations": it, "wall": wall,
            "assembly_per_it": float(ds["time_assembly"].values.sum() / steps_it),
            "solve_per_it": float(ds["time_solve"].values.sum() / steps_it),
            "amplitude_per_nm": float(np.abs(P).max() / cfg.resolved()["lengths"][0]),
            "converged": int(ds.attrs["converged"])}


def exponent(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def table(rows: list[tuple[str, dict]]) -> None:
    print(f"  {'series':<22} {'dofs':>7} {'its':>4} {'asm/it [s]':>10} {'solve/it [s]':>12} {'total [s]':>9} "
          f"{'max|P|/L [nN/nm]':>16}")
    for label, r in rows:
        print(f"  {label:<22} {r['dofs']:>7} {r['iterations']:>4} {r['assembly_per_it']:>10.3f} "
              f"{r['solve_per_it']:>12.3f} {r['wall']:>9.1f} {r['amplitude_per_nm']:>16.5f}"
              + ("" if r["converged"] else "  (did not converge)"))
    ok = [r for _, r in rows if r["converged"]]
    if len(ok) >= 2:
        d = [r["dofs"] for r in ok]
        print(f"  exponents vs dofs: assembly {exponent(d, [r['assembly_per_it'] for r in ok]):.2f}, "
              f"solve {exponent(d, [r['solve_per_it'] for r in ok]):.2f}, "
              f"total {exponent(d, [r['wall'] / r['iterations'] for r in ok]):.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--walls", type=int, nargs="+", default=[2, 3, 4, 5])
    ap.add_argument("--periods", type=int, nargs="+", default=[5, 10, 20], help="cell lengths in axial periods")
    ap.add_argument("--n-circ", type=int, default=32, help="elements around the innermost wall")
    ap.add_argument("--elements-per-period", type=float, default=1.2)
    ap.add_argument("--steps", type=int, default=2)
    args = ap.parse_args()
    common = dict(integration="inner", loading={"max": PERIOD / 8 * args.steps, "n_steps": args.steps})

    def mesh(periods: int) -> dict:
        return {"n_axial": max(4, round(args.elements_per_period * periods)), "n_circ": args.n_circ,
                "same_element_size": True}

    if args.walls:
        print(f"fe-both, number of walls (cell {5 * PERIOD:.4f} nm, {args.steps} steps to u = l/8 x steps)")
        rows = []
        for n in args.walls:
            cfg = WallsConfig(walls=SERIES[:n], length=5 * PERIOD, mesh=mesh(5), **common)
            rows.append((f"{n} walls", run(cfg)))
        table(rows)
    if args.periods:
        print("fe-both, Case 1, periodic cell length at fixed element size")
        rows = []
        for k in args.periods:
            cfg = WallsConfig(walls=SERIES[:2], length=k * PERIOD, mesh=mesh(k), **common)
            rows.append((f"cell {k * PERIOD:.3f} nm", run(cfg)))
        table(rows)


if __name__ == "__main__":
    main()
