"""Graphene lattice and nanotube geometry from the chirality (n, m).

Formulas (Dresselhaus et al. 1995, as used in paper Secs. 3.4, 6.1-6.3):

* radius ``R = sqrt(3) a_cc sqrt(n^2 + nm + m^2) / (2 pi)``              (Sec. 6.1.1)
* chiral angle ``cos theta = (2n+m) / (2 sqrt(n^2+nm+m^2))``,
  ``sin theta = sqrt(3) m / (2 sqrt(n^2+nm+m^2))``                        (Eq. (e:gaz))
* axial unit-cell length ``T = sqrt(3) L_c / d_R``, ``d_R = gcd(2n+m, 2m+n)``  (Sec. 6.2.1)
* atoms per unit cell ``4 (n^2+nm+m^2) / d_R``
* rotational symmetry order ``gcd(n, m)``; torque period of a pair
  ``gcd(n1, n2) / (n1 n2) * 2 pi`` with the orders ``n1, n2``          (Sec. 6.3.1)

Lengths in nm, angles in rad.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

A_CC = 0.1397  # nm, C-C bond length (Table potential_param)


def _squarefree_split(k: int) -> tuple[int, int]:
    """``k = f^2 * s`` with ``s`` square-free; returns ``(f, s)``."""
    f, s, p = 1, 1, 2
    while p * p <= k:
        while k % (p * p) == 0:
            k //= p * p
            f *= p
        if k % p == 0:
            k //= p
            s *= p
        p += 1
    return f, s * k


class MisalignedError(ValueError):
    """A tube pair with different chiral angles (rotated lattices): outside the aligned-lattice law."""


class ChiralityError(ValueError):
    """An invalid chirality (n, m)."""


@dataclass(frozen=True)
class Nanotube:
    """A single-walled nanotube ``(n, m)`` with bond length ``a_cc`` [nm]."""

    n: int
    m: int
    a_cc: float = A_CC

    def __post_init__(self) -> None:
        for name in ("n", "m"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int):
                raise ChiralityError(f"chirality index {name} must be an integer, got {v!r}")
        if self.n < 0 or self.m < 0 or self.m > self.n:
            raise ChiralityError(f"chirality (n, m) = ({self.n}, {self.m}) must satisfy 0 <= m <= n "
                                 "(other index pairs are lattice-equivalent or mirror images)")
        if self.n == 0:
            raise ChiralityError("chirality (0, 0) has no circumference")
        if not (math.isfinite(self.a_cc) and self.a_cc > 0):
            raise ChiralityError(f"a_cc must be a positive length in nm, got {self.a_cc!r}")

    @property
    def index_norm2(self) -> int:
        """``n^2 + n m + m^2``."""
        return self.n * self.n + self.n * self.m + self.m * self.m

    @property
    def circumference(self) -> float:
        """``L_c = |C_h| = sqrt(3) a_cc sqrt(n^2+nm+m^2)`` [nm]."""
        return math.sqrt(3.0) * self.a_cc * math.sqrt(self.index_norm2)

    @property
    def radius(self) -> float:
        """Unrelaxed radius [nm] (Sec. 6.1.1)."""
        return self.circumference / (2.0 * math.pi)

    @property
    def cos_theta(self) -> float:
        return (2 * self.n + self.m) / (2.0 * math.sqrt(self.index_norm2))

    @property
    def sin_theta(self) -> float:
        return math.sqrt(3.0) * self.m / (2.0 * math.sqrt(self.index_norm2))

    @property
    def chiral_angle(self) -> float:
        """``theta`` [rad]: 0 for zigzag (armchair direction along the axis), pi/6 for armchair."""
        return math.atan2(math.sqrt(3.0) * self.m, 2 * self.n + self.m)

    @property
    def d_R(self) -> int:
        return math.gcd(2 * self.n + self.m, 2 * self.m + self.n)

    @property
    def axial_period(self) -> float:
        """Axial unit-cell length ``T = sqrt(3) L_c / d_R`` [nm]."""
        return math.sqrt(3.0) * self.circumference / self.d_R

    @property
    def atoms_per_cell(self) -> int:
        return 4 * self.index_norm2 // self.d_R

    @property
    def rotational_order(self) -> int:
        """Order of the rotational symmetry about the axis, ``gcd(n, m)``."""
        return math.gcd(self.n, self.m)

    @property
    def kind(self) -> str:
        return "zigzag" if self.m == 0 else "armchair" if self.m == self.n else "chiral"

    def _axial_period_exact(self) -> tuple[Fraction, int]:
        """``T = 3 a_cc sqrt(s) * q`` with square-free ``s`` and rational ``q``."""
        f, s = _squarefree_split(self.index_norm2)
        return Fraction(f, self.d_R), s

    def __str__(self) -> str:
        return f"({self.n},{self.m})"


def common_axial_period(tubes) -> float | None:
    """Least common multiple of the tubes' axial unit cells [nm] (exact rational arithmetic);
    None if two of them are incommensurate (different square-free parts)."""
    exact = [t._axial_period_exact() for t in tubes]
    if len({s for _, s in exact}) != 1:
        return None
    lcm = Fraction(math.lcm(*(q.numerator for q, _ in exact)), math.gcd(*(q.denominator for q, _ in exact)))
    return 3.0 * tubes[0].a_cc * math.sqrt(exact[0][1]) * float(lcm)


@dataclass(frozen=True)
class TubePair:
    """A coaxial pair: ``inner`` inside ``outer``."""

    inner: Nanotube
    outer: Nanotube

    def __post_init__(self) -> None:
        if self.outer.radius <= self.inner.radius:
            raise ChiralityError(f"outer tube {self.outer} (R = {self.outer.radius:.4f} nm) must be wider than "
                                 f"inner tube {self.inner} (R = {self.inner.radius:.4f} nm)")
        if self.inner.a_cc != self.outer.a_cc:
            raise ChiralityError("inner and outer tube must have the same a_cc")

    @classmethod
    def from_indices(cls, inner: tuple[int, int], outer: tuple[int, int], a_cc: float = A_CC) -> "TubePair":
        return cls(Nanotube(*inner, a_cc=a_cc), Nanotube(*outer, a_cc=a_cc))

    @property
    def aligned(self) -> bool:
        """True if both chiral vectors are parallel (same chiral angle).

        Only then is the lattice interference ``2 pi G_n`` of Eq. (e:g2) a lattice
        translation of the master around the circumference, so that the
        continuum gap is periodic (Sec. 3.3); other pairs are rotated
        (incommensurate, Moire) bilayers outside the paper's aligned-lattice law.
        """
        return self.inner.n * self.outer.m == self.outer.n * self.inner.m

    def require_aligned(self) -> None:
        """Raise :class:`MisalignedError` unless the chiral angles agree: the one refusal of every fidelity
        (closed form, rigid quadrature, shell FE with one or all walls deformable) until rotated lattices
        are modelled."""
        if not self.aligned:
            raise MisalignedError(
                f"tubes {self} have different chiral angles ({math.degrees(self.inner.chiral_angle):.3f} and "
                f"{math.degrees(self.outer.chiral_angle):.3f} deg): the lattices are rotated against each other, "
                "the aligned-lattice law does not apply and the interference term of Eq. (e:g2) jumps at the seam "
                "(results would depend on where the seam is)")

    @property
    def gap(self) -> float:
        """Initial radial gap ``G_n = R_out - R_in`` [nm]."""
        return self.outer.radius - self.inner.radius

    @property
    def registry_wavenumbers(self) -> tuple[float, float, float]:
        """Waves around the circumference of each first-shell harmonic of the pair's registry (moire) pattern: the
        interference term of Eq. (e:g2) sweeps the tangential gap by ``2 pi G_n`` around it, so a harmonic ``b``
        makes ``|b . c| G_n`` waves (``c`` the unit circumferential direction, at ``90 deg - theta`` from the
        armchair axis; ``|b| = 4 pi / (3 a_cc)`` at 0 and +-60 deg). (26,0)@(35,0): 0, 9, 9; (15,15)@(20,20): 10, 5, 5."""
        phi = math.pi / 2 - self.inner.chiral_angle
        b = 4.0 * math.pi / (3.0 * self.inner.a_cc)
        return tuple(b * self.gap * abs(math.cos(phi - a)) for a in (0.0, math.pi / 3, -math.pi / 3))

    @property
    def registry_wavenumber(self) -> float:
        """The most waves of :attr:`registry_wavenumbers`: (26,0)@(35,0): 9; (15,15)@(20,20): 10."""
        return max(self.registry_wavenumbers)

    @property
    def mean_radius(self) -> float:
        """Mid-surface radius ``Rbar = (R_in + R_out) / 2`` [nm] (Sec. 3.2)."""
        return 0.5 * (self.outer.radius + self.inner.radius)

    @property
    def commensurate(self) -> bool:
        """True if the axial unit cells have a rational length ratio."""
        return self.inner._axial_period_exact()[1] == self.outer._axial_period_exact()[1]

    @property
    def axial_period(self) -> float | None:
        """Common axial period (least common multiple of the unit cells) [nm], None if incommensurate."""
        return common_axial_period([self.inner, self.outer])

    @property
    def torque_period(self) -> float:
        """Rotational period of the interaction ``2 pi gcd(n1,n2)/(n1 n2)`` [rad] (Sec. 6.3.1)."""
        n1, n2 = self.inner.rotational_order, self.outer.rotational_order
        return 2.0 * math.pi * math.gcd(n1, n2) / (n1 * n2)

    def __str__(self) -> str:
        return f"{self.inner}@{self.outer}"


#: The three double-walled tubes of the paper (Table cnt_geo).
PAPER_CASES: dict[int, TubePair] = {
    1: TubePair.from_indices((26, 0), (35, 0)),
    2: TubePair.from_indices((15, 15), (20, 20)),
    3: TubePair.from_indices((21, 9), (28, 12)),
}

#: Lengths (unit cells, nm) of Table cnt_geo and relaxed radii of Table cnt_geo_after_relax
#: (combined DWCNT relaxation: r_i, r_o [nm]).
PAPER_CASE_DATA: dict[int, dict[str, float]] = {
    1: {"unit_cells": 24, "length": 10.0584, "r_inner_relaxed": 1.0036, "r_outer_relaxed": 1.3466},
    2: {"unit_cells": 42, "length": 10.1626, "r_inner_relaxed": 0.9997, "r_outer_relaxed": 1.3362},
    3: {"unit_cells": 3, "length": 11.1751, "r_inner_relaxed": 1.0281, "r_outer_relaxed": 1.3689},
}


def parse_pair(text: str) -> TubePair:
    """Parse ``"(26,0)@(35,0)"`` or ``"26,0@35,0"`` or ``"case1"``."""
    t = text.strip().lower().replace(" ", "")
    if t.startswith("case") and t[4:].isdigit() and int(t[4:]) in PAPER_CASES:
        return PAPER_CASES[int(t[4:])]
    try:
        a, b = t.split("@")
        inner = tuple(int(v) for v in a.strip("()").split(","))
        outer = tuple(int(v) for v in b.strip("()").split(","))
        if len(inner) != 2 or len(outer) != 2:
            raise ValueError
    except ValueError:
        raise ChiralityError(f"cannot parse tube pair {text!r}; write e.g. '(26,0)@(35,0)' or 'case1'") from None
    return TubePair.from_indices(inner, outer)  # type: ignore[arg-type]


#: keys of a wall material set that give the free (stress-free) radius of a rolled wall [nm^2]
ROLLING_KEYS = ("radius_excess_zigzag", "radius_excess_armchair")


def free_radius(tube: Nanotube, values: dict | None = None) -> float:
    """The radius [nm] at which a wall of chirality ``tube`` is stress-free: ``R + e(theta) / R`` with the chirality
    radius ``R`` and ``e(theta) = e_a + (e_z - e_a) cos^2(3 theta)`` interpolating the radius excess of zigzag
    (``theta = 0``) and armchair (``pi/6``) walls [nm^2], the keys :data:`ROLLING_KEYS` of a material set (measured
    by relaxing single walls with an atomistic potential: the bonds of a rolled sheet stretch with its curvature).
    Without them (``values`` None or the keys absent) the chirality radius."""
    values = values or {}
    e_z, e_a = (float(values.get(k, 0.0)) for k in ROLLING_KEYS)
    e = e_a + (e_z - e_a) * math.cos(3.0 * tube.chiral_angle) ** 2
    return tube.radius + e / tube.radius
