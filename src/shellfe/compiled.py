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
    @numba.njit(cache=True)
    def _radial_hessian(J, eta, geta, a1, a2, aab, xl, xm, Ainv, QD, s, dPsi, d2Psi, w, full):  # pragma: no cover
        # H = J^T Psi_gg J + Psi_n G2 + R2 (see _RadialKinematics._hessian_numpy), gathered as
        # H_ij = sum_c J_ci M_cj + sum_b (eta_bi u_bj + t_bi eta_bj) + sparse blocks, with M = Psi_gg J,
        # t_b = Psi_n g_ze,b + rho_b and u_b = t_b + sum_c Q_bc eta_c, Q_bc = Psi_n g_ee,bc + r_ee,bc.
        m = J.shape[0]
        H = np.zeros((m, 21, 21))
        aabi = np.array([[0, 1], [1, 2]])
        M = np.empty((3, 21))
        t = np.zeros((2, 21))
        u = np.zeros((2, 21))
        Q = np.zeros((2, 2))
        Pis = np.zeros((3, 3))
        Pim = np.zeros((3, 3))
        hs = np.zeros(3)
        hm = np.zeros(3)
        cvec = np.zeros(3)
        av = np.zeros((2, 3))
        for p in range(m):
            for c in range(3):
                for j in range(21):
                    acc = 0.0
                    for d in range(3):
                        acc += d2Psi[p, c, d] * J[p, d, j]
                    M[c, j] = acc
            t[:, :] = 0.0
            Q[:, :] = 0.0
            d0 = dPsi[p, 0]
            mu1 = 0.0
            if full:
                rs = np.sqrt(xl[p, 1] ** 2 + xl[p, 2] ** 2)
                rm = np.sqrt(xm[p, 1] ** 2 + xm[p, 2] ** 2)
                hs[0] = 0.0
                hs[1] = xl[p, 1] / rs
                hs[2] = xl[p, 2] / rs
                hm[0] = 0.0
                hm[1] = xm[p, 1] / rm
                hm[2] = xm[p, 2] / rm
                for i in range(3):
                    for j in range(3):
                        diag = 1.0 if (i == j and i > 0) else 0.0
                        Pis[i, j] = (diag - hs[i] * hs[j]) / rs
                        Pim[i, j] = (diag - hm[i] * hm[j]) / rm
                for i in range(3):
                    av[0, i] = a1[p, i]
                    av[1, i] = a2[p, i]
                cvec[0] = 0.0
                cvec[1] = -xl[p, 2]
                cvec[2] = xl[p, 1]
                nu0 = d0 * geta[p, 0] + dPsi[p, 1] * QD[0, 0] + dPsi[p, 2] * QD[1, 0]
                nu1 = d0 * geta[p, 1] + dPsi[p, 1] * QD[0, 1] + dPsi[p, 2] * QD[1, 1]
                mu0 = -(Ainv[p, 0, 0] * nu0 + Ainv[p, 1, 0] * nu1)
                mu1 = -(Ainv[p, 0, 1] * nu0 + Ainv[p, 1, 1] * nu1)
                for b in range(2):
                    for i in range(3):
                        acc = 0.0
                        for j in range(3):
                            acc += Pim[i, j] * av[b, j]
                        t[b, 3 + i] = -s * d0 * acc                       # Psi_n g_ze (x_m part)
                        t[b, 6 + 3 * b + i] = -s * d0 * hm[i] + mu0 * (1.0 if i == 0 else 0.0) + mu1 * cvec[i]
                    t[b, 1] += mu1 * av[b, 2]                             # rho (x_l part): mu1 a_b x e1
                    t[b, 2] += -mu1 * av[b, 1]
                    for cc in range(2):
                        k = aabi[b, cc]
                        gee = 0.0
                        for i in range(3):
                            for j in range(3):
                                gee += av[b, i] * Pim[i, j] * av[cc, j]
                            gee += hm[i] * aab[p, k, i]
                        ree = mu0 * aab[p, k, 0] + mu1 * (cvec[0] * aab[p, k, 0] + cvec[1] * aab[p, k, 1]
                                                          + cvec[2] * aab[p, k, 2])
                        Q[b, cc] = -s * d0 * gee + ree
            for b in range(2):
                for j in range(21):
                    u[b, j] = t[b, j] + Q[b, 0] * eta[p, 0, j] + Q[b, 1] * eta[p, 1, j]
            wp = w[p]
            Hp = H[p]
            for i in range(21):
                j0, j1, j2 = J[p, 0, i], J[p, 1, i], J[p, 2, i]
                e0, e1_, t0, t1 = eta[p, 0, i], eta[p, 1, i], t[0, i], t[1, i]
                for j in range(21):
                    Hp[i, j] = wp * (j0 * M[0, j] + j1 * M[1, j] + j2 * M[2, j]
                                     + e0 * u[0, j] + e1_ * u[1, j] + t0 * eta[p, 0, j] + t1 * eta[p, 1, j])
            if full:
                for i in range(3):
                    for j in range(3):
                        Hp[i, j] += wp * s * d0 * Pis[i, j]
                        Hp[3 + i, 3 + j] -= wp * s * d0 * Pim[i, j]
                # r_zz: mu_1 (e1 x x_l) . x_m
                Hp[1, 5] += wp * mu1
                Hp[2, 4] -= wp * mu1
                Hp[4, 2] -= wp * mu1
                Hp[5, 1] += wp * mu1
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


