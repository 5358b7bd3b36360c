"""Contact kinematics on a rigid, movable cylindrical master (paper Secs. 3.3-3.4, App. C).

For slave points ``x_s`` (current) with reference positions ``X_s`` the master
cylinder (axis point ``x_0``, axis ``e_1``, radius ``R_m``, inside or outside
the slave; rigid axial displacement ``u_m`` and rotation ``alpha`` about
``e_1``) gives

* ``n_p = +-P(x_s - x_0)/|P(x_s - x_0)|``                    (Eq. (e:np))
* ``g_n = +-(|P(x_s - x_0)| - R_m)``                          (Eq. (e:gn))
* ``xi^1_p = (x_s - x_0).e_1 - u_m``, ``xi^2_p = R_m xibar^2_p``   (Eqs. (e:xi1), (e:xi2))
* ``g^1 = xi^1_p - xi^1_p0``, ``g^2 = xi^2_p - xi^2_p0 -+ G_n xibar^2_p0``  (Eqs. (e:g1), (e:g2))
* ``g_cc = Q g``                                              (Eqs. (e:gaz), (e:gcc))

The upper sign holds for a master inside the slave. ``a_1 = e_1`` and
``a_2 = n_p x e_1`` (Eq. (e:ap2)) form with ``n_p`` a right-handed orthonormal basis.

Traction and its gradient. With the law's traction ``t_law = -dPsi/dg`` and
tangent ``K = dt_law/dg`` and the gap Jacobian ``J = dg/dx_s`` (rows ``n_p``
and ``Q c a``, Eqs. (e:dgndx), (e:dgcdx))::

    t_s = J^T t_law = p n_p + t^gamma a_gamma                          (Eq. (e:ts))
    dt_s/dx_s = J^T K J + t_n d^2 g_n/dx^2 + t_cc,alpha d^2 g_cc^alpha/dx^2
              = J^T K J + p (s/r) a_2 (x) a_2
                - (t_cc Q)_2 (s R_m / r^2) (a_2 (x) n_p + n_p (x) a_2)

with ``s = +1`` (master inside) or ``-1`` and ``r = R_m + s g_n``. This is
the full Hessian of ``-Psi``, symmetric. It differs from the printed
Appendix C in the terms that involve ``t^2``: the printed Eq. (e:dtsdxs2) has
the opposite sign of ``d a_2 / d x_s`` to Eq. (e:dadx), the derivative of
``c^22 = R_m / (R_m +- g_n)`` is missing from ``dt^gamma/dg_n`` (Eq. (e:dt)), and
the ``t^gamma M`` term is dropped from ``C_na``. The tests compare both with
finite differences of the energy.

Chirality and mirror images: the basis ``{a_1, a_2, n_p}`` is right-handed
w.r.t. the normal pointing at the slave, so ``a_2`` points in opposite physical
directions for an inner and an outer master. Used with the same ``theta`` in
Eq. (e:gcc), the two descriptions model mirror-image chiral pairs. Here ``theta``
is the chiral angle of the master tube as seen from outside; for an outer
master the lattice seen from its inner face is mirrored and ``-theta`` enters
``Q``, so that inner-as-slave and outer-as-slave describe the same pair
(checked pointwise in the tests).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from .interface import ContactLaw

Side = Literal["inside", "outside"]


@dataclass(frozen=True)
class ContactState:
    """Kinematic and traction quantities at slave points (batch shape ``(...)``).

    ``gap`` (g_n, g_a, g_z) [nm]; ``g_cov`` (g^1, g^2) [nm]; ``normal``, ``a1``,
    ``a2`` (..., 3); ``energy`` Psi [nN/nm]; ``traction`` t_s [nN/nm^2];
    ``pressure`` p and ``t_cov`` (t^1, t^2) [nN/nm^2] (Eqs. (e:ts), (e:p), (e:t));
    ``tangent`` dt_s/dx_s [nN/nm^3] (order 2 only, else None; the same name as the law's ``dt/dg``).
    """

    gap: np.ndarray
    g_cov: np.ndarray
    normal: np.ndarray
    a1: np.ndarray
    a2: np.ndarray
    xibar0: np.ndarray
    energy: np.ndarray
    traction: np.ndarray | None = None
    pressure: np.ndarray | None = None
    t_cov: np.ndarray | None = None
    tangent: np.ndarray | None = None

    @property
    def stiffness(self) -> np.ndarray | None:
        """The old name of :attr:`tangent` (kept for one release, with a warning)."""
        import warnings

        warnings.warn("ContactState.stiffness is now ContactState.tangent (one name with the law's tangent)",
                      DeprecationWarning, stacklevel=2)
        return self.tangent


def _scalar_or_array(v: Any) -> Any:
    a = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError("master displacement and rotation must be finite")
    return float(a) if a.ndim == 0 else a


@dataclass(frozen=True)
class RigidCylinder:
    """A rigid, movable cylindrical master surface.

    Parameters
    ----------
    radius
        ``R_m`` [nm].
    side
        ``"inside"`` if the master is inside the slave (upper signs in the
        paper), ``"outside"`` if it encloses the slave.
    chirality, chiral_angle
        Lattice of the master sheet: chirality ``(n, m)`` or ``theta`` [rad].
    reference_gap
        ``G_n`` [nm] of the lattice-interference term of Eq. (e:g2), usually
        ``R_out - R_in`` of the unrelaxed tubes (exact interference periods).
    axis_point, axis, reference_direction
        ``x_0``, ``e_1`` and ``e_2`` (orthogonalized against ``e_1``); the AA
        reference line ``xibar_p0 = 0`` lies at ``x_0 - R e_2``.
    u, rotation
        Rigid axial displacement ``u_m`` [nm] and rotation ``alpha`` [rad]
        (right-hand rule about ``e_1``) of the master; arrays broadcast
        against the point batch (many master positions at once).
    """

    radius: float
    side: Side
    chirality: tuple[int, int] | None = None
    chiral_angle: float | None = None
    reference_gap: float = 0.0
    axis_point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    reference_direction: tuple[float, float, float] = (0.0, 1.0, 0.0)
    u: float = 0.0
    rotation: float = 0.0
    _frame: tuple[np.ndarray, np.ndarray, np.ndarray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"radius must be a positive length in nm, got {self.radius!r}")
        if self.side not in ("inside", "outside"):
            raise ValueError(f"side must be 'inside' (master inside the slave) or 'outside', got {self.side!r}")
        if self.chirality is not None and self.chiral_angle is not None:
            raise ValueError("give either chirality or chiral_angle, not both")
        if self.chirality is None and self.chiral_angle is None:
            raise ValueError("the master lattice needs chirality=(n, m) or chiral_angle=theta [rad]")
        if not (math.isfinite(self.reference_gap) and self.reference_gap >= 0):
            raise ValueError(f"reference_gap must be >= 0 nm, got {self.reference_gap!r}")
        e1 = np.asarray(self.axis, dtype=float)
        if e1.shape != (3,) or np.linalg.norm(e1) == 0:
            raise ValueError(f"axis must be a nonzero 3-vector, got {self.axis!r}")
        e1 = e1 / np.linalg.norm(e1)
        e2 = np.asarray(self.reference_direction, dtype=float)
        e2 = e2 - (e2 @ e1) * e1
        if np.linalg.norm(e2) < 1e-12:
            raise ValueError("reference_direction must not be parallel to the axis")
        e2 = e2 / np.linalg.norm(e2)
        e3 = np.cross(e1, e2)
        object.__setattr__(self, "_frame", (e1, e2, e3))

    # -- derived ------------------------------------------------------------
    @property
    def sign(self) -> int:
        """``s = +1`` for a master inside the slave, ``-1`` outside."""
        return 1 if self.side == "inside" else -1

    @property
    def theta(self) -> float:
        """Chiral angle of the master tube as seen from outside [rad]."""
        if self.chirality is not None:
            from .nanotube import Nanotube

            return Nanotube(*self.chirality).chiral_angle
        return float(self.chiral_angle)  # type: ignore[arg-type]

    @property
    def Q(self) -> np.ndarray:
        """``[Q^alpha_beta]`` of Eq. (e:gQ) with the effective angle (see module docstring)."""
        th = self.sign * self.theta
        c, s = math.cos(th), math.sin(th)
        return np.array([[c, s], [-s, c]])

    def moved(self, u: float | None = None, rotation: float | None = None) -> "RigidCylinder":
        """The same master after a rigid axial displacement / rotation (absolute values)."""
        return replace(self, u=self.u if u is None else _scalar_or_array(u),
                       rotation=self.rotation if rotation is None else _scalar_or_array(rotation))

    # -- kinematics ---------------------------------------------------------
    def _polar(self, x: np.ndarray):
        e1, e2, e3 = self._frame
        d = x - np.asarray(self.axis_point, dtype=float)
        axial = d @ e1
        rvec = d - axial[..., None] * e1
        r = np.linalg.norm(rvec, axis=-1)
        if np.any(r == 0.0):
            raise ValueError("a slave point lies on the master axis: the normal is undefined (Eq. (e:np))")
        rho = rvec / r[..., None]
        psi = np.arctan2(rho @ e3, rho @ e2)  # physical angle, right-handed about e1, 0 along e2
        return axial, r, rho, psi

    def project(self, x: Any, X: Any) -> dict[str, np.ndarray]:
        """Gaps and bases at current slave points ``x`` with reference ``X`` [nm]."""
        x = np.asarray(x, dtype=float)
        X = np.asarray(X, dtype=float)
        if x.shape[-1:] != (3,) or X.shape != x.shape:
            raise ValueError(f"x and X must have the same shape (..., 3), got {x.shape} and {X.shape}")
        s, R = self.sign, self.radius
        e1 = self._frame[0]
        axial, r, rho, psi = self._polar(x)
        axial0, _, _, psi0 = self._polar(X)
        n = s * rho
        a2 = np.cross(n, e1)
        gn = s * (r - R)
        batch = np.broadcast_shapes(gn.shape, np.shape(self.u), np.shape(self.rotation))
        # xibar = -s (psi - alpha) + pi (derived from Eq. (e:xi2)); reference master: alpha = 0, u_m = 0
        xibar0 = np.mod(-s * psi0, 2.0 * math.pi) - math.pi         # in [-pi, pi), 0 on the AA line
        dpsi = np.mod(psi - psi0 + math.pi, 2.0 * math.pi) - math.pi  # slave rotation, wrapped
        g1 = axial - axial0 - self.u
        g2 = -s * R * (dpsi - self.rotation) - s * self.reference_gap * xibar0
        g_cov = np.stack(np.broadcast_arrays(g1, g2), axis=-1)
        g_cc = g_cov @ self.Q.T
        if batch != gn.shape:
            raise ValueError(f"master u/rotation of shape {np.shape(self.u)}/{np.shape(self.rotation)} "
                             f"must broadcast into the point batch {gn.shape}")
        gap = np.concatenate([gn[..., None], g_cc], axis=-1)
        a1 = np.broadcast_to(e1, x.shape)
        return {"gap": gap, "g_cov": g_cov, "normal": n, "a1": a1, "a2": a2, "r": r, "xibar0": xibar0}

    def slave_fields(self, X: Any) -> dict[str, np.ndarray]:
        """Curvature-variant fields for a cylindrical slave reference surface at ``X``.

        ``mean_curvature = s / (2 R_s)`` signed towards the master,
        ``gaussian_curvature = 0`` and ``reference_gap`` the initial normal gap
        ``g_n(X_s)`` (Sec. 3.4), so that ``S R_s = Rbar`` exactly (Sec. 3.2)
        whichever tube is the slave, also for relaxed radii. (The interference
        term of Eq. (e:g2) keeps the master's ``reference_gap``, the chirality
        gap, which makes it periodic.)
        """
        _, r0, _, _ = self._polar(np.asarray(X, dtype=float))
        return {"mean_curvature": self.sign / (2.0 * r0), "gaussian_curvature": np.zeros_like(r0),
                "reference_gap": self.sign * (r0 - self.radius)}

    def contact(self, law: ContactLaw, x: Any, X: Any, order: int = 2, **fields: Any) -> ContactState:
        """Energy, traction ``t_s`` (Eq. (e:ts)) and ``dt_s/dx_s`` at slave points.

        ``order`` 0: energy only; 1: + traction; 2: + tangent. ``fields`` are
        passed to the law (e.g. those of :meth:`slave_fields`).
        """
        k = self.project(x, X)
        ev = law.evaluate(k["gap"], order, **fields)
        base = dict(gap=k["gap"], g_cov=k["g_cov"], normal=k["normal"], a1=k["a1"], a2=k["a2"],
                    xibar0=k["xibar0"], energy=ev.energy)
        if order == 0:
            return ContactState(**base)
        s, R, r = self.sign, self.radius, k["r"]
        n, a1, a2 = k["normal"], k["a1"], k["a2"]
        Q = self.Q
        c22 = R / r
        t_law = ev.traction
        tQ = t_law[..., 1:] @ Q                       # t^c_alpha Q^alpha_beta
        t_cov = np.stack([tQ[..., 0], tQ[..., 1] * c22], axis=-1)     # Eq. (e:t)
        p = t_law[..., 0]
        traction = p[..., None] * n + t_cov[..., :1] * a1 + t_cov[..., 1:] * a2
        out = dict(base, traction=traction, pressure=p, t_cov=t_cov)
        if order == 1:
            return ContactState(**out)
        # J = dg/dx_s: rows n, (Q c)_{alpha gamma} a_gamma
        Ja = Q[:, 0][:, None] * a1[..., None, :] + (Q[:, 1][:, None] * c22[..., None, None]) * a2[..., None, :]
        J = np.concatenate([n[..., None, :], Ja], axis=-2)
        K = ev.tangent
        stiff = np.einsum("...ki,...kl,...lj->...ij", J, K, J)
        stiff += (p * s / r)[..., None, None] * a2[..., :, None] * a2[..., None, :]
        w = (tQ[..., 1] * s * R / (r * r))[..., None, None]
        stiff -= w * (a2[..., :, None] * n[..., None, :] + n[..., :, None] * a2[..., None, :])
        out["tangent"] = stiff
        return ContactState(**out)
