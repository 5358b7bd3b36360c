"""Functional forms for normal-gap dependences, shared by law drivers.

Each returns ``[Psi, -dPsi/dg_n, d^2 Psi / d g_n^2 ...]`` up to ``order``
(energy per area [nN/nm], pressure [nN/nm^2], its derivative [nN/nm^3]),
element-wise over ``gn`` [nm].
"""
from __future__ import annotations

import numpy as np


def lj_10_4(gn: np.ndarray, p0: float, g0: float, order: int = 0) -> list[np.ndarray]:
    """``Psi_1 = p0 g0 ((g0/g_n)^10 / 10 - (g0/g_n)^4 / 4)`` (Eq. (e:psi1)), ``p_1`` (Eq. (e:p1)), ``p_1'``."""
    r = g0 / gn
    r4 = r**4
    r10 = r4 * r4 * r * r
    out = [p0 * g0 * (0.1 * r10 - 0.25 * r4)]
    if order >= 1:
        out.append(p0 * (r10 - r4) * r)
    if order >= 2:
        out.append(-(p0 / g0) * (11.0 * r10 - 5.0 * r4) * r * r)
    return out


def exponential(gn: np.ndarray, p0: float | np.ndarray, g0: float | np.ndarray, order: int = 0) -> list[np.ndarray]:
    """``Psi_2 = p0 g0 exp(-g_n / g0)`` (Eq. (e:psi2)), ``p_2 = p0 exp(-g_n/g0)`` (Eq. (e:p2)), ``p_2'``.

    ``p0``, ``g0`` may be arrays broadcasting against ``gn`` (several terms at once).
    """
    p2 = p0 * np.exp(-gn / g0)
    out = [g0 * p2]
    if order >= 1:
        out.append(p2)
    if order >= 2:
        out.append(-p2 / g0)
    return out
