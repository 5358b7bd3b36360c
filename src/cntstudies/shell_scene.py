"""Double-walled nanotube scenes: relaxation, pull-out and twisting with a rigid master (paper Sec. 6).

A :class:`SceneConfig` (pydantic, loadable from TOML) describes the tube pair
(chiralities; geometry from :mod:`contactlaws.nanotube`), which tube is the
deformable slave (the other is a rigid, movable :class:`RigidCylinder` at its
relaxed radius of Table cnt_geo_after_relax where the paper gives it), the
law, the material, the mesh and the loading. :func:`run_scene` performs

1. the relaxation of the slave under the contact pressure (master at rest),
2. the load path: the *master* is moved rigidly (axial displacement or
   rotation) while the slave's central cross-section is held
   (pull-out: axial motion fixed, net rotation ``sum u_theta = 0`` tied,
   radial and lateral motion free; twisting: axial and circumferential motion
   fixed, radial free). Moving the master by ``-u`` is the same relative motion
   as prescribing ``+u`` at the slave's central section (the shell energy is
   exactly invariant under the axial translation and the rotation about the
   axis, which the cylindrical-frame B-spline space represents exactly).

Results follow the archive schema: ``pullout_force = dPi/du`` [nN] with ``u``
the displacement of the inner tube relative to the outer along +e1, and
``twisting_moment = dPi/dphi`` [nN nm] with ``phi`` the rotation of the inner
tube relative to the outer about +e1, the same whichever tube is the slave.
The force is the analytic ``dPi_c/du_m`` of the master; the reaction at the
held cross-section is stored as an equilibrium check.

Control points: the held "central cross-section" is the middle control-point
row (its Greville abscissa is the centre), which needs ``n_axial + degree`` odd.

Periodic cell (``periodic=True``): an infinitely long tube modelled by a cell of
``length`` with periodic boundary conditions along the axis (periodic B-splines
in both directions, no ends). The cell must be a whole number of the pair's
common axial period (``TubePair.axial_period``; the interaction is periodic
with it, so the cell repeats exactly); by default it is the smallest multiple
>= 2 nm (Case 1: 5 x 0.4191 = 2.0955 nm). No ring is held: the mean axial
displacement and the sum of the circumferential components of the slave's
control points are tied to zero (rigid translation and rotation removed; the
reaction of the ties is a uniform load on all control points, as in the
interior of a long tube). The force reported is that of the whole cell (per
unit length: divide by the cell length); its reaction check is minus the sum of
the contact gradient over the slave's axial dofs (the tie's reaction: the free
residual vanishes at equilibrium and the shell part sums to zero there by
translation invariance). The mean axial strain is zero by construction (fixed
cell length). A mesh dict of a periodic scene is validated without the
centre-row rule; a ``MeshConfig`` instance with ``n_axial + degree`` even needs
``MeshConfig.model_validate(..., context={"periodic": True})``.

Stability: long finite tubes (Case 1 beyond about 56 nm held at the central
ring) relax to an unstable state (the interlayer energy is at a maximum along
the sliding at u = 0); ``NewtonConfig.stabilize`` (default) lets the solver
descend to stable states, and the dataset records the negative pivots of the
tangent per step (0: stable), see ``docs/fidelity.md`` "Scaling".
"""
from __future__ import annotations

import time
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import xarray as xr
from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator

