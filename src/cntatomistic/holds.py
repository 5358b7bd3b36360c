"""Distributed loads of the tube statics: the walls' relative motion prescribed by stiff springs on whole-wall
measures, every atom free (as the shell engine's frame motion spreads the load, :mod:`shellfe.walls`).

* :class:`AxialHold`: the walls' relative centre-of-mass displacement along the axis ``x`` (``fix spring couple``).
* :class:`HeldPullout`: pull-out with the walls' rotation held as well (a :class:`TwistHold` at zero rotation and
  its axial spring at ``u``): the paper's FE boundary condition; without it the walls turn freely.
* :class:`TwistHold`: each wall's rotation about the axis, linearized about a reference configuration,
  ``theta_w = sum_w (y0 z - z0 y) / sum_w (y0^2 + z0^2)``, held by the energy
  ``1/2 K [(theta_in - target)^2 + theta_out^2]`` (``fix addforce`` with per-atom variables and its energy, so the
  minimizer sees a consistent energy). The reference is stored after each rigid step. Holding each wall, as the
  engine ties each wall's mean circumferential displacement, and not only their difference, keeps the joint
  rotation (no energy) from drifting: a drift of a radian made the linearization meaningless with KC. The axial
  centre of mass is held too, as the engine's twisting ties it.

Units: LAMMPS metal (A, eV) inside; loads returned in nN (pull-out) and nN nm (twisting), displacements in nm and
rad.
"""
from __future__ import annotations

import math

import numpy as np

from .adapter import EV_PER_A_TO_NN, EV_TO_NN_NM


class AxialHold:
    """Spring ``spring`` [eV/A^2] between the walls' centres of mass along ``x`` (groups ``inner``, ``outer``)."""

    def __init__(self, S, spring: float, fix: str = "pull") -> None:
        self.S, self.spring, self.fix = S, float(spring), fix
        S.cmd("compute com_in inner com", "compute com_out outer com")     # unwrapped: periodic boxes too
        self.d0 = self._separation()

    def _separation(self) -> float:              # x of the inner tube's centre of mass minus the outer's [A]
        self.S.lmp.command("run 0 post no")
        return float(self.S.lmp.extract_compute("com_in", 0, 1)[0] - self.S.lmp.extract_compute("com_out", 0, 1)[0])

    def apply(self, u_nm: float) -> None:
        """Hold the separation at the relaxed one plus ``u_nm`` [nm]."""
        self.S.cmd(f"fix {self.fix} outer spring couple inner {self.spring} {self.d0 + u_nm * 10.0:.12f} NULL NULL 0.0",
                   f"fix_modify {self.fix} energy yes")

    def release(self) -> None:
        self.S.lmp.command(f"unfix {self.fix}")

    def rank_one(self) -> list[tuple[float, np.ndarray]]:
        """The hold's Hessian ``spring g g^T`` as ``[(spring [eV/A^2], g)]``, ``g`` (flat 3N, by atom id) the
        gradient of the centres' separation (atoms of equal mass)."""
        inner = self.S.types == 1
        g = np.zeros((self.S.n, 3))
        g[inner, 0], g[~inner, 0] = 1.0 / inner.sum(), -1.0 / (~inner).sum()
        return [(self.spring, g.ravel())]

    def step(self, dv: float) -> None:
        """Move the inner tube rigidly by ``dv`` [nm] (the hold released)."""
        self.S.cmd(f"displace_atoms inner move {dv * 10.0:.12f} 0 0 units box")

    def measure(self, v: float) -> tuple[float, float]:
        """(the spring's pull on the inner tube [nN], the measured relative displacement [nm]) at step ``v``
        (the hold released: positions only)."""
        d = self._separation()
        return -self.spring * (d - self.d0 - v * 10.0) * EV_PER_A_TO_NN, (d - self.d0) / 10.0


