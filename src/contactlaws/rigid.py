"""Rigid-tube pull-out and twisting by quadrature over the rigid slave surface (App. D).

Two rigid coaxial tubes; the slave (inner or outer) is integrated, the other
is the rigid master of :mod:`contactlaws.kinematics`. For a relative axial
displacement ``u`` [nm] and rotation ``phi`` [rad] of the inner tube w.r.t. the
outer one (about ``+e1``, right-hand rule):

* ``Pi = int Psi dA`` over the slave reference surface (Eq. (e:Pic)) [nN nm],
* ``P = dPi/du = -+ int t_s . e1 dA`` [nN] (Eq. (e:P) up to its sign convention),
* ``M = dPi/dphi = -+ int R_s t_s . e_theta dA`` [nN nm] (Eq. (e:M_T)),

with the upper sign for an inner slave. These definitions do not depend on
which tube is the slave, so both choices must agree (action = reaction).

For rigid tubes ``g^1 = u`` is uniform along the axis, so the axial integral
is exact with one point times the length; the circumferential integral uses
the periodic trapezoidal rule at midpoints (never on the ``xibar_p0 = +-pi``
seam), which is exact for harmonics below the number of points. The number of
points is doubled until energy, force and moment agree to ``rtol`` (aliased
harmonics would show up as a change).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import xarray as xr

from . import archive
from .interface import ContactLaw
from .kinematics import RigidCylinder
from .nanotube import PAPER_CASE_DATA, PAPER_CASES, TubePair

Slave = Literal["inner", "outer"]


class QuadratureError(RuntimeError):
    """The circumferential quadrature did not converge within the point limit."""


@dataclass(frozen=True)
class RigidTubes:
    """Two rigid coaxial tubes interacting through ``law``.

    ``length`` [nm] of the slave; ``r_inner``/``r_outer`` [nm] actual radii
    (default: unrelaxed, from the chirality); ``reference_gap`` [nm] the
    ``G_n`` of the interference term (default: unrelaxed ``R_out - R_in``).
    For tubes, use a curvature-corrected law (``variants=("curvature",)``)
    so that the energy is the same whichever tube is integrated (Sec. 3.2).
    """

    pair: TubePair
    law: ContactLaw
    length: float
    slave: Slave = "outer"
    r_inner: float | None = None
    r_outer: float | None = None
    reference_gap: float | None = None
    allow_misaligned: bool = False

    def __post_init__(self) -> None:
        if not self.allow_misaligned:
            try:
                self.pair.require_aligned()
            except ValueError as exc:
                raise type(exc)(f"{exc}. Pass allow_misaligned=True to integrate anyway with the master's lattice "
                                "and a fixed n_circ.") from None
        if not (math.isfinite(self.length) and self.length > 0):
            raise ValueError(f"length must be a positive length in nm, got {self.length!r}")
        if self.slave not in ("inner", "outer"):
            raise ValueError(f"slave must be 'inner' or 'outer', got {self.slave!r}")
        if self.radii[1] <= self.radii[0]:
            raise ValueError(f"r_outer ({self.radii[1]} nm) must exceed r_inner ({self.radii[0]} nm)")
        unknown = [f for f in self.law.required_fields if f not in
                   ("mean_curvature", "gaussian_curvature", "reference_gap", "stretch_a", "stretch_z")]
        if unknown:
            raise ValueError(f"rigid tubes cannot supply the field(s) {unknown} required by law {self.law.name!r}")

    @classmethod
    def paper_case(cls, case: int, law: ContactLaw, slave: Slave = "outer", relaxed: bool = False) -> "RigidTubes":
        """Case 1-3 of Table cnt_geo (``relaxed``: radii of Table cnt_geo_after_relax)."""
        if case not in PAPER_CASES:
            raise ValueError(f"paper case must be 1, 2 or 3, got {case!r}")
        data = PAPER_CASE_DATA[case]
        kw = {"r_inner": data["r_inner_relaxed"], "r_outer": data["r_outer_relaxed"]} if relaxed else {}
        pair = PAPER_CASES[case]
        length = data["unit_cells"] * pair.axial_period  # Table cnt_geo lengths
        return cls(pair, law, length, slave, **kw)

    @property
    def radii(self) -> tuple[float, float]:
        return (self.pair.inner.radius if self.r_inner is None else float(self.r_inner),
                self.pair.outer.radius if self.r_outer is None else float(self.r_outer))

    @property
    def gap(self) -> float:
        """Actual normal gap ``r_outer - r_inner`` [nm]."""
        return self.radii[1] - self.radii[0]

    @property
    def G_n(self) -> float:
        return self.pair.gap if self.reference_gap is None else float(self.reference_gap)

    @property
    def slave_radius(self) -> float:
        return self.radii[0] if self.slave == "inner" else self.radii[1]

    @property
    def slave_sign(self) -> int:
        """+1 for an inner slave (it moves with ``u``, ``phi``), -1 for an outer slave."""
        return 1 if self.slave == "inner" else -1

    def master(self) -> RigidCylinder:
        """The rigid master cylinder in its reference position."""
        if self.slave == "inner":
            return RigidCylinder(self.radii[1], "outside", chirality=(self.pair.outer.n, self.pair.outer.m),
                                 reference_gap=self.G_n)
        return RigidCylinder(self.radii[0], "inside", chirality=(self.pair.inner.n, self.pair.inner.m),
                             reference_gap=self.G_n)

    def fields(self, master: RigidCylinder, X: np.ndarray) -> dict[str, np.ndarray]:
        """The per-point fields the law requires, for rigid cylindrical tubes."""
        req = self.law.required_fields
        out: dict[str, np.ndarray] = {}
        if any(f in req for f in ("mean_curvature", "gaussian_curvature", "reference_gap")):
            out.update({k: v for k, v in master.slave_fields(X).items() if k in req})
        for f in ("stretch_a", "stretch_z"):
            if f in req:
                out[f] = np.ones(X.shape[:-1])  # rigid: unstretched master lattice
        return out

    def _integrate(self, u: np.ndarray, phi: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pi, P, M for flat arrays ``u``, ``phi`` with ``n`` circumferential points."""
        Rs = self.slave_radius
        psi = -math.pi + (np.arange(n) + 0.5) * (2.0 * math.pi / n)
        rho = np.stack([np.zeros(n), np.cos(psi), np.sin(psi)], axis=-1)
        e_theta = np.stack([np.zeros(n), -np.sin(psi), np.cos(psi)], axis=-1)
        X = np.broadcast_to(Rs * rho, u.shape + (n, 3))
        sgn = self.slave_sign
        # relative motion applied to the master: it moves by -(u, phi) for an inner slave
        master = self.master().moved(u=-sgn * u[:, None], rotation=-sgn * phi[:, None])
        cs = master.contact(self.law, X, X, order=1, **self.fields(master, X))
        w = self.length * Rs * (2.0 * math.pi / n)
        energy = w * cs.energy.sum(axis=-1)
        force = -sgn * w * cs.traction[..., 0].sum(axis=-1)
        moment = -sgn * w * Rs * np.einsum("bni,ni->b", cs.traction, e_theta)
        return energy, force, moment

    def registry_samples(self, u: float = 0.0, phi: float = 0.0, n_circ: int = 256) -> np.ndarray:
        """The tangential gaps ``(g_a, g_z)`` [nm] of ``n_circ`` slave points around the circumference at ``(u,
        phi)``, shape ``(n_circ, 2)``: the registry the rigid tubes hold there (every axial position of a rigid tube
        has the same), e.g. for a radial relaxation at the start of a path (:func:`contactlaws.relaxation.
        relaxed_radii`)."""
        Rs, sgn = self.slave_radius, self.slave_sign
        psi = -math.pi + (np.arange(n_circ) + 0.5) * (2.0 * math.pi / n_circ)
        X = Rs * np.stack([np.zeros(n_circ), np.cos(psi), np.sin(psi)], axis=-1)
        master = self.master().moved(u=-sgn * float(u), rotation=-sgn * float(phi))
        return master.contact(self.law, X, X, order=0, **self.fields(master, X)).gap[..., 1:]

    def evaluate(self, u: Any = 0.0, phi: Any = 0.0, *, n_circ: int | None = None, rtol: float = 1e-10,
                 max_points: int = 8192, chunk_points: int = 1 << 18) -> dict[str, np.ndarray]:
        """Energy [nN nm], pull-out force [nN] and moment [nN nm] at ``(u, phi)``.

        ``u`` [nm] and ``phi`` [rad] broadcast against each other. With
        ``n_circ=None`` the point count is chosen adaptively (see module doc);
        the result records it as ``n_circ``.
        """
        u_b, phi_b = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(phi, dtype=float))
        shape = u_b.shape
        uf, pf = u_b.ravel(), phi_b.ravel()
        if not (np.all(np.isfinite(uf)) and np.all(np.isfinite(pf))):
            raise ValueError("u and phi must be finite")

        def run(n: int):
            step = max(1, chunk_points // n)  # bound the memory of one vectorized batch
            parts = [self._integrate(uf[i:i + step], pf[i:i + step], n) for i in range(0, uf.size, step)]
            return tuple(np.concatenate([p[k] for p in parts]) for k in range(3))

        if n_circ is not None:
            if n_circ < 4:
                raise ValueError(f"n_circ must be >= 4, got {n_circ}")
            res, n = run(int(n_circ)), int(n_circ)
        else:
            n = 64
            res = run(n)
            while True:
                if 2 * n > max_points:
                    raise QuadratureError(f"circumferential quadrature not converged with {n} points")
                res2 = run(2 * n)
                scale = [max(np.abs(r).max(initial=0.0), 1e-300) for r in res2]
                # absolute floor: round-off of the energy sum
                floor = [rtol * max(np.abs(res2[0]).max(initial=0.0), 1e-300) / max(self.length, 1.0)] * 3
                ok = all(np.abs(a - b).max(initial=0.0) <= rtol * s + f
                         for a, b, s, f in zip(res, res2, scale, floor))
                res, n = res2, 2 * n
                if ok:
                    break
        energy, force, moment = (r.reshape(shape) for r in res)
        return {"interaction_energy": energy, "pullout_force": force, "twisting_moment": moment, "n_circ": n}


def surface_fields(model: RigidTubes, u: float = 0.0, phi: float = 0.0, n_axial: int = 25,
                   n_circ: int = 256) -> xr.Dataset:
    """Pressure ``p``, tractions ``t^1``, ``t^2`` [nN/nm^2] and gaps over the unrolled
    rigid slave (dims ``z`` [nm], ``theta`` [rad], the physical angle about +e1).

    For rigid tubes the fields do not vary along the axis; ``n_axial`` only sets
    the plotted extent. (Deformable fields come from the shell engine.)
    """
    Rs = model.slave_radius
    theta = -math.pi + (np.arange(n_circ) + 0.5) * (2.0 * math.pi / n_circ)
    z = np.linspace(-model.length / 2, model.length / 2, n_axial)
    Z, TH = np.meshgrid(z, theta, indexing="ij")
    X = np.stack([Z, Rs * np.cos(TH), Rs * np.sin(TH)], axis=-1)
    sgn = model.slave_sign
    master = model.master().moved(u=-sgn * u, rotation=-sgn * phi)
    cs = master.contact(model.law, X, X, order=1, **model.fields(master, X))
    dims = ("z", "theta")
    ds = xr.Dataset({"pressure": (dims, cs.pressure), "t1": (dims, cs.t_cov[..., 0]), "t2": (dims, cs.t_cov[..., 1]),
                     "energy": (dims, cs.energy), "g_n": (dims, cs.gap[..., 0]), "g_a": (dims, cs.gap[..., 1]),
                     "g_z": (dims, cs.gap[..., 2])},
                    coords={"z": ("z", z, {"units": "nm", "long_name": "axial position"}),
                            "theta": ("theta", theta, {"units": "rad", "long_name": "angle about +e1"})})
    ds.attrs.update(archive.provenance("rigid", model.law, tube_pair=str(model.pair), slave=model.slave,
                                       u_nm=float(u), phi_rad=float(phi), slave_radius_nm=Rs))
    return archive.annotate(ds)


def scan(model: RigidTubes, u: Any = 0.0, phi: Any = 0.0, *, method: str = "quadrature",
         **kwargs: Any) -> xr.Dataset:
    """A labeled scan over ``u`` [nm] and ``phi`` [rad] (dims of length 1 are kept).

    ``method`` is ``"quadrature"`` (this module) or ``"closed-form"``
    (:mod:`contactlaws.analytical`).
    """
    u = np.atleast_1d(np.asarray(u, dtype=float))
    phi = np.atleast_1d(np.asarray(phi, dtype=float))
    if u.ndim != 1 or phi.ndim != 1:
        raise ValueError("u and phi must be scalars or 1-D arrays")
    U, PHI = np.meshgrid(u, phi, indexing="ij")
    if method == "quadrature":
        res = model.evaluate(U, PHI, **kwargs)
        fidelity, extra = "rigid", {"n_circ": int(res["n_circ"])}
    elif method == "closed-form":
        from .analytical import closed_form

        res = closed_form(model, U, PHI)
        fidelity, extra = "analytical", {}
    else:
        raise ValueError(f"method must be 'quadrature' or 'closed-form', got {method!r}")
    ds = xr.Dataset(
        {name: (("u", "phi"), res[name]) for name in ("interaction_energy", "pullout_force", "twisting_moment")},
        coords={"u": u, "phi": phi},
    )
    r_in, r_out = model.radii
    ds.attrs.update(archive.provenance(
        fidelity, model.law, tube_pair=str(model.pair), slave=model.slave, length_nm=model.length,
        r_inner_nm=r_in, r_outer_nm=r_out, reference_gap_nm=model.G_n, method=method, **extra))
    return archive.annotate(ds)
