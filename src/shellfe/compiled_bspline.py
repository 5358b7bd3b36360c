"""Compiled B-spline basis derivatives at a point (Piegl & Tiller, Algorithm A2.3), per point and vectorized."""
from __future__ import annotations

import numpy as np

from ._jit import HAVE_NUMBA, numba  # noqa: F401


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
