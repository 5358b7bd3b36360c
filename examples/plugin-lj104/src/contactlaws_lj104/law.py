"""Surface-integrated Lennard-Jones 10-4 law between two flat sheets.

Integrating the 12-6 pair potential ``4 eps ((sigma/r)^12 - (sigma/r)^6)``
over two infinite flat sheets of areal density ``rho`` (Steele, Surf. Sci. 36,
317 (1973); Girifalco, Hodak & Lee, PRB 62, 13104 (2000)) gives the energy per
area of one sheet

    Psi(g_n) = 2 pi rho^2 eps sigma^2 [ (2/5) (sigma/g_n)^10 - (sigma/g_n)^4 ]   [nN/nm]

with its minimum ``-(6/5) pi rho^2 eps sigma^2`` at ``g_n = sigma``. It has no
corrugation: it does not depend on the tangential gaps (``lattice_periods``
None, ``symmetry`` "none"). It is the same functional form as ``Psi_1`` of the
paper's Eq. (psi1) with ``p01 = 8 pi rho^2 eps sigma`` (= 4 A / sigma) and ``g01 = sigma``.

Units: lengths nm, energies nN nm, densities 1/nm^2.
"""
from __future__ import annotations

import math

import numpy as np

from contactlaws import ContactLaw, LawEvaluation, LawParameters, PositiveFinite, quantity

#: 1 eV in nN nm (CODATA 2018: 1 eV = 1.602176634e-19 J, 1 J = 1e18 nN nm).
EV_IN_NN_NM = 1.602176634e-19 * 1e18


class LJ104Parameters(LawParameters):
    """Parameters of the 10-4 law."""

    sigma: PositiveFinite = quantity("nm", "LJ length sigma (equilibrium separation of the sheets)")
    epsilon: PositiveFinite = quantity("nN nm", "LJ well depth epsilon of one atom pair")
    rho: PositiveFinite = quantity("1/nm^2", "areal atom density of each sheet")


def carbon_parameters(sigma_nm: float = 0.34, epsilon_meV: float = 2.8437, a_cc_nm: float = 0.1397) -> dict:
    """Values for graphene: ``epsilon`` from meV, ``rho = 4 / (3 sqrt(3) a_cc^2)``
    (two atoms per hexagon of area ``3 sqrt(3) a_cc^2 / 2``)."""
    return {"sigma": sigma_nm, "epsilon": epsilon_meV * 1e-3 * EV_IN_NN_NM,
            "rho": 4.0 / (3.0 * math.sqrt(3.0) * a_cc_nm**2)}


class LJ104Law(ContactLaw):
    """``Psi = 2 pi rho^2 eps sigma^2 [(2/5)(sigma/g_n)^10 - (sigma/g_n)^4]`` [nN/nm]."""

    description = "surface-integrated Lennard-Jones 10-4 law between two flat sheets (no corrugation)"
    lattice_periods = None
    symmetry = "none"

    @property
    def amplitude(self) -> float:
        """``2 pi rho^2 eps sigma^2`` [nN/nm]."""
        P = self.parameters
        return 2.0 * math.pi * P.rho**2 * P.epsilon * P.sigma**2

    def _evaluate(self, gap: np.ndarray, order: int, fields) -> LawEvaluation:
        s = self.parameters.sigma
        A = self.amplitude
        r = s / gap[..., 0]
        r4 = r**4
        r10 = r4 * r4 * r * r
        energy = A * (0.4 * r10 - r4)
        if order == 0:
            return LawEvaluation(0, energy)
        traction = np.zeros(gap.shape)
        # p = -dPsi/dg_n = (4 A / sigma) (r^11 - r^5)
        traction[..., 0] = (4.0 * A / s) * (r10 - r4) * r
        if order == 1:
            return LawEvaluation(1, energy, traction)
        tangent = np.zeros(gap.shape + (3,))
        # dp/dg_n = -(4 A / sigma^2) (11 r^12 - 5 r^6)
        tangent[..., 0, 0] = -(4.0 * A / (s * s)) * (11.0 * r10 - 5.0 * r4) * r * r
        return LawEvaluation(2, energy, traction, tangent)
