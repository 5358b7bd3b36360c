"""Diagnosis: the atoms rung's walls replaced by the lattice itself, harmonically.

The atoms rung (``fe.interaction = "atoms"``) keeps two things of the continuum: Kirchhoff-Love walls, and atoms
that move with them. Here both go: each wall is its own relaxed lattice (AIREBO or REBO, relaxed alone in the
periodic cell) with the harmonic energy ``1/2 delta^T H delta`` of its Hessian there (central differences of LAMMPS
forces), every atom has its own displacement ``delta``, and the walls interact through the exact pair sums
(AIREBO's LJ or KC, the engine's own terms on the atoms' dofs), nonlinearly. Newton on all atoms at each load point; the walls' mean axial displacement and
rotation, and the outer wall's lateral translation, are held by penalties (the frame carries the load, as in the
engine). If this reproduces the flexible statics, what the atoms rung misses is the lattice's response (below the
mesh and at short waves); if not, it is the walls' nonlinearity or something else.

    python benchmarks/diag_harmonic_walls.py a15-20          # LJ inside AIREBO, about 2 min
    python benchmarks/diag_harmonic_walls.py --potential KC-REBO a6-11     # KC between REBO walls

``--mesh DEGREE N_AXIAL N_CIRC`` takes the atoms' freedom away: they move with a periodic B-spline wall of that mesh
(``x = X + B q``, the atoms rung's kinematics), and the lattice's energy acts in the mesh's dofs (``B^T H B``).
``--sublattice`` adds a second field on the mesh that moves graphene's two sublattices apart (an inner
displacement), and ``--hessian-model`` replaces blocks of the walls' Hessian: ``decoupled``/``onsite`` (the inner
field uncoupled from the displacement), ``relaxed`` (sublattices held together, the displacement's block relaxed),
``kl``/``kl-onsite``/``kl-coupled`` (the Kirchhoff-Love wall's tangent at rest in the displacement's block):

    python benchmarks/diag_harmonic_walls.py a15-20 --mesh 3 6 20 --sublattice                # +0.2 %
    python benchmarks/diag_harmonic_walls.py a15-20 --mesh 3 6 20 --sublattice --hessian-model kl

Records: ``benchmarks/results/validation/diagnosis/harmonic_walls[_relinearized][_mesh...][_sublattice][_model]--[KC--]<pair>.json``.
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
from diag_submesh_relaxation import relaxed_wall, wall_hessian, wall_session  # noqa: E402


class AtomCloud:
    """Atoms with their own displacements (``B`` the identity): the engine's pair terms on a lattice's own dofs."""

    def __init__(self, x: np.ndarray) -> None:
        import scipy.sparse as sps

        self.X, self.B, self.weights = x, sps.identity(3 * len(x), format="csr"), np.ones(len(x))

    def __len__(self) -> int:
        return len(self.X)

    def positions(self, q: np.ndarray, frame: tuple[float, float]) -> np.ndarray:
        x = self.X + np.asarray(q).reshape(-1, 3)
        x[:, 0] += frame[0]
        return x


def wall_forces(positions_nm: np.ndarray, length: float, intralayer: str) -> np.ndarray:
    """The intralayer forces [nN] on one periodic wall's atoms at ``positions_nm`` (flattened, LAMMPS)."""
    from cntatomistic.adapter import EV_PER_A_TO_NN

    with wall_session(positions_nm, length, intralayer) as S:
        S.evaluate()
        return S.forces().ravel() * EV_PER_A_TO_NN


