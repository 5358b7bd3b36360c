"""The molecular-statics runs reported in docs/atomistic.md (LJ inside AIREBO, the paper's REBO+LJ).

Run:  python examples/atomistic/tube_statics_runs.py [outdir] [run names...]
Runs (serial, minutes each on a shared 2-core machine): c1-pull-24, c2-pull-42, c3-pull-1, c2-twist-14,
c1-twist-4, c2-twist-finite-42, and the benchmark references bench-c1-pull-24, bench-c2-pull-42,
bench-c3-pull-1, bench-c2-twist-14 (the same settings as ``benchmarks/bench_ladder.py``'s md statics).
"""
import sys
import time
from pathlib import Path

import numpy as np

from contactlaws import archive
from cntatomistic.tubes import tube_statics

RUNS = {
    "c1-pull-24": dict(case=1, cells=24, mode="pullout", steps=np.linspace(0, 0.4191 / 2, 9), ftol=1e-4),
    "c2-pull-42": dict(case=2, cells=42, mode="pullout", steps=np.linspace(0, 0.2420, 9), ftol=1e-4),
    "c3-pull-1": dict(case=3, cells=1, mode="pullout", steps=np.linspace(0, 3.7250, 13), ftol=1e-4),
    "c2-twist-14": dict(case=2, cells=14, mode="twist", steps=np.linspace(0, 2 * np.pi / 60, 9), ftol=1e-5),
    "c1-twist-4": dict(case=1, cells=4, mode="twist", steps=np.linspace(0, 2 * np.pi / 910, 5), ftol=1e-6),
    "c2-twist-finite-42": dict(case=2, cells=42, mode="twist", steps=np.linspace(0, 2 * np.pi / 60, 9), ftol=1e-5,
                               periodic=False),
    # the md statics references of benchmarks/bench_ladder.py (docs/fidelity-benchmark.md): one force
    # period, 8 steps (half the axial / rotational period for the achiral Cases 1, 2, the full one for
    # Case 3); the benchmark runs them through the fidelity ladder, these give the full datasets
    "bench-c1-pull-24": dict(case=1, cells=24, mode="pullout", steps=np.linspace(0, 0.4191 / 2, 9), ftol=1e-4),
    "bench-c2-pull-42": dict(case=2, cells=42, mode="pullout", steps=np.linspace(0, 0.24196749781737215 / 2, 9),
                             ftol=1e-4),
    "bench-c3-pull-1": dict(case=3, cells=1, mode="pullout", steps=np.linspace(0, 3.725042280296963, 9), ftol=1e-4),
    "bench-c2-twist-14": dict(case=2, cells=14, mode="twist", steps=np.linspace(0, np.pi / 60, 9), ftol=1e-5),
}
PAPER_CELLS = {1: 24, 2: 42, 3: 3}

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/contactlaws-tubes")
    out.mkdir(parents=True, exist_ok=True)
    for name in sys.argv[2:] or list(RUNS):
        kw = dict(RUNS[name])
        t0 = time.perf_counter()
        ds = tube_statics(potential="LJ", intralayer="airebo", max_iter=2000, **kw)
        archive.write(ds, out / f"statics_{name}.nc")
        load = "pullout_force" if kw["mode"] == "pullout" else "twisting_moment"
        scale = PAPER_CELLS[kw["case"]] / kw["cells"] if kw.get("periodic", True) else 1.0
        print(f"{name}: atoms {ds.attrs['atoms']}; amplitude {ds.attrs['amplitude']:.4g} {ds.attrs['amplitude_units']} "
              f"(x{scale:.3g} -> {ds.attrs['amplitude'] * scale:.4g}); from energy {ds.attrs['amplitude_from_energy']:.4g}; "
              f"mean {ds.attrs['mean_load']:.4g}; max|reaction-load| {float(np.abs(ds.reaction - ds[load]).max()):.2g}; "
              f"gap {ds.attrs['relaxed_mean_gap_nm']:.4f} nm; relax {ds.attrs['wall_time_relax_s']:.0f} s; "
              f"{ds.attrs['wall_time_per_step_s']:.1f} s/step; {ds.attrs['wall_time_s']:.0f} s/curve; "
              f"CG iterations/step {ds.min_iterations.values[1:].mean():.0f}; load {np.round(ds[load].values, 6).tolist()}",
              flush=True)