#: nonzero 3x3 blocks F[c, d] of the kinematic operator (rows c: x, a1, a2, a11, a12, a22; basis rows
#: d: N, N1, N2, N11, N12, N22; see shellfe.kernel.kinematic_operator): row c, basis row d, frame matrix
#: (0: T, 1: dT1, 2: dT2, 3: ddT11, 4: ddT12, 5: ddT22) and factor
_BC = np.array([0, 1, 1, 2, 2, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5])
_BD = np.array([0, 0, 1, 0, 2, 0, 1, 3, 0, 1, 2, 4, 0, 2, 5])
_BM = np.array([0, 1, 0, 2, 0, 3, 1, 0, 4, 2, 1, 0, 5, 2, 0])
_BF = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0])


if HAVE_NUMBA:
    @numba.njit(cache=True, inline="always")
    def _frame_mats(T, dT, ddT, p, Mats):  # pragma: no cover
        """The six frame matrices of point p: T, T_,1, T_,2, T_,11, T_,12, T_,22."""
        for a in range(3):
            for b in range(3):
                Mats[0, a, b] = T[p, a, b]
                Mats[1, a, b] = dT[p, 0, a, b]
                Mats[2, a, b] = dT[p, 1, a, b]
                Mats[3, a, b] = ddT[p, 0, a, b]
                Mats[4, a, b] = ddT[p, 1, a, b]
                Mats[5, a, b] = ddT[p, 2, a, b]

    @numba.njit(cache=True, inline="always")
    def _frame_project(H, p, off, Mats, HF, Hp):  # pragma: no cover
        """Hp = F^T H F for the 18 x 18 block of H[p] at (off, off): rows (c, x) -> (d, k)."""
        HF[:, :] = 0.0
        for blk in range(15):
            c, d, mi, fac = _BC[blk], _BD[blk], _BM[blk], _BF[blk]
            for r in range(18):
                for y in range(3):
                    h = H[p, off + r, off + 3 * c + y] * fac
                    if h == 0.0:
                        continue
                    for l in range(3):
                        HF[r, 3 * d + l] += h * Mats[mi, y, l]
        Hp[:, :] = 0.0
        for blk in range(15):
            c, d, mi, fac = _BC[blk], _BD[blk], _BM[blk], _BF[blk]
            for k in range(3):
                for x in range(3):
                    f = Mats[mi, x, k] * fac
                    if f == 0.0:
                        continue
                    for col in range(18):
                        Hp[3 * d + k, col] += f * HF[3 * c + x, col]

    @numba.njit(cache=True, inline="always")
    def _basis_add(Hp, N, p, nl, U, K):  # pragma: no cover
        """K[(I,k),(J,l)] += sum_{d,e} N_d(I) Hp[(d,k),(e,l)] N_e(J) at point p."""
        for I in range(nl):
            for k in range(3):
                for col in range(18):
                    acc = 0.0
                    for d in range(6):
                        acc += N[p, d, I] * Hp[3 * d + k, col]
                    U[I, k, col] = acc
        for I in range(nl):
            for k in range(3):
                for J in range(nl):
                    for l in range(3):
                        acc = 0.0
                        for e in range(6):
                            acc += U[I, k, 3 * e + l] * N[p, e, J]
                        K[3 * I + k, 3 * J + l] += acc


