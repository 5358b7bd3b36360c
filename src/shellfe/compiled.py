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


if HAVE_NUMBA:
    @numba.njit(cache=True, inline="always")
    def _skew(v, out):  # pragma: no cover
        out[0, 0] = 0.0
        out[0, 1] = -v[2]
        out[0, 2] = v[1]
        out[1, 0] = v[2]
        out[1, 1] = 0.0
        out[1, 2] = -v[0]
        out[2, 0] = -v[1]
        out[2, 1] = v[0]
        out[2, 2] = 0.0

    @numba.njit(cache=True)
    def _shell_energy(Y, Aref, Bref, Cm, Cb, order):  # pragma: no cover
        m = Y.shape[0]
        W = np.zeros(m)
        G = np.zeros((m, 18))
        D = np.zeros((m, 18, 18)) if order >= 2 else np.zeros((1, 18, 18))
        c = np.array([1.0, 1.0, 2.0])
        slots = np.array([9, 15, 12])                   # rows of a_11, a_22, a_12 in Y (Voigt 11, 22, 12)
        a1 = np.empty(3)
        a2 = np.empty(3)
        v = np.empty((3, 3))
        n = np.empty(3)
        eps = np.empty(3)
        kap = np.empty(3)
        S = np.empty(3)
        M = np.empty(3)
        P = np.empty((3, 3))
        sk1 = np.empty((3, 3))
        sk2 = np.empty((3, 3))
        dn1 = np.empty((3, 3))
        dn2 = np.empty((3, 3))
        deps = np.empty((3, 18))
        dkap = np.empty((3, 18))
        Hf = np.empty((3, 3))
        T1 = np.empty((3, 3))
        S1 = np.empty((3, 3))
        S2 = np.empty((3, 3))
        for p in range(m):
            for i in range(3):
                a1[i] = Y[p, 3 + i]
                a2[i] = Y[p, 6 + i]
                for k in range(3):
                    v[k, i] = Y[p, slots[k] + i]
            eps[0] = 0.5 * (a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2] - Aref[p, 0])
            eps[1] = 0.5 * (a2[0] * a2[0] + a2[1] * a2[1] + a2[2] * a2[2] - Aref[p, 1])
            eps[2] = a1[0] * a2[0] + a1[1] * a2[1] + a1[2] * a2[2] - Aref[p, 2]
            n[0] = a1[1] * a2[2] - a1[2] * a2[1]
            n[1] = a1[2] * a2[0] - a1[0] * a2[2]
            n[2] = a1[0] * a2[1] - a1[1] * a2[0]
            j = np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
            for i in range(3):
                n[i] /= j
            for k in range(3):
                kap[k] = c[k] * (n[0] * v[k, 0] + n[1] * v[k, 1] + n[2] * v[k, 2] - Bref[p, k])
            Wp = 0.0
            for a in range(3):
                sa = 0.0
                ma = 0.0
                for b in range(3):
                    sa += Cm[p, a, b] * eps[b]
                    ma += Cb[p, a, b] * kap[b]
                S[a] = sa
                M[a] = ma
                Wp += 0.5 * (eps[a] * sa + kap[a] * ma)
            W[p] = Wp
            if order == 0:
                continue
            deps[:, :] = 0.0
            for i in range(3):
                deps[0, 3 + i] = a1[i]
                deps[1, 6 + i] = a2[i]
                deps[2, 3 + i] = a2[i]
                deps[2, 6 + i] = a1[i]
            for i in range(3):
                for k in range(3):
                    P[i, k] = ((1.0 if i == k else 0.0) - n[i] * n[k]) / j
            _skew(a2, sk2)
            _skew(a1, sk1)
            for i in range(3):
                for k in range(3):
                    s1 = 0.0
                    s2 = 0.0
                    for l in range(3):
                        s1 += P[i, l] * sk2[l, k]
                        s2 += P[i, l] * sk1[l, k]
                    dn1[i, k] = -s1
                    dn2[i, k] = s2
            dkap[:, :] = 0.0
            for k in range(3):
                for col in range(3):
                    t1 = 0.0
                    t2 = 0.0
                    for i in range(3):
                        t1 += v[k, i] * dn1[i, col]
                        t2 += v[k, i] * dn2[i, col]
                    dkap[k, 3 + col] = c[k] * t1
                    dkap[k, 6 + col] = c[k] * t2
                    dkap[k, slots[k] + col] = c[k] * n[col]
            for col in range(18):
                acc = 0.0
                for k in range(3):
                    acc += deps[k, col] * S[k] + dkap[k, col] * M[k]
                G[p, col] = acc
            if order < 2:
                continue
            Dp = D[p]
            # deps^T Cm deps + dkap^T Cb dkap (deps has nonzeros in columns 3..8 only)
            for a in range(3):
                for b in range(3):
                    cm = Cm[p, a, b]
                    cb = Cb[p, a, b]
                    for r in range(3, 18):
                        er = deps[a, r] * cm
                        kr = dkap[a, r] * cb
                        if er == 0.0 and kr == 0.0:
                            continue
                        for col in range(3, 18):
                            Dp[r, col] += er * deps[b, col] + kr * dkap[b, col]
            for i in range(3):
                Dp[3 + i, 3 + i] += S[0]
                Dp[6 + i, 6 + i] += S[1]
                Dp[3 + i, 6 + i] += S[2]
                Dp[6 + i, 3 + i] += S[2]
            wk0, wk1, wk2 = M[0] * c[0], M[1] * c[1], M[2] * c[2]
            veff0 = wk0 * v[0, 0] + wk1 * v[1, 0] + wk2 * v[2, 0]
            veff1 = wk0 * v[0, 1] + wk1 * v[1, 1] + wk2 * v[2, 1]
            veff2 = wk0 * v[0, 2] + wk1 * v[1, 2] + wk2 * v[2, 2]
            veff = np.array([veff0, veff1, veff2])
            nve = n[0] * veff0 + n[1] * veff1 + n[2] * veff2
            jj = j * j
            for i in range(3):
                for k in range(3):
                    Hf[i, k] = (-veff[i] * n[k] - n[i] * veff[k] - (nve if i == k else 0.0)
                                + 3.0 * nve * n[i] * n[k]) / jj
            g0 = P[0, 0] * veff0 + P[0, 1] * veff1 + P[0, 2] * veff2
            g1 = P[1, 0] * veff0 + P[1, 1] * veff1 + P[1, 2] * veff2
            g2 = P[2, 0] * veff0 + P[2, 1] * veff1 + P[2, 2] * veff2
            for i in range(3):
                for k in range(3):
                    S1[i, k] = -sk2[i, k]
                    S2[i, k] = sk1[i, k]
            # S1^T Hf S1, S2^T Hf S2, S1^T Hf S2
            for blk in range(3):
                L = S1 if blk != 1 else S2
                R = S1 if blk == 0 else S2
                for i in range(3):
                    for k in range(3):
                        acc = 0.0
                        for l in range(3):
                            acc += Hf[i, l] * R[l, k]
                        T1[i, k] = acc
                for i in range(3):
                    for k in range(3):
                        acc = 0.0
                        for l in range(3):
                            acc += L[l, i] * T1[l, k]
                        if blk == 0:
                            Dp[3 + i, 3 + k] += acc
                        elif blk == 1:
                            Dp[6 + i, 6 + k] += acc
                        else:
                            Dp[3 + i, 6 + k] += acc
                            Dp[6 + k, 3 + i] += acc
            # - skew(g) in D12 and its transpose
            Dp[3 + 0, 6 + 1] += g2
            Dp[3 + 0, 6 + 2] -= g1
            Dp[3 + 1, 6 + 0] -= g2
            Dp[3 + 1, 6 + 2] += g0
            Dp[3 + 2, 6 + 0] += g1
            Dp[3 + 2, 6 + 1] -= g0
            Dp[6 + 1, 3 + 0] += g2
            Dp[6 + 2, 3 + 0] -= g1
            Dp[6 + 0, 3 + 1] -= g2
            Dp[6 + 2, 3 + 1] += g0
            Dp[6 + 0, 3 + 2] += g1
            Dp[6 + 1, 3 + 2] -= g0
            for k in range(3):
                wk = M[k] * c[k]
                sl = slots[k]
                for i in range(3):
                    for col in range(3):
                        b1 = wk * dn1[col, i]          # (dn1^T)[i, col]
                        b2 = wk * dn2[col, i]
                        Dp[3 + i, sl + col] += b1
                        Dp[sl + col, 3 + i] += b1
                        Dp[6 + i, sl + col] += b2
                        Dp[sl + col, 6 + i] += b2
        return W, G, D


