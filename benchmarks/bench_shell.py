"""Benchmark: Case 1 (26,0)@(35,0) pull-out, one force period (24 steps), on a given mesh.

Prints degrees of freedom, time per Newton iteration split into assembly (residual + tangent
+ line-search evaluations) and sparse solve, iterations per step, time per pull-out curve and
peak memory (max RSS of the process).

    python benchmarks/bench_shell.py [n_axial n_circ degree]     # default 16 96 3
"""
from __future__ import annotations

import resource
import sys
import time

import numpy as np

from cntstudies.shell_scene import LoadingConfig, MeshConfig, SceneConfig, run_scene


def main() -> None:
    n_axial, n_circ, degree = (int(a) for a in (sys.argv[1:4] if len(sys.argv) >= 4 else (16, 96, 3)))
    cfg = SceneConfig(mesh=MeshConfig(degree=degree, n_axial=n_axial, n_circ=n_circ),
                      loading=LoadingConfig(kind="pullout", max=1.5 * 0.1397, n_steps=24), progress=False)
    t0 = time.perf_counter()
    ds = run_scene(cfg)
    wall = time.perf_counter() - t0
    it = ds["newton_iterations"].values[1:]
    n_it = int(it.sum())
    ta, ts = float(ds["time_assembly"].values[1:].sum()), float(ds["time_solve"].values[1:].sum())
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    P = ds["pullout_force"].values
    print(f"Case 1 pull-out, degree {degree}, mesh {n_axial} x {n_circ} (axial x circumferential)")
    print(f"  degrees of freedom           {ds.attrs['n_dofs']}")
    print(f"  converged                    {bool(ds.attrs['converged'])}")
    print(f"  Newton iterations per step   {np.round(it.mean(), 2)} (min {it.min()}, max {it.max()}), "
          f"relaxation {ds.attrs['relaxation_iterations']}")
    print(f"  time per Newton iteration    {(ta + ts) / max(n_it, 1):.3f} s "
          f"(assembly incl. line search {ta / max(n_it, 1):.3f} s, solve {ts / max(n_it, 1):.3f} s)")
    print(f"  time per pull-out curve      {wall:.1f} s (24 steps over one period l_a/2, incl. relaxation)")
    print(f"  peak memory (max RSS)        {rss:.0f} MiB")
    print(f"  P_max / P_min [nN]           {P.max():.4f} / {P.min():.4f}")


if __name__ == "__main__":
    main()