class TwistHold:
    """Torsional springs ``stiffness`` [eV/rad^2] on each wall's linearized rotation about ``x`` (the inner one at
    the prescribed relative rotation, the outer one at its reference), plus an :class:`AxialHold` at ``u = 0``
    (``axial_spring`` [eV/A^2])."""

    def __init__(self, S, stiffness: float, axial_spring: float) -> None:
        self.S, self.K = S, float(stiffness)
        self.axial = AxialHold(S, axial_spring, fix="pull")
        self.ref_phi = 0.0           # the relative rotation of the reference configuration [rad]
        self.phi = 0.0               # the measured relative rotation after the last minimization [rad]
        self.target = 0.0            # the inner wall's rotation about the reference that apply() holds [rad]
        self._has_ref = False
        S.cmd("variable lin atom f_twref[1]*z-f_twref[2]*y", "compute lin_in inner reduce sum v_lin",
              "compute lin_out outer reduce sum v_lin")
        self._reference()

    def _reference(self) -> None:
        """Store the current positions as the linearization's reference and the walls' sums of y0^2 + z0^2."""
        S = self.S
        if self._has_ref:
            S.lmp.command("unfix twref")
        S.cmd("fix twref all store/state 0 y z")
        self._has_ref = True
        x = S.positions()
        inner = S.types == 1
        r2 = x[:, 1] ** 2 + x[:, 2] ** 2
        self.yz0 = x[:, 1:3].copy()
        self.s_in, self.s_out, self.n = float(r2[inner].sum()), float(r2[~inner].sum()), len(x)

    def _rotations(self) -> tuple[float, float]:   # (theta_in, theta_out) about the reference [rad]
        self.S.lmp.command("run 0 post no")
        return (float(self.S.lmp.extract_compute("lin_in", 0, 0)) / self.s_in,
                float(self.S.lmp.extract_compute("lin_out", 0, 0)) / self.s_out)

    def apply(self, phi: float, u: float = 0.0) -> None:
        """Hold the relative rotation at ``phi`` [rad]: the inner wall at ``phi`` minus the reference's, the outer at
        its reference (and the axial separation at its relaxed value plus ``u`` [nm])."""
        K, target = self.K, phi - self.ref_phi
        self.S.cmd(f"variable dthi equal c_lin_in/{self.s_in:.12e}-({target:.15e})",
                   f"variable dtho equal c_lin_out/{self.s_out:.12e}",
                   f"variable twt atom gmask(inner)*v_dthi/{self.s_in:.12e}+gmask(outer)*v_dtho/{self.s_out:.12e}",
                   f"variable tfy atom {K:.12e}*f_twref[2]*v_twt",
                   f"variable tfz atom -{K:.12e}*f_twref[1]*v_twt",
                   f"variable tfe atom 0.5*{K:.12e}*(v_dthi*v_dthi+v_dtho*v_dtho)/{self.n}",
                   "fix twist all addforce 0.0 v_tfy v_tfz energy v_tfe", "fix_modify twist energy yes")
        self.axial.apply(u)
        self.target = target

    def release(self) -> None:
        self.S.lmp.command("unfix twist")
        self.axial.release()

    def rank_one(self) -> list[tuple[float, np.ndarray]]:
        """The hold's Hessian as rank-one terms ``[(stiffness, g)]``: each wall's torsional spring ``K`` [eV/rad^2]
        with ``g = d theta_w / dx`` [1/A] (flat 3N, by atom id), and the axial spring's (:meth:`AxialHold.rank_one`)."""
        inner = self.S.types == 1
        terms = []
        for wall, s in ((inner, self.s_in), (~inner, self.s_out)):
            g = np.zeros((self.S.n, 3))
            g[wall, 1], g[wall, 2] = -self.yz0[wall, 1] / s, self.yz0[wall, 0] / s
            terms.append((self.K, g.ravel()))
        return terms + self.axial.rank_one()

    def step(self, dv: float) -> None:
        """Rotate the inner tube rigidly by ``dv`` [rad] about ``x`` and re-store the reference (hold released)."""
        self.S.cmd(f"displace_atoms inner rotate 0 0 0 1 0 0 {math.degrees(dv):.12f} units box")
        self.ref_phi = self.phi + dv
        self._reference()

    def measure(self, v: float) -> tuple[float, float]:
        """(the spring's moment on the inner tube [nN nm], the measured relative rotation [rad]) at step ``v``."""
        th_in, th_out = self._rotations()
        self.phi = self.ref_phi + th_in - th_out
        return -self.K * (th_in - self.target) * EV_TO_NN_NM, self.phi


