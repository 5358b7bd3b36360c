"""Exact analytic reference surfaces X(theta1, theta2) with a displacement frame.

The reference surface is never discretized: only the displacement is, in the
components of a frame field ``T(theta) = [e_1, e_2, e_3]`` (columns),
``x = X(theta) + T(theta) sum_I N_I(theta) u_I``. Each surface returns, at
parameter points ``(n, 2)``:

* ``X`` (n,3), ``dX`` (n,2,3) = (A_1, A_2), ``ddX`` (n,3,3) = (A_11, A_12, A_22),
* ``T`` (n,3,3), ``dT`` (n,2,3,3), ``ddT`` (n,3,3,3) (same ordering).

With the cylindrical frame (axial, radial, circumferential) a uniform radial
expansion, an axial translation and a rigid rotation about the axis have
constant frame components and are therefore represented exactly by the
B-spline space (partition of unity); with the Cartesian frame rigid
translations are exact. Lengths in nm for nanotubes (any consistent unit for
the obstacle course); angles in rad.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

Frame = Literal["cartesian", "cylindrical"]


@dataclass(frozen=True)
class SurfaceData:
    X: np.ndarray
    dX: np.ndarray
    ddX: np.ndarray
    T: np.ndarray
    dT: np.ndarray
    ddT: np.ndarray


def _cartesian_frame(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.broadcast_to(np.eye(3), (n, 3, 3)).copy(), np.zeros((n, 2, 3, 3)), np.zeros((n, 3, 3, 3))


@dataclass(frozen=True)
class Plane:
    """Flat sheet X = (theta1, theta2, 0) [length units]; Cartesian frame."""

    def evaluate(self, t: np.ndarray) -> SurfaceData:
        t = np.asarray(t, float)
        n = t.shape[0]
        X = np.zeros((n, 3))
        X[:, 0], X[:, 1] = t[:, 0], t[:, 1]
        dX = np.zeros((n, 2, 3))
        dX[:, 0, 0] = 1.0
        dX[:, 1, 1] = 1.0
        return SurfaceData(X, dX, np.zeros((n, 3, 3)), *_cartesian_frame(n))


@dataclass(frozen=True)
class Cylinder:
    """Circular cylinder about the e1 axis: X = (theta1, R cos theta2, R sin theta2).

    theta1 is the axial coordinate [length], theta2 the polar angle [rad] from
    +e2 towards +e3. ``frame="cylindrical"`` uses (e_1, e_r, e_theta) as
    displacement frame (exact rigid rotation about the axis and uniform radial
    expansion), ``"cartesian"`` the fixed basis.
    """

    radius: float
    frame: Frame = "cylindrical"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"radius must be positive and finite (got {self.radius})")
        if self.frame not in ("cartesian", "cylindrical"):
            raise ValueError(f"frame must be 'cartesian' or 'cylindrical' (got {self.frame!r})")

    def evaluate(self, t: np.ndarray) -> SurfaceData:
        t = np.asarray(t, float)
        n, R = t.shape[0], self.radius
        c, s = np.cos(t[:, 1]), np.sin(t[:, 1])
        z = np.zeros(n)
        o = np.ones(n)
        er = np.stack([z, c, s], -1)
        et = np.stack([z, -s, c], -1)
        e1 = np.stack([o, z, z], -1)
        X = np.stack([t[:, 0], R * c, R * s], -1)
        dX = np.stack([e1, R * et], 1)
        ddX = np.stack([0 * er, 0 * er, -R * er], 1)
        if self.frame == "cartesian":
            return SurfaceData(X, dX, ddX, *_cartesian_frame(n))
        T = np.stack([e1, er, et], -1)                 # columns
        dT = np.zeros((n, 2, 3, 3))
        dT[:, 1] = np.stack([0 * e1, et, -er], -1)
        ddT = np.zeros((n, 3, 3, 3))
        ddT[:, 2] = np.stack([0 * e1, -er, -et], -1)
        return SurfaceData(X, dX, ddX, T, dT, ddT)


@dataclass(frozen=True)
class Sphere:
    """Sphere of radius R: X = R (sin t1 cos t2, sin t1 sin t2, cos t1), t1 polar, t2 azimuth [rad].

    Cartesian displacement frame. Singular at the poles (t1 = 0, pi): use a
    band away from them (e.g. the hemisphere with an 18 degree hole).
    """

    radius: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"radius must be positive and finite (got {self.radius})")

    def evaluate(self, t: np.ndarray) -> SurfaceData:
        t = np.asarray(t, float)
        n, R = t.shape[0], self.radius
        s1, c1, s2, c2 = np.sin(t[:, 0]), np.cos(t[:, 0]), np.sin(t[:, 1]), np.cos(t[:, 1])
        X = R * np.stack([s1 * c2, s1 * s2, c1], -1)
        X1 = R * np.stack([c1 * c2, c1 * s2, -s1], -1)
        X2 = R * np.stack([-s1 * s2, s1 * c2, 0 * s1], -1)
        X11 = -X
        X12 = R * np.stack([-c1 * s2, c1 * c2, 0 * s1], -1)
        X22 = R * np.stack([-s1 * c2, -s1 * s2, 0 * s1], -1)
        return SurfaceData(X, np.stack([X1, X2], 1), np.stack([X11, X12, X22], 1), *_cartesian_frame(n))
