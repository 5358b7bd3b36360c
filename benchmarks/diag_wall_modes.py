"""Diagnosis: a Kirchhoff-Love wall's stiffness against its lattice's, mode by mode, in the same mesh.

For each wall of a pair (relaxed alone in the periodic cell of ``diag_harmonic_walls.py``, its Hessian ``H`` by
central differences of LAMMPS forces), the lattice's stiffness in the mesh's dofs ``B^T H B`` with the inner
displacement of graphene's two sublattices relaxed out (its Schur complement), and the Kirchhoff-Love wall's
tangent at rest (the recommended material set), both restricted to the mesh's span of one Fourier mode: ``m``
axial waves over the cell, ``n`` waves around, all three components. Printed: the three lowest eigenvalues of
each [nN/nm] and their ratio (Kirchhoff-Love over lattice) for the lowest. A ratio above 1: the wall is stiffer
than its lattice there. The mesh must have fewer control points than half the wall's atoms (the inner field
doubles them), or the lattice's block is singular in the mesh's dofs.

    python benchmarks/diag_wall_modes.py --potential KC-REBO a6-11 --mesh 3 9 20 --wall 1    # about 30 s
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bench_validation as bench  # noqa: E402
import diag_harmonic_walls as harmonic  # noqa: E402
from diag_submesh_relaxation import relaxed_wall, wall_hessian  # noqa: E402


def mode_stiffness(label: str, mesh: tuple[int, int, int], walls=(0, 1), n_max: int = 15) -> list[dict]:
    import scipy.sparse as sps

    import contactlaws
    from cntatomistic.structures import nanotube
    from cntstudies.lattice_walls import cutoff
    from contactlaws.nanotube import TubePair
    from shellfe.assemble import ShellModel
    from shellfe.materials import get_material

    i, o = next((i, o) for lab, i, o, _ in bench.PAIRS if lab == label)
    a_cc = bench.POTENTIALS[bench.POTENTIAL]["a_cc"]
    intralayer = bench.POTENTIALS[bench.POTENTIAL]["md"].get("intralayer", "airebo")
    pair = TubePair.from_indices(i, o, a_cc)
    T = pair.axial_period
    L = T * max(1, math.ceil(max(2.1, 2 * cutoff(bench.POTENTIAL) * 1.001) / T - 1e-9))
    material = get_material("graphene", contactlaws.recommend(bench.POTENTIAL).material_set)
    rows = []
    for w in walls:
        (n, m), Tk = ((i, pair.inner.axial_period), (o, pair.outer.axial_period))[w]
        x = relaxed_wall(nanotube(n, m, round(L / Tk), a_cc)[0], L, intralayer=intralayer)
        H = wall_hessian(x, L, intralayer)
        cloud = harmonic.mesh_clouds([x], L, mesh, sublattice=True)[0]
        k = cloud.B.shape[1] // 2
        if 2 * k > 3 * len(x):
            raise ValueError(f"wall {w}: the mesh's {2 * k} dofs (with the inner field) exceed the {3 * len(x)} of its "
                             f"{len(x)} atoms; take a coarser mesh")
        Hr = np.asarray((cloud.B.T @ np.asarray((cloud.B.T @ H).T)).T)
        S = Hr[:k, :k] - Hr[:k, k:] @ np.linalg.solve(Hr[k:, k:], Hr[k:, :k])
        K = ShellModel(cloud.space, material).evaluate(np.zeros(cloud.space.n_dofs), 2)[2]
        K = K.toarray() if sps.issparse(K) else np.asarray(K)
        Bu = cloud.B[:, :k].toarray()
        th, z = np.arctan2(x[:, 2], x[:, 1]), x[:, 0]
        frame = (np.c_[np.ones_like(th), 0 * th, 0 * th], np.c_[0 * th, -np.sin(th), np.cos(th)],
                 np.c_[0 * th, np.cos(th), np.sin(th)])
        for ma in (0, 1):
            for nn in range(n_max + 1):
                axial = (np.ones_like(z),) if ma == 0 else (np.cos(2 * np.pi * ma * z / L), np.sin(2 * np.pi * ma * z / L))
                around = (np.ones_like(th),) if nn == 0 else (np.cos(nn * th), np.sin(nn * th))
                D = np.array([((a * b)[:, None] * e).ravel() for a in axial for b in around for e in frame]).T
                Q, _ = np.linalg.qr(np.linalg.lstsq(Bu, D, rcond=None)[0])
                ek, es = np.linalg.eigvalsh(Q.T @ K @ Q), np.linalg.eigvalsh(Q.T @ S @ Q)
                rows.append({"wall": f"({n},{m})", "m": ma, "n": nn, "kl": ek[:3].tolist(), "lattice": es[:3].tolist(),
                             "ratio": float(ek[0] / es[0]) if es[0] > 1e-6 * max(es.max(), 1e-12) else math.nan})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pair")
    ap.add_argument("--potential", default="LJ-AIREBO", choices=sorted(bench.POTENTIALS))
    ap.add_argument("--mesh", type=int, nargs=3, default=(3, 6, 20), metavar=("DEGREE", "N_AXIAL", "N_CIRC"))
    ap.add_argument("--wall", type=int, choices=(0, 1), nargs="+", default=(0, 1), help="0 inner, 1 outer")
    a = ap.parse_args(argv)
    bench.use_potential(a.potential)
    print(f"{'wall':>8} {'m':>2} {'n':>3} {'KL lowest [nN/nm]':>18} {'lattice lowest':>15} {'ratio':>6}")
    for r in mode_stiffness(a.pair, tuple(a.mesh), tuple(a.wall)):
        print(f"{r['wall']:>8} {r['m']:>2} {r['n']:>3} {r['kl'][0]:18.4g} {r['lattice'][0]:15.4g} {r['ratio']:6.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
