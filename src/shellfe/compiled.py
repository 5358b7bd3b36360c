"""Compiled point kernels (numba), with the NumPy implementations as the reference.

numba compiles plain loops over quadrature points to machine code, so a kernel reads like the
per-point formula and costs about what its arithmetic costs; the NumPy versions do the same work
as stacks of small array operations, whose per-call overhead dominates at the few thousand points
of a coarse wall (see ``docs/performance.md`` for the measured choice against JAX). numba is
optional: without it (or with ``SHELLFE_COMPILED=0``) every caller takes the NumPy path, and the
tests check that both agree to 1e-12.
"""
from __future__ import annotations

import os

import numpy as np

try:
    if os.environ.get("SHELLFE_COMPILED", "1") == "0":
        raise ImportError("disabled by SHELLFE_COMPILED=0")
    import numba
    HAVE_NUMBA = True
except ImportError:          # pragma: no cover - exercised where numba is absent
    numba = None
    HAVE_NUMBA = False


def enabled() -> bool:
    """Whether the compiled kernels are used."""
    return HAVE_NUMBA


if HAVE_NUMBA:
    @numba.njit(cache=True, fastmath=False)
    def _radial_hessian(J, eta, geta, a1, a2, aab, xl, xm, Ainv, QD, s, dPsi, d2Psi, w, full):  # pragma: no cover
        m = J.shape[0]
        H = np.zeros((m, 21, 21))
        e1 = np.array([1.0, 0.0, 0.0])
        aabi = np.array([[0, 1], [1, 2]])
        for p in range(m):
            Hp = H[p]
            # law part J^T Psi_gg J
            for c in range(3):
                for d in range(3):
                    dd = d2Psi[p, c, d]
                    if dd == 0.0:
                        continue
                    for i in range(21):
                        jci = J[p, c, i] * dd
                        if jci == 0.0:
                            continue
                        for j in range(21):
                            Hp[i, j] += jci * J[p, d, j]
            if full:
                rs = np.sqrt(xl[p, 1] ** 2 + xl[p, 2] ** 2)
                rm = np.sqrt(xm[p, 1] ** 2 + xm[p, 2] ** 2)
                hs = np.array([0.0, xl[p, 1] / rs, xl[p, 2] / rs])
                hm = np.array([0.0, xm[p, 1] / rm, xm[p, 2] / rm])
                Pis = np.zeros((3, 3))
                Pim = np.zeros((3, 3))
                for i in range(1, 3):
                    Pis[i, i] = 1.0
                    Pim[i, i] = 1.0
                for i in range(3):
                    for j in range(3):
                        Pis[i, j] = (Pis[i, j] - hs[i] * hs[j]) / rs
                        Pim[i, j] = (Pim[i, j] - hm[i] * hm[j]) / rm
                av = (a1[p], a2[p])
                cvec = np.array([0.0, -xl[p, 2], xl[p, 1]])          # e1 x x_l
                G2 = np.zeros((21, 21))
                for i in range(3):
                    for j in range(3):
                        G2[i, j] += s * Pis[i, j]
                        G2[3 + i, 3 + j] -= s * Pim[i, j]
                for b in range(2):
                    ab = av[b]
                    gze = np.zeros(21)
                    for i in range(3):
                        acc = 0.0
                        for j in range(3):
                            acc += Pim[i, j] * ab[j]
                        gze[3 + i] = -s * acc
                        gze[6 + 3 * b + i] = -s * hm[i]
                    for i in range(21):
                        for j in range(21):
                            G2[i, j] += gze[i] * eta[p, b, j] + eta[p, b, i] * gze[j]
                    for cc in range(2):
                        ac = av[cc]
                        k = aabi[b, cc]
                        gee = 0.0
                        for i in range(3):
                            for j in range(3):
                                gee += ab[i] * Pim[i, j] * ac[j]
                            gee += hm[i] * aab[p, k, i]
                        gee *= -s
                        for i in range(21):
                            ei = gee * eta[p, b, i]
                            for j in range(21):
                                G2[i, j] += ei * eta[p, cc, j]
                d0 = dPsi[p, 0]
                for i in range(21):
                    for j in range(21):
                        Hp[i, j] += d0 * G2[i, j]
                # projection: mu = -A^-T (Psi_n g_eta + QD^T Psi_c)
                nu = np.zeros(2)
                for a in range(2):
                    nu[a] = d0 * geta[p, a] + dPsi[p, 1] * QD[0, a] + dPsi[p, 2] * QD[1, a]
                mu0 = -(Ainv[p, 0, 0] * nu[0] + Ainv[p, 1, 0] * nu[1])
                mu1 = -(Ainv[p, 0, 1] * nu[0] + Ainv[p, 1, 1] * nu[1])
                for b in range(2):
                    ab = av[b]
                    for cc in range(2):
                        k = aabi[b, cc]
                        ree = mu0 * aab[p, k, 0] + mu1 * (cvec[0] * aab[p, k, 0] + cvec[1] * aab[p, k, 1]
                                                          + cvec[2] * aab[p, k, 2])
                        for i in range(21):
                            ei = ree * eta[p, b, i]
                            for j in range(21):
                                Hp[i, j] += ei * eta[p, cc, j]
                    rho = np.zeros(21)
                    for i in range(3):
                        rho[6 + 3 * b + i] = mu0 * e1[i] + mu1 * cvec[i]
                    # a_b x e1 = (0, a_b[2], -a_b[1])
                    rho[1] = mu1 * ab[2]
                    rho[2] = -mu1 * ab[1]
                    for i in range(21):
                        for j in range(21):
                            Hp[i, j] += rho[i] * eta[p, b, j] + eta[p, b, i] * rho[j]
                # r_zz: mu_1 (e1 x x_m) . x_l terms: E v = e1 x v, E = [[0,0,0],[0,0,-1],[0,1,0]]
                Hp[0 + 1, 3 + 2] += mu1 * 1.0        # (E^T)[1,2] = E[2,1] = 1
                Hp[0 + 2, 3 + 1] += -mu1 * 1.0       # (E^T)[2,1] = E[1,2] = -1
                Hp[3 + 1, 0 + 2] += -mu1 * 1.0       # E[1,2]
                Hp[3 + 2, 0 + 1] += mu1 * 1.0        # E[2,1]
            for i in range(21):
                for j in range(21):
                    Hp[i, j] *= w[p]
        return H


def radial_hessian(J, eta, geta, a1, a2, aab, xl, xm, Ainv, QD, s, dPsi, d2Psi, w, full):
    """Compiled ``w d2Psi(g(z))/dz2`` (m,21,21) of :class:`shellfe.wallcontact._RadialKinematics`."""
    f = np.ascontiguousarray
    return _radial_hessian(f(J), f(eta), f(geta), f(a1), f(a2), f(aab), f(xl), f(xm), f(Ainv), f(QD, dtype=float),
                           float(s), f(dPsi), f(d2Psi), f(w), bool(full))
