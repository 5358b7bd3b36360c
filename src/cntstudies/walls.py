"""Multi-walled nanotube scenes with every wall deformable (fidelity ``fe-both``; 2 or more coaxial walls).

:class:`WallsConfig` (pydantic, loadable from TOML) names the walls by chirality, the law and the material by
their registered names and parameter sets, the mesh, the loading and the Newton settings; it resolves the
geometry (chirality radii; the paper's tube length for its cases) and builds the engine's explicit
:class:`shellfe.walls.WallsModel`. :func:`run_walls` relaxes all walls, walks the load path and returns an
archive-schema dataset. The rigid-master error of the paper's model (Sec. 6.2: 2.82 % in Case 1, 18.42 % in
Case 2) is absent: no wall is rigid.

``pullout_force = dPi/du`` [nN] and ``twisting_moment = dPi/dphi`` [nN nm] are the analytic derivatives of the
interaction energy with respect to the rigid motion of wall 0. ``periodic = true`` (default) models
infinitely long walls by a cell of a whole number of common axial periods; finite walls
(``periodic = false``) need every integrated wall to project inside its partner (give the partner a longer
``lengths`` entry).
"""
from __future__ import annotations

import math
import time
import tomllib
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from contactlaws.nanotube import A_CC
from shellfe.materials import get_material
from shellfe.free_rotation import solve_free_path
from shellfe.results import failure_record
from shellfe.solve import NewtonOptions, PathResult, solve_path
from shellfe.walls import WallsModel, WallSystem, pair_fields

from . import orientation
from .loading import check_tube_path
from .shell_scene import PERIODIC_MIN_LENGTH, LawParameterSet, LoadingConfig, NewtonConfig, add_fields, relaxation_residuals


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class WallMesh(_Strict):
    degree: int = Field(3, ge=2, le=4, description="B-spline degree (both directions)")
    n_axial: int = Field(8, ge=2, le=4000, description="elements along the axis per wall")
    n_circ: int = Field(64, ge=8, le=4000, description="elements around the circumference (of the innermost wall "
                        "if same_element_size)")
    same_element_size: bool = Field(False, description="scale n_circ with the wall radius (outer walls finer)")
    n_gauss: int | None = Field(None, ge=1, le=10, description="Gauss points per direction (default degree + 1)")


