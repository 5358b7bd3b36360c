"""Double-walled nanotubes: rigid-tube scans and molecular statics of pull-out / twisting.

Scene: CNT(n_i, m_i) inside CNT(n_o, m_o), axis +e1 (x), ``cells`` axial periods in a
box that is periodic along the axis (infinite tubes, no edges; Sec. FEM uses finite
tubes, see docs/atomistic.md). ``u`` [nm] is the axial displacement of the inner tube
relative to the outer along +e1, ``phi`` [rad] its rotation about +e1 (right-hand rule).
Reported in the shared schema: ``interaction_energy`` Pi [nN nm],
``pullout_force`` P = dPi/du [nN] and ``twisting_moment`` M = dPi/dphi [nN nm], both
from the interlayer forces on the inner tube (P = -sum F_x, M = -sum (y F_z - z F_y)),
plus finite differences of Pi as a check.

* :func:`rigid_tube_scan`: ideal rigid walls, only the interlayer potential (``run 0``
  per step) -- the atomistic counterpart of the rigid continuum quadrature.
* :func:`tube_statics`: flexible walls (REBO intralayer + interlayer), relaxed by
  conjugate gradients; then the inner tube's loaded atoms (a ring at the start of the
  periodic cell) are moved in prescribed steps of ``u`` or ``phi`` with an energy
  minimization at each, while a ring of the outer tube is held fixed.
"""
from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence

import numpy as np
import xarray as xr

from contactlaws import archive
from .adapter import EV_PER_A_TO_NN, EV_TO_NN_NM, lammps_version, shipped_potentials_dir
from .holds import distributed_hold, relative_turn, twist_note
from .potentials import InterlayerPotential, interlayer_potential
from .minimize import Minimizer
from .polish import residual_forces
from .runner import LammpsSession
from .structures import A_CC, coaxial_tubes, structure_variables

log = logging.getLogger("cntatomistic")   #: INFO per LAMMPS relaxation and load step (quiet by default)

PAPER_CASES = {1: ((26, 0), (35, 0), 24), 2: ((15, 15), (20, 20), 42), 3: ((21, 9), (28, 12), 3)}


class UnsupportedPotential(ValueError):
    """The interlayer potential cannot be used for tubes (e.g. Lebedeva: lebedeva/z is flat-only)."""


def _potential(potential: str | InterlayerPotential, whole_system_ok: bool = False, **options) -> InterlayerPotential:
    """The interlayer potential of a tube run; a whole-system one (AIREBO) only where ``whole_system_ok``: rigid
    tubes, whose intralayer energy is constant and whose intratube forces cancel in the load on the inner tube."""
    pot = potential if isinstance(potential, InterlayerPotential) else interlayer_potential(potential, **options)
    if pot.normals == "z":
        raise UnsupportedPotential(f"potential {pot.name!r} ({pot.style}) takes the layer normals along z and is valid for "
                         "flat sheets only; LAMMPS has no Lebedeva style with local normals, so it cannot be used "
                         "for tubes (use 'LJ' or 'KC')")
    if pot.whole_system and not whole_system_ok:
        raise UnsupportedPotential(f"potential {pot.name!r} contains the intralayer terms; choose 'LJ' or 'KC' for tubes")
    return pot


def _inner_loads(S: LammpsSession, inner: np.ndarray) -> tuple[float, float, float]:
    """(F_x [eV/A], M_x [eV], energy [eV]) of the inner tube from the current forces."""
    x = S.positions()[inner]
    f = S.forces()[inner]
    return float(f[:, 0].sum()), float((x[:, 1] * f[:, 2] - x[:, 2] * f[:, 1]).sum())


def _steps(name: str, values: Sequence[float]) -> np.ndarray:
    arr = np.asarray(values, dtype=float).ravel()
    if arr.size < 1 or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a non-empty list of finite values")
    return arr


