"""Cases 1-3: pull-out force amplitudes (Cases 2, 3), relaxed radii and axial strains, and
twisting moments, with the inner tube as slave (REBO+LJ) unless told otherwise.
Writes JSON lines to argv[1].

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_shell_cases.py out.jsonl
"""
from __future__ import annotations

import json
import sys
import time

from cntstudies.shell_scene import LoadingConfig, MeshConfig, SceneConfig, run_scene

PAIRS = {1: ((26, 0), (35, 0)), 2: ((15, 15), (20, 20)), 3: ((21, 9), (28, 12))}


def run(case: int, kind: str, mesh: tuple[int, int], n_steps: int, slave: str = "inner",
        material: str = "REBO+LJ") -> dict:
    inner, outer = PAIRS[case]
    cfg = SceneConfig(inner=inner, outer=outer, slave=slave, material_parameters=material,
                      mesh=MeshConfig(degree=3, n_axial=mesh[0], n_circ=mesh[1]),
                      loading=LoadingConfig(kind=kind, n_steps=n_steps), progress=False)
    t0 = time.perf_counter()
    ds = run_scene(cfg)
    var = "pullout_force" if kind == "pullout" else "twisting_moment"
    v = ds[var].values
    return {"case": case, "kind": kind, "slave": slave, "material": material, "mesh": list(mesh),
            "converged": int(ds.attrs["converged"]), "max": float(v.max()), "min": float(v.min()),
            "amplitude": float(v.max() - v.min()), "values": v.tolist(),
            "load": ds["u" if kind == "pullout" else "phi"].values.tolist(),
            "radius": ds.attrs["slave_radius_relaxed"], "axial_strain": ds.attrs["slave_axial_strain"],
            "iterations": ds["newton_iterations"].values.tolist(), "wall_s": time.perf_counter() - t0}


def main() -> None:
    dest = open(sys.argv[1], "a") if len(sys.argv) > 1 else sys.stdout
    plan = [(2, "pullout", (16, 96), 24), (3, "pullout", (16, 96), 24),
            (1, "twist", (8, 64), 12), (2, "twist", (8, 64), 12), (3, "twist", (8, 64), 12),
            (1, "pullout", (8, 64), 4, "outer"), (2, "pullout", (8, 64), 4, "outer"),
            (3, "pullout", (8, 64), 4, "outer")]
    for args in plan:
        print(json.dumps(run(*args)), file=dest, flush=True)


if __name__ == "__main__":
    main()
