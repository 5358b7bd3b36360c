"""The cheap predictive rung: relaxed radii of coaxial walls from the continuum itself (milliseconds).

Every wall is a uniform cylinder of reference radius ``R0_i`` (its chirality radius) and current radius
``R_i``, axially periodic (no axial strain, as the periodic cells of the shell fidelities and of the
atomistic reference). Its energy per unit length [nN] is the shell engine's, specialized to uniform breathing:

* membrane: ``2 pi R0 (lam + 2 mu) E^2 / 2`` with the Green-Lagrange hoop strain ``E = ((R/R0)^2 - 1) / 2``;
* bending: ``2 pi R0 c_b k^2 / 2`` with the curvature change ``k = (R - R0) / R0^2`` (the change of the
  covariant curvature ``b_22 - B_22`` on the reference metric, as the Kirchhoff-Love sheet measures it);
* contact of each neighbouring pair: the law's energy per reference area averaged over the registry the walls
  hold (``registry``: e.g. the rigid tubes' at ``u = 0`` around the circumference, where every harmonic that is
  not along the axis averages out and the ones along the axis count at their phase, as in the statics'
  relaxation at the start of the path; default the whole registry cell, where all of them average out),
  integrated over the slave's reference area ``2 pi R0_s``, with the
  curvature-variant fields of that slave (:meth:`contactlaws.kinematics.RigidCylinder.slave_fields`), and, for
  ``integration="both"``, half from each wall as slave (the symmetric two-half-pass of ``fe-both``).

The radii minimize the sum (BFGS with the exact gradient; the law's normal traction gives the contact part).
The result feeds the rigid and rigid-master fidelities for any pair without molecular-dynamics input.
"""
from __future__ import annotations

import math
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize

from .interface import ConservativeRangeWarning
from .kinematics import RigidCylinder

INTEGRATIONS = ("both", "inner", "outer")


@dataclass(frozen=True)
class RadialRelaxation:
    """Relaxed radii of coaxial walls (innermost first): ``radii`` [nm], ``gaps`` [nm] between neighbours, the
    energy per unit length at the reference and relaxed state [nN], BFGS ``iterations``, ``wall_time`` [s]."""

    reference_radii: np.ndarray
    radii: np.ndarray
    gaps: np.ndarray
    energy_reference: float
    energy: float
    iterations: int
    wall_time: float
    integration: str

    def to_dict(self) -> dict[str, Any]:
        return {"reference_radii_nm": self.reference_radii.tolist(), "radii_nm": self.radii.tolist(),
                "gaps_nm": self.gaps.tolist(), "energy_reference_nN": self.energy_reference, "energy_nN": self.energy,
                "iterations": self.iterations, "wall_time_s": self.wall_time, "integration": self.integration}


def _constants(material: Any) -> tuple[float, float]:
    """(membrane hoop stiffness lam + 2 mu [N/m], bending stiffness c_b [nN nm]) of a material or mapping."""
    get = material.get if isinstance(material, Mapping) else (lambda k: getattr(material, k, None))
    lam, mu, c_b = get("lam"), get("mu"), get("c_b")
    if lam is None or mu is None or c_b is None:
        raise ValueError(f"material must give lam, mu [N/m] and c_b [nN nm], got {material!r}")
    return float(lam) + 2.0 * float(mu), float(c_b)


class _Pair:
    """The registry-averaged contact energy per unit length of one pair of walls and its gap derivative."""

    def __init__(self, law: Any, r_in: float, r_out: float, integration: str, grid: tuple[int, int], a_cc: float,
                 registry: Mapping[str, np.ndarray] | None = None):
        ga = np.arange(grid[0]) * (3.0 * a_cc / grid[0])
        gz = np.arange(grid[1]) * (math.sqrt(3.0) * a_cc / grid[1])
        cell = np.stack(np.meshgrid(ga, gz, indexing="ij"), axis=-1).reshape(-1, 2)
        self.samples = {w: (cell if registry is None else np.asarray(registry[w], dtype=float).reshape(-1, 2))
                        for w in ("inner", "outer")}
        self.law = law
        slaves = {"inner": [("inner", 1.0)], "outer": [("outer", 1.0)],
                  "both": [("inner", 0.5), ("outer", 0.5)]}[integration]
        self.terms = []
        for which, weight in slaves:
            r_s, r_m = (r_in, r_out) if which == "inner" else (r_out, r_in)
            master = RigidCylinder(radius=r_m, side="outside" if which == "inner" else "inside",
                                   reference_gap=r_out - r_in, chiral_angle=0.0)   # the fields need no lattice
            fields = master.slave_fields(np.array([[0.0, r_s, 0.0]]))
            n = len(self.samples[which])
            fields = {k: np.broadcast_to(np.asarray(v, float).ravel()[:1], (n,)) for k, v in fields.items()}
            fields = {k: v for k, v in fields.items() if k in getattr(law, "required_fields", fields)}
            self.terms.append((weight * 2.0 * math.pi * r_s, fields, self.samples[which]))

    def __call__(self, gap: float) -> tuple[float, float]:
        e = de = 0.0
        for scale, fields, tangential in self.terms:
            g = np.column_stack([np.full(len(tangential), gap), tangential])
            ev = self.law.evaluate(g, 1, **fields)
            e += scale * float(np.mean(ev.energy))
            de -= scale * float(np.mean(ev.traction[:, 0]))           # t_n = -dPsi/dg_n
        return e, de


