"""Diagnosis of the armchair deficit (docs/validation.md): ``fe-both`` with the registry pattern's forcing split
unequally between the walls, as the atoms split it, to see whether that is what the continuum lacks.

A local law puts equal and opposite pattern tractions (per angle) on the two walls; LAMMPS's rigid tubes put more
on the outer wall (``diag_curved_walls.py``). Here two extra contact terms with a *pattern-only* copy of the
recommended law (Psi_1 removed, a chosen set of Fourier terms kept) act on one wall each, against the partner's
*reference* surface moved with its frame: weight ``+w_out`` with the outer wall integrated, ``-w_in`` with the inner
one. To first order in the walls' displacements they add ``w_out`` to the outer wall's pattern forcing and take
``w_in`` from the inner one's, and they vanish on rigid walls (an n-wave pattern integrates to zero), so the rigid
calibration is untouched. The energy stays conservative; the tangent is exact (the partner is fixed in each term).

    python benchmarks/diag_forcing_split.py LJ-AIREBO a15-20 --split 0.1 0.2      # shell 1, w_out = w_in = s
    python benchmarks/diag_forcing_split.py LJ-AIREBO a15-20 --modes 5:0.174:0.218 10:0.99:0.18
    python benchmarks/diag_forcing_split.py LJ-AIREBO a15-20 --theory 0.58      # every term, the estimate

``--modes n:w_out:w_in``: the terms whose circumferential wave number ``round(|b_theta| G)`` is ``n``.
``--theory c``: every term's outer forcing times ``exp(beta/2)``, the inner's times ``exp(-beta/2)``, with
``beta = c (b_theta G)^2 / (|b| Rbar)``, the curved-lattice estimate below.
About 10-40 s per run (the extra terms take the uncompiled tangent path).

    python benchmarks/diag_forcing_split.py --constants     # c of every recorded pair and direction (instant)

The curved-lattice estimate: the outer wall's pattern forcing comes from the inner wall's lattice field, whose
wavevector seen at the common angle is smaller by ``b_theta G / Rbar`` than the outer lattice's, so it decays
less across the gap; the inner wall's forcing comes from the outer lattice's field. The per-angle ratio, inner over
outer, is then about ``exp(-beta)``, ``beta = c (b_theta G)^2 / (|b| Rbar)`` (``b_theta`` the term's circumferential
wavevector [1/nm], ``G`` the gap, ``Rbar`` the mean radius [nm]; ``c = 1`` for a field decaying as exp(-|b| z);
less for a power-law pair potential). :func:`split_constants` reads ``c`` off the rigid tubes' tractions.
"""
import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import scipy.sparse as sps

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bench_validation as bench  # noqa: E402

#: the weights of the next WallSystem built: ``weights(b, |b|, G, Rbar, shell) -> (w_out, w_in)``, one value per
#: Fourier term of the law (``b`` its (axial, circumferential) wavevector [1/nm]); set by :func:`amplitude`
WEIGHTS: list = []
#: softened ring modes of the next WallSystem built: ``{n: (ratio_inner, ratio_outer)}``, the atoms' radial compliance
#: over the Kirchhoff-Love ring's (``diag_wall_compliance.py``); set by :func:`amplitude`
SOFTEN: dict = {}


def _core(law):
    while not hasattr(law, "wavevectors"):
        law = law.base
    return law


