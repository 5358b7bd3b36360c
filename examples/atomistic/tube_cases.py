"""Rigid-tube scans and molecular statics for the paper's Cases 1-3 (Sec. FEM).

Run:  python examples/atomistic/tube_cases.py rigid|rigid-finite [LJ|KC] [outdir]
      python examples/atomistic/tube_cases.py statics [LJ|KC] [outdir] [cells_case1 cells_case2] [steps] [rebo|airebo]
      python examples/atomistic/tube_cases.py statics3 LJ [outdir] [cells] [steps]      (Case 3, AIREBO)
      python examples/atomistic/tube_cases.py statics-finite LJ [outdir] [case] [mode]  (finite tubes, AIREBO)
Prints amplitudes (half peak-to-peak) [nN, nN nm], atoms and wall times; writes archives.
"""
import sys
from pathlib import Path

import numpy as np

from contactlaws import archive
from cntatomistic.tubes import PAPER_CASES, rigid_tube_scan, tube_statics

PAPER_MD = {1: (4.091, 1.71e-4), 2: (0.132, 6.64e-3), 3: (9.65e-4, 1.31e-3)}  # pull-out nN, twist nN nm

if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "rigid"
    pot = sys.argv[2] if len(sys.argv) > 2 else "LJ"
    out = Path(sys.argv[3] if len(sys.argv) > 3 else "/tmp/contactlaws-tubes")
    out.mkdir(parents=True, exist_ok=True)
    if what in ("rigid", "rigid-finite"):
        periodic = what == "rigid"
        for case in (1, 2, 3):
            for mode in ("pullout", "twist"):
                steps = None
                if mode == "pullout":
                    # finite tubes: start 2.5 nm out, past the end transient (about the cutoff)
                    u0 = 0.0 if periodic else 2.5
                    T = {1: 0.4191, 2: 0.2420, 3: 3.7250}[case]
                    steps = u0 + np.linspace(0, T, 49 if case == 3 else 25)
                ds = rigid_tube_scan(case=case, potential=pot, mode=mode, periodic=periodic, steps=steps)
                archive.write(ds, out / f"{what}_case{case}_{mode}_{pot}.nc")
                print(f"{what} case {case} {mode:7s} {pot}: amplitude {ds.attrs['amplitude']:.4g} "
                      f"{ds.attrs['amplitude_units']} (mean {ds.attrs['mean_load']:.4g}; "
                      f"paper MD {PAPER_MD[case][mode == 'twist']:.3g}); "
                      f"atoms {ds.attrs['atoms']}; {ds.attrs['wall_time_per_step_s']:.3f} s/step, "
                      f"{ds.attrs['wall_time_s']:.1f} s/curve ({ds.attrs['steps']} steps)", flush=True)
    elif what == "statics3":
        cells = int(sys.argv[4]) if len(sys.argv) > 4 else 1
        nsteps = int(sys.argv[5]) if len(sys.argv) > 5 else 9
        for mode, period, ftol in (("pullout", 3.7250, 1e-4), ("twist", 2 * np.pi / 12, 1e-6)):
            ds = tube_statics(case=3, cells=cells, mode=mode, steps=np.linspace(0, period, nsteps), intralayer="airebo",
                              ftol=ftol)
            archive.write(ds, out / f"statics_case3_{mode}_LJ_airebo_cells{cells}.nc")
            scale = 3 / cells
            print(f"statics case 3 {mode:7s} LJ/airebo cells {cells}: amplitude {ds.attrs['amplitude']:.4g} "
                  f"{ds.attrs['amplitude_units']} (x{scale:.3g}: {ds.attrs['amplitude'] * scale:.4g}; energy FD "
                  f"{ds.attrs['amplitude_from_energy']:.4g}; paper MD {PAPER_MD[3][mode == 'twist']:.3g}); atoms "
                  f"{ds.attrs['atoms']}; relax {ds.attrs['wall_time_relax_s']:.1f} s, {ds.attrs['wall_time_per_step_s']:.1f}"
                  f" s/step, {ds.attrs['wall_time_s']:.1f} s/curve", flush=True)
    elif what == "statics-finite":
        case = int(sys.argv[4]) if len(sys.argv) > 4 else 2
        mode = sys.argv[5] if len(sys.argv) > 5 else "twist"
        nsteps = 9
        period = {("pullout", 1): 0.4191 / 2, ("pullout", 2): 0.2420, ("twist", 1): 2 * np.pi / 910,
                  ("twist", 2): 2 * np.pi / 60}[(mode, case)]
        ds = tube_statics(case=case, mode=mode, steps=np.linspace(0, period, nsteps), intralayer="airebo",
                          periodic=False, ftol=1e-4 if mode == "pullout" else 1e-6)
        archive.write(ds, out / f"statics-finite_case{case}_{mode}_LJ_airebo.nc")
        print(f"finite statics case {case} {mode}: amplitude {ds.attrs['amplitude']:.4g} {ds.attrs['amplitude_units']}"
              f" (energy FD {ds.attrs['amplitude_from_energy']:.4g}, mean {ds.attrs['mean_load']:.4g}; paper MD "
              f"{PAPER_MD[case][mode == 'twist']:.3g}); atoms {ds.attrs['atoms']}; relax {ds.attrs['wall_time_relax_s']:.1f}"
              f" s, {ds.attrs['wall_time_per_step_s']:.1f} s/step, {ds.attrs['wall_time_s']:.1f} s/curve", flush=True)
    else:
        cells = [int(c) for c in sys.argv[4:6]] if len(sys.argv) > 5 else [24, 42]
        nsteps = int(sys.argv[6]) if len(sys.argv) > 6 else 9
        intra = sys.argv[7] if len(sys.argv) > 7 else "rebo"
        for case, c in zip((1, 2), cells):
            (ni, no, _) = PAPER_CASES[case]
            for mode in ("pullout", "twist"):
                if mode == "pullout":
                    period = {1: 0.4191 / 2, 2: 0.2420}[case]
                else:
                    period = 2 * np.pi / {1: 910, 2: 60}[case]
                steps = np.linspace(0.0, period, nsteps)
                ds = tube_statics(case=case, cells=c, potential=pot, mode=mode, steps=steps, intralayer=intra,
                                  ftol=1e-4 if mode == "pullout" else 1e-6)
                archive.write(ds, out / f"statics_case{case}_{mode}_{pot}_{intra}_cells{c}.nc")
                scale = PAPER_CASES[case][2] / c
                print(f"statics case {case} {mode:7s} {pot}/{intra} cells {c}: amplitude {ds.attrs['amplitude']:.4g} "
                      f"{ds.attrs['amplitude_units']} (x{scale:.3g} to paper length: {ds.attrs['amplitude'] * scale:.4g}; "
                      f"paper MD {PAPER_MD[case][mode == 'twist']:.3g}); atoms {ds.attrs['atoms']}; relax "
                      f"{ds.attrs['wall_time_relax_s']:.1f} s, {ds.attrs['wall_time_per_step_s']:.1f} s/step, "
                      f"{ds.attrs['wall_time_s']:.1f} s/curve ({ds.attrs['steps']} steps); "
                      f"gap {ds.attrs['relaxed_mean_gap_nm']:.4f} nm; amplitude from energy FD "
                      f"{ds.attrs.get('amplitude_from_energy', float('nan')):.4g}; max |reaction - P| "
                      f"{float(np.abs(ds.reaction - ds[ds.attrs['mode'] == 'pullout' and 'pullout_force' or 'twisting_moment']).max()):.2g}",
                      flush=True)
