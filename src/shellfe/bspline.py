"""Univariate B-spline bases on uniform open or periodic knot vectors.

A :class:`BSplineBasis1D` covers the parameter interval ``[a, b]`` with
``n_elements`` equal knot spans (the elements). ``kind="open"`` repeats the end
knots ``p+1`` times (``n_elements + p`` functions, interpolating at the ends);
``kind="periodic"`` extends the uniform knots beyond both ends and identifies
function ``i`` with ``i mod n_elements`` (``n_elements`` functions, C^{p-1}
across ``a = b``: closed tubes without a seam).

Basis values and derivatives are computed with the Cox-de Boor recursion,
vectorized over evaluation points (loops only over the degree).
"""
from __future__ import annotations

from dataclasses import dataclass
from math import factorial
from typing import Literal

import numpy as np

Kind = Literal["open", "periodic"]


def basis_derivatives(knots: np.ndarray, p: int, span: np.ndarray, u: np.ndarray, nd: int,
                      compiled: bool | None = None) -> np.ndarray:
    """Nonzero B-splines ``N_{span-p..span, p}`` and derivatives up to ``nd`` at ``u``.

    ``span`` (n,) are knot-span indices with ``knots[span] <= u < knots[span+1]``.
    Returns ``ders`` of shape (nd+1, p+1, n): ``ders[k, j]`` is the k-th derivative
    of function ``span-p+j``. ``compiled``: the numba version of :mod:`shellfe.compiled`
    (default: when available); ``False`` this NumPy reference.
    """
    from . import compiled as cmp

    if cmp.enabled() if compiled is None else compiled:
        return cmp.basis_derivatives(knots, p, span, u, nd)
    u = np.asarray(u, float)
    span = np.asarray(span, int)
    n = u.shape[0]
    ndu = np.zeros((p + 1, p + 1, n))
    ndu[0, 0] = 1.0
    left = np.zeros((p + 1, n))
    right = np.zeros((p + 1, n))
    for j in range(1, p + 1):
        left[j] = u - knots[span + 1 - j]
        right[j] = knots[span + j] - u
        saved = np.zeros(n)
        for r in range(j):
            ndu[j, r] = right[r + 1] + left[j - r]          # knot differences (lower triangle)
            temp = ndu[r, j - 1] / ndu[j, r]
            ndu[r, j] = saved + right[r + 1] * temp          # basis values (upper triangle)
            saved = left[j - r] * temp
        ndu[j, j] = saved
    ders = np.zeros((nd + 1, p + 1, n))
    ders[0] = ndu[:, p]
    for r in range(p + 1):
        a = np.zeros((2, nd + 1, n))
        a[0, 0] = 1.0
        s1, s2 = 0, 1
        for k in range(1, nd + 1):
            d = np.zeros(n)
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
                ders[k, r] = d
            s1, s2 = s2, s1
    for k in range(1, nd + 1):
        ders[k] *= factorial(p) / factorial(p - k) if k <= p else 0.0
    return ders


@dataclass(frozen=True)
class BSplineBasis1D:
    """Uniform B-spline basis of degree ``degree`` on ``[a, b]`` with ``n_elements`` spans."""

    degree: int
    n_elements: int
    a: float = 0.0
    b: float = 1.0
    kind: Kind = "open"

    def __post_init__(self) -> None:
        if self.degree not in (1, 2, 3, 4, 5):
            raise ValueError(f"degree must be 1..5 (got {self.degree}); KL shells need >= 2 for C1 continuity")
        if self.kind not in ("open", "periodic"):
            raise ValueError(f"kind must be 'open' or 'periodic' (got {self.kind!r})")
        if int(self.n_elements) != self.n_elements or self.n_elements < 1:
            raise ValueError(f"n_elements must be a positive integer (got {self.n_elements})")
        if self.kind == "periodic" and self.n_elements <= self.degree:
            raise ValueError(f"a periodic basis needs n_elements > degree (got {self.n_elements} <= {self.degree})")
        if not (np.isfinite(self.a) and np.isfinite(self.b) and self.b > self.a):
            raise ValueError(f"need finite a < b (got a={self.a}, b={self.b})")

    @property
    def h(self) -> float:
        return (self.b - self.a) / self.n_elements

    @property
    def n_functions(self) -> int:
        return self.n_elements + (self.degree if self.kind == "open" else 0)

    @property
    def knots(self) -> np.ndarray:
        p, ne, h = self.degree, self.n_elements, self.h
        if self.kind == "open":
            inner = self.a + h * np.arange(ne + 1)
            inner[-1] = self.b
            return np.concatenate([np.full(p, self.a), inner, np.full(p, self.b)])
        return self.a + h * np.arange(-p, ne + p + 1)

    @property
    def breakpoints(self) -> np.ndarray:
        return self.a + self.h * np.arange(self.n_elements + 1)

    def connectivity(self) -> np.ndarray:
        """(n_elements, p+1) global function indices of each element."""
        e = np.arange(self.n_elements)[:, None] + np.arange(self.degree + 1)[None, :]
        return e % self.n_elements if self.kind == "periodic" else e

    def element_of(self, t: np.ndarray) -> np.ndarray:
        """Element index containing parameter ``t`` (right end belongs to the last element)."""
        t = np.asarray(t, float)
        if self.kind == "periodic":
            t = self.a + np.mod(t - self.a, self.b - self.a)
        elif np.any((t < self.a - 1e-12 * self.h) | (t > self.b + 1e-12 * self.h)):
            raise ValueError(f"parameter outside [{self.a}, {self.b}]")
        return np.clip(np.floor((t - self.a) / self.h).astype(int), 0, self.n_elements - 1)

    def evaluate(self, t: np.ndarray, nd: int = 2, element: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Values/derivatives at ``t``: returns (ders (n, nd+1, p+1), global indices (n, p+1))."""
        t = np.atleast_1d(np.asarray(t, float))
        if self.kind == "periodic":
            t = self.a + np.mod(t - self.a, self.b - self.a)
        e = self.element_of(t) if element is None else np.asarray(element, int)
        d = basis_derivatives(self.knots, self.degree, e + self.degree, t, nd)
        return np.moveaxis(d, 2, 0), self.connectivity()[e]

    def greville(self) -> np.ndarray:
        """Greville abscissae of the (non-identified) functions."""
        k, p = self.knots, self.degree
        g = np.array([k[i + 1:i + p + 1].mean() for i in range(self.n_functions)])
        if self.kind == "periodic":
            g = self.a + np.mod(g - self.a, self.b - self.a)
        return g
