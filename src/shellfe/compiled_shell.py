"""Compiled shell kernels (numba): the KL energy and its derivatives per point, the kinematic operator's
blocks and forces without forming it, the surface jet, and the CSR scatter of node blocks."""
from __future__ import annotations

import numpy as np

from ._jit import HAVE_NUMBA, numba  # noqa: F401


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


def surface_jet(N, U, X, dX, ddX, T, dT, ddT) -> np.ndarray:
    """(m, 6, 3): x, a_1, a_2, a_11, a_12, a_22 of ``x = X + T N U`` (basis rows N (m,6,nloc), frame
    components U (m,nloc,3) of the points' control points)."""
    f = np.ascontiguousarray
    return _surface_jet(f(N), f(U, dtype=float), f(X), f(dX), f(ddX), f(T), f(dT), f(ddT))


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
