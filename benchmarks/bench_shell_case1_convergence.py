"""Case 1 (26,0)@(35,0) pull-out: mesh convergence of the FE force amplitude, both material sets,
either tube as slave. Writes a JSON line per run to the file given as argv[1] (default stdout).

Each run: relaxation + 24 steps over one force period l_a/2 = 3 a_cc / 2 (the pull-out force of
Case 1 has period l_a/2). Reported: max P, min P, amplitude (max - min), the first Fourier
harmonic of P over the period, relaxed radius, axial strain, Newton iterations, wall time.
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_shell_case1_convergence.py out.jsonl [quick | START]
"""
from __future__ import annotations

import json
import sys
import time

import numpy as np

from cntstudies.shell_scene import LoadingConfig, MeshConfig, SceneConfig, run_scene

A_CC = 0.1397


def run(slave: str, material: str, degree: int, n_axial: int, n_circ: int, n_steps: int = 24) -> dict:
    cfg = SceneConfig(slave=slave, material_parameters=material,
                      mesh=MeshConfig(degree=degree, n_axial=n_axial, n_circ=n_circ),
                      loading=LoadingConfig(kind="pullout", max=1.5 * A_CC, n_steps=n_steps), progress=False)
    t0 = time.perf_counter()
    ds = run_scene(cfg)
    wall = time.perf_counter() - t0
    P = ds["pullout_force"].values
    out = {"slave": slave, "material": material, "degree": degree, "mesh": [n_axial, n_circ],
           "n_dofs": int(ds.attrs["n_dofs"]), "converged": int(ds.attrs["converged"]), "wall_s": wall}
    if len(P) == n_steps + 1:
        c = np.fft.rfft(P[:-1]) / n_steps
        out.update(P_max=float(P.max()), P_min=float(P.min()), amplitude=float(P.max() - P.min()),
                   harmonic1=float(2 * abs(c[1])), harmonic1_sin=float(-2 * c[1].imag),
                   periodicity_error=float(abs(P[-1] - P[0])),
                   reaction_mismatch=float(np.abs(P - ds["pullout_force_reaction"].values).max()),
                   iterations=ds["newton_iterations"].values.tolist(),
                   t_assembly=float(ds["time_assembly"].sum()), t_solve=float(ds["time_solve"].sum()))
    out.update(radius=ds.attrs["slave_radius_relaxed"], axial_strain=ds.attrs["slave_axial_strain"])
    return out


def main() -> None:
    dest = open(sys.argv[1], "a") if len(sys.argv) > 1 else sys.stdout
    quick = len(sys.argv) > 2 and sys.argv[2] == "quick"
    start = int(sys.argv[2]) if len(sys.argv) > 2 and sys.argv[2].isdigit() else 0
    plan = [("inner", "REBO+LJ", 3, 8, 64), ("inner", "REBO+LJ", 3, 16, 96), ("inner", "DFT", 3, 16, 96),
            ("outer", "REBO+LJ", 3, 16, 96), ("outer", "DFT", 3, 16, 96), ("inner", "REBO+LJ", 3, 16, 128),
            ("inner", "REBO+LJ", 3, 32, 128), ("inner", "DFT", 3, 16, 128)]
    if quick:
        plan = plan[:2]
    plan = plan[start:]
    for args in plan:
        res = run(*args)
        print(json.dumps(res), file=dest, flush=True)


if __name__ == "__main__":
    main()
