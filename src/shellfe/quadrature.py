"""Gauss-Legendre quadrature on elements (tensor product on parameter rectangles)."""
from __future__ import annotations

import numpy as np


def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Points and weights on [0, 1] (exact for polynomials of degree 2n-1)."""
    if int(n) != n or n < 1:
        raise ValueError(f"number of Gauss points must be a positive integer (got {n})")
    x, w = np.polynomial.legendre.leggauss(int(n))
    return 0.5 * (x + 1.0), 0.5 * w
