"""Contact of a shell slave surface with a rigid, movable master through any registered law.

:class:`CylinderContact` is a quadrature-point term of :class:`~shellfe.assemble.ShellModel`:
at every reference slave point it evaluates ``master.contact(law, x, X)``
(:class:`contactlaws.kinematics.RigidCylinder`) and contributes the energy
``Psi`` per reference slave area [nN/nm], its gradient ``-t_s`` and Hessian
``-dt_s/dx_s``, so that the assembled vectors are the paper's Sec. 5 arrays
``f_c^e = -int N^T t_s dA`` and ``k_c^e = -int N^T (dt_s/dx_s) N dA`` over the
reference slave element (Eqs. (e:ts), (e:dtsdxs)). The law's required fields
(e.g. ``mean_curvature``, ``gaussian_curvature``, ``reference_gap`` of the
curvature variant, Eq. (e:Psic)) come from ``master.slave_fields`` at the exact
reference points. The engine knows nothing about graphene.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class CylinderContact:
    """Contact term; ``master`` may be replaced (``master.moved(...)``) between solves."""

    master: Any
    law: Any
    X: np.ndarray
    fields: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        X = np.asarray(self.X, float)
        if X.ndim != 2 or X.shape[1] != 3:
            raise ValueError(f"X must be (n_points, 3) reference slave points [nm], got {X.shape}")
        req = tuple(getattr(self.law, "required_fields", ()))
        if req and not self.fields:
            avail = self.master.slave_fields(X)
            missing = [k for k in req if k not in avail]
            if missing:
                raise ValueError(f"law needs fields {missing} that the master cannot provide")
            self.fields = {k: np.asarray(avail[k], float) for k in req}

    def _fields(self, idx: np.ndarray | None) -> dict[str, np.ndarray]:
        return {k: (v if idx is None else v[idx]) for k, v in self.fields.items()}

    def evaluate(self, x: np.ndarray, X: np.ndarray, idx: np.ndarray, order: int):
        cs = self.master.contact(self.law, x, X, order=order, **self._fields(idx))
        g = None if order < 1 else -cs.traction
        H = None if order < 2 else -cs.tangent
        return cs.energy, g, H

    def state(self, x: np.ndarray, order: int = 1, idx: np.ndarray | None = None):
        """The kinematics' :class:`ContactState` at current points ``x`` (all points or ``idx``)."""
        X = self.X if idx is None else self.X[idx]
        return self.master.contact(self.law, x, X, order=order, **self._fields(idx))

    def master_generalized_forces(self, x: np.ndarray, weights: np.ndarray) -> dict[str, float]:
        """``dPi_c/du_m`` [nN] and ``dPi_c/dalpha`` [nN nm] at fixed slave state (master displacement/rotation).

        From Eqs. (e:xi1), (e:g1), (e:g2): ``dg^1/du_m = -1`` and ``dg^2/dalpha = s R_m``, so with
        ``t^c = -dPsi/dg^c`` (after Q of Eq. (e:gcc)): ``dPsi/du_m = t^1`` and
        ``dPsi/dalpha = -s r t^2`` (``r`` the current distance to the axis, Eq. (e:t)).
        """
        cs = self.state(x, order=1)
        s = self.master.sign
        r = self.master.radius + s * cs.gap[..., 0]
        return {"energy": float(weights @ cs.energy),
                "dPi_du_m": float(weights @ cs.t_cov[..., 0]),
                "dPi_dalpha": float(weights @ (-s * r * cs.t_cov[..., 1]))}
