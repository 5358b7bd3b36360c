"""The main job: the paper's model-side numbers on built-in defaults, written as archives."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from . import tables


def main_job(out: Path, fe: bool = True) -> int:
    """The paper's model-side results on built-in defaults, as archives in ``out`` (``contactlaws paper``): the
    verification kit on every registered law, the stacking table, rigid pull-out and twisting of Cases 1-3 in
    closed form and by quadrature, and (``fe``) Case 1 against the shell engine with one and with both walls
    deformable. Returns the exit status (0: the verification kit passed)."""
    import contactlaws
    from contactlaws import archive
    from contactlaws.nanotube import PAPER_CASES
    from contactlaws.rigid import RigidTubes, scan
    from contactlaws.verification import verify_registered

    t0 = time.perf_counter()
    print(f"# contactlaws {archive.package_version()}: laws {contactlaws.available_laws()}, "
          f"parameter sets {contactlaws.available_parameter_sets()}")
    suite = verify_registered(seed=0)
    print(f"verification kit: {'PASSED' if suite.passed else 'FAILED'} on {len(suite.reports)} law/variant "
          f"combinations")
    law = contactlaws.get_law("mgs2024", "LJ")
    from scipy.optimize import brentq

    a = law.parameters.a_cc
    print(f"{'stacking':<9} {'PsiT':>6} {'d0 [nm]':>9} {'p(0.3 nm) [GPa]':>16}")
    for name, (ga, gz) in {"AA": (0.0, 0.0), "AB": (a, 0.0), "SP": (1.5 * a, 0.0)}.items():
        d0 = brentq(lambda gn: law.evaluate([gn, ga, gz], 1).traction[0], 0.3, 0.4, xtol=1e-12)
        _, _, k = law.fourier_modes(np.array(0.34))
        psit = float(np.cos(k @ np.array([ga, gz])).sum())           # PsiT, Eq. (e:Psit)
        p03 = float(law.evaluate([0.3, ga, gz], 1).traction[0])
        print(f"{name:<9} {psit:6.2f} {d0:9.4f} {p03:16.3f}")
    curved = contactlaws.get_law("mgs2024", "LJ", variants=("curvature",))
    print(f"{'case':<18} {'fidelity':<11} {'P amplitude [nN]':>17} {'M amplitude [nN nm]':>20} {'time [s]':>9}")
    for case, pair in PAPER_CASES.items():
        for method, fid in (("closed-form", "analytical"), ("quadrature", "rigid")):
            model = RigidTubes.paper_case(case, curved, "outer")
            period = pair.axial_period
            u = np.linspace(0.0, period, 49)
            phi = np.linspace(0.0, pair.torque_period, 25)
            t1 = time.perf_counter()
            ds_u = scan(model, u, 0.0, method=method)
            ds_phi = scan(model, 0.0, phi, method=method)
            dt = time.perf_counter() - t1
            amp_p = float(ds_u.pullout_force.max() - ds_u.pullout_force.min())
            amp_m = float(ds_phi.twisting_moment.max() - ds_phi.twisting_moment.min())
            print(f"{str(pair):<18} {fid:<11} {amp_p:17.6e} {amp_m:20.6e} {dt:9.3f}")
            archive.write(ds_u, out / f"case{case}_pullout_{fid}.nc")
            archive.write(ds_phi, out / f"case{case}_twisting_{fid}.nc")
    if fe:
        from . import ladder
        from .scene import Scene

        scene = Scene.paper_case(1, fe={"n_axial": 8, "n_circ": 32, "degree": 3}, loading={"steps": 12})
        t1 = time.perf_counter()
        cmp = ladder.compare(scene, ["analytical", "rigid", "fe"], reference="fe")
        print(f"Case 1 with relaxed radii, rigid vs shell FE (8 x 32 cubic elements, 12 steps; "
              f"{time.perf_counter() - t1:.1f} s):")
        tables.print_comparison(cmp, scene.output_units)
        archive.write(cmp, out / "case1_ladder.nc")
        # the rigid-master error of the shell model, and both walls deformable (periodic cell, coarse)
        models = {f"fe {sl} slave": ("fe", {"fe": {"slave": sl}}) for sl in ("inner", "outer")}
        models["fe-both"] = ("fe-both", {"fe": {"integration": "both"}})
        cell = scene.with_changes(fe={"periodic": True, "n_axial": 4, "n_circ": 24}, loading={"steps": 4,
                                                                                              "stop": 0.4191 / 4})
        t1 = time.perf_counter()
        both = ladder.compare(cell, models, reference="fe-both")
        a = {str(f): float(both.amplitude.sel(fidelity=f)) for f in both.fidelity.values}
        print(f"Case 1, rigid master against both walls deformable (periodic cell 4 x 24, "
              f"{time.perf_counter() - t1:.1f} s); rigid-master error "
              f"{abs(a['fe outer slave'] - a['fe inner slave']) / a['fe inner slave']:.1%}:")
        tables.print_comparison(both, scene.output_units)
        archive.write(both, out / "case1_fe_both.nc")
    print(f"wrote {len(list(out.glob('case*.nc')))} archives to {out}/ in {time.perf_counter() - t0:.1f} s")
    return 0 if suite.passed else 1
