"""How the cost grows: shell FE with tube length and mesh size; periodic cell; rigid fidelities with length.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_scaling.py [--lengths 10.0584 20.1168 ...]
        [--degree 3] [--elements-per-nm 1.6] [--n-circ 32] [--steps 2] [--meshes 32 64 128]
        [--periodic] [--cache-mb 256] [--no-rigid]

FE (Case 1 pull-out, inner slave, rigid master at its relaxed radius): the element size is kept
fixed while the tube grows (``n_axial`` = length x elements-per-nm, made ``n_axial + degree``
odd), and the mesh is refined around the circumference at the paper length (``--meshes``,
empty to skip). Each run (relaxation + ``--steps`` load steps of ``l_a / 24``) is a fresh
process, so its peak memory (max RSS) is its own. Reported per run: dofs, Newton iterations
(relaxation + path), LU factorizations (the stabilized Newton of ``shellfe.solve`` factorizes
shifted tangents where the tangent is indefinite), time per tangent assembly (one order-2
evaluation of ``ShellModel``), time per factorization (reduction ``P^T K P`` + SuperLU +
solve), wall time, max RSS, the force per length at the last step and whether the relaxed
state and the steps converged. Exponents ``b`` of ``cost ~ dofs^b`` are least-squares fits
in log-log over the converged runs; the 1 um line extrapolates them (time per assembly and per
factorization, memory). ``--periodic`` adds periodic cells (one axial period and the default
cell of at least 2 nm) at the same element size: an infinitely long tube at a cost that does
not grow with the length. The rigid fidelities do not depend on the length (one axial point:
the gap is uniform along a rigid tube).
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import resource
import time

import numpy as np

L_PAPER = 10.0584        # Case 1 length of Table cnt_geo [nm] (24 axial periods)
L_A = 3 * 0.1397         # axial period l_a of Case 1 [nm]


def _run(kw: dict) -> dict:
    """One FE run in this (child) process: costs and a few results."""
    from cntstudies.shell_scene import SceneConfig, run_scene

    cache = kw.pop("cache_mb")
    cfg = SceneConfig(progress=False, **kw)
    t0 = time.perf_counter()
    ds = run_scene(cfg, progress=False, model_options=None if cache is None else {"cache_limit_mb": cache})
    wall = time.perf_counter() - t0
    a = ds.attrs
    ok = int(a.get("converged", 0))
    m = cfg.mesh
    nloc = (m.degree + 1) ** 2
    nq = (m.n_gauss or m.degree + 1) ** 2
    b_mb = m.n_axial * m.n_circ * nq * 18 * nloc * 3 * 8 / 2 ** 20          # ShellModel's kinematic operator
    row = {"dofs": int(a["n_dofs"]), "length": float(a["cell_length"]), "periodic": int(a["periodic"]),
           "b_cache": f"{b_mb:.0f} MB {'cached' if b_mb <= (cache if cache is not None else 256.0) else 'recomputed'}",
           "mesh": f"{cfg.mesh.n_axial} x {cfg.mesh.n_circ}", "converged": ok, "wall": wall,
           "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}
    if "newton_iterations" not in ds:               # the relaxation failed
        row.update(iterations=0, factorizations=0, assembly=np.nan, solve=np.nan, force_per_nm=np.nan,
                   relax_neg=-1, failure=str(a.get("failure", ""))[:200])
        return row
    it = int(a["relaxation_iterations"]) + int(ds["newton_iterations"].values.sum())
    n_asm = int(a["relaxation_iterations"]) + 1 + int((ds["newton_iterations"].values + 1).sum())
    fac = int(a["relaxation_factorizations"]) + int(ds["factorizations"].values.sum())
    t_asm = float(a["relaxation_time_assembly"]) + float(ds["time_assembly"].values.sum())
    t_sol = float(a["relaxation_time_solve"]) + float(ds["time_solve"].values.sum())
    row.update(iterations=it, factorizations=fac, assembly=t_asm / max(n_asm, 1), solve=t_sol / max(fac, 1),
               force_per_nm=float(ds["pullout_force"].values[-1]) / row["length"],
               relax_neg=int(a["relaxation_negative_pivots"]),
               failure="" if ok else str(a.get("failure", ""))[:200])
    return row


def fe_run(**kw) -> dict:
    with mp.get_context("spawn").Pool(1, maxtasksperchild=1) as pool:
        return pool.apply(_run, (kw,))


def exponent(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def fit(rows: list[dict], key: str):
    ok = [r for r in rows if r["converged"] and np.isfinite(r[key])]
    if len(ok) < 2:
        return None
    x = np.log([r["dofs"] for r in ok])
    b, a = np.polyfit(x, np.log([r[key] for r in ok]), 1)
    return float(b), float(a)


HEAD = (f"  {'case':>24} {'dofs':>7} {'its':>4} {'LUs':>4} {'asm/eval [s]':>12} {'LU+solve [s]':>12} "
        f"{'wall [s]':>9} {'RSS [MiB]':>9} {'P/L [nN/nm]':>11} {'B operator':>18}  note")


def show(label: str, r: dict) -> None:
    note = "" if r["converged"] else "NOT CONVERGED " + r.get("failure", "")[:120]
    if r["converged"] and r.get("relax_neg", 0) > 0:
        note += f"relaxed state unstable ({r['relax_neg']} negative pivots)"
    print(f"  {label:>24} {r['dofs']:7d} {r['iterations']:4d} {r['factorizations']:4d} {r['assembly']:12.3f} "
          f"{r['solve']:12.3f} {r['wall']:9.1f} {r['rss_mib']:9.0f} {r['force_per_nm']:11.5f} {r['b_cache']:>18}  "
          f"{note}", flush=True)


def report(rows: list[dict], extrapolate_to: dict | None = None) -> None:
    parts = []
    fits = {}
    for key, name in (("assembly", "assembly"), ("solve", "factorization"), ("wall", "wall"),
                      ("rss_mib", "memory")):
        with np.errstate(all="ignore"):
            f = fit(rows, key)
        fits[key] = f
        if f:
            parts.append(f"{name} {f[0]:.2f}")
    n_ok = sum(r["converged"] for r in rows)
    print(f"  exponents b (cost ~ dofs^b, {n_ok} converged runs): " + (", ".join(parts) if parts else "none"))
    if extrapolate_to and all(fits[k] for k in ("assembly", "solve", "rss_mib")):
        d = extrapolate_to["dofs"]
        est = {k: np.exp(fits[k][1]) * d ** fits[k][0] for k in ("assembly", "solve", "rss_mib")}
        print(f"  {extrapolate_to['label']}: {d} dofs -> about {est['assembly']:.1f} s per assembly, "
              f"{est['solve']:.1f} s per factorization, {est['rss_mib'] / 1024:.1f} GiB (extrapolated)")


def n_axial_for(L: float, epn: float, degree: int) -> int:
    n = max(4, int(round(L * epn)))
    return n if (n + degree) % 2 == 1 else n + 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lengths", type=float, nargs="*", default=[L_PAPER * 2 ** k for k in range(5)],
                    help="finite tube lengths [nm] (default 10-161 nm)")
    ap.add_argument("--degree", type=int, default=3)
    ap.add_argument("--elements-per-nm", type=float, default=1.6)
    ap.add_argument("--n-circ", type=int, default=32)
    ap.add_argument("--steps", type=int, default=2, help="load steps of l_a/24 after the relaxation")
    ap.add_argument("--max-iter", type=int, default=40)
    ap.add_argument("--meshes", type=int, nargs="*", default=[32, 64, 128], help="n_circ at the paper length")
    ap.add_argument("--periodic", action="store_true", help="add periodic cells (one period, default cell)")
    ap.add_argument("--cache-mb", type=float, default=None, help="ShellModel cache_limit_mb (default: engine's)")
    ap.add_argument("--no-rigid", action="store_true")
    args = ap.parse_args()
    p, epn = args.degree, args.elements_per_nm
    common = dict(loading={"n_steps": args.steps, "max": L_A * args.steps / 24},
                  newton={"max_iter": args.max_iter}, cache_mb=args.cache_mb)
    print(f"FE, Case 1 pull-out, degree {p}, {epn} elements/nm along the axis, {args.n_circ} around; "
          f"relaxation + {args.steps} steps of l_a/24")
    print(HEAD)
    rows = []
    for L in args.lengths:
        n_ax = n_axial_for(L, epn, p)
        r = fe_run(length=L, mesh={"degree": p, "n_axial": n_ax, "n_circ": args.n_circ}, **common)
        rows.append(r)
        show(f"L = {L:.2f} nm ({r['mesh']})", r)
    L_um = 1005.84
    n_um = n_axial_for(L_um, epn, p)
    report(rows, {"dofs": 3 * (n_um + p) * args.n_circ, "label": f"1 um tube ({n_um} x {args.n_circ})"})
    if args.periodic:
        print("FE, Case 1, periodic cell (infinitely long tube), same element size")
        print(HEAD)
        for periods in (1, None):
            L = L_A * (periods or int(np.ceil(2.0 / L_A)))
            n_ax = max(p + 1, int(round(L * epn)))
            r = fe_run(length=L, periodic=True, mesh={"degree": p, "n_axial": n_ax, "n_circ": args.n_circ},
                       **common)
            show(f"cell {L:.4f} nm ({r['mesh']})", r)
    if args.meshes:
        print(f"FE, Case 1 pull-out, paper length {L_PAPER} nm, refined circumference")
        print(HEAD)
        rows = []
        for n_c in args.meshes:
            r = fe_run(length=L_PAPER, mesh={"degree": p, "n_axial": n_axial_for(L_PAPER, epn, p), "n_circ": n_c},
                       **common)
            rows.append(r)
            show(f"n_circ {n_c} ({r['mesh']})", r)
        report(rows)
    if not args.no_rigid:
        from cntstudies import fidelity
        from cntstudies.scene import Scene

        print("rigid fidelities, Case 1 (time per 25-point curve)")
        for L in (10.0584, 100.584, 1005.84):
            sc = Scene.paper_case(1, tubes={"length": L, "unit_cells": None})
            t = [float(fidelity.run(sc, f).attrs["wall_time_s"]) for f in ("analytical", "rigid")]
            print(f"  L = {L:8.1f} nm: analytical {t[0]:.4f} s, rigid {t[1]:.4f} s")


if __name__ == "__main__":
    main()
