"""Nonlinear Kirchhoff-Love shell kernel at quadrature points (rotation free).

Kinematic vector per point (18 components): ``Y = (x, a_1, a_2, a_11, a_12, a_22)``
(current position, tangent vectors, second parametric derivatives). It is
*affine* in the dofs, ``Y = Y_ref + B q`` (see :func:`kinematic_operator`), so
the element residual and tangent are exactly ``B^T dW/dY`` and
``B^T d2W/dY2 B``: all nonlinearity sits in the energy density ``W(Y)``.

Strain measures (Voigt, covariant components w.r.t. the reference basis):
membrane Green-Lagrange ``eps = (E_11, E_22, 2 E_12)``, ``E_ab = (a_a.a_b - A_ab)/2``;
curvature change ``kap = (K_11, K_22, 2 K_12)``, ``K_ab = n.a_ab - B_ab``,
``n = a_1 x a_2 / |a_1 x a_2|``. Energy per reference area
``W = eps.Cm.eps/2 + kap.Cb.kap/2`` with constant (reference) Voigt matrices
``Cm`` [nN/nm] and ``Cb`` [nN nm] from :mod:`shellfe.materials`.
"""
from __future__ import annotations

import numpy as np

X_, A1, A2, A11, A12, A22 = (slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12), slice(12, 15), slice(15, 18))


def skew(v: np.ndarray) -> np.ndarray:
    """[v]x with [v]x w = v x w, batched (...,3) -> (...,3,3)."""
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1),
                     np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def kinematic_operator(N: np.ndarray, T: np.ndarray, dT: np.ndarray, ddT: np.ndarray) -> np.ndarray:
    """``B = dY/dq`` at points: N (m,6,nloc), T (m,3,3), dT (m,2,3,3), ddT (m,3,3,3) -> (m,18,nloc*3).

    ``x = X + T U``, ``U = sum_I N_I u_I``; the product rule gives
    ``a_a = A_a + T_,a U + T U_,a`` and
    ``a_ab = A_ab + T_,ab U + T_,a U_,b + T_,b U_,a + T U_,ab``.
    """
    m, _, nloc = N.shape
    N0, N1, N2, N11, N12, N22 = (N[:, i, :, None, None] for i in range(6))
    t = T[:, None]
    d1, d2 = dT[:, 0, None], dT[:, 1, None]
    B = np.empty((m, 6, nloc, 3, 3))
    B[:, 0] = N0 * t
    B[:, 1] = N0 * d1 + N1 * t
    B[:, 2] = N0 * d2 + N2 * t
    B[:, 3] = N0 * ddT[:, 0, None] + 2 * N1 * d1 + N11 * t
    B[:, 4] = N0 * ddT[:, 1, None] + N1 * d2 + N2 * d1 + N12 * t
    B[:, 5] = N0 * ddT[:, 2, None] + 2 * N2 * d2 + N22 * t
    # (m, blk, I, xyz, k) -> (m, blk*3 + xyz, I*3 + k)
    return B.transpose(0, 1, 3, 2, 4).reshape(m, 18, nloc * 3)