def shell_energy(Y, Aref, Bref, Cm, Cb, order):
    """Compiled :func:`shellfe.kernel.shell_energy` (same arguments and results)."""
    f = np.ascontiguousarray
    W, G, D = _shell_energy(f(Y, dtype=float), f(Aref, dtype=float), f(Bref, dtype=float), f(Cm, dtype=float),
                            f(Cb, dtype=float), int(order))
    return W, (G if order >= 1 else None), (D if order >= 2 else None)


if HAVE_NUMBA:
    @numba.njit(cache=True)
    def _contact_blocks(Hz, N0s, RT, es, N, T, dT, ddT, em, pidx, Kss, Kmm, Ksm):  # pragma: no cover
        m = Hz.shape[0]
        nls = N0s.shape[1]
        nlm = N.shape[2]
        # nonzero 3x3 blocks F[c, d] of the master's kinematic operator (rows c: x, a1, a2, a11, a12, a22;
        # basis rows d: N, N1, N2, N11, N12, N22): (c, d, which matrix, factor); matrices 0: T, 1: dT1, 2: dT2,
        # 3: ddT11, 4: ddT12, 5: ddT22
        bc = np.array([0, 1, 1, 2, 2, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5])
        bd = np.array([0, 0, 1, 0, 2, 0, 1, 3, 0, 1, 2, 4, 0, 2, 5])
        bm = np.array([0, 1, 0, 2, 0, 3, 1, 0, 4, 2, 1, 0, 5, 2, 0])
        bf = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0])
        Mats = np.empty((6, 3, 3))
        HF = np.empty((18, 18))        # Hmm F: rows (c', x), cols (d, l)
        Hp = np.empty((18, 18))        # F^T Hmm F: rows (d, k), cols (e, l)
        HsF = np.empty((3, 18))
        E = np.empty((3, 18))          # RT^T Hsm F
        Css = np.empty((3, 3))
        V = np.empty((nlm, 3, 3))
        U = np.empty((nlm, 3, 18))
        for p in range(m):
            for a in range(3):
                for b in range(3):
                    Mats[0, a, b] = T[p, a, b]
                    Mats[1, a, b] = dT[p, 0, a, b]
                    Mats[2, a, b] = dT[p, 1, a, b]
                    Mats[3, a, b] = ddT[p, 0, a, b]
                    Mats[4, a, b] = ddT[p, 1, a, b]
                    Mats[5, a, b] = ddT[p, 2, a, b]
            # HF = Hmm F  (Hmm = Hz[3:, 3:])
            HF[:, :] = 0.0
            HsF[:, :] = 0.0
            for blk in range(15):
                c, d, mi, fac = bc[blk], bd[blk], bm[blk], bf[blk]
                for r in range(18):
                    for y in range(3):
                        h = Hz[p, 3 + r, 3 + 3 * c + y] * fac
                        if h == 0.0:
                            continue
                        for l in range(3):
                            HF[r, 3 * d + l] += h * Mats[mi, y, l]
                for r in range(3):
                    for y in range(3):
                        h = Hz[p, r, 3 + 3 * c + y] * fac
                        for l in range(3):
                            HsF[r, 3 * d + l] += h * Mats[mi, y, l]
            # Hp = F^T HF
            Hp[:, :] = 0.0
            for blk in range(15):
                c, d, mi, fac = bc[blk], bd[blk], bm[blk], bf[blk]
                for k in range(3):
                    for x in range(3):
                        f = Mats[mi, x, k] * fac
                        if f == 0.0:
                            continue
                        for col in range(18):
                            Hp[3 * d + k, col] += f * HF[3 * c + x, col]
            # E = RT^T HsF ; Css = RT^T Hss RT
            for k in range(3):
                for col in range(18):
                    acc = 0.0
                    for x in range(3):
                        acc += RT[p, x, k] * HsF[x, col]
                    E[k, col] = acc
                for l in range(3):
                    acc = 0.0
                    for x in range(3):
                        for y in range(3):
                            acc += RT[p, x, k] * Hz[p, x, y] * RT[p, y, l]
                    Css[k, l] = acc
            # slave-slave
            Ks = Kss[es[p]]
            for I in range(nls):
                nI = N0s[p, I]
                if nI == 0.0:
                    continue
                for J in range(nls):
                    nIJ = nI * N0s[p, J]
                    for k in range(3):
                        for l in range(3):
                            Ks[3 * I + k, 3 * J + l] += nIJ * Css[k, l]
            # slave-master: V[J, k, l] = sum_d N_d(J) E[k, (d, l)]
            for J in range(nlm):
                for k in range(3):
                    for l in range(3):
                        acc = 0.0
                        for d in range(6):
                            acc += N[p, d, J] * E[k, 3 * d + l]
                        V[J, k, l] = acc
            Kc = Ksm[pidx[p]]
            for I in range(nls):
                nI = N0s[p, I]
                if nI == 0.0:
                    continue
                for k in range(3):
                    for J in range(nlm):
                        for l in range(3):
                            Kc[3 * I + k, 3 * J + l] += nI * V[J, k, l]
            # master-master: U[I, k, (e, l)] = sum_d N_d(I) Hp[(d, k), (e, l)]; K += sum_e U[I, k, e, l] N_e(J)
            for I in range(nlm):
                for k in range(3):
                    for col in range(18):
                        acc = 0.0
                        for d in range(6):
                            acc += N[p, d, I] * Hp[3 * d + k, col]
                        U[I, k, col] = acc
            Km = Kmm[em[p]]
            for I in range(nlm):
                for k in range(3):
                    for J in range(nlm):
                        for l in range(3):
                            acc = 0.0
                            for e in range(6):
                                acc += U[I, k, 3 * e + l] * N[p, e, J]
                            Km[3 * I + k, 3 * J + l] += acc


def contact_blocks(Hz, N0s, RT, es, N, T, dT, ddT, em, pidx, Kss, Kmm, Ksm) -> None:
    """Add the contact tangent ``W^T Hz W`` of points to the slave element blocks ``Kss``, master element
    blocks ``Kmm`` and slave-master pair blocks ``Ksm`` (in place), with ``W`` the slave operator
    ``N0s (x) RT`` (RT = rotation to the master frame times the slave frame) and the master's kinematic
    operator built from its basis rows ``N`` and frame derivatives (see :func:`shellfe.kernel.kinematic_operator`)."""
    f = np.ascontiguousarray
    _contact_blocks(f(Hz), f(N0s), f(RT), f(es, dtype=np.int64), f(N), f(T), f(dT), f(ddT), f(em, dtype=np.int64),
                    f(pidx, dtype=np.int64), Kss, Kmm, Ksm)
