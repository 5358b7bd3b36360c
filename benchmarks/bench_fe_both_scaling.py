"""How the cost of one fe-both Newton iteration grows with the number of walls and the tube length.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_fe_both_scaling.py [--walls 2 3 4 5]
        [--lengths 10 30 100 300 1000] [--degree 3] [--h 0.8] [--integration inner]
        [--five-walls-um] [--json FILE]

Walls: zigzag (26,0), (35,0), (44,0), ... (gaps about 0.35 nm) on the default periodic cell, element
size ``--h`` [nm] along the axis and around every wall (``same_element_size``). Length: two walls
(26,0)@(35,0), finite, the outer wall 2 nm longer (every integrated point keeps a partner), same
element size. One Newton iteration = one tangent evaluation (order 2: shells, contact, assembly),
one factorization and solve of the reduced tangent (:class:`shellfe.solve.ReducedTangent`) and one
residual evaluation (the trial of the full step), timed at a pulled state (u = l_a / 8, undeformed
walls) and reported with its parts. Exponents ``b`` of ``time ~ dofs^b`` are least-squares fits in
log-log. ``--five-walls-um`` adds the relaxation (from :func:`shellfe.walls.breathing_start`, every pair in its
minimum-energy registry) and one pull-out load step (u = l_a / 24, the curve's increment) of a five-wall
tube of ``--five-walls-length`` nm (default 1 um).
"""
from __future__ import annotations

import argparse
import json
import resource
import time

import numpy as np

L_A = 3 * 0.1397                      # zigzag axial period [nm]