if HAVE_NUMBA:
    @numba.njit(cache=True)
    def _contact_blocks(Hz, N0s, RT, es, N, T, dT, ddT, em, pidx, Kss, Kmm, Ksm):  # pragma: no cover
        m = Hz.shape[0]
        nls = N0s.shape[1]
        nlm = N.shape[2]
        Mats = np.empty((6, 3, 3))
        HF = np.empty((18, 18))        # Hmm F: rows (c', x), cols (d, l)
        Hp = np.empty((18, 18))        # F^T Hmm F: rows (d, k), cols (e, l)
        HsF = np.empty((3, 18))
        E = np.empty((3, 18))          # RT^T Hsm F
        Css = np.empty((3, 3))
        V = np.empty((nlm, 3, 3))
        U = np.empty((nlm, 3, 18))
        for p in range(m):
            _frame_mats(T, dT, ddT, p, Mats)
            _frame_project(Hz, p, 3, Mats, HF, Hp)          # the master block Hz[3:, 3:]
            HsF[:, :] = 0.0                                 # Hsm F, Hsm = Hz[0:3, 3:]
            for blk in range(15):
                c, d, mi, fac = _BC[blk], _BD[blk], _BM[blk], _BF[blk]
                for r in range(3):
                    for y in range(3):
                        h = Hz[p, r, 3 + 3 * c + y] * fac
                        for l in range(3):
                            HsF[r, 3 * d + l] += h * Mats[mi, y, l]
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
            # master-master: sum_{d,e} N_d(I) Hp[(d, k), (e, l)] N_e(J)
            _basis_add(Hp, N, p, nlm, U, Kmm[em[p]])


def contact_blocks(Hz, N0s, RT, es, N, T, dT, ddT, em, pidx, Kss, Kmm, Ksm) -> None:
    """Add the contact tangent ``W^T Hz W`` of points to the slave element blocks ``Kss``, master element
    blocks ``Kmm`` and slave-master pair blocks ``Ksm`` (in place), with ``W`` the slave operator
    ``N0s (x) RT`` (RT = rotation to the master frame times the slave frame) and the master's kinematic
    operator built from its basis rows ``N`` and frame derivatives (see :func:`shellfe.kernel.kinematic_operator`)."""
    f = np.ascontiguousarray
    _contact_blocks(f(Hz), f(N0s), f(RT), f(es, dtype=np.int64), f(N), f(T), f(dT), f(ddT), f(em, dtype=np.int64),
                    f(pidx, dtype=np.int64), Kss, Kmm, Ksm)


if HAVE_NUMBA:
    @numba.njit(cache=True)
    def _kl_blocks(D, N, T, dT, ddT, el, Ke):  # pragma: no cover
        m = D.shape[0]
        nl = N.shape[2]
        Mats = np.empty((6, 3, 3))
        HF = np.empty((18, 18))
        Hp = np.empty((18, 18))
        U = np.empty((nl, 3, 18))
        for p in range(m):
            _frame_mats(T, dT, ddT, p, Mats)
            _frame_project(D, p, 0, Mats, HF, Hp)
            _basis_add(Hp, N, p, nl, U, Ke[el[p]])


def kl_blocks(D, N, T, dT, ddT, el, Ke) -> None:
    """Add ``B^T D B`` of points (D (m,18,18), weights included) to the element blocks ``Ke[el]`` in place,
    with ``B`` the kinematic operator of :func:`shellfe.kernel.kinematic_operator` built from the basis rows
    ``N`` (m,6,nloc) and the frame derivatives, without forming ``B``."""
    f = np.ascontiguousarray
    _kl_blocks(f(D), f(N), f(T), f(dT), f(ddT), f(el, dtype=np.int64), Ke)