def mesh_clouds(X: list[np.ndarray], L: float, mesh: tuple[int, int, int], sublattice: bool = False) -> list:
    """Each lattice's atoms moving with a periodic B-spline wall of ``mesh`` = (degree, axial elements,
    circumferential elements), the atoms rung's kinematics: ``x = X + B q`` with the lattice's own positions ``X``
    [nm] and ``B`` the wall's point operator at each atom's axial position and angle."""
    from cntstudies.lattice_stiffness import sublattice_signs
    from shellfe.bspline import BSplineBasis1D
    from shellfe.embedded import EmbeddedCloud
    from shellfe.geometry import Cylinder
    from shellfe.space import ShellSpace

    degree, n1, n2 = mesh
    out = []
    for x in X:
        R = float(np.hypot(x[:, 1], x[:, 2]).mean())
        space = ShellSpace(BSplineBasis1D(degree, n1, -L / 2, L / 2, "periodic"),
                           BSplineBasis1D(degree, n2, 0.0, 2 * np.pi, "periodic"), Cylinder(R))
        t = np.stack([np.mod(x[:, 0] + L / 2, L) - L / 2, np.mod(np.arctan2(x[:, 2], x[:, 1]), 2 * np.pi)], 1)
        cloud = EmbeddedCloud(space, t)
        cloud.X = x.copy()
        if sublattice:       # a second field on the same mesh moves the two sublattices apart: +-s at each atom
            import scipy.sparse as sps

            S = sps.diags(np.repeat(sublattice_signs(x, L), 3))
            cloud.B = sps.hstack([cloud.B, S @ cloud.B], format="csr")
        out.append(cloud)
    return out


def optical_stiffness(x: np.ndarray, L: float, H: np.ndarray) -> tuple[float, float]:
    """``(k_t, k_n)`` [nN/nm]: a periodic wall's stiffness per atom against a uniform shift of its two sublattices
    apart, in plane (the mean of the axial and circumferential) and along the radius, ``v^T H v / N`` with
    ``v = sign * direction`` (``H`` [nN/nm] its Hessian at positions ``x`` [nm])."""
    from cntstudies.lattice_stiffness import sublattice_signs

    sign = sublattice_signs(x, L)
    rho = np.hypot(x[:, 1], x[:, 2])
    dirs = {"axial": np.c_[np.ones(len(x)), 0 * rho, 0 * rho],
            "circumferential": np.c_[0 * rho, -x[:, 2] / rho, x[:, 1] / rho],
            "radial": np.c_[0 * rho, x[:, 1] / rho, x[:, 2] / rho]}
    k = {name: float((sign[:, None] * d).ravel() @ H @ (sign[:, None] * d).ravel()) / len(x) for name, d in dirs.items()}
    print(f"optical stiffness per atom [nN/nm]: {k}", flush=True)
    return 0.5 * (k["axial"] + k["circumferential"]), k["radial"]


def kl_model(Hr: np.ndarray, clouds: list, model: str) -> np.ndarray:
    """The displacement's block replaced by the Kirchhoff-Love wall's tangent at rest on the same mesh (the atoms
    rung's walls, the recommended material set of the potential): ``"kl"`` the sublattices held together; ``"kl-onsite"`` with the inner
    displacement on each atom's own optical stiffness, uncoupled; ``"kl-coupled"`` with the lattice's inner block
    and its coupling, the shell's block stiffened by what the coupling relaxes (so that the uniform strains keep
    the shell's relaxed constants)."""
    import scipy.sparse as sps

    from shellfe.assemble import ShellModel
    from shellfe.materials import get_material

    import contactlaws

    mat = get_material("graphene", contactlaws.recommend(bench.POTENTIAL).material_set)
    out = np.zeros_like(Hr)
    off = 0
    for c in clouds:
        k = c.B.shape[1] // 2
        u, s = slice(off, off + k), slice(off + k, off + 2 * k)
        K = ShellModel(c.space, mat).evaluate(np.zeros(c.space.n_dofs), 2)[2]
        K = K.toarray() if sps.issparse(K) else np.asarray(K)
        Hus, Hss = Hr[u, s], Hr[s, s]
        out[u, u] = K
        if model == "kl":
            out[s, s] = 1e6 * Hss
        elif model == "kl-onsite":
            out[s, s] = wall_model(Hr[off:off + 2 * k, off:off + 2 * k], [c], "onsite")[k:, k:]
        elif model == "kl-coupled":
            out[u, u] = K + Hus @ np.linalg.solve(Hss, Hus.T)
            out[u, s], out[s, u], out[s, s] = Hus, Hus.T, Hss
        else:
            raise ValueError(f"unknown Kirchhoff-Love model {model!r}")
        off += 2 * k
    return out