def relaxed_radii(reference_radii: Sequence[float], law: Any, material: Any, *, integration: str = "both",
                  registry_grid: tuple[int, int] = (24, 16), a_cc: float | None = None,
                  registry: Sequence[Mapping[str, np.ndarray]] | None = None,
                  tolerance: float = 1e-9) -> RadialRelaxation:
    """Relax coaxial walls of ``reference_radii`` [nm] (innermost first) under ``law`` (a contact law with the
    curvature variant for tubes) and ``material`` (``lam``, ``mu`` [N/m], ``c_b`` [nN nm]; a mapping or a
    sheet material); see the module docstring. ``integration``: which wall of each pair carries the contact
    integral ("both": half each, as ``fe-both``'s default). ``registry``: per neighbouring pair, the tangential
    gaps ``(g_a, g_z)`` [nm] each slave ("inner", "outer") holds (:meth:`contactlaws.rigid.RigidTubes.
    registry_samples`); default a ``registry_grid`` over the whole cell of bond length ``a_cc`` [nm] (default the
    law's). ``tolerance``: the scaled gradient norm at which BFGS stops; the result must reach a gradient below
    1e-6 nN/nm per unit length (radii to about 1e-9 nm)."""
    r0 = np.asarray(reference_radii, dtype=float).ravel()
    if r0.size < 2 or not np.all(np.isfinite(r0)) or np.any(r0 <= 0) or np.any(np.diff(r0) <= 0):
        raise ValueError(f"reference_radii must be >= 2 increasing positive radii in nm, got {list(r0)}")
    if integration not in INTEGRATIONS:
        raise ValueError(f"integration must be one of {INTEGRATIONS}, got {integration!r}")
    hoop, c_b = _constants(material)
    if a_cc is None:
        a_cc = float(getattr(getattr(law, "parameters", None), "a_cc", 0.1397))
    if registry is not None and len(registry) != r0.size - 1:
        raise ValueError(f"registry: one mapping per neighbouring pair ({r0.size - 1}), got {len(registry)}")
    pairs = [_Pair(law, r0[i], r0[i + 1], integration, registry_grid, a_cc,
                   None if registry is None else registry[i]) for i in range(r0.size - 1)]
    area = 2.0 * math.pi * r0

    def energy(x: np.ndarray) -> tuple[float, np.ndarray]:
        R = r0 + x
        E = 0.5 * ((R / r0) ** 2 - 1.0)
        k = x / r0**2
        total = float(np.sum(area * (0.5 * hoop * E**2 + 0.5 * c_b * k**2)))
        grad = area * (hoop * E * R / r0**2 + c_b * k / r0**2)
        for i, pair in enumerate(pairs):
            e, de = pair(R[i + 1] - R[i])
            total += e
            grad[i] -= de
            grad[i + 1] += de
        return total, grad

    # BFGS on y = sqrt(K) x with K the walls' own radial stiffness [nN/nm^2]: unit curvature from the walls, so
    # that the first step is of the size of the relaxation and no trial interpenetrates
    scale = np.sqrt(area * (hoop / r0**2 + c_b / r0**4))

    def scaled(y: np.ndarray) -> tuple[float, np.ndarray]:
        e, g = energy(y / scale)
        return e, g / scale

    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConservativeRangeWarning)     # trial gaps of the line search
        e_ref = energy(np.zeros_like(r0))[0]
        res = minimize(scaled, np.zeros_like(r0), jac=True, method="BFGS", options={"gtol": tolerance,
                                                                                   "maxiter": 500})
    res.x = res.x / scale
    R = r0 + res.x
    if not np.all(np.isfinite(R)) or np.max(np.abs(energy(res.x)[1])) > 1e-6:
        raise ArithmeticError(f"the radial relaxation did not converge: {res.message}")
    return RadialRelaxation(r0, R, np.diff(R), e_ref, float(res.fun), int(res.nit), time.perf_counter() - t0,
                            integration)