from contactlaws import archive
from contactlaws.nanotube import A_CC
from shellfe.assemble import ShellModel
from shellfe.bspline import BSplineBasis1D
from shellfe.contact import CylinderContact
from shellfe.geometry import Cylinder
from shellfe.materials import get_material
from shellfe.results import failure_record
from shellfe.solve import NewtonOptions, PathResult, solve_path
from shellfe.space import ShellSpace
from .loading import Loading, check_tube_path
from shellfe.tube import (NanotubeProblem, central_nodes, periodic_constraints, pullout_constraints, surface_fields,  # noqa: F401
                          tube_measures, twist_constraints)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class MeshConfig(_Strict):
    degree: int = Field(3, ge=2, le=4, description="B-spline degree (both directions)")
    n_axial: int = Field(16, ge=2, le=2000, description="elements along the axis")
    n_circ: int = Field(96, ge=8, le=4000, description="elements around the circumference (periodic)")
    n_gauss: int | None = Field(None, ge=1, le=10, description="Gauss points per direction (default degree + 1)")

    @model_validator(mode="before")
    @classmethod
    def _centre_row(cls, data, info: ValidationInfo):
        # A finite tube holds its central control-point row (SceneConfig checks it again when
        # periodic=False); a periodic cell has no such row: SceneConfig validates the mesh of a
        # periodic scene with context {"periodic": True}. Raw input only (instances pass through).
        if isinstance(data, dict) and not (info.context or {}).get("periodic"):
            try:
                n = int(data.get("n_axial", cls.model_fields["n_axial"].default))
                p = int(data.get("degree", cls.model_fields["degree"].default))
            except (TypeError, ValueError):
                return data                      # the field validators report it
            _check_centre_row(n, p)
        return data


def _check_centre_row(n_axial: int, degree: int) -> None:
    if (n_axial + degree) % 2 == 0:
        raise ValueError(f"mesh.n_axial + mesh.degree must be odd so that a control-point row sits at the centre "
                         f"of a finite tube (got n_axial={n_axial}, degree={degree}; periodic=True has "
                         f"no such rule)")


#: default periodic cell: the smallest whole number of axial periods at least this long [nm]
PERIODIC_MIN_LENGTH = 2.0


LoadingConfig = Loading          #: the one loading description (:mod:`cntstudies.loading`)


class NewtonConfig(_Strict):
    rtol: float = Field(1e-8, gt=0, lt=1)
    atol: float = Field(1e-12, ge=0)
    max_iter: int = Field(25, ge=1, le=500)
    max_cuts: int = Field(6, ge=0, le=30)
    stabilize: bool = Field(True, description="shift an indefinite tangent so that Newton descends to a stable "
                            "state (see shellfe.solve); False: plain Newton")
    reuse_tangent: bool = Field(True, description="solve a load step with the kept tangent of an earlier stable "
                                "state while it converges in at most two corrections (residual evaluations "
                                "only; see shellfe.solve.KeptTangent); False: a fresh tangent every step")


def rolling_values(material: str, parameters: str | dict[str, Any], overrides: dict[str, Any] | None = None) -> dict:
    """The rolled-wall geometry keys (:data:`contactlaws.nanotube.ROLLING_KEYS`) of a material set: what
    :func:`contactlaws.nanotube.free_radius` needs; {} for a material without them (walls at chirality radii)."""
    import contactlaws
    from contactlaws.nanotube import ROLLING_KEYS

    spec = contactlaws.registry().materials.get(material)
    values = dict(parameters) if isinstance(parameters, dict) else dict(spec.parameter_sets.get(parameters, {})) \
        if spec is not None else {}
    values.update(overrides or {})
    return {k: values[k] for k in ROLLING_KEYS if k in values}


#: the law's parameters in a shell scene file: a registered set name, or the values as a mapping (field -> value)
LawParameterSet = Annotated[str | dict[str, Any], Field(description="a registered parameter set of the law, or "
                                                          "its parameters as a mapping (field -> value)")]


