"""The walls' mirror symmetries, and the relative orientations where they make a pair's registry torque vanish.

A mirror or glide plane of a wall contains its axis: ``(x, theta) -> (x + tau, 2 beta - theta)``, plane angle
``beta`` [rad] (mod pi), translation ``tau`` [nm] along the axis (0 for a mirror). Where one plane with the same
``tau`` maps both walls of a pair onto themselves, it maps the pair at ``(u, phi_s + d)`` onto the pair at
``(u, phi_s - d)`` (``u`` the walls' relative axial displacement, ``phi`` the inner wall's turn): the interaction
energy is even in ``d``, so its moment about the axis vanishes at ``phi_s`` for every ``u``. Chiral walls have no
such plane.

Measured (``docs/validation.md``): in flexible LJ statics of CNT(15,15) in CNT(20,20), with the walls free to turn,
the inner wall sits 0.5 degrees (8.72687e-3 rad) from the built orientation at every loaded point, a glide-symmetric
orientation of this module's (8.72665e-3 rad).

Atoms as :func:`cntatomistic.structures.nanotube` builds them (the lattice walls' and the statics' own).
"""
from __future__ import annotations

import math

import numpy as np

from contactlaws.nanotube import Nanotube, common_axial_period

from .structures import A_CC, nanotube

#: positions [nm] that a symmetry must match (the builder's are exact to rounding)
MATCH_TOL = 1e-6


def _embed(x: np.ndarray, theta: np.ndarray, radius: float, length: float) -> np.ndarray:
    """Points on the (periodic axis) x (circumference) torus in 4-d, distances about those on the wall [nm]."""
    c = length / (2.0 * math.pi)
    return np.c_[c * np.cos(x / c), c * np.sin(x / c), radius * np.cos(theta), radius * np.sin(theta)]


def wall_planes(n: int, m: int, length: float, a_cc: float = A_CC) -> list[tuple[float, float]]:
    """The mirror and glide planes of an ideal CNT(n, m), periodic over ``length`` [nm] (whole axial periods):
    ``[(beta [rad] in [0, pi), tau [nm] in [0, length))]``, every plane that maps its atoms onto themselves."""
    from scipy.spatial import cKDTree

    geo = Nanotube(n, m, a_cc)
    cells = round(length / geo.axial_period)
    if cells < 1 or abs(cells * geo.axial_period - length) > 1e-6:
        raise ValueError(f"length must be whole axial periods of CNT({n},{m}) ({geo.axial_period:.6f} nm; got "
                         f"{length} nm)")
    X, _ = nanotube(n, m, cells, a_cc)
    x, theta = X[:, 0], np.arctan2(X[:, 2], X[:, 1])
    tree = cKDTree(_embed(x, theta, geo.radius, length))
    planes = set()
    for j in range(len(X)):                     # a plane maps atom 0 onto some atom j
        beta, tau = 0.5 * (theta[0] + theta[j]), x[j] - x[0]
        d, _ = tree.query(_embed(x + tau, 2.0 * beta - theta, geo.radius, length))
        if d.max() < MATCH_TOL:
            planes.add((round(beta % math.pi, 12), round(tau % length, 9) % length))
    return sorted(planes)


def symmetric_orientations(inner: tuple[int, int], outer: tuple[int, int], a_cc: float = A_CC,
                           classes: bool = True) -> list[float]:
    """The inner wall's turns ``phi_s`` [rad] about the axis, from the pair as built, where a plane of both walls
    coincides (module docstring), one per class: turns that the pair's rotational symmetry
    (``2 pi / lcm(gcd(n_i, m_i), gcd(n_o, m_o))``) or a mirror image through another ``phi_s`` relate are one
    class, represented by its turn nearest 0, in (-period / 2, period / 2]. Empty for a chiral wall."""
    length = common_axial_period([Nanotube(*inner, a_cc), Nanotube(*outer, a_cc)])
    if length is None:
        raise ValueError(f"CNT{tuple(inner)} and CNT{tuple(outer)} are axially incommensurate: no common period")
    p_in, p_out = (wall_planes(*w, length, a_cc) for w in (inner, outer))
    period = 2.0 * math.pi / math.lcm(math.gcd(*inner), math.gcd(*outer))
    tol = 1e-9

    def wrap(phi: float) -> float:                     # into (-period / 2, period / 2]
        r = (phi + period / 2) % period - period / 2
        return period / 2 if abs(r + period / 2) < tol else r

    found = []
    for b_i, t_i in p_in:
        for b_o, t_o in p_out:
            if min(abs(t_i - t_o), length - abs(t_i - t_o)) < 1e-6:
                for k in (0, 1):                       # the plane beta_o = beta_i + phi (mod pi, and mod period)
                    phi = wrap(b_o - b_i + k * math.pi)
                    if all(abs(wrap(phi - f)) > tol for f in found):
                        found.append(phi)
    if not classes:
        return sorted(found)
    groups: list[list[float]] = []
    for phi in sorted(found, key=abs):
        for c in groups:
            if any(abs(wrap(2 * s - phi - f)) < tol for s in found for f in c):
                c.append(phi)
                break
        else:
            groups.append([phi])
    return [c[0] for c in groups]