def iteration_cost(cfg) -> dict:
    from shellfe.linalg import ReducedTangent
    from shellfe.walls import WallSystem

    t0 = time.perf_counter()
    system = WallSystem(cfg)
    t_setup = time.perf_counter() - t0
    q = np.zeros(system.n_dofs)
    s = L_A / 8
    P, g, free = system.constraints(s)
    PT = P.T.tocsr()
    system.evaluate(q, s, 2)                      # first call: pattern, compiled kernels
    best = None
    for _ in range(2):
        t0 = time.perf_counter()
        E, R, K = system.evaluate(q, s, 2)
        t1 = time.perf_counter()
        red = ReducedTangent(PT, K, P)
        dz, n_neg = red.solve(-(PT @ R))
        t2 = time.perf_counter()
        system.evaluate(P @ dz + g, s, 1)
        t3 = time.perf_counter()
        run = {"tangent_s": t1 - t0, "solve_s": t2 - t1, "residual_s": t3 - t2, "iteration_s": t3 - t0}
        best = run if best is None or run["iteration_s"] < best["iteration_s"] else best
    return {"dofs": int(system.n_dofs), "setup_s": t_setup, **best,
            "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def fit(rows: list[dict], key: str) -> float:
    x = np.log([r["dofs"] for r in rows])
    y = np.log([r[key] for r in rows])
    return float(np.polyfit(x, y, 1)[0]) if len(rows) >= 2 else float("nan")


def row(label: str, r: dict) -> dict:
    """Print one measured case and return it."""
    print(f"  {label:<28} {r['dofs']:>8} {r['iteration_s']:>14.4f} {r['tangent_s']:>9.4f} {r['solve_s']:>9.4f} "
          f"{r['residual_s']:>9.4f} {r['rss_mib']:>8.0f}", flush=True)
    return r


def exponents(rows: list[dict]) -> None:
    print(f"  exponent b (iteration ~ dofs^b): {fit(rows, 'iteration_s'):.2f}  "
          f"(tangent {fit(rows, 'tangent_s'):.2f}, solve {fit(rows, 'solve_s'):.2f})")


def walls_of(n: int) -> tuple:
    return tuple((26 + 9 * k, 0) for k in range(n))


def main() -> None:
    from cntstudies.walls import WallsConfig

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--walls", type=int, nargs="*", default=[2, 3, 4, 5])
    ap.add_argument("--lengths", type=float, nargs="*", default=[10, 30, 100, 300])
    ap.add_argument("--degree", type=int, default=3)
    ap.add_argument("--h", type=float, default=0.8, help="element size [nm] (the auto mesh's level 0)")
    ap.add_argument("--integration", default="inner", choices=("inner", "outer", "both"))
    ap.add_argument("--five-walls-um", action="store_true", help="one pull-out step of a five-wall 1 um tube")
    ap.add_argument("--five-walls-length", type=float, default=1000.0, help="length of that tube [nm]")
    ap.add_argument("--json", default="")
    args = ap.parse_args()
    from contactlaws.nanotube import Nanotube

    def mesh(length: float) -> dict:
        r0 = Nanotube(26, 0).radius
        return {"degree": args.degree, "n_axial": max(args.degree + 1, int(np.ceil(length / args.h))),
                "n_circ": max(8, int(np.ceil(2 * np.pi * r0 / args.h))), "same_element_size": True}

    head = f"  {'case':<28} {'dofs':>8} {'iteration [s]':>14} {'tangent':>9} {'solve':>9} {'residual':>9} {'RSS MiB':>8}"
    out = {"walls": [], "lengths": []}
    if args.walls:
        print(f"walls on the periodic cell (degree {args.degree}, h = {args.h} nm, integration {args.integration})")
        print(head)
        for n in args.walls:
            cfg = WallsConfig(walls=walls_of(n), mesh=mesh(2.0), integration=args.integration)
            cfg = cfg.model_copy(update={"mesh": cfg.mesh.model_copy(update={"n_axial": max(
                args.degree + 1, int(np.ceil(cfg.resolved()["lengths"][0] / args.h)))})})
            out["walls"].append(row(f"{n} walls", {"walls": n, **iteration_cost(cfg)}))
        exponents(out["walls"])
    if args.lengths:
        print(f"\nfinite tubes (26,0)@(35,0), outer wall 2 nm longer (degree {args.degree}, h = {args.h} nm)")
        print(head)
        for L in args.lengths:
            cfg = WallsConfig(walls=walls_of(2), periodic=False, lengths=(L, L + 2.0), mesh=mesh(L),
                              integration="inner")
            out["lengths"].append(row(f"L = {L:g} nm", {"length": L, **iteration_cost(cfg)}))
        exponents(out["lengths"])
    if args.five_walls_um:
        from shellfe.solve import NewtonOptions, newton_step
        from shellfe.walls import WallSystem, breathing_start

        L = args.five_walls_length
        # every other wall offset by l_a/4: each pair starts at its interlayer energy minimum (at the chirality
        # registry it sits at a maximum, which tubes longer than about 50 nm leave by slipping locally)
        cfg = WallsConfig(walls=walls_of(5), periodic=False, lengths=tuple(L + 2.0 * k for k in range(5)),
                          mesh=mesh(L), integration="inner",
                          registry_offsets=tuple((k % 2) * L_A / 4 for k in range(5)))
        t0 = time.perf_counter()
        system = WallSystem(cfg)
        t_setup = time.perf_counter() - t0
        system.scale = float(np.linalg.norm(system.evaluate(np.zeros(system.n_dofs), 0.0, 1, shell=False)[1]))
        opt = NewtonOptions(progress=False)
        t0 = time.perf_counter()
        q, rec = breathing_start(system)                                             # uniform radial start
        t_breathe = time.perf_counter() - t0
        print(f"five walls, {L:g} nm: {system.n_dofs} dofs, setup {t_setup:.1f} s; breathing start {t_breathe:.1f} s "
              f"(radial displacements {np.round(rec['radial_displacement_nm'], 5)} nm)", flush=True)
        q, info0 = newton_step(system, q, 0.0, opt)                                  # relaxation at u = 0
        t_relax = time.perf_counter() - t0
        t0 = time.perf_counter()
        q, info = newton_step(system, q, L_A / 24, opt)                              # one load step of the curve
        t = time.perf_counter() - t0
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"\nfive walls, {L:g} nm: {system.n_dofs} dofs, setup {t_setup:.1f} s, relaxation {t_relax:.1f} s "
              f"({info0.iterations} iterations, {info0.factorizations} factorizations, {len(info0.shifts)} shifted, "
              f"converged {info0.converged}); one pull-out load step (l_a/24): {t:.1f} s, {info.iterations} "
              f"iterations, {info.evaluations} evaluations, {info.factorizations} factorizations "
              f"({len(info.shifts)} shifted, last negative pivots {info.negative_pivots}), converged {info.converged}; "
              f"max RSS {rss:.0f} MiB", flush=True)
        out["five_walls"] = {"length_nm": L, "dofs": int(system.n_dofs), "step_s": t, "relax_s": t_relax,
                             "breathing_start_s": t_breathe, "relax_iterations": info0.iterations,
                             "relax_factorizations": info0.factorizations, "relax_shifted": len(info0.shifts),
                             "step_factorizations": info.factorizations, "step_shifted": len(info.shifts),
                             "step_negative_pivots": info.negative_pivots,
                             "setup_s": t_setup, "iterations": info.iterations, "evaluations": info.evaluations,
                             "converged": bool(info.converged), "rss_mib": rss}
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()
