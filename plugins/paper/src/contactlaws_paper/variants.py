"""Variants that apply to any registered law.

* ``curvature``: ``Psi_c = S Psi`` with ``S = 1 - H_0 G_n + kappa_0 G_n^2 / 4``
  (Eq. (e:Psic)). ``S`` depends on reference quantities only, so traction and
  tangent scale by the same ``S``.
* ``strain``: lattice periods ``l_a = lambda_a L_a``, ``l_z = lambda_z L_z``
  (Remark r:strain). For a law that depends on the tangential gaps only through
  ``g_a / l_a`` and ``g_z / l_z`` (the contract of ``lattice_periods``) this is
  the base law at ``(g_n, g_a / lambda_a, g_z / lambda_z)``, with the chain rule
  applied to traction and tangent. The stretches are per-point data; their own
  variation is not linearized (as in the paper).
"""
from __future__ import annotations

import numpy as np

from contactlaws import ContactLaw, GapError, LawEvaluation


class _Wrapped(ContactLaw):
    """A law built on another one; it forwards the identifying attributes."""

    extra_fields: tuple[str, ...] = ()

    def __init__(self, base: ContactLaw) -> None:
        super().__init__(base.parameters, below_limit=base.below_limit)
        self.base = base
        self.name, self.parameter_set, self.plugin = base.name, base.parameter_set, base.plugin
        self.variants = base.variants
        self.required_fields = base.required_fields + tuple(
            f for f in self.extra_fields if f not in base.required_fields)
        self.lattice_periods = base.lattice_periods
        self.symmetry = base.symmetry
        self.gap_range = base.gap_range
        self.tangential_range = base.tangential_range
        self.conservative_gap_min = base.conservative_gap_min

    def _base_fields(self, fields):
        return {k: fields[k] for k in self.base.required_fields}

    def fourier_modes(self, gn):
        return self.base.fourier_modes(gn)


class CurvatureCorrected(_Wrapped):
    """``Psi_c = S Psi`` (Eq. (e:Psic)); needs ``mean_curvature`` [1/nm],
    ``gaussian_curvature`` [1/nm^2] and ``reference_gap`` [nm] per point."""

    description = "curvature correction Psi_c = S Psi, S = 1 - H0 Gn + K0 Gn^2/4 (Eq. (e:Psic))"
    extra_fields = ("mean_curvature", "gaussian_curvature", "reference_gap")

    @staticmethod
    def factor(mean_curvature, gaussian_curvature, reference_gap) -> np.ndarray:
        """``S = 1 - H_0 G_n + kappa_0 G_n^2 / 4`` (Eq. (e:Psic)), dimensionless."""
        G = np.asarray(reference_gap, dtype=float)
        return 1.0 - np.asarray(mean_curvature) * G + np.asarray(gaussian_curvature) * G * G / 4.0

    def _evaluate(self, gap, order, fields):
        S = self.factor(fields["mean_curvature"], fields["gaussian_curvature"], fields["reference_gap"])
        if np.any(S <= 0.0):
            raise GapError(f"curvature correction factor S = 1 - H0 Gn + K0 Gn^2/4 is {S.min():.4g} <= 0: "
                           "the curvature radius is below half the reference gap (Eq. (e:Psic))")
        return self.base._evaluate(gap, order, self._base_fields(fields)).scaled(S)


class StrainAdjusted(_Wrapped):
    """Strain-adjusted lattice periods (Remark r:strain); needs ``stretch_a``,
    ``stretch_z`` (dimensionless) per point."""

    description = "strain-adjusted lattice periods l_a = lambda_a L_a, l_z = lambda_z L_z (Remark r:strain)"
    extra_fields = ("stretch_a", "stretch_z")

    def __init__(self, base: ContactLaw) -> None:
        if base.lattice_periods is None:
            raise TypeError(f"variant 'strain' needs a law with lattice periods; {base.name!r} declares none")
        super().__init__(base)

    def fourier_modes(self, gn):
        return None  # per-point periods: no global Fourier form

    def _evaluate(self, gap, order, fields):
        la, lz = fields["stretch_a"], fields["stretch_z"]
        if np.any(la <= 0.0) or np.any(lz <= 0.0):
            raise GapError("stretches stretch_a and stretch_z must be > 0")
        scale = np.stack([np.ones_like(la), 1.0 / la, 1.0 / lz], axis=-1)
        ev = self.base._evaluate(gap * scale, order, self._base_fields(fields))
        if order == 0:
            return ev
        traction = ev.traction * scale
        tangent = ev.tangent * scale[..., :, None] * scale[..., None, :] if order == 2 else None
        return LawEvaluation(order, ev.energy, traction, tangent)