class WallsConfig(_Strict):
    """A multi-walled tube with all walls deformable. Lengths in nm, angles in rad."""

    name: str = ""
    walls: tuple[tuple[int, int], ...] = ((26, 0), (35, 0))
    a_cc: float = Field(A_CC, gt=0, lt=1, description="C-C bond length of the walls' lattice [nm]: the radii "
                        "and axial periods of the chiralities (the lattice the law was calibrated on)")
    periodic: bool = True
    length: float | None = Field(None, gt=0, lt=1e4, description="periodic cell or wall length [nm]; default the "
                                 "smallest multiple of the common axial period >= 2 nm (periodic) or Table cnt_geo")
    cell_periods: int | None = Field(None, ge=1, le=100000, description="periodic cell as a number of common axial "
                                     "periods (instead of length)")
    lengths: tuple[float, ...] | None = Field(None, description="finite walls: one length per wall [nm]")
    integration: Literal["inner", "outer", "both"] = "both"
    law: str = "mgs2024"
    law_parameters: LawParameterSet = "LJ"
    variants: tuple[str, ...] = ("curvature",)
    material: str = "graphene"
    material_parameters: str = "REBO+LJ"
    material_overrides: dict[str, float] = Field(default_factory=dict)
    wall_overrides: dict[int, dict[str, float]] = Field(default_factory=dict, description="material overrides "
                                                        "of single walls, e.g. {1 = {c_m = 3.4e4}} (a stiff wall)")
    registry_offsets: tuple[float, ...] | None = Field(None, description="rigid axial offset of each wall [nm] at "
                                                       "u = 0 (its registry against its neighbours); default 0. "
                                                       "Commensurate zigzag walls at their chirality registry sit "
                                                       "at an interlayer energy maximum, which long finite tubes "
                                                       "leave by slipping locally; offsets of l_a/4 on every other "
                                                       "wall put each pair at its minimum")
    interaction: Literal["law", "atoms"] = Field("law", description="how neighbouring walls interact: 'law' (the "
                                                 "contact law) or 'atoms' (each wall carries its lattice's atoms "
                                                 "and the walls interact through pair_potential; finite walls: "
                                                 "lengths of whole axial periods)")
    pair_potential: str = Field("LJ-AIREBO", description="interaction = 'atoms': the atoms' pair potential "
                                "(cntstudies.lattice_walls.INTERACTIONS: LJ-AIREBO, KC-REBO)")
    wall_model: Literal["shell", "lattice"] = Field("shell", description="interaction = 'atoms', periodic: "
                                                    "'shell' (Kirchhoff-Love walls) or 'lattice' (each wall's "
                                                    "stiffness to second order its own lattice's, with the "
                                                    "sublattices' inner displacement; LAMMPS; "
                                                    "cntstudies.lattice_stiffness)")
    mesh: WallMesh = WallMesh()
    loading: LoadingConfig = LoadingConfig(n_steps=12)   # max default: one period of walls 0 and 1
    newton: NewtonConfig = NewtonConfig()
    fields_at: tuple[int, ...] = Field((), description="step indices (0 = relaxed) at which p, t1, t2, g_n of the "
                                       "first pair are stored on its integrated wall's quadrature grid")
    progress: bool = False

    @field_validator("walls")
    @classmethod
    def _walls(cls, v):
        if len(v) < 2:
            raise ValueError(f"walls needs at least two chiralities (n, m), got {len(v)}")
        for n, m in v:
            if n < 0 or m < 0 or n + m == 0:
                raise ValueError(f"chirality (n, m) needs n, m >= 0 and n + m > 0 (got {(n, m)})")
        return v

    @model_validator(mode="after")
    def _geometry(self) -> "WallsConfig":
        from contactlaws.nanotube import Nanotube

        check_tube_path(self.loading)
        r = [Nanotube(*w, a_cc=self.a_cc).radius for w in self.walls]
        if any(b <= a for a, b in zip(r, r[1:])):
            raise ValueError(f"walls must be listed from the inside out with growing radii (got radii "
                             f"{[round(x, 4) for x in r]} nm)")
        from contactlaws.nanotube import TubePair

        for a, b in zip(self.walls, self.walls[1:]):
            TubePair.from_indices(a, b, self.a_cc).require_aligned()                   # as every other fidelity
        if self.lengths is not None:
            if self.periodic:
                raise ValueError("lengths (one per wall) are for finite walls: set periodic = false")
            if len(self.lengths) != len(self.walls) or min(self.lengths) <= 0:
                raise ValueError(f"lengths needs one positive length per wall ({len(self.walls)}), got {self.lengths}")
        if self.registry_offsets is not None and (len(self.registry_offsets) != len(self.walls) or not all(
                math.isfinite(x) and abs(x) < 1e3 for x in self.registry_offsets)):
            raise ValueError(f"registry_offsets needs one finite offset [nm] per wall ({len(self.walls)}), got "
                             f"{self.registry_offsets}")
        if self.wall_model == "lattice" and (self.interaction != "atoms" or not self.periodic):
            raise ValueError("wall_model = 'lattice' needs interaction = 'atoms' and periodic walls (the lattice's "
                             "Hessian is taken in the periodic cell)")
        if self.interaction == "atoms":
            from .lattice_walls import INTERACTIONS

            if self.pair_potential not in INTERACTIONS:
                raise ValueError(f"pair_potential must be one of {list(INTERACTIONS)} (got {self.pair_potential!r})")
            if self.pair_potential == "KC-REBO" and not self.periodic:
                raise ValueError("KC's normals need three neighbours per atom, which the open ends' atoms lack: "
                                 "interaction = 'atoms' with KC-REBO needs periodic walls")
            if self.fields_at:
                raise ValueError("interaction = 'atoms' has no contact fields (they are the law's tractions on "
                                 "the quadrature grid); leave fields_at empty")
            if not self.periodic and self.lengths is not None:
                from .lattice_walls import unit_cells

                for (n, m), L in zip(self.walls, self.lengths):
                    unit_cells(n, m, self.a_cc, L)
        if self.cell_periods is not None and (self.length is not None or not self.periodic):
            raise ValueError("cell_periods sets the length of a periodic cell: give it instead of length, with "
                             "periodic = true")
        if self.periodic:
            per = common_axial_period(self.walls, self.a_cc)
            if per is None:
                raise ValueError(f"walls {self.walls} have no common axial period: a periodic cell cannot hold them")
            if self.length is not None:
                k = self.length / per
                if abs(k - round(k)) > 1e-6 * max(1.0, k) or round(k) < 1:
                    raise ValueError(f"length = {self.length} nm is not a whole number of the common axial period "
                                     f"{per:.6f} nm of the walls (periodic cell)")
            if self.mesh.n_axial <= self.mesh.degree:
                raise ValueError(f"a periodic cell needs mesh.n_axial > degree ({self.mesh.n_axial} <= "
                                 f"{self.mesh.degree})")
        return self

    def engine_model(self) -> WallsModel:
        """The engine's explicit input: radii and lengths [nm], one material per wall, the law object and the
        masters' kinematics (:class:`contactlaws.kinematics.RigidCylinder` with each wall's lattice)."""
        import contactlaws
        from contactlaws.kinematics import RigidCylinder

        geo = self.resolved()
        tubes = self.tubes()
        materials = [get_material(self.material, self.material_parameters,
                                  **{**self.material_overrides, **self.wall_overrides.get(k, {})})
                     for k in range(len(tubes))]
        law = contactlaws.get_law(self.law, parameters=self.law_parameters, variants=tuple(self.variants))

        def master_surface(j: int, side: str, reference_gap: float):
            # the interference term of Eq. (e:g2) needs the chirality gap (the lattices' circumference mismatch),
            # whatever the walls' reference radii (free radii of rolled walls differ from the chirality radii)
            partner = j - 1 if side == "outside" else j + 1
            chirality_gap = abs(tubes[j].radius - tubes[partner].radius)
            return RigidCylinder(radius=geo["radii"][j], side=side, chirality=(tubes[j].n, tubes[j].m),
                                 reference_gap=chirality_gap)

        embedded = None
        if self.interaction == "atoms":
            from shellfe.geometry import Cylinder
            from shellfe.walls import EmbeddedInteraction

            from .lattice_walls import normal_potential, pair_potential, wall_neighbours, wall_points

            L = geo["lengths"]
            period = L[0] if self.periodic else None
            points = wall_points(self.walls, self.a_cc, L, self.periodic)
            normal = normal_potential(self.pair_potential)
            neighbours = None if normal is None else [wall_neighbours(Cylinder(R).evaluate(t).X, period)
                                                      for t, R in zip(points, geo["radii"])]
            embedded = EmbeddedInteraction(points, pair_potential(self.pair_potential), period, normal, neighbours)
        model = WallsModel(radii=geo["radii"], lengths=geo["lengths"], periodic=self.periodic, mesh=self.mesh,
                           materials=materials, law=law, master_surface=master_surface, integration=self.integration,
                           loading=self.loading.kind, registry_offsets=self.registry_offsets, embedded=embedded,
                           relative_rotation="free" if self.loading.relative_rotation == "free" else "held")
        return model if self.wall_model == "shell" else self._lattice_walls(model)

    def _lattice_walls(self, model):
        """``model`` with each wall's lattice stiffness and inner field (:mod:`cntstudies.lattice_stiffness`)."""
        import dataclasses

        from .lattice_stiffness import choose_inner_mesh, lattice_blocks

        inner, system = choose_inner_mesh(model)           # the walls' fields, their atoms' signs and maps
        clouds = [system.embedded[0][2].a] + [term.b for _, _, term in system.embedded]
        tangents = [m.evaluate(np.zeros(m.space.n_dofs), 2)[2] for m in system.models]
        blocks = lattice_blocks(self.walls, self.a_cc, model.lengths[0], [c.B for c in clouds], tangents,
                                self.pair_potential)
        emb = dataclasses.replace(system.spec.embedded, wall_stiffness=blocks)
        return dataclasses.replace(model, embedded=emb)

    def tubes(self):
        from contactlaws.nanotube import Nanotube

        return [Nanotube(*w, a_cc=self.a_cc) for w in self.walls]

    def resolved(self) -> dict:
        """Cell/wall lengths [nm], radii [nm], gaps [nm] and load range actually used."""
        from contactlaws.nanotube import PAPER_CASE_DATA, PAPER_CASES, TubePair, free_radius

        from .shell_scene import rolling_values

        tubes = self.tubes()
        rolled = rolling_values(self.material, self.material_parameters, self.material_overrides)
        radii = [free_radius(t, rolled) for t in tubes]
        pair01 = TubePair(tubes[0], tubes[1])
        if self.periodic:
            per = common_axial_period(self.walls, self.a_cc)
            if self.cell_periods is not None:
                L = self.cell_periods * per
            else:
                shortest = PERIODIC_MIN_LENGTH
                if self.interaction == "atoms":      # the pair sums' minimum image needs a cell over twice the cutoff
                    from .lattice_walls import cutoff

                    shortest = max(shortest, 2.0 * cutoff(self.pair_potential) * (1 + 1e-6))
                L = self.length or per * max(1, math.ceil(shortest / per - 1e-9))
            lengths = [L] * len(tubes)
        elif self.lengths is not None:
            lengths = list(self.lengths)
        else:
            case = next((k for k, p in PAPER_CASES.items() if len(tubes) == 2 and
                         (p.inner.n, p.inner.m, p.outer.n, p.outer.m) == (*self.walls[0], *self.walls[1])), None)
            L = self.length or PAPER_CASE_DATA.get(case, {}).get("length") or 24 * tubes[0].axial_period
            lengths = [L] * len(tubes)
        per01 = pair01.axial_period if self.loading.kind == "pullout" else pair01.torque_period
        if per01 is None:
            per01 = tubes[0].axial_period
        return {"lengths": [float(x) for x in lengths], "radii": radii,
                "gaps": [b - a for a, b in zip(radii, radii[1:])],
                "load_max": float(self.loading.max if self.loading.max is not None else per01),
                "common_axial_period": common_axial_period(self.walls, self.a_cc)}


