"""Diagnosis: how much the atoms relax below the mesh when the walls interact through their atoms.

With ``fe.interaction = "atoms"`` each atom moves with its wall (a smooth field on the mesh). The lattice can do
more: each atom can follow the interlayer forces of its own registry. In the harmonic approximation about ideal
tubes at the statics' relaxed radii, with the forcing ``g(u)`` the interlayer forces on every atom (both walls) and
``H`` the lattice's stiffness (each wall's intralayer Hessian, by central differences of LAMMPS forces, plus the
interlayer pair Hessian), the energy the atoms gain by relaxing freely, over what the mesh's smooth field
(``a = B q``) lets them gain, is

    dE(u) = -1/2 g^T [H^+ - B (B^T H B)^+ B^T] g        [nN nm]

and its slope ``d(dE)/du`` at ``T_f/4`` is the sub-mesh relaxation's share of the pull-out force, to compare with
the difference between the atoms rung and the statics. The Einstein estimate (each atom alone on its on-site
spring, neighbours held: ``-1/2 sum |g_ns|^2 / k``, ``g_ns`` the forcing less its projection on the mesh) is
printed beside it.

    python benchmarks/diag_submesh_relaxation.py a15-20 z26-35
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bench_validation as bench  # noqa: E402

EV_PER_A2_TO_NN_PER_NM = 16.021766208           #: 1 eV/A^2 in nN/nm
H_FD = 1e-3                                      #: central-difference step [A]


def wall_session(positions_nm: np.ndarray, length: float, intralayer: str = "airebo"):
    """A LAMMPS session of one periodic wall alone (atoms at ``positions_nm`` [nm], axial period ``length`` [nm],
    the intralayer potential ``intralayer``)."""
    from cntatomistic.materials import _pair
    from cntatomistic.runner import LammpsSession
    from cntatomistic.structures import Structure

    n = len(positions_nm)
    r = float(np.hypot(positions_nm[:, 1], positions_nm[:, 2]).max()) + 1.5
    ones = np.ones(n, int)
    s = Structure(positions_nm, ones, ones.copy(), np.array([[0.0, length], [-r, r], [-r, r]]), (True, False, False), {})
    return LammpsSession(s, _pair(intralayer))


def relaxed_wall(positions_nm: np.ndarray, length: float, radius: float | None = None,
                 intralayer: str = "airebo") -> np.ndarray:
    """One periodic wall relaxed alone (CG, the cell's length held) [nm], then, given ``radius`` [nm], scaled to
    it: the lattice's own atomic arrangement at the statics' radius, so that its Hessian is taken about a state
    whose only residual force is the uniform radial one (smooth, the mesh's)."""
    with wall_session(positions_nm, length, intralayer) as S:
        S.cmd("min_style cg", "minimize 0.0 1e-10 10000 100000")
        p = S.positions() / 10.0
    p[:, 0] = np.mod(p[:, 0], length)
    if radius is not None:
        p[:, 1:] *= radius / np.hypot(p[:, 1], p[:, 2]).mean()
    return p


def wall_hessian(positions_nm: np.ndarray, length: float, intralayer: str = "airebo") -> np.ndarray:
    """Intralayer Hessian [nN/nm] of one periodic wall (dense, 3N x 3N) by central differences of LAMMPS forces."""
    n = len(positions_nm)
    H = np.empty((3 * n, 3 * n))
    with wall_session(positions_nm, length, intralayer) as S:
        x = S.lmp.numpy.extract_atom("x")
        ids = np.asarray(S.lmp.numpy.extract_atom("id"))[:n] - 1
        row = np.empty(n, int)
        row[ids] = np.arange(n)                        # LAMMPS' local index of atom id k+1
        for k in range(n):
            for c in range(3):
                x[row[k], c] += H_FD
                S.evaluate()
                fp = S.forces()
                x[row[k], c] -= 2 * H_FD
                S.evaluate()
                fm = S.forces()
                x[row[k], c] += H_FD
                H[:, 3 * k + c] = -(fp - fm).ravel() / (2 * H_FD)
    H = 0.5 * (H + H.T)
    return H * EV_PER_A2_TO_NN_PER_NM


def run(label: str, k_radial: float, k_tangent: float, relax: bool = False) -> dict:
    import scipy.linalg as sla

    from cntstudies.lattice_walls import pair_potential, wall_points
    from contactlaws.nanotube import TubePair
    from shellfe.bspline import BSplineBasis1D
    from shellfe.embedded import EmbeddedCloud, EmbeddedPairTerm
    from shellfe.geometry import Cylinder
    from shellfe.space import ShellSpace

    i, o = next((i, o) for lab, i, o, _ in bench.PAIRS if lab == label)
    md = json.loads((bench.RESULTS / f"{label}--md_statics.json").read_text())
    atoms = json.loads((bench.RESULTS / f"{label}--fe-both__atoms.json").read_text())
    pair = TubePair.from_indices(i, o, bench.POTENTIALS[bench.POTENTIAL]["a_cc"])
    T = pair.axial_period
    L = T * max(1, math.ceil(2.0 / T - 1e-9))                 # the rungs' periodic cell
    mesh = atoms["mesh"]
    clouds = []
    for t, R in zip(wall_points([i, o], pair.inner.a_cc, L), md["relaxed_radii"]):
        space = ShellSpace(BSplineBasis1D(3, mesh["n_axial"], 0.0, L, "periodic"),
                           BSplineBasis1D(3, mesh["n_circ"], 0.0, 2 * math.pi, "periodic"), Cylinder(R))
        if relax:                           # the atoms where the lattice puts them, at the statics' radius
            x0 = EmbeddedCloud(space, t).positions(np.zeros(space.n_dofs), (0.0, 0.0))
            p = relaxed_wall(x0, L, R)
            t = np.stack([p[:, 0], np.mod(np.arctan2(p[:, 2], p[:, 1]), 2 * math.pi)], 1)
        clouds.append(EmbeddedCloud(space, t))
    term = EmbeddedPairTerm(*clouds, pair_potential("LJ-AIREBO"), L)
    t0 = time.perf_counter()
    X = [c.positions(np.zeros(c.space.n_dofs), (0.0, 0.0)) for c in clouds]
    Hw = [wall_hessian(x, L) for x in X]
    t_h = time.perf_counter() - t0
    m = [len(x) for x in X]
    B = sla.block_diag(clouds[0].B.toarray(), clouds[1].B.toarray())

    def forcing(u):
        xa = clouds[0].positions(np.zeros(clouds[0].space.n_dofs), (u, 0.0))
        ii, jj, d = term.pairs(xa, X[1])
        r = np.linalg.norm(d, axis=1)
        _, de, d2e = term.potential.function(r)
        n = d / r[:, None]
        fb = de[:, None] * n
        g = np.concatenate([-np.stack([np.bincount(ii, fb[:, c], m[0]) for c in range(3)], 1),
                            np.stack([np.bincount(jj, fb[:, c], m[1]) for c in range(3)], 1)]).ravel()
        nn = n[:, :, None] * n[:, None, :]
        Hp = d2e[:, None, None] * nn + (de / r)[:, None, None] * (np.eye(3) - nn)
        Hil = np.zeros((3 * sum(m), 3 * sum(m)))
        ia, jb = 3 * ii[:, None] + np.arange(3), 3 * (m[0] + jj)[:, None] + np.arange(3)
        for p, q, s in ((ia, ia, 1), (jb, jb, 1), (ia, jb, -1), (jb, ia, -1)):
            np.add.at(Hil, (p[:, :, None], q[:, None, :]), s * Hp)
        return -g, Hil, xa                                  # the forces on the atoms (= -gradient)

    def gains(u):
        f, Hil, xa = forcing(u)
        H = sla.block_diag(*Hw) + Hil
        # the forcing has no net force or axial moment (action and reaction), so the joint rigid modes (zero
        # eigenvalues) take none of it: a shift of 1e-9 of the largest stiffness only removes them
        eps = 1e-9 * np.abs(H).max()
        full = -0.5 * f @ sla.solve(H + eps * np.eye(len(H)), f, assume_a="sym")
        Hs = B.T @ H @ B
        smooth = -0.5 * (B.T @ f) @ sla.solve(Hs + eps * np.eye(len(Hs)), B.T @ f, assume_a="sym")
        fs = B @ np.linalg.lstsq(B.T @ B, B.T @ f, rcond=None)[0]           # the forcing's smooth part
        ns = (f - fs).reshape(-1, 3)
        x = np.concatenate([xa, X[1]])
        er = x.copy()
        er[:, 0] = 0.0
        er /= np.linalg.norm(er, axis=1)[:, None]
        fr = (ns * er).sum(1)
        einstein = -0.5 * (fr ** 2 / k_radial).sum() - 0.5 * ((ns ** 2).sum(1) - fr ** 2).sum() / k_tangent
        return np.array([full - smooth, einstein, full, smooth, float(f[0:3 * m[0]:3].sum())])

    h = 1e-4
    u4 = md["u"][1]
    scale = md["length"] / L
    gp, gm = gains(u4 + h), gains(u4 - h)
    dP = (gp - gm) / (2 * h) * scale
    rigid = -0.5 * (gp[4] + gm[4]) * scale               # dPi/du = -(axial force on the inner atoms)
    P_atoms = float(np.interp(u4, atoms["u"], atoms["pullout_force"]))
    return {"label": label, "relaxed_walls": relax, "cell_nm": L, "atoms": sum(m), "mesh": mesh, "hessian_time_s": t_h,
            "P_statics_T4": md["pullout_force"][1], "P_atoms_rung_T4": P_atoms,
            "dP_submesh_harmonic": float(dP[0]), "dP_einstein": float(dP[1]),
            "P_atoms_plus_harmonic": P_atoms + float(dP[0]), "P_rigid_T4": rigid,
            "P_linear_lattice_T4": rigid + float(dP[2]), "P_linear_smooth_lattice_T4": rigid + float(dP[3])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pairs", nargs="+")
    ap.add_argument("--k", nargs=2, type=float, default=[109.3, 1200.0],
                    help="Einstein on-site stiffness, radial and tangential [nN/nm] (AIREBO, (20,20): 109, 1200)")
    ap.add_argument("--relax", action="store_true", help="relax each wall alone (cell held) before the Hessian")
    a = ap.parse_args(argv)
    for label in a.pairs:
        print(json.dumps(run(label, *a.k, relax=a.relax)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