class SceneConfig(_Strict):
    name: str = ""
    inner: tuple[int, int] = (26, 0)
    outer: tuple[int, int] = (35, 0)
    slave: Literal["inner", "outer"] = "inner"
    a_cc: float = Field(A_CC, gt=0, lt=1, description="C-C bond length of the walls' lattice [nm]: the radii "
                        "and axial periods of the chiralities (the lattice the law was calibrated on)")
    length: float | None = Field(None, gt=0, lt=1e4, description="tube length [nm]; default Table cnt_geo "
                                 "(periodic: the cell length, a whole number of the pair's axial period; "
                                 "default the smallest multiple >= 2 nm)")
    periodic: bool = Field(False, description="infinitely long tube modelled by a cell of `length` with periodic "
                           "boundary conditions along the axis")
    master_radius: float | None = Field(None, gt=0, lt=1e3, description="rigid master radius [nm]; default the "
                                        "combined-relaxation radius of Table cnt_geo_after_relax (paper cases) "
                                        "or the chirality radius")
    reference_gap: float | None = Field(None, gt=0, lt=10, description="G_n of Eq. (e:g2) [nm]; default R_o - R_i")
    law: str = "mgs2024"
    law_parameters: LawParameterSet = "LJ"
    variants: tuple[str, ...] = ("curvature",)
    material: str = "graphene"
    material_parameters: str = "REBO+LJ"
    material_overrides: dict[str, float] = Field(default_factory=dict, description="e.g. {c_b = 0.3} [units of "
                                                 "the material fields]")
    mesh: MeshConfig = MeshConfig()
    loading: LoadingConfig = LoadingConfig()
    newton: NewtonConfig = NewtonConfig()
    fields_at: tuple[int, ...] = Field((), description="step indices (0 = relaxed) at which p, t1, t2 are stored")
    field_grid: tuple[int, int] = (33, 129)
    progress: bool = True

    @field_validator("inner", "outer")
    @classmethod
    def _chirality(cls, v: tuple[int, int]) -> tuple[int, int]:
        n, m = v
        if n < 0 or m < 0 or n + m == 0:
            raise ValueError(f"chirality (n, m) needs n, m >= 0 and n + m > 0 (got {v})")
        return v

    @model_validator(mode="before")
    @classmethod
    def _periodic_mesh(cls, data):
        # the centre-row rule of a finite tube does not apply to a periodic cell
        if isinstance(data, dict) and data.get("periodic") and isinstance(data.get("mesh"), dict):
            data = {**data, "mesh": MeshConfig.model_validate(data["mesh"], context={"periodic": True})}
        return data

    @model_validator(mode="after")
    def _geometry(self) -> "SceneConfig":
        from contactlaws.nanotube import TubePair

        TubePair.from_indices(self.inner, self.outer, self.a_cc).require_aligned()   # as every other fidelity
        check_tube_path(self.loading)
        if not self.periodic:
            _check_centre_row(self.mesh.n_axial, self.mesh.degree)
            return self
        if self.mesh.n_axial <= self.mesh.degree:
            raise ValueError(f"periodic=True needs mesh.n_axial > mesh.degree (got n_axial={self.mesh.n_axial}, "
                             f"degree={self.mesh.degree})")
        self.cell_periods()
        return self

    def axial_period(self) -> float:
        """Common axial period of the pair [nm]; a periodic cell must be a whole number of it."""
        per = self.pair().axial_period
        if per is None:
            raise ValueError(f"periodic=True needs a commensurate pair (common axial period); "
                             f"{self.pair()} has none")
        return float(per)

    def cell_periods(self) -> int:
        """Number of axial periods in the periodic cell (``length`` / period, checked to 1e-6)."""
        per = self.axial_period()
        if self.length is None:
            return max(1, int(np.ceil(PERIODIC_MIN_LENGTH / per - 1e-9)))
        k = self.length / per
        if round(k) < 1 or abs(k - round(k)) > 1e-6 * max(1.0, k):
            raise ValueError(f"length = {self.length} nm must be a whole number of the pair's common axial period "
                             f"{per:.8g} nm when periodic=True (length / period = {k:.6g}; e.g. length = "
                             f"{max(1, round(k)) * per:.8g})")
        return int(round(k))

    def pair(self):
        from contactlaws.nanotube import TubePair

        return TubePair.from_indices(self.inner, self.outer, self.a_cc)

    def paper_case(self) -> int | None:
        from contactlaws.nanotube import PAPER_CASES

        for k, p in PAPER_CASES.items():
            if (p.inner.n, p.inner.m) == tuple(self.inner) and (p.outer.n, p.outer.m) == tuple(self.outer):
                return k
        return None

    def resolved(self) -> dict:
        """Geometry actually used: slave/master radii, length, G_n, load range [nm or rad]."""
        from contactlaws.nanotube import PAPER_CASE_DATA, free_radius

        pair = self.pair()
        rolled = rolling_values(self.material, self.material_parameters, self.material_overrides)
        case = self.paper_case()
        data = PAPER_CASE_DATA.get(case, {}) if case else {}
        if self.periodic:
            L = self.cell_periods() * self.axial_period()       # the exact multiple
        else:
            L = self.length or data.get("length") or 24 * pair.inner.axial_period
        slave_t, master_t = (pair.inner, pair.outer) if self.slave == "inner" else (pair.outer, pair.inner)
        key = "r_outer_relaxed" if self.slave == "inner" else "r_inner_relaxed"
        Rm = self.master_radius or data.get(key) or free_radius(master_t, rolled)
        per = pair.axial_period if self.loading.kind == "pullout" else pair.torque_period
        if per is None:
            per = pair.inner.axial_period
        return {"case": case, "length": float(L), "periodic": self.periodic,
                "cell_periods": self.cell_periods() if self.periodic else None,
                "slave_radius": float(free_radius(slave_t, rolled)), "master_radius": float(Rm),
                "master_chirality": [master_t.n, master_t.m], "reference_gap": float(self.reference_gap or pair.gap),
                "load_max": float(self.loading.max if self.loading.max is not None else per)}


