"""Multi-shell Fourier expansion of the bilayer registry energy.

``Psi = Psi_1(g_n) + sum_{k=1}^{K} Psi_2^(k)(g_n) PsiT^(k)(g_a, g_z)``

* ``Psi_1`` as Eq. (e:psi1) of Mokhalingam, Gupta & Sauer (2024);
* ``Psi_2^(k) = p0_k g0_k exp(-g_n / g0_k)`` (the paper's Eq. (e:psi2) per shell;
  ``p0_k`` may be negative for k > 1);
* ``PsiT^(k) = sum_{b in shell k, one of each +-b} cos(b . g_t)`` over the k-th
  orbit of reciprocal lattice vectors under the point group of the bilayer
  registry (6-fold rotations about AA and the mirrors), so each term has the
  stacking symmetries of the registry. Shell 1 is ``{(4pi/l_a, 0),
  (2pi/l_a, +-2pi/l_z)}``, i.e. the paper's Eq. (e:Psit): ``K = 1`` reproduces
  the paper's law exactly.

Reciprocal vectors are ``b = (2 pi p / l_a, 2 pi q / l_z)`` with integers
``p + q`` even (dual to the lattice translations ``(l_a/2, +-l_z/2)``).
Orbits are ordered by ``|b|`` (then by the smallest ``|p|``); equal-length
orbits that no symmetry maps onto each other are separate shells.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from contactlaws import (ContactLaw, Finite, HexagonalLatticeParameters, LawEvaluation, PositiveFinite, forms,
                         quantity)


class ShellTerm(BaseModel):
    """Decay law of one shell: ``Psi_2^(k) = a g0 exp(-g_n / g0) [+ a' g0' exp(-g_n / g0')]``.

    One exponential by default (as the paper's Eq. (e:psi2)); a second one
    (``amplitude2``, ``decay2``) lets a shell coefficient change sign with the gap.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")
    amplitude: Finite = quantity("nN/nm^2", "pressure scale p0_k of the shell (any sign)")
    decay: PositiveFinite = quantity("nm", "decay length g0_k of the shell")
    amplitude2: Finite = quantity("nN/nm^2", "pressure scale of an optional second exponential", default=0.0)
    decay2: PositiveFinite = quantity("nm", "decay length of the optional second exponential", default=0.01)


class MultiShellParameters(HexagonalLatticeParameters):
    p01: PositiveFinite = quantity("nN/nm^2", "pressure scale of Psi_1 (Eq. (e:psi1))")
    g01: PositiveFinite = quantity("nm", "length scale of Psi_1 (Eq. (e:psi1))")
    shells: list[ShellTerm] = Field(min_length=1, max_length=12,
                                    description="decay laws of shells 1..K of the reciprocal lattice")
    corrugation_curvature: float | list[float] = quantity(
        "nm^2", "b: on a curved bilayer of mean radius Rbar every shell's term is scaled by max(0, 1 - b / Rbar^2) "
        "(0: the flat law), or shell k's by max(0, 1 - b_k / Rbar^2) (a list, one per shell); Rbar from the slave's "
        "mean_curvature and reference_gap fields, which the law then requires", default=0.0)

    @model_validator(mode="after")
    def _check_curvature(self) -> "MultiShellParameters":
        b = self.corrugation_curvature
        values = b if isinstance(b, list) else [b]
        if isinstance(b, list) and len(b) != len(self.shells):
            raise ValueError(f"corrugation_curvature: one value per shell ({len(self.shells)}), got {len(b)}")
        if not all(math.isfinite(v) and abs(v) < 1.0 for v in values):
            raise ValueError(f"corrugation_curvature: each b must be finite with |b| < 1 nm^2, got {b!r}")
        if not isinstance(b, list) and b < 0.0:
            raise ValueError(f"corrugation_curvature: a single b must be >= 0 nm^2, got {b!r}")
        return self

    @property
    def curved(self) -> bool:
        """Whether the corrugation depends on the curvature fields (any b non-zero)."""
        b = self.corrugation_curvature
        return any(v != 0.0 for v in (b if isinstance(b, list) else [b]))


def _rotate60(p: int, q: int) -> tuple[int, int]:
    # 60-degree rotation of b = (2 pi p / l_a, 2 pi q / l_z) in the physical plane
    return (p - 3 * q) // 2, (p + q) // 2


@lru_cache(maxsize=None)
def reciprocal_shells(count: int) -> tuple[tuple[tuple[int, int], ...], ...]:
    """The first ``count`` shells as tuples of integer pairs ``(p, q)``, one of each ``+-b``."""
    if count < 1:
        raise ValueError("count must be >= 1")
    radius = 4
    while True:
        vecs = [(p, q) for p in range(-radius, radius + 1) for q in range(-radius, radius + 1)
                if (p + q) % 2 == 0 and (p, q) != (0, 0)]
        seen: set[tuple[int, int]] = set()
        orbits = []
        for v in sorted(vecs, key=lambda v: (v[0] ** 2 + 3 * v[1] ** 2, abs(v[0]), v)):
            if v in seen:
                continue
            orbit = set()
            frontier = [v]
            while frontier:
                w = frontier.pop()
                if w in orbit:
                    continue
                orbit.add(w)
                frontier += [_rotate60(*w), (w[0], -w[1]), (-w[0], -w[1])]
            seen |= orbit
            norm = v[0] ** 2 + 3 * v[1] ** 2
            half = tuple(sorted(w for w in orbit if w > (-w[0], -w[1])))   # one of each +-b
            orbits.append((norm, half))
        # orbits are complete only if their norm is well inside the search box
        complete = [o for o in orbits if o[0] < (radius - 1) ** 2]
        if len(complete) >= count:
            return tuple(o[1] for o in complete[:count])
        radius *= 2


class MultiShellLaw(ContactLaw):
    """Multi-shell registry law (see module docstring), energy per reference area [nN/nm]."""

    description = "multi-shell Fourier expansion over the hexagonal reciprocal lattice (K = 1: paper's law)"
    symmetry = "hexagonal"

    def __init__(self, parameters: MultiShellParameters, **options) -> None:
        super().__init__(parameters, **options)
        P = parameters
        self.lattice_periods = (P.l_a, P.l_z)
        shells = reciprocal_shells(len(P.shells))
        pq = np.array([v for shell in shells for v in shell], dtype=float)
        self.shell_index = np.concatenate([np.full(len(s), k) for k, s in enumerate(shells)])
        self.wavevectors = 2.0 * math.pi * pq / np.array([P.l_a, P.l_z])      # (M, 2) [1/nm]
        self._shell_matrix = (self.shell_index[:, None] == np.arange(len(shells))[None, :]).astype(float)
        self.amplitudes = np.array([[s.amplitude, s.amplitude2] for s in P.shells])   # (K, 2)
        self.decays = np.array([[s.decay, s.decay2] for s in P.shells])
        if P.curved:
            self.required_fields = ("mean_curvature", "reference_gap")

    def corrugation_factor(self, fields) -> np.ndarray | float:
        """``max(0, 1 - b / Rbar^2)`` (dimensionless) with ``Rbar = 1/(2|H0|) - sign(H0) G_n / 2``, the mean radius of
        the pair seen from the slave (``H0 = s / (2 R_s)`` signed towards the master, ``G_n`` the reference gap: the
        fields of :meth:`contactlaws.kinematics.RigidCylinder.slave_fields`); 1 for ``b = 0`` or a flat slave. With
        one ``b`` per shell, shape ``(..., K)``. Zero below ``Rbar = sqrt(b)``, where the fit's extrapolation ends
        (reference fields only: no derivative of the factor enters the traction or the tangent)."""
        b = self.parameters.corrugation_curvature
        if not self.parameters.curved:
            return 1.0
        H = np.asarray(fields["mean_curvature"], dtype=float)
        G = np.asarray(fields["reference_gap"], dtype=float)
        curved = H != 0.0
        R_bar = 0.5 / np.abs(np.where(curved, H, 1.0)) - np.sign(H) * G / 2.0
        inv2 = np.where(curved, 1.0 / R_bar, 0.0) ** 2
        if isinstance(b, list):
            return np.maximum(0.0, 1.0 - np.asarray(b) * inv2[..., None])
        return np.maximum(0.0, 1.0 - b * inv2)

    @property
    def shell_count(self) -> int:
        return len(self.decays)

    def psi1(self, gn, order=0):
        """``Psi_1`` (Eq. (e:psi1)) and its derivatives, see :func:`contactlaws.forms.lj_10_4`."""
        return forms.lj_10_4(gn, self.parameters.p01, self.parameters.g01, order)

    def psi2(self, gn, order=0):
        """Per-shell ``Psi_2^(k)`` [nN/nm] and its ``-d/dg_n`` [nN/nm^2], ``d^2/dg_n^2``; shape (..., K)."""
        terms = forms.exponential(np.asarray(gn)[..., None, None], self.amplitudes, self.decays, order)
        return [t.sum(axis=-1) for t in terms]                                        # (..., K, 2) -> (..., K)

    def fourier_modes(self, gn):
        if self.parameters.curved:
            return None                          # the corrugation depends on the curvature fields per point
        gn = np.asarray(gn, dtype=float)
        psi2 = self.psi2(gn)[0]
        return self.psi1(gn)[0], psi2[..., self.shell_index], self.wavevectors

    def _evaluate(self, gap, order, fields):
        gn = gap[..., 0]
        l_a, l_z = self.lattice_periods
        gt = np.stack([np.fmod(gap[..., 1], l_a), np.fmod(gap[..., 2], l_z)], axis=-1)  # exact reduction
        phase = gt @ self.wavevectors.T                                  # (..., M)
        n1, n2 = self.psi1(gn, order), self.psi2(gn, order)
        if self.parameters.curved:               # reference quantities only: derivatives scale alike
            f = np.asarray(self.corrugation_factor(fields), dtype=float)
            f = f if isinstance(self.parameters.corrugation_curvature, list) else f[..., None]
            n2 = [t * f for t in n2]
        idx = self.shell_index

        cos = np.cos(phase)
        psit = cos @ self._shell_matrix                                   # (..., K)
        energy = n1[0] + (n2[0] * psit).sum(axis=-1)
        if order == 0:
            return LawEvaluation(0, energy)
        sin = np.sin(phase)
        amp = n2[0][..., idx]                                           # Psi_2 of each term
        traction = np.empty(gap.shape)
        traction[..., 0] = n1[1] + (n2[1] * psit).sum(axis=-1)
        traction[..., 1:] = (amp * sin) @ self.wavevectors             # -d/dg_t of sum A cos(b.g)
        if order == 1:
            return LawEvaluation(1, energy, traction)
        tangent = np.empty(gap.shape + (3,))
        tangent[..., 0, 0] = n1[2] + (n2[2] * psit).sum(axis=-1)
        dt_n = -(n2[1][..., idx] * sin) @ self.wavevectors              # d t_n / d g_t
        tangent[..., 0, 1:] = dt_n
        tangent[..., 1:, 0] = dt_n
        tangent[..., 1:, 1:] = np.einsum("...m,mi,mj->...ij", amp * cos, self.wavevectors, self.wavevectors)
        return LawEvaluation(2, energy, traction, tangent)
