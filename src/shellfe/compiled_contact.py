"""Compiled contact kernels (numba) of two deformable walls: the one-pass radial projection, the order-1 gap
and its Jacobian, the contact gradient scatter, the Hessian of the radial kinematics and the tangent blocks."""
from __future__ import annotations

import numpy as np

from ._jit import HAVE_NUMBA, numba  # noqa: F401
from .compiled_bspline import _ders_point  # noqa: F401
from .compiled_shell import _BC, _BD, _BF, _BM, _basis_add, _frame_jet, _frame_mats, _frame_project  # noqa: F401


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
    """Compiled ``w d2Psi(g(z))/dz2`` (m,21,21) of :class:`shellfe.radial._RadialKinematics`."""
    f = np.ascontiguousarray
    return _radial_hessian(f(J), f(eta), f(geta), f(a1), f(a2), f(aab), f(xl), f(xm), f(Ainv), f(QD, dtype=float),
                           float(s), f(dPsi), f(d2Psi), f(w), bool(full))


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


def contact_gradient(gxs, N0s, Ts, edofs, nq, wd, N, T, dT, mdofs, fs, fm) -> None:
    """Scatter the contact gradient of points into the slave (``fs``) and master (``fm``) dof vectors; the
    slave's dofs are its element dofs ``edofs`` of point ``p``'s element ``p // nq``."""
    f = np.ascontiguousarray
    _contact_gradient(f(gxs), f(N0s), f(Ts), f(edofs, dtype=np.int64), int(nq), f(wd), f(N), f(T), f(dT),
                      f(mdofs, dtype=np.int64), fs, fm)


# -- radial projection onto a deformed cylindrical wall, in one pass ----------------------------------
#: status codes of :func:`radial_projection`
PROJ_OK, PROJ_OFF_END, PROJ_NONFINITE, PROJ_NO_CONVERGENCE, PROJ_FAR_SIDE = 0, 1, 2, 3, 4


if HAVE_NUMBA:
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
    ``gxi0 = G_n xibar_0`` [nm]. The compiled first-order part of :class:`shellfe.radial._RadialKinematics`."""
    m = xl.shape[0]
    gap, nrm, J = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3, 6))
    f = np.ascontiguousarray
    _radial_gap(f(xl, dtype=float), f(xm, dtype=float), f(xi, dtype=float), f(a1, dtype=float), f(a2, dtype=float),
                f(A, dtype=float), float(s), float(Rm), f(psi0, dtype=float), f(axial0, dtype=float),
                f(gxi0, dtype=float), f(Q, dtype=float), gap, nrm, J)
    return gap, nrm, J
