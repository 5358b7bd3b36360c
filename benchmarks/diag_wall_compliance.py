"""Diagnosis of the armchair deficit (docs/validation.md): is a Kirchhoff-Love wall's response right at the registry
pattern's wavelengths? One periodic atomistic tube under a radial dead load ``p cos(n theta)`` [nN/nm^2] against
the Kirchhoff-Love ring's radial compliance ``w / p = R^4 / (c_b (n^2 - 1)^2)`` [nm^3/nN] (plane strain, the
tangential displacement free: the mode is inextensional, so the membrane stiffness drops out), with the bending
rigidity ``c_b`` [nN nm] the material set measures from uniformly bent tubes.

    python benchmarks/diag_wall_compliance.py --tube 20 20 --modes 2 3 5 10 15 20     # about 1 min (AIREBO)
    python benchmarks/diag_wall_compliance.py --tube 20 20 --direction axial            # in-plane shear

``--direction axial``: an axial dead load ``tau cos(n theta)`` [nN/nm^2] (the registry pattern's axial tractions)
against the membrane's shear compliance ``u / tau = R^2 / (mu n^2)`` (the axial displacement uniform along the
axis, shear strain ``du/(R dtheta)``, ``mu`` the material set's 2D shear modulus [N/m]).

The load is scaled so that the continuum's amplitude is 1e-3 nm (linear response); the measured amplitude is the
``n``-th Fourier coefficient of the atoms' radial displacement about the relaxed tube.
"""
import argparse
import math
import sys
import time

import numpy as np

NN_TO_EV_PER_A = 1.0 / 1.602176634           # 1 nN = 0.6242 eV/A


def atomistic_compliance(n: int, m: int, modes, intralayer: str = "airebo", a_cc: float = 0.1397,
                         length: float = 2.5, amplitude: float = 1e-3, c_b: float = 0.152,
                         ftol: float = 1e-8, direction: str = "radial", mu: float = 104.6) -> list[dict]:
    """Radial (or ``direction="axial"``) compliance [nm^3/nN] of the periodic CNT(n, m) wall for each mode number in
    ``modes``, against the Kirchhoff-Love ring's (``c_b`` [nN nm]) or the membrane's (``mu`` [N/m])."""
    if direction not in ("radial", "axial"):
        raise ValueError(f"direction must be 'radial' or 'axial', got {direction!r}")
    from cntatomistic.materials import _pair, single_tube
    from cntatomistic.runner import LammpsSession

    from contactlaws.nanotube import Nanotube

    period = Nanotube(n, m, a_cc).axial_period
    cells = max(1, math.ceil(length / period))
    L = cells * period
    s = single_tube(n, m, cells, a_cc)
    area = 3.0 * math.sqrt(3.0) / 4.0 * a_cc ** 2                   # nm^2 per atom
    out = []
    with LammpsSession(s, _pair(intralayer)) as S:
        S.cmd("min_style cg", f"minimize 0.0 {ftol} 5000 50000")
        p0 = S.positions()
        R = float(np.hypot(p0[:, 1], p0[:, 2]).mean()) / 10.0      # nm
        th0 = np.arctan2(p0[:, 2], p0[:, 1])
        S.cmd("fix ref all store/state 0 y z", "variable th0 atom atan2(f_ref[2],f_ref[1])",
              "variable r0 atom sqrt(f_ref[1]^2+f_ref[2]^2)")
        S.cmd("fix refx all store/state 0 xu", "compute xu all property/atom xu")
        for k in modes:
            if direction == "radial":
                w_cont = R ** 4 / (c_b * (k * k - 1) ** 2)         # nm^3/nN
            else:
                w_cont = R ** 2 / (mu * k * k)
            p = amplitude / w_cont                                 # nN/nm^2
            F = p * area * NN_TO_EV_PER_A                          # eV/A per atom (peak)
            if direction == "radial":
                S.cmd("variable fx atom 0.0", f"variable fy atom {F:.12e}*cos({k}*v_th0)*f_ref[1]/v_r0",
                      f"variable fz atom {F:.12e}*cos({k}*v_th0)*f_ref[2]/v_r0")
            else:
                S.cmd(f"variable fx atom {F:.12e}*cos({k}*v_th0)", "variable fy atom 0.0", "variable fz atom 0.0")
            S.cmd("variable fe atom -(v_fx*(c_xu-f_refx)+v_fy*(y-f_ref[1])+v_fz*(z-f_ref[2]))",
                  "fix load all addforce v_fx v_fy v_fz energy v_fe", "fix_modify load energy yes",
                  f"minimize 0.0 {ftol} 20000 200000")
            pk = S.positions()
            if direction == "radial":
                dr = (np.hypot(pk[:, 1], pk[:, 2]) - np.hypot(p0[:, 1], p0[:, 2])) / 10.0    # nm
            else:
                ux = (pk[:, 0] - p0[:, 0] + 0.5 * L * 10.0) % (L * 10.0) - 0.5 * L * 10.0
                dr = (ux - ux.mean()) / 10.0                          # nm; the mean is the free rigid mode
            w = 2.0 * float(np.mean(dr * np.cos(k * th0)))          # the n-th Fourier coefficient [nm]
            out.append({"mode": k, "radius": R, "load": p, "w": w, "compliance": w / p, "continuum": w_cont,
                        "ratio": (w / p) / w_cont})
            S.cmd("unfix load", f"minimize 0.0 {ftol} 20000 200000")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tube", type=int, nargs=2, default=[20, 20])
    ap.add_argument("--modes", type=int, nargs="*", default=[2, 3, 5, 10, 15, 20])
    ap.add_argument("--intralayer", default="airebo", choices=("airebo", "rebo"))
    ap.add_argument("--c-b", type=float, default=None, help="bending rigidity [nN nm] (default: the material set's)")
    ap.add_argument("--direction", default="radial", choices=("radial", "axial"))
    args = ap.parse_args(argv)
    import contactlaws as cl

    mset = "AIREBO" if args.intralayer == "airebo" else "REBO"
    a_cc = 0.1397 if args.intralayer == "airebo" else 0.14203
    values = cl.registry().materials["graphene"].parameter_sets[mset]
    c_b = args.c_b or float(values["c_b"])
    t = time.perf_counter()
    rows = atomistic_compliance(*args.tube, args.modes, args.intralayer, a_cc=a_cc, c_b=c_b,
                                direction=args.direction, mu=float(values["mu"]))
    print(f"CNT{tuple(args.tube)}, {args.intralayer} (a_cc {a_cc} nm), c_b {c_b:.4g} nN nm, mu {values['mu']} N/m: "
          f"{args.direction} compliance of a load cos(n theta) [nm^3/nN]  ({time.perf_counter() - t:.0f} s)")
    print(" n  wavelength [nm]  atoms        continuum            atoms / continuum")
    for r in rows:
        print(f"{r['mode']:2d}  {2 * math.pi * r['radius'] / r['mode']:8.3f}        {r['compliance']:.4e}   "
              f"{r['continuum']:.4e}           {r['ratio']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