def common_axial_period(walls, a_cc: float = A_CC) -> float | None:
    """Least common multiple of the walls' axial unit cells [nm] (bond length ``a_cc`` [nm]); None if
    incommensurate."""
    from contactlaws.nanotube import Nanotube, common_axial_period as common

    return common([Nanotube(*w, a_cc=a_cc) for w in walls])


def load_walls(path: str | Path) -> WallsConfig:
    """Read and validate a multi-wall scene TOML file."""
    with open(path, "rb") as fh:
        return WallsConfig.model_validate(tomllib.load(fh))


def _walk(system: WallSystem, values, opt: NewtonOptions, turn: np.ndarray, energies: bool) -> dict:
    """Relax the walls with their frames turned by ``turn`` [rad], then walk ``values`` (the frames held there, or
    free to turn: ``system.spec.relative_rotation``); the relaxation, the path, each step's turns, its total
    energy [nN nm] where ``energies`` (to compare walks) and the times [s] (``res`` None where the relaxation
    failed)."""
    system.turn(turn)
    t0 = time.perf_counter()
    relax = solve_path(system, [0.0], q0=np.zeros(system.n_dofs),
                       options=NewtonOptions(**{**opt.__dict__, "progress": False}))
    t_relax = time.perf_counter() - t0
    if not relax.converged:
        return {"relax": relax, "res": None, "t_relax": t_relax, "t_path": 0.0}
    t0 = time.perf_counter()
    if system.spec.relative_rotation == "free":        # each inner wall's frame turns until its moment vanishes
        res, turns = solve_free_path(system, values, relax.q, opt, s0=0.0)
    else:
        res = solve_path(system, values, q0=relax.q, options=opt, s0=0.0)
        turns = [np.asarray(turn, float).copy() for _ in res.states]
    energy = []
    for s, q, t in zip(res.loads, res.states, turns) if energies else ():
        system.turn(t)
        energy.append(float(system.evaluate(q, s, 0)[0]))
    return {"relax": relax, "res": res, "turns": turns, "energy": energy, "t_relax": t_relax,
            "t_path": time.perf_counter() - t0}