def load_scene(path: str | Path) -> SceneConfig:
    """Read and validate a scene TOML file (errors name the offending field)."""
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    return SceneConfig.model_validate(data)


def build_scene(cfg: SceneConfig, model_options: dict | None = None):
    """Model, contact term, law and resolved geometry of a scene.

    ``model_options`` go to :class:`~shellfe.assemble.ShellModel` (e.g. ``cache_limit_mb``, ``chunk``:
    memory/time trade of the assembly, no effect on the results)."""
    import contactlaws
    from contactlaws.kinematics import RigidCylinder

    geo = cfg.resolved()
    L = geo["length"]
    m = cfg.mesh
    b1 = BSplineBasis1D(m.degree, m.n_axial, -L / 2, L / 2, "periodic" if cfg.periodic else "open")
    b2 = BSplineBasis1D(m.degree, m.n_circ, 0.0, 2 * np.pi, "periodic")
    space = ShellSpace(b1, b2, Cylinder(geo["slave_radius"]), n_gauss=m.n_gauss)
    material = get_material(cfg.material, cfg.material_parameters, **cfg.material_overrides)
    law = contactlaws.get_law(cfg.law, parameters=cfg.law_parameters, variants=tuple(cfg.variants))
    side = "outside" if cfg.slave == "inner" else "inside"
    master = RigidCylinder(radius=geo["master_radius"], side=side, chirality=tuple(geo["master_chirality"]),
                           reference_gap=geo["reference_gap"])
    model = ShellModel(space, material, **(model_options or {}))
    term = CylinderContact(master, law, model.Yref[:, :3])
    model.terms.append(term)
    return model, term, law, material, geo