def wall_model(Hr: np.ndarray, clouds: list, model: str) -> np.ndarray:
    """The walls' Hessian in the mesh dofs (``B^T H B``) as is (``"lattice"``), or, with the sublattice field,
    ``"decoupled"``: the displacement block relaxed over the inner displacement (its Schur complement: the relaxed
    constants a shell would carry) and the coupling between the two fields dropped; ``"onsite"``: decoupled, and the
    inner displacement's block each atom's own stiffness ``k_t (1 - n n^T) + k_n n n^T`` (``n`` radial), with
    ``k_t``, ``k_n`` [nN/nm] the lattice's for a uniform sublattice shift; ``"relaxed"``: the displacement's block
    relaxed, the sublattices held together (what a wall with relaxed elastic constants and no inner field is)."""
    if model == "lattice":
        return Hr
    if model.startswith("kl"):
        return kl_model(Hr, clouds, model)
    out = np.zeros_like(Hr)
    off = 0
    for c in clouds:
        k = c.B.shape[1] // 2
        u, s = slice(off, off + k), slice(off + k, off + 2 * k)
        Huu, Hus, Hss = Hr[u, u], Hr[u, s], Hr[s, s]
        out[u, u] = Huu - Hus @ np.linalg.solve(Hss, Hus.T)
        if model == "decoupled":
            out[s, s] = Hss
        elif model == "relaxed":             # the sublattices held together, the displacement's block relaxed
            out[s, s] = 1e6 * Hss
        elif model == "onsite":
            n = c.X.copy()
            n[:, 0] = 0.0
            n /= np.linalg.norm(n, axis=1, keepdims=True)
            Bs = c.B[:, k:]
            kt, kn = c.optical
            P = kt * (np.eye(3) - n[:, :, None] * n[:, None, :]) + kn * n[:, :, None] * n[:, None, :]
            import scipy.sparse as sps

            Kat = sps.block_diag(list(P), format="csr")
            out[s, s] = np.asarray((Bs.T @ (Kat @ Bs)).todense())
        else:
            raise ValueError(f"hessian_model must be 'lattice', 'decoupled' or 'onsite' (got {model!r})")
        off += 2 * k
    return out


