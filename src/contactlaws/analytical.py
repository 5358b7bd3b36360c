"""Closed-form rigid-tube results for laws with a Fourier form (generalizes App. D).

For a law ``Psi = c(g_n) [Psi_0(g_n) + sum_k A_k(g_n) cos(k . g_cc)]`` (see
:meth:`ContactLaw.fourier_modes`; ``c`` is a per-tube constant such as the
curvature factor ``S``) and rigid tubes, the gap along the slave circumference
is linear in ``xibar_p0`` (Eqs. (e:g1), (e:g2)): ``g = (g^1, c_0 + c_1 xibar_p0)``.
With ``q = Q^T k``::

    int_{-pi}^{pi} cos(q . g) dxibar = 2 pi cos(q_1 g^1 + q_2 c_0) sinc(q_2 c_1)

(``sinc(x) = sin(pi x)/(pi x)``), so

    Pi(u, phi) = L R_s c [2 pi Psi_0 + 2 pi sum_k A_k cos(q_1 g^1 + q_2 c_0) sinc(q_2 c_1)]

and ``P = dPi/du``, ``M = dPi/dphi`` follow in closed form. A harmonic
survives only if ``q_2 G_n`` is not a nonzero integer: for Case 1 only
``k_1`` survives, giving ``P = -P_max sin(4 pi u / l_a)`` with
``P_max = 8 pi^2 Psi_2 L Rbar / l_a`` (App. D.1); for Cases 2 and 3 all
harmonics vanish (App. D.2, D.3). This one integral replaces the appendix's case-by-case derivation:
its tractions Eq. (e:t2), the gaps of Eqs. (e:gz2), (e:ga1), (e:hatg) and the integrands of Eqs. (e:t1P3),
(e:t2M3) are the special cases of the cylinder gap and the Fourier form above.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:                      # annotations only: rigid.scan imports this module
    from .rigid import RigidTubes


class ClosedFormUnavailable(TypeError):
    """The law has no Fourier form (or a variant breaks it)."""


def _modes(model: RigidTubes):
    law = model.law
    gn = np.asarray(model.gap)
    modes = law.fourier_modes(gn)
    if modes is None:
        raise ClosedFormUnavailable(f"law {law.name!r} with variants {list(law.variants)} has no Fourier form; "
                                    "use the quadrature (method='quadrature')")
    mean, amp, k = (np.asarray(v, dtype=float) for v in modes)
    # the per-tube constant factor c (e.g. curvature S): compare evaluate() with the series at two points
    master = model.master()
    Rs = model.slave_radius
    X = np.array([[0.0, 0.0, Rs], [0.0, -Rs, 0.0]])
    kin = master.project(X, X)
    fields = model.fields(master, X)
    direct = law.evaluate(kin["gap"], 0, **fields).energy
    gcc = kin["gap"][:, 1:]
    series = mean + (amp[None, :] * np.cos(gcc @ k.T)).sum(axis=-1)
    factor = direct / series
    if not np.allclose(factor, factor[0], rtol=1e-10, atol=0):
        raise ClosedFormUnavailable(f"law {law.name!r}: evaluate() is not a constant multiple of its "
                                    "fourier_modes() around the tube; the closed form does not apply")
    return float(mean), amp, k, float(factor[0])


def closed_form(model: RigidTubes, u: Any = 0.0, phi: Any = 0.0) -> dict[str, np.ndarray]:
    """Energy [nN nm], pull-out force [nN] and moment [nN nm] of rigid tubes in closed form."""
    mean, amp, k, factor = _modes(model)
    u, phi = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(phi, dtype=float))
    master = model.master()
    s = master.sign
    R_m = master.radius
    sgn = model.slave_sign
    # gap along the slave (kinematics.project with the master moved by -sgn (u, phi)):
    # g^1 = sgn u ;  g^2 = c0 + c1 xibar0 with c0 = -s R_m sgn phi, c1 = -s G_n
    g1 = sgn * u
    c0 = -s * R_m * sgn * phi
    c1 = -s * model.G_n
    q = k @ master.Q          # q_beta = k_alpha Q^alpha_beta
    pref = model.length * model.slave_radius * factor * 2.0 * math.pi
    phase = g1[..., None] * q[:, 0] + c0[..., None] * q[:, 1]
    damp = amp * np.sinc(q[:, 1] * c1)
    energy = pref * (mean + (damp * np.cos(phase)).sum(axis=-1))
    dphase_du = sgn * q[:, 0]
    dphase_dphi = -s * R_m * sgn * q[:, 1]
    force = -pref * (damp * np.sin(phase) * dphase_du).sum(axis=-1)
    moment = -pref * (damp * np.sin(phase) * dphase_dphi).sum(axis=-1)
    return {"interaction_energy": energy, "pullout_force": force, "twisting_moment": moment}


def surviving_harmonics(model: RigidTubes, tol: float = 1e-12) -> list[dict[str, float]]:
    """Fourier terms whose circumferential average does not vanish: axial and
    angular wavenumbers [1/nm, 1/rad] and the amplitude factor ``sinc``."""
    mean, amp, k, factor = _modes(model)
    master = model.master()
    q = k @ master.Q
    out = []
    for j in range(len(k)):
        damp = float(np.sinc(q[j, 1] * (-master.sign * model.G_n)))
        if abs(damp) > tol:
            out.append({"k_a": float(k[j, 0]), "k_z": float(k[j, 1]), "axial_wavenumber": float(q[j, 0]),
                        "angular_wavenumber": float(master.radius * q[j, 1]), "sinc": damp})
    return out


def pmax_case1(psi2: float, length: float, mean_radius: float, l_a: float) -> float:
    """``P_max = 8 pi^2 Psi_2 L Rbar / l_a`` [nN] (App. D.1)."""
    return 8.0 * math.pi**2 * psi2 * length * mean_radius / l_a
