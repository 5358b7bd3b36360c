"""The flat interlayer law of Mokhalingam, Gupta & Sauer (2024), Sec. 4.1.

``Psi_flat = Psi_1(g_n) + Psi_2(g_n) PsiT(g_a, g_z)``           (Psif)

* ``Psi_1 = p01 g01 ((g01/g_n)^10 / 10 - (g01/g_n)^4 / 4)``       (psi1)
* ``Psi_2 = p02 g02 exp(-g_n / g02)``                            (psi2)
* ``PsiT = cos(4 pi g_a / l_a) + 2 cos(2 pi g_a / l_a) cos(2 pi g_z / l_z)``   (Psit)

with ``l_a = 3 a_cc``, ``l_z = sqrt(3) a_cc`` (Table potential_param). Traction
``t = -dPsi/dg = (p, Psi_2 tbar_a, Psi_2 tbar_z)`` with ``p = p_1 + p_2 PsiT``
(Eqs. (e:p1), (e:p2), (e:btaz)) and the tangent ``dt/dg`` (Sec. 4.1, Appendix C).
"""
from __future__ import annotations

import math

import numpy as np

from contactlaws import (ContactLaw, HexagonalLatticeParameters, LawEvaluation, PositiveFinite, forms, quantity,
                         reduce_periodic)


class MGS2024Parameters(HexagonalLatticeParameters):
    """Parameters of Eqs. (e:psi1), (e:psi2) (Table fitting_param); ``a_cc``, ``l_a``, ``l_z`` from the base."""

    p01: PositiveFinite = quantity("nN/nm^2", "pressure scale of Psi_1")
    g01: PositiveFinite = quantity("nm", "length scale of Psi_1 (zero of p_1)")
    p02: PositiveFinite = quantity("nN/nm^2", "pressure scale of Psi_2")
    g02: PositiveFinite = quantity("nm", "decay length of Psi_2")


def registry_potential(ga: np.ndarray, gz: np.ndarray, l_a: float, l_z: float, order: int):
    """``PsiT`` (Psit), ``(tbar_a, tbar_z) = -grad PsiT`` (btaz) and ``d tbar / d g``.

    Returns ``(psit, tbar, dtbar)`` with shapes ``(...)``, ``(..., 2)``,
    ``(..., 2, 2)`` (the latter two ``None`` below the requested order).
    """
    A = reduce_periodic(ga, l_a)
    Z = reduce_periodic(gz, l_z)
    cA, cZ, c2A = np.cos(A), np.cos(Z), np.cos(2.0 * A)
    psit = c2A + 2.0 * cA * cZ
    if order == 0:
        return psit, None, None
    sA, sZ, s2A = np.sin(A), np.sin(Z), np.sin(2.0 * A)
    ka, kz = 2.0 * math.pi / l_a, 2.0 * math.pi / l_z
    tbar = np.stack([2.0 * ka * (s2A + sA * cZ), 2.0 * kz * cA * sZ], axis=-1)
    if order == 1:
        return psit, tbar, None
    dtbar = np.empty(ga.shape + (2, 2))
    dtbar[..., 0, 0] = 2.0 * ka * ka * (2.0 * c2A + cA * cZ)
    dtbar[..., 0, 1] = dtbar[..., 1, 0] = -2.0 * ka * kz * sA * sZ
    dtbar[..., 1, 1] = 2.0 * kz * kz * cA * cZ
    return psit, tbar, dtbar


class MGS2024Law(ContactLaw):
    """Flat graphene bilayer law, Eq. (e:Psif), energy per reference area [nN/nm]."""

    description = "Mokhalingam-Gupta-Sauer 2024 flat graphene bilayer law, Eq. (e:Psif)"
    symmetry = "hexagonal"

    def __init__(self, parameters: MGS2024Parameters, **options) -> None:
        super().__init__(parameters, **options)
        self.lattice_periods = (parameters.l_a, parameters.l_z)

    # Normal parts ------------------------------------------------------------
    def psi1(self, gn: np.ndarray, order: int = 0):
        """``Psi_1`` [nN/nm], ``p_1 = -dPsi_1/dg_n`` [nN/nm^2], ``p_1'`` [nN/nm^3] (Eqs. (e:psi1), (e:p1))."""
        return forms.lj_10_4(gn, self.parameters.p01, self.parameters.g01, order)

    def psi2(self, gn: np.ndarray, order: int = 0):
        """``Psi_2`` [nN/nm], ``p_2 = -dPsi_2/dg_n`` [nN/nm^2], ``p_2'`` [nN/nm^3] (Eqs. (e:psi2), (e:p2))."""
        return forms.exponential(gn, self.parameters.p02, self.parameters.g02, order)

    def fourier_modes(self, gn):
        """``PsiT = cos(k1.g) + cos(k2.g) + cos(k3.g)`` with the first reciprocal shell
        ``k1 = (4 pi/l_a, 0)``, ``k2,3 = (2 pi/l_a, +-2 pi/l_z)`` [1/nm] (Eq. (e:Psit))."""
        gn = np.asarray(gn, dtype=float)
        l_a, l_z = self.lattice_periods
        k = np.array([[4.0 * math.pi / l_a, 0.0], [2.0 * math.pi / l_a, 2.0 * math.pi / l_z],
                      [2.0 * math.pi / l_a, -2.0 * math.pi / l_z]])
        psi2 = self.psi2(gn)[0]
        return self.psi1(gn)[0], np.repeat(psi2[..., None], 3, axis=-1), k

    def _evaluate(self, gap: np.ndarray, order: int, fields) -> LawEvaluation:
        gn, ga, gz = gap[..., 0], gap[..., 1], gap[..., 2]
        l_a, l_z = self.lattice_periods
        n1 = self.psi1(gn, order)
        n2 = self.psi2(gn, order)
        psit, tbar, dtbar = registry_potential(ga, gz, l_a, l_z, order)
        energy = n1[0] + n2[0] * psit
        if order == 0:
            return LawEvaluation(0, energy)
        traction = np.empty(gap.shape)
        traction[..., 0] = n1[1] + n2[1] * psit                  # p, Eq. (e:p2) with S = 1
        traction[..., 1:] = n2[0][..., None] * tbar              # Eq. (e:tc2) with S = 1
        if order == 1:
            return LawEvaluation(1, energy, traction)
        tangent = np.empty(gap.shape + (3,))
        tangent[..., 0, 0] = n1[2] + n2[2] * psit                # C_nn, Eq. (e:dp)
        tangent[..., 0, 1:] = -n2[1][..., None] * tbar           # dp/dg_cc = -p_2 tbar
        tangent[..., 1:, 0] = tangent[..., 0, 1:]
        tangent[..., 1:, 1:] = n2[0][..., None, None] * dtbar    # Psi_2 d tbar/d g_cc
        return LawEvaluation(2, energy, traction, tangent)