def run_walls(cfg: WallsConfig, progress: bool | None = None):
    """Relax all walls, then walk the load path; an archive-schema :class:`xarray.Dataset`.

    A non-converged step ends the path: the dataset keeps the converged steps
    and records ``converged = 0`` and ``failure``.
    """
    import xarray as xr
    from contactlaws import archive

    t0 = time.perf_counter()
    system = WallSystem(cfg)
    kind = cfg.loading.kind
    q0 = np.zeros(system.n_dofs)
    F0 = float(np.linalg.norm(system.evaluate(q0, 0.0, 1, shell=False)[1]))
    system.scale = max(F0, 1e-12)
    opt = NewtonOptions(rtol=cfg.newton.rtol, atol=cfg.newton.atol, max_iter=cfg.newton.max_iter,
                        max_cuts=cfg.newton.max_cuts, stabilize=cfg.newton.stabilize,
                        reuse_tangent=cfg.newton.reuse_tangent,
                        progress=cfg.progress if progress is None else progress)
    geo = cfg.resolved()
    attrs = {"scene": cfg.model_dump(mode="json"), "resolved_geometry": geo, "n_dofs": system.n_dofs,
             "n_walls": len(system.models), "integration": cfg.integration, "periodic": int(cfg.periodic),
             "mesh": cfg.mesh.model_dump(),
             "material": {"name": cfg.material, "set": cfg.material_parameters, **system.materials[0].model_dump()}}
    values = cfg.loading.path(geo["load_max"])
    candidates = orientation.candidate_turns(cfg)
    walks = [_walk(system, values, opt, turn, len(candidates) > 1) for turn in candidates]
    t_relax, t_path = sum(w["t_relax"] for w in walks), sum(w["t_path"] for w in walks)
    done = [w for w in walks if w["res"] is not None]
    if not done:
        return xr.Dataset(attrs=archive.provenance(fidelity="fe-both", law=system.law, converged=0,
                                                   failure=failure_record(walks[0]["relax"].failure), **attrs))
    walk = orientation.least_energy(done, PathResult)
    relax, res, turns = walk["relax"], walk["res"], walk["turns"]
    if len(candidates) > 1:
        attrs["orientation_classes_rad"] = [float(t[0]) for t, w in zip(candidates, walks) if w["res"] is not None]
        attrs["orientation_chosen"] = walk["chosen"]         # per step: the class of least energy (its index)
        failed = [float(t[0]) for t, w in zip(candidates, walks) if w["res"] is None]
        if failed:                                            # kept, not dropped silently
            attrs["orientation_failed_rad"] = failed
    n_ok = len(res.states)
    coord = "u" if kind == "pullout" else "phi"
    main = "pullout_force" if kind == "pullout" else "twisting_moment"
    comp = 0 if kind == "pullout" else 1
    out, moment, e_c, e_s = [], [], [], []
    radius = np.full((max(n_ok, 1), len(system.models)), np.nan)
    fields = []
    for k, (s, q, info) in enumerate(zip(res.loads, res.states, res.steps)):
        system.turn(turns[k])                              # the walls' frames as that step left them
        E, _, _, d = system.evaluate(q, s, 1, details=True)
        out.append(float(d["frame_forces"][0, comp]))
        moment.append(float(d["frame_forces"][0, 1]))
        e_c.append(d["interaction_energy"])
        e_s.append(E - d["interaction_energy"])
        for w, model in enumerate(system.models):
            x = model.positions(q[system.sl(w)])
            radius[k, w] = float(np.average(np.linalg.norm(x[:, 1:], axis=1), weights=model.w))
        if k in cfg.fields_at:
            fields.append((k, pair_fields(system, q, s)))
    ds = res.to_dataset(coord, values, opt.max_iter, force_units="nN")             # the solver's diagnostics
    ds = ds.assign_coords(wall=np.arange(len(system.models)))
    ds[main] = (coord, np.asarray(out))
    if kind == "pullout":
        ds["twisting_moment"] = (coord, np.asarray(moment), {
            "units": "nN nm", "long_name": "the interaction's moment about the axis on wall 0 (dPi/dphi): the "
            "reaction of its held rotation, zero where loading.relative_rotation = 'free'"})
    ds["interaction_energy"] = (coord, np.asarray(e_c))
    ds["strain_energy"] = (coord, np.asarray(e_s))
    ds["strain_energy"].attrs.update(units="nN nm", long_name="shell strain energy of all walls")
    ds["mean_radius"] = ((coord, "wall"), radius[:n_ok])
    ds["mean_radius"].attrs.update(units="nm", long_name="area-weighted mean radius of each wall")
    if kind == "pullout":
        ds["wall_rotation"] = ((coord, "wall"), np.asarray(turns).reshape(-1, len(system.models))[:n_ok])
        ds["wall_rotation"].attrs.update(units="rad", long_name="each wall's rotation about the axis (its frame's): "
                                         "0 with loading.relative_rotation = 'held', where 'free' turned it, or "
                                         "the symmetric orientation chosen ('symmetric')")
    ds["wall"].attrs.update(units="1", long_name="wall index from the inside out")
    ds["wall_chirality"] = ("wall", [f"({n},{m})" for n, m in cfg.walls])
    ds["wall_chirality"].attrs.update(units="1", long_name="chirality (n, m) of each wall")
    ds = add_fields(ds, fields, values, coord, where=" on the integrated wall of pair 0")
    if fields:
        ds["theta1"].attrs.update(units="nm", long_name="axial reference coordinate (quadrature grid)")
        ds["theta2"].attrs.update(units="rad", long_name="polar reference angle about +e1 (quadrature grid)")
    ds = archive.annotate(ds)
    r_relaxed = radius[0] if n_ok else np.full(len(system.models), np.nan)
    ds.attrs.update(archive.provenance(
        fidelity="fe-both", law=system.law, converged=int(res.converged),
        failure=failure_record(res.failure),
        relaxation_iterations=relax.steps[0].iterations,
        wall_time=time.perf_counter() - t0, wall_time_relax_s=t_relax, wall_time_path_s=t_path,
        evaluations=int(sum(st.evaluations for st in res.steps)), **attrs))
    ds["relaxed_radii"] = ("wall", r_relaxed, {"units": "nm", "long_name": "area-weighted mean radius of each "
                                               "wall in the relaxed state (before the load path)"})
    return relaxation_residuals(ds, relax.steps[0].residuals)