def reference_measures(Yref: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Covariant metric (A_11, A_22, A_12), its inverse (m,2,2) and curvature (B_11, B_22, B_12)."""
    a1, a2 = Yref[:, A1], Yref[:, A2]
    g = np.stack([np.einsum("mi,mi->m", a1, a1), np.einsum("mi,mi->m", a2, a2), np.einsum("mi,mi->m", a1, a2)], -1)
    G = np.stack([np.stack([g[:, 0], g[:, 2]], -1), np.stack([g[:, 2], g[:, 1]], -1)], -2)
    n = np.cross(a1, a2)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    b = np.stack([np.einsum("mi,mi->m", n, Yref[:, A11]), np.einsum("mi,mi->m", n, Yref[:, A22]),
                  np.einsum("mi,mi->m", n, Yref[:, A12])], -1)
    return g, np.linalg.inv(G), b


def shell_energy(Y: np.ndarray, Aref: np.ndarray, Bref: np.ndarray, Cm: np.ndarray, Cb: np.ndarray,
                 order: int = 2, compiled: bool | None = None) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Energy density W (m,) [energy/area], dW/dY (m,18) and d2W/dY2 (m,18,18).

    ``Aref``/``Bref``: reference metric and curvature as returned by
    :func:`reference_measures` (Voigt order 11, 22, 12). ``compiled``: the numba kernel of
    :mod:`shellfe.compiled` (default: when available); ``False`` this NumPy reference.
    """
    from . import compiled as cmp

    if cmp.enabled() if compiled is None else compiled:
        return cmp.shell_energy(Y, Aref, Bref, Cm, Cb, order)
    m = Y.shape[0]
    a1, a2 = Y[:, A1], Y[:, A2]
    v = np.stack([Y[:, A11], Y[:, A22], Y[:, A12]], 1)          # (m,3 voigt,3)
    c = np.array([1.0, 1.0, 2.0])
    eps = np.stack([0.5 * (np.einsum("mi,mi->m", a1, a1) - Aref[:, 0]),
                    0.5 * (np.einsum("mi,mi->m", a2, a2) - Aref[:, 1]),
                    np.einsum("mi,mi->m", a1, a2) - Aref[:, 2]], -1)
    at = np.cross(a1, a2)
    j = np.linalg.norm(at, axis=-1)
    n = at / j[:, None]
    nv = np.einsum("mi,mki->mk", n, v)
    kap = c * (nv - Bref)
    S = np.einsum("mij,mj->mi", Cm, eps)
    M = np.einsum("mij,mj->mi", Cb, kap)
    W = 0.5 * np.einsum("mi,mi->m", eps, S) + 0.5 * np.einsum("mi,mi->m", kap, M)
    if order == 0:
        return W, None, None
    deps = np.zeros((m, 3, 18))
    deps[:, 0, A1] = a1
    deps[:, 1, A2] = a2
    deps[:, 2, A1] = a2
    deps[:, 2, A2] = a1
    P = (np.eye(3) - n[:, :, None] * n[:, None, :]) / j[:, None, None]
    dn1 = -P @ skew(a2)                                          # dn/da1 (m,3,3)
    dn2 = P @ skew(a1)
    dkap = np.zeros((m, 3, 18))
    dkap[:, :, A1] = c[None, :, None] * np.einsum("mki,mij->mkj", v, dn1)
    dkap[:, :, A2] = c[None, :, None] * np.einsum("mki,mij->mkj", v, dn2)
    for k, sl in enumerate((A11, A22, A12)):
        dkap[:, k, sl] = c[k] * n
    G = np.einsum("mki,mk->mi", deps, S) + np.einsum("mki,mk->mi", dkap, M)
    if order == 1:
        return W, G, None
    D = np.matmul(deps.transpose(0, 2, 1), np.matmul(Cm, deps)) + np.matmul(dkap.transpose(0, 2, 1), np.matmul(Cb, dkap))
    I3 = np.eye(3)
    D[:, A1, A1] += S[:, 0, None, None] * I3
    D[:, A2, A2] += S[:, 1, None, None] * I3
    D[:, A1, A2] += S[:, 2, None, None] * I3
    D[:, A2, A1] += S[:, 2, None, None] * I3
    # bending: second derivatives of n.v w.r.t. (a1, a2), weighted by M_I c_I
    w = M * c
    veff = np.einsum("mk,mki->mi", w, v)
    nve = np.einsum("mi,mi->m", n, veff)
    Hf = (-veff[:, :, None] * n[:, None, :] - n[:, :, None] * veff[:, None, :]
          - nve[:, None, None] * I3 + 3 * nve[:, None, None] * n[:, :, None] * n[:, None, :]) / (j ** 2)[:, None, None]
    g = np.einsum("mij,mj->mi", P, veff)
    S1, S2 = -skew(a2), skew(a1)                                 # d(a1 x a2)/da1, /da2
    S1T, S2T = S1.transpose(0, 2, 1), S2.transpose(0, 2, 1)
    D[:, A1, A1] += S1T @ Hf @ S1
    D[:, A2, A2] += S2T @ Hf @ S2
    D12 = S1T @ Hf @ S2 - skew(g)
    D[:, A1, A2] += D12
    D[:, A2, A1] += D12.transpose(0, 2, 1)
    for k, sl in enumerate((A11, A22, A12)):
        b1 = w[:, k, None, None] * dn1.transpose(0, 2, 1)        # [a1 comp, v comp]
        b2 = w[:, k, None, None] * dn2.transpose(0, 2, 1)
        D[:, A1, sl] += b1
        D[:, sl, A1] += b1.transpose(0, 2, 1)
        D[:, A2, sl] += b2
        D[:, sl, A2] += b2.transpose(0, 2, 1)
    return W, G, D