def _dataset(mode: str, steps: np.ndarray, energy: np.ndarray, load: np.ndarray, extra: dict, attrs: dict) -> xr.Dataset:
    coord = "u" if mode == "pullout" else "phi"
    var = "pullout_force" if mode == "pullout" else "twisting_moment"
    ds = xr.Dataset({"interaction_energy": (coord, energy), var: (coord, load)}, coords={coord: steps})
    for k, (vals, units, ln) in extra.items():
        ds[k] = (coord, vals, {"units": units, "long_name": ln})
    ds = archive.annotate(ds)
    ds.attrs.update(attrs)
    return ds


def _fd(steps: np.ndarray, energy: np.ndarray) -> np.ndarray:
    return np.gradient(energy, steps) if steps.size > 2 else np.full(steps.size, np.nan)


def rigid_tube_scan(case: int | None = None, inner: tuple[int, int] | None = None, outer: tuple[int, int] | None = None,
                    cells: int | None = None, potential: str | InterlayerPotential = "LJ", mode: str = "pullout",
                    steps: Sequence[float] | None = None, a_cc: float = A_CC, periodic: bool = True,
                    outer_cells: int | None = None, **potential_options) -> xr.Dataset:
    """Rigid double-walled tube: interlayer energy, force and moment over ``u`` [nm] or ``phi`` [rad].

    Give ``case`` (1, 2, 3 of Sec. FEM; paper lengths) or ``inner``, ``outer``, ``cells``. ``potential`` may be the
    whole-system "LJ-AIREBO": the rigid walls' intralayer energy is constant and their intratube forces cancel in
    the loads, while ``interaction_energy`` is then the total potential energy.
    ``mode``: "pullout" (steps in ``u``) or "twist" (steps in ``phi``). Default steps: one
    axial period (pull-out) or one rotational period ``2 pi / lcm(gcd(n_i, m_i), gcd(n_o, m_o))``
    (twist), 25 points. ``periodic=False``: finite tubes of equal length with open ends
    (as the paper's MD) instead of an axially periodic box; with ``outer_cells`` the outer tube is longer and
    centred on the inner one (the finite scene of ``fe-both``).
    """
    inner, outer, cells = _scene(case, inner, outer, cells)
    if mode not in ("pullout", "twist"):
        raise ValueError(f"mode must be 'pullout' or 'twist', got {mode!r}")
    pot = _potential(potential, whole_system_ok=True, **potential_options)
    if outer_cells is not None and periodic:
        raise ValueError("outer_cells (a longer outer tube) needs periodic=False")
    s = coaxial_tubes([inner, outer], [cells, outer_cells or cells], a_cc=a_cc, periodic=periodic,
                      centered=outer_cells is not None)
    steps_ = _steps("steps", steps if steps is not None else _default_steps(s, mode))
    ids_inner = s.types == 1
    energy = np.empty(steps_.size)
    Fx = np.empty(steps_.size)
    Mx = np.empty(steps_.size)
    t0 = time.perf_counter()
    with LammpsSession(s, lambda d: pot.commands(d, [(1, 2)])) as S:
        S.cmd("group inner type 1")
        setup = list(S.log)
        cur = 0.0
        for i, v in enumerate(steps_):
            dv = v - cur
            if mode == "pullout":
                S.cmd(f"displace_atoms inner move {dv * 10.0:.12f} 0 0 units box")
            else:
                S.cmd(f"displace_atoms inner rotate 0 0 0 1 0 0 {math.degrees(dv):.12f} units box")
            cur = v
            energy[i] = S.evaluate()
            Fx[i], Mx[i] = _inner_loads(S, ids_inner)
    wall = time.perf_counter() - t0
    return _finish(mode, steps_, energy, Fx, Mx, None, s, pot, wall, setup,
                   f"rigid tubes (ideal geometry, run 0 per step), {'periodic axis' if periodic else 'finite, open ends'}",
                   case, dict(wall_time_per_step_s=wall / steps_.size))