def _split_system():
    import contactlaws as cl
    import shellfe.walls as sw
    from shellfe.wallcontact import WallPairContact

    class SplitWalls(sw.WallSystem):
        """Walls with the extra pattern-only terms of :data:`WEIGHTS` (pair 0 only)."""

        def __init__(self, spec):
            super().__init__(spec)
            self.extra = []
            self.soften = [self._softening(k) for k in range(len(self.models))] if SOFTEN else []
            if SOFTEN:
                self.stream_tangent = False
            if not WEIGHTS:
                return
            p = self.law.parameters.model_dump()
            p["p01"] = 1e-12                                  # Psi_1 off: the pattern alone
            variants = cl.recommend(bench.POTENTIAL).variants
            R = list(self.spec.radii)
            G, Rbar = R[1] - R[0], 0.5 * (R[0] + R[1])
            m_in, m_out = self.spec.master_surface(0, "inside", G), self.spec.master_surface(1, "outside", G)
            core = _core(cl.get_law("multishell", p, variants=variants, below_limit="ignore"))
            b = core.wavevectors @ m_out.Q                        # (axial, circumferential) [1/nm]
            w = np.round(np.stack(WEIGHTS[0](b, np.linalg.norm(core.wavevectors, axis=1), G, Rbar,
                                             core.shell_index), -1), 4)
            for w_out, w_in in {tuple(x) for x in w if x.any()}:
                keep = (w[:, 0] == w_out) & (w[:, 1] == w_in)
                law = cl.get_law("multishell", p, variants=variants, below_limit="ignore")
                one = _core(law)
                one.wavevectors, one.shell_index = one.wavevectors[keep], one.shell_index[keep]
                one._shell_matrix = one._shell_matrix[keep]
                self.extra += [(1, 0, WallPairContact(self.models[1], self.models[0], law, m_in, weight=w_out)),
                               (0, 1, WallPairContact(self.models[0], self.models[1], law, m_out, weight=-w_in))]
            self.stream_tangent = False

        def _softening(self, k: int):
            """``-1/2 q^T M q`` on wall ``k``: for each softened mode n, ``kappa_n (a_n^2 + b_n^2)`` with ``a_n, b_n``
            the cos / sin coefficients of the radial displacement (area-weighted over the wall) and ``kappa_n =
            (1 - 1/ratio) c_b (n^2 - 1)^2 pi L / R^3``, so that a radial n-wave has the atoms' compliance
            (inextensional modes: bending only)."""
            model = self.models[k]
            nd = model.space.n_dofs
            X = model.positions(np.zeros(nd))
            er = np.zeros_like(X)
            rho = np.hypot(X[:, 1], X[:, 2])
            er[:, 1:] = X[:, 1:] / rho[:, None]
            theta = np.arctan2(X[:, 2], X[:, 1])
            L = np.empty((len(X), nd))
            for j in range(nd):                               # the radial displacement is linear in q
                e = np.zeros(nd)
                e[j] = 1.0
                L[:, j] = np.einsum("mi,mi->m", model.positions(e) - X, er)
            w, R = model.w, float(rho.mean())
            half_area = 0.5 * w.sum()                         # pi R L
            c_b = float(self.materials[k].c_b)
            M = np.zeros((nd, nd))
            for n, ratios in SOFTEN.items():
                kappa = (1.0 - 1.0 / ratios[0 if k == 0 else 1]) * c_b * (n * n - 1) ** 2 * half_area / R ** 4
                for trig in (np.cos, np.sin):
                    row = (w * trig(n * theta)) @ L / half_area
                    M += kappa * np.outer(row, row)
            return M

        def evaluate(self, q, s, order, *, shell=True, details=False):
            self._last = None                                 # the parent's cache holds its own terms only
            E, f, K, d = super().evaluate(q, s, order, shell=shell, details=True)
            self._last = None
            for k, M in enumerate(self.soften):
                qk = q[self.sl(k)]
                E -= 0.5 * qk @ M @ qk
                if order >= 1:
                    f = f.copy()
                    f[self.sl(k)] -= M @ qk
                if order >= 2:
                    idx = np.arange(self.sl(k).start, self.sl(k).stop)
                    Ms = sps.coo_matrix((-M.ravel(), (np.repeat(idx, len(idx)), np.tile(idx, len(idx)))), shape=K.shape)
                    K = (K + Ms).tocsr() if sps.issparse(K) else np.asarray(K) + Ms.toarray()
            frames, gen, d = self.frames(s), d["frame_forces"].copy(), dict(d)
            blocks = []
            for i, j, term in self.extra:
                out = term.evaluate(q[self.sl(i)], np.zeros(self.sl(j).stop - self.sl(j).start), frames[i],
                                    frames[j], order)
                E += out["energy"]
                d["interaction_energy"] += out["energy"]
                if order >= 1:
                    f = f.copy()
                    f[self.sl(i)] += out["grad_slave"]
                    gen[i] += out["frame_slave"]
                    gen[j] += out["frame_master"]
                if order >= 2:
                    ed = self.models[i].edofs + self.offsets[i]
                    n = ed.shape[1]
                    blocks.append((np.repeat(ed, n, 1).ravel(), np.tile(ed, (1, n)).ravel(),
                                   out["element_blocks_slave"].ravel()))
            d["frame_forces"] = gen
            if blocks:
                r, c, v = (np.concatenate(x) for x in zip(*blocks))
                Kx = sps.coo_matrix((v, (r, c)), shape=K.shape).tocsr()
                K = (K + Kx).tocsr() if sps.issparse(K) else np.asarray(K) + Kx.toarray()
            return (E, f, K, d) if details else (E, f, K)

    return SplitWalls


