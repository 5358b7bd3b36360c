"""Per-point cost of the shell engine's kernels, NumPy reference against compiled (numba), in ns per point.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_kernels.py [--mesh 4x16] [--degree 3] [--repeat 20]

One fe-both wall pair of Case 1 (26,0)@(35,0) on an axially periodic cell at a generic deformed state;
each kernel is timed on all quadrature points of one wall (one contact half-pass) and the median of
``--repeat`` calls is divided by the number of points. Kernels:

* ``shell W,dW,d2W``: energy density, gradient and Hessian in the kinematic vector (18 x 18 per point);
* ``shell element tangent``: the whole wall at order 2 (kinematics, kernel, B^T D B, element blocks);
* ``pairing``: the radial projection onto the deformed master (warm-started Newton, surface jets);
* ``law order 2``: the registered law's energy, traction and tangent at the gaps;
* ``contact Hessian``: d2(w Psi)/dz2 (21 x 21 per point) of the radial kinematics;
* ``contact half-pass order 1``: one wall-pair term's energy and gradient (pairing, gap and its Jacobian,
  law, scatter to both walls' dofs): the residual evaluation of a kept-tangent correction;
* ``contact half-pass order 2``: one wall-pair term with its tangent blocks (everything above and the
  mapping to both walls' dofs);
* ``system order 1 | 2``: both walls, both half-passes (and at order 2 the assembly);
* ``global assembly``: all blocks of the pair into one tangent (per point of the pair).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from shellfe import compiled
from shellfe.kernel import shell_energy
from cntstudies.walls import WallsConfig
from shellfe.walls import WallSystem


def median_time(fn, repeat: int) -> float:
    fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="4x16")
    ap.add_argument("--degree", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args()
    na, nc = (int(v) for v in args.mesh.split("x"))
    system = WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh={"degree": args.degree, "n_axial": na,
                                                                    "n_circ": nc}, integration="both"))
    rng = np.random.default_rng(0)
    q = (rng.standard_normal(system.n_dofs).reshape(-1, 3) * [2e-2, 5e-3, 2e-2]).ravel()
    s = 0.05
    frames = system.frames(s)
    i, j, term = system.terms[0]
    term.keep_last = True                                        # the Hessian row reads the last kinematics
    qs, qm = q[system.sl(i)], q[system.sl(j)]
    model = system.models[i]
    m = len(model.w)
    el = np.arange(model.space.n_elements)
    B, idx = model._B_compute(el)
    Y = model.Yref[idx] + np.matmul(B, np.repeat(q[system.sl(i)][model.edofs[el]], model.nq, axis=0)[:, :, None])[:, :, 0]
    args_k = (Y, model.Aref[idx], model.Bref[idx], model.Cm[idx], model.Cb[idx], 2)
    out = term.evaluate(qs, qm, frames[i], frames[j], order=1)
    gap = out["gap"]
    print(f"Case 1 periodic cell, mesh {args.mesh} degree {args.degree}: {m} quadrature points per wall, "
          f"{system.n_dofs} dofs; compiled kernels available: {compiled.enabled()}")
    print(f"  {'kernel':<30} {'NumPy [ns/pt]':>14} {'compiled [ns/pt]':>17}   (per quadrature point of one wall)")

    def row(name, f_np, f_c=None):
        t_np = median_time(f_np, args.repeat) / m * 1e9
        t_c = median_time(f_c, args.repeat) / m * 1e9 if (f_c is not None and compiled.enabled()) else float("nan")
        print(f"  {name:<30} {t_np:>14.0f} {t_c:>17.0f}")

    from shellfe import kernel as K

    row("shell W,dW,d2W", lambda: shell_energy(*args_k, compiled=False),
        lambda: K.shell_energy(*args_k, compiled=True))
    row("shell element tangent", lambda: _with(model, False, lambda: model.evaluate(qs, 2, blocks=True)),
        lambda: _with(model, True, lambda: model.evaluate(qs, 2, blocks=True)))
    xl = _xl(term, qs, frames, i, j)

    def pairing(c):
        term.compiled = c
        return term._project(xl, qm)

    row("pairing (radial projection)", lambda: pairing(False), lambda: pairing(True))
    row("law order 2 (plugin, NumPy)", lambda: term.law.evaluate(gap, 2, **term.fields))

    def half(c, order=2):
        term.compiled = c
        return term.evaluate(qs, qm, frames[i], frames[j], order=order)

    def hess(c):
        term.compiled = c
        return term._last_kin.hessian(slice(None), term._last_dpsi, term._last_d2psi, weights=term.w, compiled=c)

    half(False)
    row("contact Hessian", lambda: hess(False), lambda: hess(True))
    row("contact half-pass order 1", lambda: half(False, 1), lambda: half(True, 1))
    row("contact half-pass order 2", lambda: half(False), lambda: half(True))
    row("system order 1 (both halves)", lambda: _system(system, q, s, False, 1),
        lambda: _system(system, q, s, True, 1))
    row("system order 2 (both halves)", lambda: _system(system, q, s, False), lambda: _system(system, q, s, True))
    outs = [t.evaluate(q[system.sl(a)], q[system.sl(b)], frames[a], frames[b], order=2) for a, b, t in system.terms]
    blocks = [(m.edofs + system.offsets[k], m.edofs + system.offsets[k], m.evaluate(q[system.sl(k)], 2, blocks=True)[2])
              for k, m in enumerate(system.models)]
    coupling = [(o["coupling"][0] + system.offsets[a], o["coupling"][1] + system.offsets[b], o["coupling"][2])
                for (a, b, _), o in zip(system.terms, outs)]
    from shellfe.assembly import BlockAssembler

    dense, sparse = BlockAssembler(system.n_dofs), BlockAssembler(system.n_dofs, dense_limit=0)
    row("global assembly (dense | CSR)", lambda: dense.assemble(blocks, coupling, pattern_key=1),
        lambda: sparse.assemble(blocks, coupling, pattern_key=1))


def _with(model, flag, fn):
    model.compiled = flag
    return fn()


def _system(system, q, s, flag, order=2):
    for _, _, t in system.terms:
        t.compiled = flag
    for mdl in system.models:
        mdl.compiled = flag
    return system.evaluate(q, s, order)


def _xl(term, qs, frames, i, j):
    from shellfe.wallcontact import _E1, _rot

    us, als = frames[i]
    um, alm = frames[j]
    return term.slave.positions(qs) @ _rot(als - alm).T + (us - um) * _E1


if __name__ == "__main__":
    main()