def run_scene(cfg: SceneConfig, progress: bool | None = None, model_options: dict | None = None):
    """Relax, then walk the load path; returns an archive-schema :class:`xarray.Dataset`.

    ``model_options``: see :func:`build_scene` (performance only).

    Raises nothing on a non-converged step: the dataset then holds the converged
    steps only and its attributes ``converged = 0`` and ``failure`` (message and
    residual history of the failed step).
    """
    import xarray as xr

    t_start = time.perf_counter()
    model, term, law, material, geo = build_scene(cfg, model_options)
    sp_ = model.space
    kind = cfg.loading.kind
    # u = inner relative to outer = -u_m if the master is the outer tube
    sign = -1.0 if cfg.slave == "inner" else 1.0
    q0 = np.zeros(model.n_dofs)
    F0 = float(np.linalg.norm(model.evaluate(q0, order=1, shell=False)[1]))
    periodic = cfg.periodic
    cons = periodic_constraints(sp_) if periodic else pullout_constraints(sp_)
    prob = NanotubeProblem(model, term, cons, kind, term.master, max(F0, 1e-12))
    opt = NewtonOptions(rtol=cfg.newton.rtol, atol=cfg.newton.atol, max_iter=cfg.newton.max_iter,
                        max_cuts=cfg.newton.max_cuts, stabilize=cfg.newton.stabilize,
                        reuse_tangent=cfg.newton.reuse_tangent,
                        progress=cfg.progress if progress is None else progress)
    relax = solve_path(prob, [0.0], q0=q0, options=NewtonOptions(**{**opt.__dict__, "progress": False}))
    attrs_extra = {"scene": cfg.model_dump(mode="json"), "resolved_geometry": geo,
                   "material": {"name": cfg.material, "set": cfg.material_parameters, **material.model_dump()},
                   "n_dofs": model.n_dofs, "mesh": cfg.mesh.model_dump(),
                   "periodic": int(periodic), "cell_length": float(geo["length"])}
    if not relax.converged:
        ds = xr.Dataset(attrs=archive.provenance(fidelity="fe", law=law, converged=0,
                                                 failure=failure_record(relax.failure), **attrs_extra))
        return ds
    q_relax = relax.q
    relaxed = tube_measures(model, q_relax, periodic)
    if kind == "twist" and not periodic:
        prob.set_constraints(twist_constraints(sp_, q_relax))
    values = cfg.loading.path(geo["load_max"])                                    # u or phi (relative, inner)
    loads = sign * values                                                         # master u_m or alpha
    t_path = time.perf_counter()
    res: PathResult = solve_path(prob, loads, q0=q_relax, options=opt, s0=0.0)
    t_path = time.perf_counter() - t_path
    force, react, e_c, e_s = [], [], [], []
    fields = []
    for k, (s, q, info) in enumerate(zip(res.loads, res.states, res.steps)):
        term.master = prob.master_at(s)
        x = model.positions(q)
        gf = term.master_generalized_forces(x, model.w)
        E_tot, R, _ = model.evaluate(q, order=1)
        if periodic:
            # the ties carry the reaction; the shell part of the residual sums to zero over the axial
            # (circumferential) dofs (translation/rotation invariance), so use the contact gradient
            R = model.evaluate(q, order=1, shell=False)[1]
        mid = np.arange(sp_.n_nodes) if periodic else central_nodes(sp_)
        if kind == "pullout":
            force.append(sign * gf["dPi_du_m"])
            react.append(-sign * float(R[sp_.dofs(mid, 0)].sum()))
        else:
            force.append(sign * gf["dPi_dalpha"])
            r_cp = geo["slave_radius"] + q[sp_.dofs(mid, 1)]
            react.append(-sign * float(R[sp_.dofs(mid, 2)] @ r_cp))
        e_c.append(gf["energy"])
        e_s.append(E_tot - gf["energy"])
        if k in cfg.fields_at:
            fields.append((k, surface_fields(model, term, q, cfg.field_grid)))
    coord = "u" if kind == "pullout" else "phi"
    ds = res.to_dataset(coord, values, opt.max_iter, force_units="nN")             # the solver's diagnostics
    main = "pullout_force" if kind == "pullout" else "twisting_moment"
    unit = "nN" if kind == "pullout" else "nN nm"
    ds[main] = (coord, np.asarray(force))
    ds[main + "_reaction"] = (coord, np.asarray(react))
    ds[main + "_reaction"].attrs.update(
        units=unit, long_name="the same from the reaction at the held central cross-section (equilibrium check)"
        if not periodic else "the same from the reaction of the ties: minus the sum of the contact gradient "
        "over the slave's axial (pull-out) or circumferential x radius (twisting) dofs")
    ds["interaction_energy"] = (coord, np.asarray(e_c))
    ds["strain_energy"] = (coord, np.asarray(e_s))
    ds["strain_energy"].attrs.update(units="nN nm", long_name="shell strain energy of the slave")
    ds = add_fields(ds, fields, values, coord)
    if fields:
        ds["theta1"].attrs.update(units="nm", long_name="axial reference coordinate of the slave")
        ds["theta2"].attrs.update(units="rad", long_name="polar angle of the slave reference point about +e1")
    ds = archive.annotate(ds)
    relax_info = relax.steps[0]
    ds.attrs.update(archive.provenance(
        fidelity="fe", law=law, converged=int(res.converged),
        failure=failure_record(res.failure),
        slave_tube=cfg.slave, slave_radius_relaxed=relaxed["radius"], slave_radius_min=relaxed["radius_min"],
        slave_radius_max=relaxed["radius_max"], slave_axial_strain=relaxed["axial_strain"],
        **({"slave_axial_strain_note": "periodic cell of fixed length: mean axial strain is 0"} if periodic else {}),
        relaxation_iterations=relax_info.iterations,
        relaxation_negative_pivots=relax_info.negative_pivots, relaxation_shifts=relax_info.shifts,
        relaxation_factorizations=relax_info.factorizations, relaxation_time_assembly=relax_info.time_assembly,
        relaxation_time_solve=relax_info.time_solve,
        wall_time=time.perf_counter() - t_start, wall_time_path_s=t_path,
        evaluations=int(sum(st.evaluations for st in res.steps)), **attrs_extra))
    return relaxation_residuals(ds, relax_info.residuals)


