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

Records: ``benchmarks/results/validation/diagnosis/harmonic_walls--[KC--]<pair>.json``.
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


def run(label: str, penalty: float = 1e4, relinearize: bool = False) -> dict:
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
    clouds = [AtomCloud(x) for x in X]
    terms = [EmbeddedPairTerm(*clouds, pair_potential(bench.POTENTIAL), L)]
    normal = normal_potential(bench.POTENTIAL)
    if normal is not None:                               # KC: each atom's normal from its three neighbours
        terms.append(NormalPairTerm(*clouds, *(wall_neighbours(x, L) for x in X), normal, L))

    f_lin, d_ref = np.zeros(N), np.zeros(N)         # the walls' energy -f_lin.(d - d_ref) + 1/2 (d - d_ref) Hw (d - d_ref)

    def state(delta, u, order=2):
        dd = delta - d_ref
        E = -f_lin @ dd + 0.5 * dd @ Hw @ dd + 0.5 * delta @ Kp @ delta
        grad, K, P = -f_lin + Hw @ dd + Kp @ delta, Hw + Kp, 0.0
        for term in terms:
            out = term.evaluate(delta[:3 * m0], delta[3 * m0:], (u, 0.0), (0.0, 0.0), order)
            E += out["energy"]
            if order >= 2:
                grad = grad + np.concatenate([out["grad_a"], out["grad_b"]])
                K = K + out["tangent"].toarray()
                P += out["frame_a"][0]
        return E, grad, K, P

    delta = np.zeros(N)
    out = []
    path = [0.0] + list(md["u"][1:])
    if relinearize:           # solve u = 0, then expand the walls about where the pair holds them (its prestress)
        path = [0.0] + path
    for k, u in enumerate(path):
        if relinearize and k == 1:
            pos = [X[0] + delta[:3 * m0].reshape(-1, 3), X[1] + delta[3 * m0:].reshape(-1, 3)]
            for p in pos:
                p[:, 0] = np.mod(p[:, 0], L)
            Hw[:3 * m0, :3 * m0], Hw[3 * m0:, 3 * m0:] = (wall_hessian(p, L, intralayer) for p in pos)
            f_lin[:] = np.concatenate([wall_forces(p, L, intralayer) for p in pos])
            d_ref[:] = delta
            out = []
        for it in range(30):
            E, grad, K, P = state(delta, u)
            if np.linalg.norm(grad) < 1e-9 * max(1.0, N):
                break
            step = np.linalg.solve(K + 1e-10 * np.abs(K).max() * np.eye(N), -grad)
            alpha = 1.0
            for _ in range(20):                           # backtracking on the energy
                if state(delta + alpha * step, u, 0)[0] <= E + 1e-4 * alpha * grad @ step:
                    break
                alpha *= 0.5
            delta = delta + alpha * step
        out.append({"u": u, "P": P * md["length"] / L, "iterations": it, "residual": float(np.linalg.norm(grad))})
    x = np.concatenate(X) + delta.reshape(-1, 3)
    R = [float(np.hypot(x[sl, 1], x[sl, 2]).mean()) for sl in (slice(0, m0), slice(m0, None))]
    P = [r["P"] for r in out]
    return {"label": label, "potential": bench.POTENTIAL, "relinearized": relinearize, "cell_nm": L, "atoms": m0 + m1, "hessian_time_s": t_h,
            "wall_time_s": time.perf_counter() - t0, "statics_wall_time_s": md["wall_time_s"],
            "points": out, "amplitude": float(max(P) - min(P)), "statics_amplitude": float(np.ptp(md["pullout_force"])),
            "gap_last": R[1] - R[0], "statics_gap": md["relaxed_gap"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pairs", nargs="+")
    ap.add_argument("--potential", default="LJ-AIREBO", choices=sorted(bench.POTENTIALS))
    ap.add_argument("--relinearize", action="store_true", help="expand each wall about where the pair holds it at "
                    "u = 0 (its prestress), not about the wall relaxed alone (twice the Hessians' cost)")
    a = ap.parse_args(argv)
    bench.use_potential(a.potential)
    out = bench.RESULTS / "diagnosis"
    out.mkdir(parents=True, exist_ok=True)
    for label in a.pairs:
        rec = run(label, relinearize=a.relinearize)
        tag = "_relinearized" if a.relinearize else ""
        bench._write(out / f"harmonic_walls{tag}--{bench.POTENTIALS[bench.POTENTIAL]['tag']}{label}.json", rec)
        print(json.dumps(rec), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