def amplitude(label: str, weights=None, soften: dict | None = None) -> tuple[float, list, list]:
    """``fe-both`` amplitude [nN], force curve [nN] and its ``u`` [nm] of one pair with the extra terms of ``weights``
    (None: none) and the
    ring modes ``soften`` (``{n: (ratio_inner, ratio_outer)}``) softened to the atoms' compliance."""
    import cntstudies.walls as cw
    from cntstudies import fidelity

    WEIGHTS[:] = [weights] if weights is not None else []
    SOFTEN.clear()
    SOFTEN.update(soften or {})
    original = cw.WallSystem
    cw.WallSystem = _split_system()
    try:
        i, o = next((i, o) for lab, i, o, _ in bench.PAIRS if lab == label)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = fidelity.run(bench.scene_for(label, i, o, "unrelaxed", None), "fe-both")
            P, u = ds.pullout_force.values, ds.u.values
    finally:
        cw.WallSystem = original
        WEIGHTS[:] = []
        SOFTEN.clear()
    return float(P.max() - P.min()), P.tolist(), u.tolist()


def lj_field(b, z, sigma: float = 0.34):
    """Flat field ``V_b(z)`` of a sheet of LJ atoms (unit epsilon and areal density) at wavevector ``b`` [1/nm] and
    height ``z`` [nm]: the 2D Fourier transform of ``4 [(sigma/r)^12 - (sigma/r)^6]``, Bessel functions K_5, K_2."""
    from scipy.special import gamma, kv

    def term(n):                      # int J_0(b rho) rho (rho^2 + z^2)^-n d rho, times 2 pi
        return 2.0 * np.pi * (b / (2.0 * z)) ** (n - 1) * kv(n - 1, b * z) / gamma(n)
    return 4.0 * (sigma ** 12 * term(6) - sigma ** 6 * term(3))


def split_constant(field, b: float, gap: float, h: float = 1e-5) -> float:
    """``c = -(1/G) d ln|dV_b/dz| / d|b|`` at the gap ``G`` [nm] (central differences) for a flat field
    ``field(b, z)``: the curved-lattice estimate's constant for the radial forcing."""
    def dz(bb):
        return (field(bb, gap + h) - field(bb, gap - h)) / (2.0 * h)
    return -float(np.log(abs(dz(b + h * b))) - np.log(abs(dz(b - h * b)))) / (2.0 * h * b) / gap