if HAVE_NUMBA:
    @numba.njit(cache=True)
    def _surface_jet(N, U, X, dX, ddX, T, dT, ddT):  # pragma: no cover
        m, _, nl = N.shape
        out = np.empty((m, 6, 3))          # x, a1, a2, a11, a12, a22
        J = np.empty((6, 3))
        for p in range(m):
            for d in range(6):
                for k in range(3):
                    acc = 0.0
                    for I in range(nl):
                        acc += N[p, d, I] * U[p, I, k]
                    J[d, k] = acc
            _frame_jet(J, X, dX, ddX, T, dT, ddT, p, out)
        return out

    @numba.njit(cache=True)
    def _frame_jet(J, X, dX, ddX, T, dT, ddT, p, out):  # pragma: no cover
        # out[p] = (x, a_1, a_2, a_11, a_12, a_22) of x = X + T u from the frame components' jet J (6,3) at point p
        for x in range(3):
            t0 = 0.0
            a1 = 0.0
            a2 = 0.0
            a11 = 0.0
            a12 = 0.0
            a22 = 0.0
            for k in range(3):
                t0 += T[p, x, k] * J[0, k]
                a1 += dT[p, 0, x, k] * J[0, k] + T[p, x, k] * J[1, k]
                a2 += dT[p, 1, x, k] * J[0, k] + T[p, x, k] * J[2, k]
                a11 += ddT[p, 0, x, k] * J[0, k] + 2.0 * dT[p, 0, x, k] * J[1, k] + T[p, x, k] * J[3, k]
                a12 += (ddT[p, 1, x, k] * J[0, k] + dT[p, 0, x, k] * J[2, k] + dT[p, 1, x, k] * J[1, k]
                        + T[p, x, k] * J[4, k])
                a22 += ddT[p, 2, x, k] * J[0, k] + 2.0 * dT[p, 1, x, k] * J[2, k] + T[p, x, k] * J[5, k]
            out[p, 0, x] = X[p, x] + t0
            out[p, 1, x] = dX[p, 0, x] + a1
            out[p, 2, x] = dX[p, 1, x] + a2
            out[p, 3, x] = ddX[p, 0, x] + a11
            out[p, 4, x] = ddX[p, 1, x] + a12
            out[p, 5, x] = ddX[p, 2, x] + a22

    @numba.njit(cache=True)
    def _contact_gradient(gxs, N0s, Ts, edofs, nq, wd, N, T, dT, mdofs, fs, fm):  # pragma: no cover
        m = gxs.shape[0]
        nls = N0s.shape[1]
        nlm = N.shape[2]
        for p in range(m):
            # slave: d x_own / d q = N0 T_s; gxs = (w dPsi/dx_l) Rb (own frame)
            for k in range(3):
                gk = gxs[p, 0] * Ts[p, 0, k] + gxs[p, 1] * Ts[p, 1, k] + gxs[p, 2] * Ts[p, 2, k]
                for I in range(nls):
                    fs[edofs[p // nq, 3 * I + k]] += N0s[p, I] * gk
            # master: rows (x, a1, a2) of its kinematic operator
            for k in range(3):
                c0 = 0.0
                c1 = 0.0
                c2 = 0.0
                for x in range(3):
                    c0 += wd[p, 3 + x] * T[p, x, k] + wd[p, 6 + x] * dT[p, 0, x, k] + wd[p, 9 + x] * dT[p, 1, x, k]
                    c1 += wd[p, 6 + x] * T[p, x, k]
                    c2 += wd[p, 9 + x] * T[p, x, k]
                for J in range(nlm):
                    fm[mdofs[p, 3 * J + k]] += N[p, 0, J] * c0 + N[p, 1, J] * c1 + N[p, 2, J] * c2


def surface_jet(N, U, X, dX, ddX, T, dT, ddT) -> np.ndarray:
    """(m, 6, 3): x, a_1, a_2, a_11, a_12, a_22 of ``x = X + T N U`` (basis rows N (m,6,nloc), frame
    components U (m,nloc,3) of the points' control points)."""
    f = np.ascontiguousarray
    return _surface_jet(f(N), f(U, dtype=float), f(X), f(dX), f(ddX), f(T), f(dT), f(ddT))


def contact_gradient(gxs, N0s, Ts, edofs, nq, wd, N, T, dT, mdofs, fs, fm) -> None:
    """Scatter the contact gradient of points into the slave (``fs``) and master (``fm``) dof vectors; the
    slave's dofs are its element dofs ``edofs`` of point ``p``'s element ``p // nq``."""
    f = np.ascontiguousarray
    _contact_gradient(f(gxs), f(N0s), f(Ts), f(edofs, dtype=np.int64), int(nq), f(wd), f(N), f(T), f(dT),
                      f(mdofs, dtype=np.int64), fs, fm)


if HAVE_NUMBA:
    @numba.njit(cache=True)
    def _basis_derivatives(knots, p, span, u, nd):  # pragma: no cover
        n = u.shape[0]
        ders = np.zeros((nd + 1, p + 1, n))
        out = np.zeros((nd + 1, p + 1))
        ndu = np.zeros((p + 1, p + 1))
        left = np.zeros(p + 1)
        right = np.zeros(p + 1)
        a = np.zeros((2, nd + 1))
        for q in range(n):
            _ders_point(knots, p, span[q], u[q], nd, out, ndu, left, right, a)
            ders[:, :, q] = out
        return ders


def basis_derivatives(knots, p, span, u, nd) -> np.ndarray:
    """Compiled :func:`shellfe.bspline.basis_derivatives` (same arguments and result)."""
    return _basis_derivatives(np.ascontiguousarray(knots, dtype=float), int(p),
                              np.ascontiguousarray(span, dtype=np.int64), np.ascontiguousarray(u, dtype=float), int(nd))


if HAVE_NUMBA:
    @numba.njit(cache=True)
    def _kl_forces(G, N, T, dT, ddT, pdofs, f):  # pragma: no cover
        m = G.shape[0]
        nl = N.shape[2]
        Mats = np.empty((6, 3, 3))
        Gp = np.empty(18)
        for p in range(m):
            _frame_mats(T, dT, ddT, p, Mats)
            Gp[:] = 0.0                                    # F^T G
            for blk in range(15):
                c, d, mi, fac = _BC[blk], _BD[blk], _BM[blk], _BF[blk]
                for k in range(3):
                    acc = 0.0
                    for x in range(3):
                        acc += Mats[mi, x, k] * G[p, 3 * c + x]
                    Gp[3 * d + k] += fac * acc
            for I in range(nl):
                for k in range(3):
                    acc = 0.0
                    for d in range(6):
                        acc += N[p, d, I] * Gp[3 * d + k]
                    f[pdofs[p, 3 * I + k]] += acc


def kl_forces(G, N, T, dT, ddT, pdofs, f) -> None:
    """Add ``B^T G`` of points (G (m,18), weights included) to the dof vector ``f`` at the points' element dofs
    ``pdofs`` (m, nloc*3), without forming ``B`` (see :func:`kl_blocks`)."""
    c = np.ascontiguousarray
    _kl_forces(c(G), c(N), c(T), c(dT), c(ddT), c(pdofs, dtype=np.int64), f)


# -- radial projection onto a deformed cylindrical wall, in one pass ----------------------------------
#: status codes of :func:`radial_projection`
PROJ_OK, PROJ_OFF_END, PROJ_NONFINITE, PROJ_NO_CONVERGENCE, PROJ_FAR_SIDE = 0, 1, 2, 3, 4

if HAVE_NUMBA:
    @numba.njit(cache=True)
    def _ders_point(knots, p, span, x, nd, out, ndu, left, right, a):  # pragma: no cover
        # out (nd+1, p+1): the nonzero B-splines at x and their derivatives up to nd (Piegl & Tiller, Algorithm A2.3)
        ndu[0, 0] = 1.0
        for j in range(1, p + 1):
            left[j] = x - knots[span + 1 - j]
            right[j] = knots[span + j] - x
            saved = 0.0
            for r in range(j):
                ndu[j, r] = right[r + 1] + left[j - r]
                temp = ndu[r, j - 1] / ndu[j, r]
                ndu[r, j] = saved + right[r + 1] * temp
                saved = left[j - r] * temp
            ndu[j, j] = saved
        for k in range(nd + 1):
            for j in range(p + 1):
                out[k, j] = 0.0
        for j in range(p + 1):
            out[0, j] = ndu[j, p]
        for r in range(p + 1):
            a[:, :] = 0.0
            a[0, 0] = 1.0
            s1, s2 = 0, 1
            for k in range(1, nd + 1):
                d = 0.0
                rk, pk = r - k, p - k
                if r >= k:
                    a[s2, 0] = a[s1, 0] / ndu[pk + 1, rk]
                    d += a[s2, 0] * ndu[rk, pk]
                j1 = 1 if rk >= -1 else -rk
                j2 = k - 1 if r - 1 <= pk else p - r
                for j in range(j1, j2 + 1):
                    a[s2, j] = (a[s1, j] - a[s1, j - 1]) / ndu[pk + 1, rk + j]
                    d += a[s2, j] * ndu[rk + j, pk]
                if r <= pk:
                    a[s2, k] = -a[s1, k - 1] / ndu[pk + 1, r]
                    d += a[s2, k] * ndu[r, pk]
                if k <= p:
                    f = 1.0
                    for i in range(p - k + 1, p + 1):
                        f *= i
                    out[k, r] = d * f
                s1, s2 = s2, s1

    @numba.njit(cache=True)
    def _radial_projection(xi, xl, U, kn1, p1, ne1, a1, b1, per1, kn2, p2, ne2, a2, b2, per2, nf1, R, cyl,
                           tol, max_iter, N, nodes, X, dX, ddX, T, dT, ddT, jet, A, info):  # pragma: no cover
        m = xi.shape[0]
        w1 = np.zeros((3, p1 + 1))
        w2 = np.zeros((3, p2 + 1))
        pm = max(p1, p2) + 1
        ndu = np.zeros((pm, pm))
        left = np.zeros(pm)
        right = np.zeros(pm)
        aw = np.zeros((2, 3))
        Jd = np.zeros((6, 3))
        worst = 0.0
        size = 0.0
        h1 = (b1 - a1) / ne1
        h2 = (b2 - a2) / ne2
        n1 = p1 + 1
        nl = n1 * (p2 + 1)
        for q in range(m):
            c1, c2 = -xl[q, 2], xl[q, 1]                  # c = e1 x x_l = (0, -x_l3, x_l2)
            t1, t2 = xi[q, 0], xi[q, 1]
            done = False
            for it in range(max_iter + 1):
                # basis rows, reference geometry (the cylinder about e1) and jet x = X + T N U at (t1, t2)
                u1, u2 = t1, t2
                X[q, 0] = u1                                   # the reference surface at the unwrapped parameters
                c = np.cos(u2)
                s = np.sin(u2)
                if per1:
                    u1 = a1 + (u1 - a1) % (b1 - a1)
                elif u1 < a1 - 1e-12 * h1 or u1 > b1 + 1e-12 * h1:
                    info[0] = 1
                    info[1] = q
                    return
                if per2:
                    u2 = a2 + (u2 - a2) % (b2 - a2)
                e1 = min(max(int(np.floor((u1 - a1) / h1)), 0), ne1 - 1)
                e2 = min(max(int(np.floor((u2 - a2) / h2)), 0), ne2 - 1)
                _ders_point(kn1, p1, e1 + p1, u1, 2, w1, ndu, left, right, aw)
                _ders_point(kn2, p2, e2 + p2, u2, 2, w2, ndu, left, right, aw)
                for j in range(p2 + 1):
                    k2 = (e2 + j) % ne2 if per2 else e2 + j
                    for i in range(n1):
                        k1 = (e1 + i) % ne1 if per1 else e1 + i
                        I = j * n1 + i
                        nodes[q, I] = k1 + nf1 * k2
                        N[q, 0, I] = w1[0, i] * w2[0, j]
                        N[q, 1, I] = w1[1, i] * w2[0, j]
                        N[q, 2, I] = w1[0, i] * w2[1, j]
                        N[q, 3, I] = w1[2, i] * w2[0, j]
                        N[q, 4, I] = w1[1, i] * w2[1, j]
                        N[q, 5, I] = w1[0, i] * w2[2, j]
                X[q, 1], X[q, 2] = R * c, R * s
                for d in range(2):
                    for x in range(3):
                        dX[q, d, x] = 0.0
                for d in range(3):
                    for x in range(3):
                        ddX[q, d, x] = 0.0
                dX[q, 0, 0] = 1.0
                dX[q, 1, 1], dX[q, 1, 2] = -R * s, R * c
                ddX[q, 2, 1], ddX[q, 2, 2] = -R * c, -R * s
                for x in range(3):
                    for k in range(3):
                        T[q, x, k] = 0.0
                        for d in range(2):
                            dT[q, d, x, k] = 0.0
                        for d in range(3):
                            ddT[q, d, x, k] = 0.0
                if cyl:
                    T[q, 0, 0] = 1.0
                    T[q, 1, 1], T[q, 2, 1] = c, s            # e_r
                    T[q, 1, 2], T[q, 2, 2] = -s, c           # e_theta
                    dT[q, 1, 1, 1], dT[q, 1, 2, 1] = -s, c   # d e_r = e_theta
                    dT[q, 1, 1, 2], dT[q, 1, 2, 2] = -c, -s  # d e_theta = -e_r
                    ddT[q, 2, 1, 1], ddT[q, 2, 2, 1] = -c, -s
                    ddT[q, 2, 1, 2], ddT[q, 2, 2, 2] = s, -c
                else:
                    for x in range(3):
                        T[q, x, x] = 1.0
                # jet: x = X + T N U and its derivatives
                for d in range(6):
                    for k in range(3):
                        acc = 0.0
                        for I in range(nl):
                            acc += N[q, d, I] * U[nodes[q, I], k]
                        Jd[d, k] = acc
                _frame_jet(Jd, X, dX, ddX, T, dT, ddT, q, jet)
                r0 = jet[q, 0, 0] - xl[q, 0]
                r1 = c1 * jet[q, 0, 1] + c2 * jet[q, 0, 2]
                A00, A01 = jet[q, 1, 0], jet[q, 2, 0]
                A10 = c1 * jet[q, 1, 1] + c2 * jet[q, 1, 2]
                A11 = c1 * jet[q, 2, 1] + c2 * jet[q, 2, 2]
                A[q, 0, 0], A[q, 0, 1], A[q, 1, 0], A[q, 1, 1] = A00, A01, A10, A11
                det = A00 * A11 - A01 * A10
                s0 = -(A11 * r0 - A01 * r1) / det
                s1 = -(-A10 * r0 + A00 * r1) / det
                size = abs(s0) + R * abs(s1)
                if not np.isfinite(size):
                    info[0] = 2
                    info[1] = q
                    return
                if it > 0 and size <= tol:
                    done = True
                    break
                if it == max_iter:
                    break
                t1 += s0
                t2 += s1
            if not done:
                worst = max(worst, size)
                info[0] = 3
                info[1] = q
                info[2] = worst
                return
            xi[q, 0], xi[q, 1] = t1, t2
            if jet[q, 0, 1] * xl[q, 1] + jet[q, 0, 2] * xl[q, 2] <= 0.0:
                info[0] = 4
                info[1] = q
                return


def radial_projection(xi0, xl, U, basis1, basis2, radius: float, cylindrical: bool, tol: float, max_iter: int):
    """Radial projection of points ``xl`` (m,3) onto a deformed cylindrical wall ``x = X + T N U`` (control point
    frame components ``U`` (ncp,3)), Newton from ``xi0`` (m,2), per point until its step is below ``tol`` [nm].

    Returns (status, detail, xi, jet (m,6,3), N (m,6,nloc), nodes (m,nloc), (X, dX, ddX, T, dT, ddT), A (m,2,2)),
    the jet and A evaluated at the returned ``xi``; status is one of ``PROJ_*`` (detail: the point or worst step)."""
    m = xi0.shape[0]
    n1, n2 = basis1.degree + 1, basis2.degree + 1
    nl = n1 * n2
    xi = np.array(xi0, dtype=float, order="C")
    N = np.empty((m, 6, nl))
    nodes = np.empty((m, nl), dtype=np.int64)
    X, dX, ddX = np.empty((m, 3)), np.empty((m, 2, 3)), np.empty((m, 3, 3))
    T, dT, ddT = np.empty((m, 3, 3)), np.empty((m, 2, 3, 3)), np.empty((m, 3, 3, 3))
    jet = np.empty((m, 6, 3))
    A = np.empty((m, 2, 2))
    info = np.zeros(3)
    _radial_projection(xi, np.ascontiguousarray(xl, dtype=float), np.ascontiguousarray(U, dtype=float),
                       np.ascontiguousarray(basis1.knots, dtype=float), basis1.degree, basis1.n_elements,
                       float(basis1.a), float(basis1.b), basis1.kind == "periodic",
                       np.ascontiguousarray(basis2.knots, dtype=float), basis2.degree, basis2.n_elements,
                       float(basis2.a), float(basis2.b), basis2.kind == "periodic", basis1.n_functions, float(radius),
                       bool(cylindrical), float(tol), int(max_iter), N, nodes, X, dX, ddX, T, dT, ddT, jet, A, info)
    return int(info[0]), (int(info[1]) if info[0] != PROJ_NO_CONVERGENCE else float(info[2])), xi, jet, N, nodes, \
        (X, dX, ddX, T, dT, ddT), A


if HAVE_NUMBA:
    @numba.njit(cache=True)
    def _radial_gap(xl, xm, xi, a1, a2, A, s, Rm, psi0, axial0, gxi0, Q, gap, nrm, J):  # pragma: no cover
        # gap g = (g_n, Q (g^1, g^2)) of the radial pairing and its first derivative J = dg/d(x_l, x_m) (m,3,6)
        # (the derivatives in a_1, a_2 vanish at first order), as _RadialKinematics.J[:, :, :6]
        m = xl.shape[0]
        two_pi = 2.0 * np.pi
        for p in range(m):
            rs = np.sqrt(xl[p, 1] ** 2 + xl[p, 2] ** 2)
            rm = np.sqrt(xm[p, 1] ** 2 + xm[p, 2] ** 2)
            hs1, hs2 = xl[p, 1] / rs, xl[p, 2] / rs
            hm1, hm2 = xm[p, 1] / rm, xm[p, 2] / rm
            gn = s * (rs - rm)
            nrm[p, 0], nrm[p, 1], nrm[p, 2] = 0.0, s * hs1, s * hs2
            d = xi[p, 1] - psi0[p] + np.pi
            d = d - two_pi * np.floor(d / two_pi) - np.pi
            g1 = xi[p, 0] - axial0[p]
            g2 = -s * Rm * d - s * gxi0[p]
            gap[p, 0] = gn
            gap[p, 1] = Q[0, 0] * g1 + Q[0, 1] * g2
            gap[p, 2] = Q[1, 0] * g1 + Q[1, 1] * g2
            # eta_z = -A^-1 r_z, r_z rows: (-e1 | e1) and (x_m x e1 | e1 x x_l) in (x_l | x_m)
            det = A[p, 0, 0] * A[p, 1, 1] - A[p, 0, 1] * A[p, 1, 0]
            i00, i01 = A[p, 1, 1] / det, -A[p, 0, 1] / det
            i10, i11 = -A[p, 1, 0] / det, A[p, 0, 0] / det
            r0 = (-1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
            r1 = (0.0, xm[p, 2], -xm[p, 1], 0.0, -xl[p, 2], xl[p, 1])
            ge0 = -s * (hm1 * a1[p, 1] + hm2 * a1[p, 2])
            ge1 = -s * (hm1 * a2[p, 1] + hm2 * a2[p, 2])
            gz = (0.0, s * hs1, s * hs2, 0.0, -s * hm1, -s * hm2)
            for k in range(6):
                e0 = -(i00 * r0[k] + i01 * r1[k])
                e1 = -(i10 * r0[k] + i11 * r1[k])
                J[p, 0, k] = gz[k] + ge0 * e0 + ge1 * e1
                # g_cc = Q D eta, D = diag(1, -s R_m)
                J[p, 1, k] = Q[0, 0] * e0 - s * Rm * Q[0, 1] * e1
                J[p, 2, k] = Q[1, 0] * e0 - s * Rm * Q[1, 1] * e1


def radial_gap(xl, xm, xi, a1, a2, A, s, Rm, psi0, axial0, gxi0, Q):
    """(gap (m,3), normal n_p (m,3), dg/d(x_l, x_m) (m,3,6)) of the radial pairing (Eqs. (e:np), (e:gn), (e:g1), (e:g2), (e:gcc));
    ``gxi0 = G_n xibar_0`` [nm]. The compiled first-order part of :class:`shellfe.wallcontact._RadialKinematics`."""
    m = xl.shape[0]
    gap, nrm, J = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3, 6))
    f = np.ascontiguousarray
    _radial_gap(f(xl, dtype=float), f(xm, dtype=float), f(xi, dtype=float), f(a1, dtype=float), f(a2, dtype=float),
                f(A, dtype=float), float(s), float(Rm), f(psi0, dtype=float), f(axial0, dtype=float),
                f(gxi0, dtype=float), f(Q, dtype=float), gap, nrm, J)
    return gap, nrm, J


if HAVE_NUMBA:
    @numba.njit(cache=True)
    def _scatter_node_blocks(r, c, V, transpose, node_indptr, node_cols, data):  # pragma: no cover
        # data[pos(i, j)] += V[b, i, j] for node-major blocks (dofs 3 node + k), the CSR position found from the
        # node-level structure: pos(3a + k, 3b + l) = 9 node_indptr[a] + 3 k len_a + 3 rank_a(b) + l
        nb = V.shape[0]
        na, nbn = r.shape[1] // 3, c.shape[1] // 3
        for e in range(nb):
            for ia in range(na):
                a = r[e, 3 * ia] // 3
                lo, hi = node_indptr[a], node_indptr[a + 1]
                ln = hi - lo
                for jb in range(nbn):
                    bn = c[e, 3 * jb] // 3
                    s, t = lo, hi - 1                      # binary search of b among a's sorted neighbours
                    while s < t:
                        mid = (s + t) // 2
                        if node_cols[mid] < bn:
                            s = mid + 1
                        else:
                            t = mid
                    base = 9 * lo + 3 * (s - lo)
                    for k in range(3):
                        for l in range(3):
                            if transpose:
                                data[base + 3 * k * ln + l] += V[e, 3 * jb + l, 3 * ia + k]
                            else:
                                data[base + 3 * k * ln + l] += V[e, 3 * ia + k, 3 * jb + l]


def scatter_node_blocks(r, c, V, node_indptr, node_cols, data, transpose: bool = False) -> None:
    """Add node-major blocks (rows ``r``, columns ``c`` (nb, 3 m), values ``V``; ``transpose``: add ``V^T`` at
    (c, r)) into the CSR ``data`` of the node-level structure (``node_indptr``, sorted ``node_cols``), without
    a cached position per entry."""
    f = np.ascontiguousarray
    if transpose:
        r, c = c, r
    _scatter_node_blocks(f(r, dtype=np.int64), f(c, dtype=np.int64), f(V, dtype=float), bool(transpose),
                         f(node_indptr, dtype=np.int64), f(node_cols, dtype=np.int64), data)