def _scene(case, inner, outer, cells):
    if case is not None:
        if case not in PAPER_CASES:
            raise ValueError(f"case must be 1, 2 or 3 (Sec. FEM), got {case!r}")
        ci, co, c = PAPER_CASES[case]
        return (inner or ci), (outer or co), (cells or c)
    if inner is None or outer is None or cells is None:
        raise ValueError("give case=1|2|3 or all of inner=(n, m), outer=(n, m), cells=")
    return tuple(inner), tuple(outer), int(cells)


def _default_steps(s, mode: str, n: int = 25) -> np.ndarray:
    if mode == "pullout":
        period = max(s.info["periods"])
        return np.linspace(0.0, period, n)
    (ni, mi), (no, mo) = s.info["chiralities"]
    # pure rotational symmetries C_d (d = gcd(n, m)) of both walls: Pi has period 2 pi / lcm
    sym = math.lcm(math.gcd(ni, mi), math.gcd(no, mo))
    return np.linspace(0.0, 2.0 * math.pi / sym, n)


def _finish(mode, steps_, energy, Fx, Mx, react, s, pot, wall, setup, method, case, extra_attrs):
    pi = energy * EV_TO_NN_NM
    P = -Fx * EV_PER_A_TO_NN
    M = -Mx * EV_TO_NN_NM
    load = P if mode == "pullout" else M
    other = M if mode == "pullout" else P
    extra = {
        "dPi_fd": (_fd(steps_, pi), "nN" if mode == "pullout" else "nN nm",
                   "finite-difference derivative of Pi over the step variable (check)"),
        ("twisting_moment" if mode == "pullout" else "pullout_force"):
            (other, "nN nm" if mode == "pullout" else "nN",
             "the other interlayer load on the inner tube (should stay near zero)"),
    }
    if react is not None:
        extra["reaction"] = (react, "nN" if mode == "pullout" else "nN nm",
                             "reaction on the loaded atoms (minus their potential force/moment)")
    amp = float(load.max() - load.min())
    mean = float(load.mean())
    attrs = archive.provenance(
        fidelity="atomistic", method=method, mode=mode, case=case if case is not None else "custom",
        engine=f"LAMMPS {lammps_version()} (PyPI wheel), serial", units_lammps="metal", length_nm=s.info["length"],
        atoms=s.n_atoms, boundary=s.boundary(),
        a_cc_nm=s.info["a_cc"], amplitude=amp, mean_load=mean, amplitude_units="nN" if mode == "pullout" else "nN nm",
        amplitude_definition="max - min of the load over the steps; mean_load is its mean",
        wall_time_s=wall, steps=int(steps_.size), **extra_attrs, **pot.attributes())
    ds = _dataset(mode, steps_, pi, load, extra, attrs)
    if pot.whole_system:                 # AIREBO: the interlayer part of the energy cannot be split off
        ds["interaction_energy"].attrs["long_name"] = ("total potential energy of the system (whole-system "
                                                       "potential: its interlayer part cannot be split off)")
    return structure_variables(ds, s, setup)