def relaxation_residuals(ds: xr.Dataset, residuals: list[float]) -> xr.Dataset:
    """``ds`` with the relaxation's residual norm per Newton iteration [nN] as a variable."""
    return archive.with_list(ds, "relaxation_residuals", [float(r) for r in residuals], dim="relaxation_iteration",
                             units="nN", long_name="free-dof residual norm per Newton iteration of the relaxation")



FIELD_NAMES = ("pressure", "t1", "t2", "g_n")


def add_fields(ds, fields, values, coord: str, where: str = ""):
    """The contact fields ``pressure``, ``t1``, ``t2`` [nN/nm^2] and ``g_n`` [nm] of the steps in ``fields``
    (pairs of step index and field grids) as variables on ``(field_step, theta1, theta2)``, with the step index
    ``field_step`` and its load value ``<coord>_field`` as coordinates; shared by :func:`run_scene` and
    :func:`cntstudies.walls.run_walls`."""

    if not fields:
        return ds
    steps = np.asarray([k for k, _ in fields], int)
    ds = ds.assign_coords(field_step=("field_step", steps), theta1=fields[0][1]["theta1"],
                          theta2=fields[0][1]["theta2"])
    ds = ds.assign_coords({f"{coord}_field": ("field_step", np.asarray(values, float)[steps])})
    ds["field_step"].attrs.update(units="1", long_name="load step of the stored contact fields (0 = relaxed)")
    ds[f"{coord}_field"].attrs.update(units=ds[coord].attrs.get("units", "nm" if coord == "u" else "rad"),
                                      long_name=f"{coord} at the field steps")
    for name in FIELD_NAMES:
        ds[name] = (("field_step", "theta1", "theta2"), np.stack([f[name] for _, f in fields]))
        units, long_name = archive.STANDARD_VARIABLES[name]
        ds[name].attrs.update(units=units, long_name=f"{long_name}{where}")
    return ds