def split_constants(potential: str) -> list[dict]:
    """``c = -ln(inner/outer) / ((b_theta G)^2 / (|b| Rbar))`` of the fundamental pattern mode of every pair in the
    rigid tubes' diagnosis record (``results/validation/diagnosis/curved_walls[_KC].txt``), radial and axial:
    per-angle amplitudes (per-area amplitude times the wall's radius), ``G`` the relaxed gap of ``fe-both`` the
    record gives, radii from the chiralities on the potential's lattice. The fundamental's wavevector: 60 degrees
    from the circumference for armchair pairs, 30 for zigzag ones (``|b| = 4 pi / (sqrt(3) a)``)."""
    import math
    import re

    from contactlaws.nanotube import TubePair

    name = "curved_walls.txt" if potential == "LJ-AIREBO" else "curved_walls_KC.txt"
    text = (HERE / "results" / "validation" / "diagnosis" / name).read_text()
    a_cc = bench.POTENTIALS[potential]["a_cc"]
    out = []
    for block in re.split(r"\n(?=\S)", text.strip()):
        label = block.split(":")[0]
        i, o = next((i, o) for lab, i, o, _ in bench.PAIRS if lab == label)
        pair = TubePair.from_indices(i, o, a_cc)
        R_in, R_out = pair.inner.radius, pair.outer.radius
        gap = float(re.search(r"mean gap ([0-9.]+) nm", block).group(1))
        rows = {}
        for kind, head in (("radial", "rigid radial traction"), ("axial", "axial traction")):
            part = block[block.index(head):]
            for wall in ("inner", "outer"):
                rows[kind, wall] = float(re.search(rf"{wall} LAMMPS\s+\S+\s+(\S+)", part).group(1))
        b = 4.0 * math.pi / (math.sqrt(3.0) * math.sqrt(3.0) * a_cc)
        b_theta = b * (math.cos(math.radians(60.0)) if i[0] == i[1] else math.cos(math.radians(30.0)))
        x = (b_theta * gap) ** 2 / (b * 0.5 * (R_in + R_out))
        for kind in ("radial", "axial"):
            ratio = rows[kind, "inner"] * R_in / (rows[kind, "outer"] * R_out)
            out.append({"pair": label, "direction": kind, "inner_over_outer": ratio, "x": x,
                        "c": -math.log(ratio) / x})
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("potential", nargs="?", choices=sorted(bench.POTENTIALS))
    ap.add_argument("pair", nargs="?")
    ap.add_argument("--constants", action="store_true", help="c of the recorded rigid tubes' tractions, and stop")
    ap.add_argument("--split", type=float, nargs="*", default=[], help="w_out = w_in = s on shell 1's terms")
    ap.add_argument("--modes", nargs="*", default=None, help="n:w_out:w_in by circumferential wave number")
    ap.add_argument("--theory", type=float, nargs="*", default=[], help="c of the curved-lattice estimate")
    ap.add_argument("--soften", nargs="*", default=None,
                    help="n:ratio_inner:ratio_outer: the walls' n-wave radial compliance over Kirchhoff-Love's (every run)")
    args = ap.parse_args(argv)
    if args.constants:
        b = 4.0 * np.pi / (3.0 * bench.POTENTIALS["LJ-AIREBO"]["a_cc"])
        print(f"LJ (sigma 0.34 nm) predicts c = {split_constant(lj_field, b, 0.337):.2f} at |b| = {b:.2f}/nm, "
              "G = 0.337 nm")
        for pot in bench.POTENTIALS:
            for r in split_constants(pot):
                print(f"{pot:10s} {r['pair']:8s} {r['direction']:6s} inner/outer {r['inner_over_outer']:.3f}  "
                      f"(b_theta G)^2/(|b| Rbar) {r['x']:.3f}  c {r['c']:.2f}")
        return 0
    if args.potential is None or args.pair is None:
        ap.error("potential and pair are required (or --constants)")
    bench.use_potential(args.potential)
    rec = json.loads(bench._record_path(args.pair, "md_statics").read_text())
    md, quarter = np.array(rec["pullout_force"]), float(rec["u"][1])          # the statics' T_f/4

    runs = [("local law", None)]
    for s_ in args.split:
        runs.append((f"shell 1 split {s_}", lambda b, bn, G, Rb, k, s_=s_: (np.where(k == 0, s_, 0.0),) * 2))
    if args.modes:
        table = {int(n): (float(a), float(c)) for n, a, c in (m.split(":") for m in args.modes)}

        def by_mode(b, bn, G, Rb, k):
            n = np.rint(np.abs(b[:, 1]) * G).astype(int)
            return (np.array([table.get(x, (0.0, 0.0))[0] for x in n]),
                    np.array([table.get(x, (0.0, 0.0))[1] for x in n]))
        runs.append((f"modes {' '.join(args.modes)}", by_mode))
    for c in args.theory:
        def estimate(b, bn, G, Rb, k, c=c):         # outer x exp(beta/2), inner x exp(-beta/2)
            beta = c * (b[:, 1] * G) ** 2 / (bn * Rb)
            return np.expm1(beta / 2.0), -np.expm1(-beta / 2.0)
        runs.append((f"curved-lattice estimate c = {c}", estimate))

    print(f"{args.potential} {args.pair}: flexible statics amplitude {np.ptp(md):.4f} nN, P(T/4) = {md[1]:+.4f} nN")
    soften = ({int(n): (float(a), float(b)) for n, a, b in (m.split(":") for m in args.soften)}
              if args.soften else None)
    if soften:
        print(f"  walls softened to the atoms' compliance: {soften}")
    for name, weights in runs:
        t = time.perf_counter()
        a, P, u = amplitude(args.pair, weights, soften)
        print(f"  {name:42s} fe-both {a:.4f} nN ({100 * (a / np.ptp(md) - 1):+6.1f} %), "
              f"P(T/4) = {np.interp(quarter, u, P):+.4f} nN"
              f"  [{time.perf_counter() - t:.0f} s]", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