def run(label: str, penalty: float = 1e4, relinearize: bool = False,
        mesh: tuple[int, int, int] | None = None, sublattice: bool = False, hessian_model: str = "lattice",
        free_rotation: bool = False) -> dict:
    from cntatomistic.structures import nanotube
    from cntstudies.lattice_walls import cutoff, normal_potential, pair_potential, wall_neighbours
    from contactlaws.nanotube import TubePair
    from shellfe.embedded import EmbeddedPairTerm
    from shellfe.embedded_normals import NormalPairTerm

    i, o = next((i, o) for lab, i, o, _ in bench.PAIRS if lab == label)
    md = json.loads((bench.RESULTS / f"{label}--{bench.POTENTIALS[bench.POTENTIAL]['tag']}md_statics.json").read_text())
    a_cc = bench.POTENTIALS[bench.POTENTIAL]["a_cc"]
    intralayer = bench.POTENTIALS[bench.POTENTIAL]["md"].get("intralayer", "airebo")
    pair = TubePair.from_indices(i, o, a_cc)
    T = pair.axial_period
    L = T * max(1, math.ceil(max(2.1, 2 * cutoff(bench.POTENTIAL) * 1.001) / T - 1e-9))
    t0 = time.perf_counter()
    X = [relaxed_wall(nanotube(n, m, round(L / Tk), a_cc)[0], L, intralayer=intralayer)
         for (n, m), Tk in ((i, pair.inner.axial_period), (o, pair.outer.axial_period))]
    H = [wall_hessian(x, L, intralayer) for x in X]
    t_h = time.perf_counter() - t0
    m0, m1 = len(X[0]), len(X[1])
    N = 3 * (m0 + m1)
    Hw = np.zeros((N, N))
    Hw[:3 * m0, :3 * m0], Hw[3 * m0:, 3 * m0:] = H
    # penalty rows: each wall's mean axial displacement and rotation about e1, the outer wall's lateral mean
    rows = []
    for k, (x, off, m) in enumerate(((X[0], 0, m0), (X[1], 3 * m0, m1))):
        r = np.zeros(N)
        r[off:off + 3 * m:3] = 1.0 / m
        rows.append(r)
        if free_rotation and k == 0:       # the walls' relative rotation left to the registry, as in the statics
            continue
        rho2 = x[:, 1] ** 2 + x[:, 2] ** 2
        r = np.zeros(N)
        r[off + 1:off + 3 * m:3], r[off + 2:off + 3 * m:3] = -x[:, 2] / rho2.sum(), x[:, 1] / rho2.sum()
        rows.append(r)
        if k == 1:
            for c in (1, 2):
                r = np.zeros(N)
                r[off + c:off + 3 * m:3] = 1.0 / m
                rows.append(r)
    Rp = np.array(rows)
    Kp = penalty * (Rp.T @ Rp) * (m0 + m1)
    clouds = [AtomCloud(x) for x in X] if mesh is None else mesh_clouds(X, L, mesh, sublattice)
    import scipy.sparse as sps

    if sublattice:        # the lattice's stiffness against a uniform sublattice shift, per atom [nN/nm]
        for c, x, Hk in zip(clouds, X, H):
            c.optical = optical_stiffness(x, L, Hk)
    Bmap = sps.block_diag([c.B for c in clouds], format="csr")       # the dofs to the atoms' displacements
    n0 = clouds[0].B.shape[1]
    terms = [EmbeddedPairTerm(*clouds, pair_potential(bench.POTENTIAL), L)]
    normal = normal_potential(bench.POTENTIAL)
    if normal is not None:                               # KC: each atom's normal from its three neighbours
        terms.append(NormalPairTerm(*clouds, *(wall_neighbours(x, L) for x in X), normal, L))

    Bt = Bmap.T.tocsr()
    nq = Bmap.shape[1]

    def reduced(M):                                  # B^T M B, dense
        return np.asarray((Bt @ np.asarray((Bt @ M).T)).T) if mesh is not None else M

    # the walls' energy -fr.(q - q_ref) + 1/2 (q - q_ref) Hr (q - q_ref), in the dofs (B^T of the atoms' terms)
    Hr, Kpr = wall_model(reduced(Hw), clouds, hessian_model), reduced(Kp)
    fr, q_ref = np.zeros(nq), np.zeros(nq)

    def state(q, u, order=2):
        dd = q - q_ref
        E = -fr @ dd + 0.5 * dd @ Hr @ dd + 0.5 * q @ Kpr @ q
        grad, K, P = -fr + Hr @ dd + Kpr @ q, Hr + Kpr, 0.0
        for term in terms:
            out = term.evaluate(q[:n0], q[n0:], (u, 0.0), (0.0, 0.0), order)
            E += out["energy"]
            if order >= 2:
                grad = grad + np.concatenate([out["grad_a"], out["grad_b"]])
                K = K + out["tangent"].toarray()
                P += out["frame_a"][0]
        return E, grad, K, P

    X0 = np.concatenate(X)

    def relative_rotation(d):                   # the inner wall's mean rotation about e1 less the outer's [rad]
        d = d.reshape(-1, 3)
        phi = (X0[:, 1] * d[:, 2] - X0[:, 2] * d[:, 1]) / (X0[:, 1] ** 2 + X0[:, 2] ** 2)
        return float(phi[:m0].mean() - phi[m0:].mean())

    q = np.zeros(nq)
    out = []
    path = [0.0] + list(md["u"][1:])
    if relinearize:           # solve u = 0, then expand the walls about where the pair holds them (its prestress)
        path = [0.0] + path
    for k, u in enumerate(path):
        if relinearize and k == 1:
            delta = Bmap @ q
            pos = [X[0] + delta[:3 * m0].reshape(-1, 3), X[1] + delta[3 * m0:].reshape(-1, 3)]
            for p in pos:
                p[:, 0] = np.mod(p[:, 0], L)
            Hw[:3 * m0, :3 * m0], Hw[3 * m0:, 3 * m0:] = (wall_hessian(p, L, intralayer) for p in pos)
            Hr = wall_model(reduced(Hw), clouds, hessian_model)
            fr = Bt @ np.concatenate([wall_forces(p, L, intralayer) for p in pos])
            q_ref = q.copy()
            out = []
        for it in range(30):
            E, grad, K, P = state(q, u)
            if np.linalg.norm(grad) < 1e-9 * max(1.0, N):
                break
            step = np.linalg.solve(K + 1e-10 * np.abs(K).max() * np.eye(nq), -grad)
            alpha = 1.0
            for _ in range(20):                           # backtracking on the energy
                if state(q + alpha * step, u, 0)[0] <= E + 1e-4 * alpha * grad @ step:
                    break
                alpha *= 0.5
            q = q + alpha * step
        out.append({"u": u, "P": P * md["length"] / L, "iterations": it, "residual": float(np.linalg.norm(grad)),
                    "relative_rotation_rad": relative_rotation(Bmap @ q)})
    delta = Bmap @ q
    x = np.concatenate(X) + delta.reshape(-1, 3)
    R = [float(np.hypot(x[sl, 1], x[sl, 2]).mean()) for sl in (slice(0, m0), slice(m0, None))]
    P = [r["P"] for r in out]
    return {"label": label, "potential": bench.POTENTIAL, "relinearized": relinearize, "mesh": mesh,
            "free_rotation": free_rotation,
            "sublattice_field": sublattice, "hessian_model": hessian_model, "cell_nm": L, "atoms": m0 + m1, "hessian_time_s": t_h,
            "wall_time_s": time.perf_counter() - t0, "statics_wall_time_s": md["wall_time_s"],
            "points": out, "amplitude": float(max(P) - min(P)), "statics_amplitude": float(np.ptp(md["pullout_force"])),
            "gap_last": R[1] - R[0], "statics_gap": md["relaxed_gap"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pairs", nargs="+")
    ap.add_argument("--potential", default="LJ-AIREBO", choices=sorted(bench.POTENTIALS))
    ap.add_argument("--relinearize", action="store_true", help="expand each wall about where the pair holds it at "
                    "u = 0 (its prestress), not about the wall relaxed alone (twice the Hessians' cost)")
    ap.add_argument("--mesh", type=int, nargs=3, metavar=("DEGREE", "N_AXIAL", "N_CIRC"),
                    help="the atoms move with a periodic B-spline wall of this mesh (the atoms rung's kinematics) "
                    "instead of each on its own: separates the lattice's stiffness from its sub-mesh freedom")
    ap.add_argument("--sublattice", action="store_true", help="with --mesh: a second field on the mesh moves "
                    "graphene's two sublattices apart (an inner displacement)")
    ap.add_argument("--hessian-model", default="lattice", choices=("lattice", "decoupled", "onsite", "relaxed", "kl", "kl-onsite",
                                                              "kl-coupled"),
                    help="with --mesh --sublattice: the walls' Hessian as is, with the two fields decoupled (the "
                    "displacement's block relaxed), or decoupled with each atom's own optical stiffness, or relaxed with the "
                    "sublattices held together (what a shell with relaxed constants is)")
    ap.add_argument("--free-rotation", action="store_true", help="leave the walls' relative rotation to the "
                    "registry, as the statics do (held by default, as in fe-both)")
    a = ap.parse_args(argv)
    bench.use_potential(a.potential)
    out = bench.RESULTS / "diagnosis"
    out.mkdir(parents=True, exist_ok=True)
    for label in a.pairs:
        rec = run(label, relinearize=a.relinearize, mesh=tuple(a.mesh) if a.mesh else None,
                  sublattice=a.sublattice, hessian_model=a.hessian_model, free_rotation=a.free_rotation)
        tag = ("_relinearized" if a.relinearize else "") + ("_free_rotation" if a.free_rotation else "") + ("_mesh{}x{}x{}".format(*a.mesh) if a.mesh else "") + (
            "_sublattice" if a.sublattice else "") + ("" if a.hessian_model == "lattice" else "_" + a.hessian_model)
        bench._write(out / f"harmonic_walls{tag}--{bench.POTENTIALS[bench.POTENTIAL]['tag']}{label}.json", rec)
        print(json.dumps(rec), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