def tube_statics(case: int | None = None, inner: tuple[int, int] | None = None, outer: tuple[int, int] | None = None,
                 cells: int | None = None, potential: str | InterlayerPotential = "LJ", mode: str = "pullout",
                 steps: Sequence[float] | None = None, ring_width: float = 0.2, ftol: float = 1e-4,
                 max_iter: int = 5000, a_cc: float = A_CC, intralayer: str = "auto", periodic: bool = True,
                 loading: str = "ring", outer_cells: int | None = None, spring: float = 1.0e4,
                 line_search: str = "quadratic", rigid_inner: bool = False, polish: bool | None = None,
                 minimizer: str | None = None, rotation: str | None = None, **potential_options) -> xr.Dataset:
    """Molecular statics of pull-out (``mode="pullout"``, steps in ``u`` [nm]) or twisting
    (``"twist"``, ``phi`` [rad]) of a flexible double-walled tube.

    REBO (shipped ``CH.rebo``) within each wall, ``potential`` between them (hybrid/overlay).
    Relax all atoms with the outer tube's ring ``x < ring_width`` [nm] fixed, then move
    the inner tube's ring ``x < ring_width`` rigidly to each step (``displace_atoms``) and
    minimize the rest (``min_style cg``, force tolerance ``ftol`` [eV/A]). ``pullout_force``
    / ``twisting_moment`` are the interlayer loads on the whole inner tube; ``reaction``
    the load on the prescribed ring (equal at a converged minimum).

    ``intralayer``: "auto" (default: "airebo" for LJ, "rebo" otherwise), "rebo" (REBO within walls, ``potential`` between them; REBO's own
    bond length is about 0.142 nm, not the 0.1397 nm of the built tubes, so the walls
    are prestrained in the fixed periodic box) or "airebo" (whole-system AIREBO with its
    LJ at 3 sigma: the paper's REBO+LJ, bond length about 0.1397 nm; the interlayer
    potential is then AIREBO's LJ and ``potential`` must be "LJ"; ``interaction_energy``
    is then the total potential energy, as AIREBO's LJ cannot be split by layer).

    ``periodic=False``: finite tubes with open ends, as the paper's MD: the loaded ring is
    the inner tube's right end (x > L - ring_width), the held ring the outer tube's left end.

    ``loading="distributed"``: no ring is held or moved; a stiff spring ``spring`` [eV/A^2]
    (``fix spring couple``) between the walls' centres of mass prescribes their relative axial displacement
    ``u``, so the load is spread over every atom in proportion to its mass, as the shell engine's frame
    motion (:mod:`shellfe.walls`) spreads it. ``u`` is then the relative displacement of the centres of mass
    measured after each minimization (it differs from the step by ``P / spring``). Twisting: torsional springs as
    stiff per atom (:func:`cntatomistic.holds.torsional_stiffness`) hold each wall's linearized rotation, the inner
    at the step ``phi`` and the outer at rest (:class:`cntatomistic.holds.TwistHold`), and the axial spring their
    separation at 0. Pull-out: ``rotation`` "free" (default) leaves the walls' rotation to the interaction, "held"
    holds each one's at rest by such springs (:class:`cntatomistic.holds.HeldPullout`). With ``periodic=False`` and
    ``outer_cells`` the outer tube is longer than the inner one (centred on it), so that the inner tube never
    reaches an end of the outer one: the finite scene of ``fe-both``, with the ends of the inner tube inside.

    ``line_search``: LAMMPS's CG line search (``min_modify line``): "quadratic" (its default) or "forcezero",
    which keeps reducing the forces where the energy no longer resolves the step (tiny armchair forces).

    ``polish`` (default: with ``loading="distributed"``, unless ``rigid_inner``): where CG stops above ``ftol`` (its
    line search no longer resolves the energy), Newton steps on the forces alone take the minimization on
    (:func:`cntatomistic.polish.newton_polish`, up to 1000 force evaluations). ``residual_force`` records what is left.

    ``minimizer``: "cg" (LAMMPS' CG, then the polish) or "newton" (with ``loading="distributed"``, without
    ``rigid_inner``): Newton-Krylov preconditioned by the scene's coloured sparse Hessian, CG where it stops above
    ``ftol`` (:mod:`cntatomistic.minimize`). Default: "newton" for periodic AIREBO scenes at ``ftol`` 1e-5 eV/A or
    below (armchair pairs at 1e-6: 0.8-17 times faster than CG, the same loads), "cg" otherwise (at 1e-4 CG needs
    fewer evaluations than the Hessian; KC stalls Newton; a finite scene took 229 s with Newton, 47 s with CG).

    ``rigid_inner`` (with ``loading="distributed"``): the inner tube is rigid, as built, and moved as a whole;
    only the outer one relaxes (the atomistic counterpart of the rigid-master fidelity ``fe`` with the outer
    tube as the slave). Pull-out or twisting; the frozen tube feels the spring alone, so ``reaction`` is then
    not the balance of the interlayer load (use ``pullout_force`` / ``twisting_moment``).
    """
    inner, outer, cells = _scene(case, inner, outer, cells)
    if mode not in ("pullout", "twist"):
        raise ValueError(f"mode must be 'pullout' or 'twist', got {mode!r}")
    if not (ring_width > 0):
        raise ValueError(f"ring_width must be > 0 nm, got {ring_width!r}")
    if intralayer == "auto":
        intralayer = "airebo" if potential == "LJ" else "rebo"
    if intralayer not in ("rebo", "airebo"):
        raise ValueError(f"intralayer must be 'auto', 'rebo' or 'airebo', got {intralayer!r}")
    if intralayer == "airebo":
        if potential != "LJ":
            raise ValueError("intralayer='airebo' includes the LJ interlayer; use potential='LJ'")
        pot = interlayer_potential("LJ-AIREBO", **potential_options)
    else:
        pot = _potential(potential, **potential_options)
    if loading not in ("ring", "distributed"):
        raise ValueError(f"loading must be 'ring' or 'distributed', got {loading!r}")
    if outer_cells is not None and (periodic or loading != "distributed"):
        raise ValueError("outer_cells (a longer outer tube) needs periodic=False and loading='distributed'")
    distributed = loading == "distributed"
    if polish is None:
        polish = distributed and not rigid_inner
    if polish and (not distributed or rigid_inner):
        raise ValueError("polish needs loading='distributed' without rigid_inner (held atoms keep zero forces)")
    if minimizer is None:
        newton = pot.whole_system and distributed and periodic and not rigid_inner and ftol <= 1e-5
        minimizer = "newton" if newton else "cg"
    if minimizer != "cg" and (not distributed or rigid_inner):
        raise ValueError(f"minimizer={minimizer!r} needs loading='distributed' without rigid_inner (held atoms keep "
                         "zero forces)")
    if rigid_inner and not distributed:
        raise ValueError("rigid_inner needs loading='distributed' (the ring load moves one ring of the inner tube)")
    if rotation is not None and not distributed:
        raise ValueError("rotation is for loading='distributed' (the ring load holds the rings' rotation)")
    s = coaxial_tubes([inner, outer], [cells, outer_cells or cells], a_cc=a_cc, periodic=periodic,
                      centered=outer_cells is not None)
    steps_ = _steps("steps", steps if steps is not None else _default_steps(s, mode, 11))
    rebo = shipped_potentials_dir() / "CH.rebo"
    ring = s.positions[:, 0] < ring_width
    ids_inner = s.types == 1
    right = s.positions[:, 0] > s.positions[ids_inner, 0].max() - ring_width
    loaded = ids_inner & (ring if periodic else right) & (not distributed)
    held = (s.types == 2) & ring & (not distributed)
    energy, etot, Fx, Mx, R, iters, t_steps, turn = (np.empty(steps_.size) for _ in range(8))
    residual = np.empty((steps_.size, 2))
    u_actual = steps_.copy()
    interlayer = pot.style

    def pair(d):
        if pot.whole_system:
            return pot.commands(d, [(1, 2)])
        return pot.commands(d, [(1, 2)], rebo_file=str(rebo))

    t0 = time.perf_counter()
    with LammpsSession(s, pair) as S:
        xr_lo = (s.positions[ids_inner, 0].max() - ring_width) * 10.0
        S.cmd(f"region ring block INF {ring_width * 10.0:.10f} INF INF INF INF units box", "group ring region ring",
              f"region rend block {xr_lo:.10f} INF INF INF INF INF units box", "group rend region rend",
              "group inner type 1", "group outer type 2",
              f"group loaded intersect {'ring' if periodic else 'rend'} inner",
              "group held intersect ring outer",
              "group fixed union loaded held", *(() if distributed else ("fix hold fixed setforce 0.0 0.0 0.0",)),
              (f"compute eint all pair {interlayer}" if not pot.whole_system else "compute eint all pe"),
              "thermo_style custom step pe c_eint", "min_style cg",
              f"min_modify dmax 0.05 line {line_search}")
        hold = None
        if distributed:
            hold = distributed_hold(S, mode, rotation or "free", spring)
        if rigid_inner:                  # before the spring: its pull then moves the rigid tube as a whole
            S.cmd("fix frozen inner setforce 0.0 0.0 0.0")
        if distributed:
            hold.apply(0.0)
        setup = list(S.log)
        built = S.positions()
        minimize = Minimizer(S, minimizer, ftol, max_iter, polish, hold,
                             rotation_free=mode == "pullout" and rotation != "held")
        minimize(0.0)
        relax_residual = residual_forces(S)
        t_relax = time.perf_counter() - t0
        log.info("LAMMPS relaxation of %d atoms: %.1f s", S.lmp.get_natoms(), t_relax)
        r0 = S.positions()
        turn_relax = relative_turn(r0, built, ids_inner)
        rho = np.hypot(r0[:, 1], r0[:, 2]) / 10.0
        relaxed_radii = [float(rho[s.molecules == k + 1].mean()) for k in range(len(s.info["chiralities"]))]
        gn_relaxed = float(np.hypot(r0[~ids_inner, 1], r0[~ids_inner, 2]).mean()
                           - np.hypot(r0[ids_inner, 1], r0[ids_inner, 2]).mean()) / 10.0
        cur = 0.0
        for i, v in enumerate(steps_):
            ts = time.perf_counter()
            dv = v - cur
            if distributed:
                hold.release()
                hold.step(dv)
                hold.apply(v)
            elif mode == "pullout":
                S.cmd(f"displace_atoms loaded move {dv * 10.0:.12f} 0 0 units box")
            else:
                S.cmd(f"displace_atoms loaded rotate 0 0 0 1 0 0 {math.degrees(dv):.12f} units box")
            cur = v
            step0 = float(S.lmp.get_thermo("step"))
            minimize(v)
            iters[i] = float(S.lmp.get_thermo("step")) - step0
            residual[i] = residual_forces(S)
            log.info("LAMMPS %s step %d/%d to %.6g: %d CG iterations, %.1f s", mode, i + 1, len(steps_), v, iters[i],
                     time.perf_counter() - ts)
            if distributed:                                                   # the potential's forces alone
                hold.release()
            else:
                S.lmp.command("unfix hold")
            if rigid_inner:
                S.lmp.command("unfix frozen")
            S.lmp.command("run 0 post no")
            energy[i] = float(S.lmp.extract_compute("eint", 0, 0))  # global scalar
            etot[i] = float(S.lmp.get_thermo("pe"))
            # interlayer load on the inner tube = total force on all its atoms (REBO forces sum to zero)
            Fx[i], Mx[i] = _inner_loads(S, ids_inner)
            if distributed:              # the spring's pull on the inner tube, and where the walls really are
                R[i], u_actual[i] = hold.measure(v)
                turn[i] = relative_turn(S.positions(), built, ids_inner)
                if rigid_inner:          # before the spring: its pull then moves the rigid tube as a whole
                    S.cmd("fix frozen inner setforce 0.0 0.0 0.0")
                hold.apply(v)
            else:
                fl, ml = _inner_loads(S, loaded)
                R[i] = -fl * EV_PER_A_TO_NN if mode == "pullout" else -ml * EV_TO_NN_NM
                S.lmp.command("fix hold fixed setforce 0.0 0.0 0.0")
            t_steps[i] = time.perf_counter() - ts
    wall = time.perf_counter() - t0
    # R holds minus the potential force on the ring: the reaction the loading device supplies is
    # -(potential force) and the pull-out force P = dPi/du equals it
    ds = _finish(mode, steps_, energy, Fx, Mx, R, s, pot, wall, setup,
                 f"molecular statics: {'AIREBO' if pot.whole_system else 'REBO + interlayer'}, CG minimization per "
        f"prescribed step, {'periodic axis' if periodic else 'finite tubes'}", case,
                 dict(wall_time_relax_s=t_relax, wall_time_per_step_s=float(t_steps.mean()),
                      ftol_eV_per_A=ftol, ring_width_nm=ring_width, loaded_atoms=int(loaded.sum()),
                      held_atoms=int(held.sum()), relaxed_mean_gap_nm=gn_relaxed,
                      intralayer=("airebo (whole system, shipped CH.airebo)" if pot.whole_system else
                                  f"rebo ({rebo.name}, shipped, sha256 of text in potential_files)"),
                      boundary_conditions=(
                          f"{'axially periodic box' if periodic else 'finite tubes, open ends'}"
                          f"{', outer tube longer and centred on the inner' if outer_cells else ''}; the walls' "
                          f"relative centre-of-mass displacement held by a spring of {spring} eV/A^2 (fix spring "
                          f"couple){twist_note(hold)}, every atom free" if distributed else
                          "axially periodic box; outer ring x < ring_width fixed; inner ring "
                          "x < ring_width prescribed rigidly (all 3 components); others free"
                          if periodic else
                          "finite tubes, open ends; outer tube's left-end ring fixed; inner tube's "
                          "right-end ring prescribed rigidly (all 3 components); others free"),
                      loading=loading))
    dim = ds[("u" if mode == "pullout" else "phi")].dims
    ds["relaxed_radius"] = ("wall", relaxed_radii, {"units": "nm", "long_name": "mean atomic radius of each wall "
                                                    "after the relaxation (before the first step)"})
    ds["wall_length"] = ("wall", [float(x) for x in s.info["lengths"]], {"units": "nm", "long_name": "length of "
                                                                          "each wall (finite: centred on each other)"})
    ds["wall_time"] = (dim, t_steps, {"units": "s", "long_name": "wall time of the step"})
    if mode == "pullout":
        ds["u_measured"] = (dim, u_actual, {"units": "nm", "long_name": "relative axial displacement of the walls' "
                                            "centres of mass after the step (loading='distributed'; the step otherwise)"})
        if distributed:
            ds["wall_turn"] = (dim, turn, {"units": "rad", "long_name": "the inner wall's rotation about the axis "
                                           "relative to the outer's since they were built (holds.relative_turn)"})
            ds.attrs["wall_turn_relaxed_rad"] = turn_relax
    else:
        ds["phi_measured"] = (dim, u_actual, {"units": "rad", "long_name": "relative rotation of the walls after the "
                                              "step (loading='distributed': linearized, summed over the steps; the "
                                              "step otherwise)"})
    et = (etot - etot[0]) * EV_TO_NN_NM
    ds["total_energy_change"] = (dim, et, {"units": "nN nm", "long_name": "total potential energy minus its first value"})
    ds["load_from_energy"] = (dim, _fd(steps_, et), {
        "units": "nN" if mode == "pullout" else "nN nm",
        "long_name": "d(total energy)/d(step) by finite differences: the load, accurate to second order in the "
                     "minimization residual (use for tiny twisting moments)"})
    if steps_.size > 2:
        lfe = ds["load_from_energy"].values
        ds.attrs["amplitude_from_energy"] = float(lfe.max() - lfe.min())
    ds["residual_force"] = ((dim[0], "norm"), residual, {
        "units": "nN", "long_name": "force left after each step's minimization: the 2-norm of all atoms' forces "
        "and the largest component (LAMMPS fnorm, fmax, here in nN; converged where fnorm is at most ftol_eV_per_A "
        "times 1.602 nN per eV/A)"})
    ds = ds.assign_coords(norm=("norm", ["2-norm", "max"], {"units": "1", "long_name": "norm of the force vector"}))
    ds.attrs["relaxation_residual_force_nN"] = relax_residual.tolist()
    ds.attrs["newton_polish"] = minimize.describe_polish(steps_.size + 1)
    ds.attrs["minimizer"] = minimize.describe()
    ds["min_iterations"] = (ds[("u" if mode == "pullout" else "phi")].dims, iters, {"units": "1", "long_name": "CG iterations"})
    import json

    from .potentials import sha256
    files = json.loads(ds.attrs["potential_files"])
    files[rebo.name] = {"sha256": sha256(rebo.read_text()), "text": "(shipped with LAMMPS; not repeated here)"}
    ds.attrs["potential_files"] = json.dumps(files, sort_keys=True)
    return ds