class HeldPullout:
    """Pull-out with each wall's linearized rotation held at its reference (torsional springs ``stiffness``
    [eV/rad^2], :class:`TwistHold`) and the walls' axial separation prescribed (``axial_spring`` [eV/A^2])."""

    def __init__(self, S, stiffness: float, axial_spring: float) -> None:
        self.twist = TwistHold(S, stiffness, axial_spring)
        self.axial, self.K = self.twist.axial, self.twist.K

    def apply(self, u_nm: float) -> None:
        """Hold the separation at the relaxed one plus ``u_nm`` [nm] and the walls' rotations at zero."""
        self.twist.apply(0.0, u_nm)

    def release(self) -> None:
        self.twist.release()

    def rank_one(self) -> list[tuple[float, np.ndarray]]:
        """The torsional and axial springs' Hessian as rank-one terms (:meth:`TwistHold.rank_one`)."""
        return self.twist.rank_one()

    def step(self, dv: float) -> None:
        """Move the inner tube rigidly by ``dv`` [nm] along the axis (its rotation's reference unchanged)."""
        self.axial.step(dv)

    def measure(self, v: float) -> tuple[float, float]:
        """As :meth:`AxialHold.measure`: (the pull on the inner tube [nN], the relative displacement [nm])."""
        return self.axial.measure(v)


def distributed_hold(S, mode: str, rotation: str, spring: float):
    """The hold that loads a distributed scene: pull-out with the walls' ``rotation`` "free"
    (:class:`AxialHold`) or "held" (:class:`HeldPullout`), or twisting (:class:`TwistHold`); torsional springs
    as stiff per atom as the axial ``spring`` [eV/A^2]."""
    if rotation not in ("free", "held"):
        raise ValueError(f"rotation must be 'free' or 'held' (got {rotation!r})")
    if mode == "pullout" and rotation == "free":
        return AxialHold(S, spring)
    K = torsional_stiffness(S.positions(), spring)
    return HeldPullout(S, K, spring) if mode == "pullout" else TwistHold(S, K, spring)


def torsional_stiffness(positions: np.ndarray, spring: float) -> float:
    """The torsional spring [eV/rad^2] as stiff, per atom, as the axial one ``spring`` [eV/A^2]: ``spring`` times
    the mean squared radius of the atoms [A^2]."""
    return float(spring * np.mean(positions[:, 1] ** 2 + positions[:, 2] ** 2))


def relative_turn(x: np.ndarray, x0: np.ndarray, inner: np.ndarray) -> float:
    """The inner wall's rotation about the axis ``x`` relative to the outer's [rad], from the positions ``x``
    against ``x0`` ((N, 3), the same length unit; ``inner`` marks the inner wall's atoms): each wall's
    ``atan2(sum (y0 z - z0 y), sum (y0 y + z0 z))``, exact for a rigid turn with any radial scaling."""
    x, x0, inner = np.asarray(x, float), np.asarray(x0, float), np.asarray(inner, bool)
    cross = x0[:, 1] * x[:, 2] - x0[:, 2] * x[:, 1]
    dot = x0[:, 1] * x[:, 1] + x0[:, 2] * x[:, 2]
    return float(math.atan2(cross[inner].sum(), dot[inner].sum()) - math.atan2(cross[~inner].sum(), dot[~inner].sum()))


def twist_note(hold) -> str:
    """The boundary-condition text of a :class:`TwistHold` (empty for any other hold)."""
    if isinstance(hold, HeldPullout):
        return (f" and each wall's linearized rotation at rest by torsional springs of {hold.K:.4g} eV/rad^2 (fix "
                "addforce with its energy)")
    if not isinstance(hold, TwistHold):
        return " (the walls' rotation free)" if isinstance(hold, AxialHold) else ""
    return (f" and each wall's linearized rotation (the inner at the step, the outer at rest) by torsional springs of "
            f"{hold.K:.4g} eV/rad^2 (fix addforce with its energy)")
