"""Gap kinematics of the radial projection between two deformable walls, to second order.

:class:`_RadialKinematics` holds, for every slave point, the derivatives of the gap ``g = (g_n, g_cc)`` with
respect to the local vector ``z = (x_l, x_m, a_1, a_2, a_11, a_12, a_22)`` of the slave point and the master
surface at its pairing (Eqs. (e:gn), (e:gcc)); :meth:`_RadialKinematics.hessian` gives ``w d2Psi/dz2`` for
:class:`shellfe.wallcontact.WallPairContact`'s tangent (compiled or NumPy).
"""
from __future__ import annotations

import numpy as np

_E1 = np.array([1.0, 0.0, 0.0])


#: positions of (x_l, x_m, a_1, a_2, a_11, a_12, a_22) in the local vector z (21,)
_XL, _XM = slice(0, 3), slice(3, 6)
_A = (slice(6, 9), slice(9, 12))
_AA = {(0, 0): slice(12, 15), (0, 1): slice(15, 18), (1, 0): slice(15, 18), (1, 1): slice(18, 21)}
_AAI = {(0, 0): 0, (0, 1): 1, (1, 0): 1, (1, 1): 2}                 # rows of aab = (a_11, a_12, a_22)


class _RadialKinematics:
    """First and second derivatives of the gap ``g = (g_n, g_cc)`` in ``z = (x_l, x_m, a_1, a_2, a_11, a_12, a_22)``.

    Radial projection ``r(eta, z) = (e1.(x_m(eta) - x_l), (e1 x x_l).x_m(eta)) = 0`` on the master's
    second-order Taylor surface ``x_m(eta) = x_m + a_b eta^b + a_bc eta^b eta^c / 2`` at the current
    pairing (exact to second order: ``r`` and ``g_n`` involve ``x_m(eta)`` only); ``A = dr/deta``, ``eta_z = -A^-1 r_z`` and
    ``g_n = s (|P x_l| - |P x_m(eta)|)`` (``P`` the projector normal to the axis), ``g_cc = QD eta``.
    Second derivatives by implicit differentiation,
    ``A eta_zz = -(r_ee(eta_z, eta_z) + r_ez eta_z + (r_ez eta_z)^T + r_zz)``.
    """

    def __init__(self, xl, xm, a1, a2, aab, A, s, QD) -> None:
        m = len(xl)
        self.m, self.s, self.QD = m, s, QD
        self.a = (a1, a2)
        self.aab = aab
        self.xl, self.xm = xl, xm
        self.c = np.cross(_E1, xl)
        self.rho_s = np.linalg.norm(xl[:, 1:], axis=1)
        self.rho_m = np.linalg.norm(xm[:, 1:], axis=1)
        self.hs = np.zeros_like(xl)
        self.hs[:, 1:] = xl[:, 1:] / self.rho_s[:, None]
        self.hm = np.zeros_like(xm)
        self.hm[:, 1:] = xm[:, 1:] / self.rho_m[:, None]
        self.Ainv = np.linalg.inv(A)
        rz = np.zeros((m, 2, 21))
        rz[:, 0, _XL] = -_E1
        rz[:, 0, _XM] = _E1
        rz[:, 1, _XL] = np.cross(xm, _E1)
        rz[:, 1, _XM] = self.c
        self.eta = -np.matmul(self.Ainv, rz)                                   # (m,2,21)
        gz = np.zeros((m, 21))
        gz[:, _XL] = s * self.hs
        gz[:, _XM] = -s * self.hm
        self.geta = -s * np.stack([np.einsum("mi,mi->m", self.hm, a1), np.einsum("mi,mi->m", self.hm, a2)], -1)
        J = np.zeros((m, 3, 21))
        J[:, 0] = gz + np.einsum("mb,mbk->mk", self.geta, self.eta)
        J[:, 1:] = np.einsum("ca,mak->mck", QD, self.eta)
        self.J = J

    def hessian(self, p: slice, dPsi: np.ndarray, d2Psi: np.ndarray, full: bool = True,
                weights: np.ndarray | None = None, compiled: bool | None = None) -> np.ndarray:
        """``w d2 Psi(g(z))/dz2`` (c,21,21) at the points ``p`` for ``dPsi = dPsi/dg``, ``d2Psi = d2Psi/dg2``
        and weights ``w`` (default 1); compiled (:mod:`shellfe.compiled`) when available unless
        ``compiled=False`` (the NumPy reference)."""
        from . import compiled as cmp

        w = np.ones(len(dPsi)) if weights is None else weights
        if cmp.enabled() if compiled is None else compiled:
            return cmp.radial_hessian(self.J[p], self.eta[p], self.geta[p], self.a[0][p], self.a[1][p], self.aab[p],
                                      self.xl[p], self.xm[p], self.Ainv[p], self.QD, self.s, dPsi, d2Psi, w, full)
        return self._hessian_numpy(p, dPsi, d2Psi, full) * w[:, None, None]

    def _hessian_numpy(self, p: slice, dPsi: np.ndarray, d2Psi: np.ndarray, full: bool = True) -> np.ndarray:
        J, eta = self.J[p], self.eta[p]
        H = np.einsum("mci,mcd,mdj->mij", J, d2Psi, J)
        if not full:
            return H
        s = self.s
        a = (self.a[0][p], self.a[1][p])
        aab, c = self.aab[p], self.c[p]
        hs, hm, rs, rm = self.hs[p], self.hm[p], self.rho_s[p], self.rho_m[p]
        m = len(rs)
        Pp = np.diag([0.0, 1.0, 1.0])
        Pis = (Pp - hs[:, :, None] * hs[:, None, :]) / rs[:, None, None]
        Pim = (Pp - hm[:, :, None] * hm[:, None, :]) / rm[:, None, None]
        dot = lambda u, v: np.einsum("mi,mi->m", u, v)                          # noqa: E731
        sym = lambda M: M + M.transpose(0, 2, 1)                                # noqa: E731
        outer = lambda u, v: u[:, :, None] * v[:, None, :]                      # noqa: E731
        # normal gap: g_zz + g_ze eta_z + (.)^T + g_ee(eta_z, eta_z)
        G2 = np.zeros((m, 21, 21))
        G2[:, _XL, _XL] = s * Pis
        G2[:, _XM, _XM] = -s * Pim
        for b in range(2):
            gze = np.zeros((m, 21))
            gze[:, _XM] = -s * np.einsum("mij,mj->mi", Pim, a[b])
            gze[:, _A[b]] = -s * hm
            G2 += sym(outer(gze, eta[:, b]))
            for cc in range(2):
                gee = -s * (np.einsum("mi,mij,mj->m", a[b], Pim, a[cc]) + dot(hm, aab[:, _AAI[(b, cc)]]))
                G2 += gee[:, None, None] * outer(eta[:, b], eta[:, cc])
        H += dPsi[:, 0, None, None] * G2
        # projection: mu . (r_ee(eta_z, eta_z) + r_ez eta_z + (.)^T + r_zz), mu = -A^-T (Psi_n g_eta + QD^T Psi_c)
        nu = dPsi[:, 0, None] * self.geta[p] + np.einsum("mc,ca->ma", dPsi[:, 1:], self.QD)
        mu = -np.einsum("mba,mb->ma", self.Ainv[p], nu)
        R2 = np.zeros((m, 21, 21))
        for b in range(2):
            for cc in range(2):
                abc = aab[:, _AAI[(b, cc)]]
                ree = mu[:, 0] * abc[:, 0] + mu[:, 1] * dot(c, abc)
                R2 += ree[:, None, None] * outer(eta[:, b], eta[:, cc])
            rho = np.zeros((m, 21))
            rho[:, _A[b]] = mu[:, 0, None] * _E1 + mu[:, 1, None] * c
            rho[:, _XL] = mu[:, 1, None] * np.cross(a[b], _E1)
            R2 += sym(outer(rho, eta[:, b]))
        E = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])    # E v = e1 x v
        R2[:, _XL, _XM] += mu[:, 1, None, None] * E.T
        R2[:, _XM, _XL] += mu[:, 1, None, None] * E
        return H + R2
