"""Multi-walled nanotubes with every wall deformable (fidelity ``fe-both``; 2 or more coaxial walls).

Each wall is its own :class:`~shellfe.assemble.ShellModel` on its reference
cylinder (chirality radius); neighbouring walls interact through
:class:`~shellfe.wallcontact.WallPairContact`, so no wall is rigid and the
rigid-master error of the paper's model (Sec. 6.2: 2.82 % in Case 1, 18.42 %
in Case 2) is removed. Which wall of a pair is integrated is a choice of
quadrature, not of physics: ``integration = "inner"``, ``"outer"`` or
``"both"`` (the symmetric two-half-pass form: each wall is the slave of the
other with weight 1/2, within one solve). The tests check that the choices
agree.

Loading moves wall 0 (the innermost) rigidly by ``u`` [nm] (pull-out) or
``phi`` [rad] (twisting) relative to all other walls; the rigid motion is
applied to the wall's frame, so the elastic displacement of every wall has
its mean axial component and the sum of its circumferential components tied to
zero, and the joint lateral translation is tied on one ring of the outermost wall. ``pullout_force = dPi/du``
[nN] and ``twisting_moment = dPi/dphi`` [nN nm] are the analytic derivatives
of the interaction energy with respect to the frame motion.

``periodic = true`` (default) models infinitely long walls by a cell of a
whole number of common axial periods with periodic B-splines along the axis:
no ends, and the cell length is fixed (mean axial strain zero). Finite walls
(``periodic = false``) need every integrated wall to project inside its
partner (give the partner a longer ``lengths`` entry).
"""
from __future__ import annotations

import json
import math
import time
import tomllib
from pathlib import Path
from typing import Literal

import numpy as np
import scipy.linalg as sla
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .assemble import ShellModel
from .bspline import BSplineBasis1D
from .constraints import Constraints
from .geometry import Cylinder
from .materials import get_material
from .scene import PERIODIC_MIN_LENGTH, LoadingConfig, NewtonConfig, add_solver_and_fields
from .solve import NewtonOptions, solve_path
from .space import ShellSpace
from .assembly import BlockAssembler
from .wallcontact import WallPairContact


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
    periodic: bool = True
    length: float | None = Field(None, gt=0, lt=1e4, description="periodic cell or wall length [nm]; default the "
                                 "smallest multiple of the common axial period >= 2 nm (periodic) or Table cnt_geo")
    cell_periods: int | None = Field(None, ge=1, le=100000, description="periodic cell as a number of common axial "
                                     "periods (instead of length)")
    lengths: tuple[float, ...] | None = Field(None, description="finite walls: one length per wall [nm]")
    integration: Literal["inner", "outer", "both"] = "both"
    law: str = "mgs2024"
    law_parameters: str = "LJ"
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

        r = [Nanotube(*w).radius for w in self.walls]
        if any(b <= a for a, b in zip(r, r[1:])):
            raise ValueError(f"walls must be listed from the inside out with growing radii (got radii "
                             f"{[round(x, 4) for x in r]} nm)")
        from contactlaws.nanotube import TubePair

        for a, b in zip(self.walls, self.walls[1:]):
            TubePair.from_indices(a, b).require_aligned()                   # as every other fidelity
        if self.lengths is not None:
            if self.periodic:
                raise ValueError("lengths (one per wall) are for finite walls: set periodic = false")
            if len(self.lengths) != len(self.walls) or min(self.lengths) <= 0:
                raise ValueError(f"lengths needs one positive length per wall ({len(self.walls)}), got {self.lengths}")
        if self.registry_offsets is not None and (len(self.registry_offsets) != len(self.walls) or not all(
                math.isfinite(x) and abs(x) < 1e3 for x in self.registry_offsets)):
            raise ValueError(f"registry_offsets needs one finite offset [nm] per wall ({len(self.walls)}), got "
                             f"{self.registry_offsets}")
        if self.cell_periods is not None and (self.length is not None or not self.periodic):
            raise ValueError("cell_periods sets the length of a periodic cell: give it instead of length, with "
                             "periodic = true")
        if self.periodic:
            per = common_axial_period(self.walls)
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

    def tubes(self):
        from contactlaws.nanotube import Nanotube

        return [Nanotube(*w) for w in self.walls]

    def resolved(self) -> dict:
        """Cell/wall lengths [nm], radii [nm], gaps [nm] and load range actually used."""
        from contactlaws.nanotube import PAPER_CASE_DATA, PAPER_CASES, TubePair

        tubes = self.tubes()
        pair01 = TubePair(tubes[0], tubes[1])
        if self.periodic:
            per = common_axial_period(self.walls)
            if self.cell_periods is not None:
                L = self.cell_periods * per
            else:
                L = self.length or per * max(1, math.ceil(PERIODIC_MIN_LENGTH / per - 1e-9))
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
        return {"lengths": [float(x) for x in lengths], "radii": [t.radius for t in tubes],
                "gaps": [b.radius - a.radius for a, b in zip(tubes, tubes[1:])],
                "load_max": float(self.loading.max if self.loading.max is not None else per01),
                "common_axial_period": common_axial_period(self.walls)}


def common_axial_period(walls) -> float | None:
    """Least common multiple of the walls' axial unit cells [nm]; None if incommensurate."""
    from contactlaws.nanotube import Nanotube, common_axial_period as common

    return common([Nanotube(*w) for w in walls])


def load_walls(path: str | Path) -> WallsConfig:
    """Read and validate a multi-wall scene TOML file."""
    with open(path, "rb") as fh:
        return WallsConfig.model_validate(tomllib.load(fh))


def _tie_rows(c: Constraints, rows: np.ndarray, dofs: np.ndarray) -> None:
    """Impose ``rows @ q[dofs] = 0`` (k independent rows) by expressing k pivot dofs through the others."""
    _, _, piv = sla.qr(rows, mode="economic", pivoting=True)
    k = rows.shape[0]
    dep, rest = piv[:k], piv[k:]
    coef = -np.linalg.solve(rows[:, dep], rows[:, rest])          # q_dep = coef @ q_rest
    for i in range(k):
        nz = np.flatnonzero(np.abs(coef[i]) > 1e-14)
        c.tie(int(dofs[dep[i]]), dofs[rest[nz]], coef[i, nz])


class WallSystem:
    """All walls, their contact pairs and constraints; ``evaluate(q, s, order)`` for :func:`solve_path`."""

    def __init__(self, cfg: WallsConfig) -> None:
        import contactlaws
        from contactlaws.kinematics import RigidCylinder

        self.cfg = cfg
        geo = cfg.resolved()
        self.geo = geo
        m = cfg.mesh
        self.models: list[ShellModel] = []
        self.offsets = [0]
        self.materials = []
        for k, (R, L) in enumerate(zip(geo["radii"], geo["lengths"])):
            kind = "periodic" if cfg.periodic else "open"
            b1 = BSplineBasis1D(m.degree, m.n_axial, -L / 2, L / 2, kind)
            nc = math.ceil(m.n_circ * R / geo["radii"][0] - 1e-9) if m.same_element_size else m.n_circ
            b2 = BSplineBasis1D(m.degree, nc, 0.0, 2 * np.pi, "periodic")
            space = ShellSpace(b1, b2, Cylinder(R), n_gauss=m.n_gauss)
            over = {**cfg.material_overrides, **cfg.wall_overrides.get(k, {})}
            mat = get_material(cfg.material, cfg.material_parameters, **over)
            self.materials.append(mat)
            self.models.append(ShellModel(space, mat))
            self.offsets.append(self.offsets[-1] + space.n_dofs)
        self.n_dofs = self.offsets[-1]
        self.law = contactlaws.get_law(cfg.law, parameters=cfg.law_parameters, variants=tuple(cfg.variants))
        tubes = cfg.tubes()
        self.terms: list[tuple[int, int, WallPairContact]] = []
        for k in range(len(tubes) - 1):
            G = tubes[k + 1].radius - tubes[k].radius
            halves = {"inner": [(k, k + 1, 1.0)], "outer": [(k + 1, k, 1.0)],
                      "both": [(k, k + 1, 0.5), (k + 1, k, 0.5)]}[cfg.integration]
            for i, j, w in halves:
                side = "outside" if j > i else "inside"
                cyl = RigidCylinder(radius=tubes[j].radius, side=side, chirality=(tubes[j].n, tubes[j].m),
                                    reference_gap=G)
                self.terms.append((i, j, WallPairContact(self.models[i], self.models[j], self.law, cyl, weight=w)))
        self._constraints = self._build_constraints()
        self._assembler = BlockAssembler(self.n_dofs)
        #: stream the sparse tangent's blocks into its CSR data (memory: the matrix, not every block);
        #: False assembles all blocks at once (the reference path, same matrix)
        self.stream_tangent = True
        self.scale = 1.0

    def sl(self, k: int) -> slice:
        return slice(self.offsets[k], self.offsets[k + 1])

    def _build_constraints(self):
        """Ties that define the load and remove the zero-energy mode.

        The frames carry the prescribed rigid motion, so each wall's elastic displacement has its mean
        axial component and the sum of its circumferential components tied to zero (over all control
        points: the reaction is spread over the wall, as for an infinitely long tube; a single held ring
        would concentrate it). The joint lateral translation of all walls (no energy) is removed by
        ties over one ring of the outermost wall: a gauge, local to keep the tangent sparse. Finite tubes
        can also tilt jointly about a lateral axis (no energy either; under the unrelaxed state's prestress
        these modes turn negative in long tubes and stall the stabilized Newton): ties over the ring at the
        outermost wall's other end remove them."""
        c = Constraints(self.n_dofs)
        last = len(self.models) - 1
        for k, model in enumerate(self.models):
            sp_ = model.space
            n = sp_.n_nodes
            nodes = np.arange(n)
            base = self.offsets[k]
            _tie_rows(c, np.ones((1, n)), base + sp_.dofs(nodes, 0))             # mean axial displacement 0
            n1, n2 = sp_.basis1.n_functions, sp_.basis2.n_functions
            ends = [0] if self.cfg.periodic else [0, n1 - 1]
            rings = [sp_.node_index(i, np.arange(n2)) for i in ends]
            held = np.concatenate(rings)
            order = np.concatenate([held, np.setdiff1d(nodes, held)])
            dofs = base + np.concatenate([sp_.dofs(order, 1), sp_.dofs(order, 2)])
            rows = [np.concatenate([np.zeros(n), np.ones(n)])]                  # no net rotation
            if k == last:       # joint lateral translation (one ring) and, for finite tubes, tilt (both ends)
                th = sp_.basis2.greville()[np.arange(n2)]
                for r, _ in enumerate(rings[:1] if self.cfg.periodic else rings):
                    c_, s_ = np.zeros(n), np.zeros(n)
                    c_[r * n2:(r + 1) * n2], s_[r * n2:(r + 1) * n2] = np.cos(th), np.sin(th)
                    rows.append(np.concatenate([c_, -s_]))
                    rows.append(np.concatenate([s_, c_]))
            _tie_rows(c, np.array(rows), dofs)
        P, g = c.build()
        return P, g, c.free()

    def constraints(self, s: float):
        return self._constraints

    def reference_force(self, s: float) -> float:
        return self.scale

    def frames(self, s: float) -> list[tuple[float, float]]:
        off = self.cfg.registry_offsets or (0.0,) * len(self.models)
        f = [(float(o), 0.0) for o in off]
        f[0] = (f[0][0] + s, 0.0) if self.cfg.loading.kind == "pullout" else (f[0][0], s)
        return f

    def evaluate(self, q: np.ndarray, s: float, order: int, *, shell: bool = True, details: bool = False):
        q = np.asarray(q, float)
        last = getattr(self, "_last", None)
        if details and order <= 1 and shell and last is not None and last[0] == s and np.array_equal(last[1], q):
            E, f, d = last[2:]                    # the solver's last evaluation was this state: reuse it
            return E, (f.copy() if order >= 1 else None), None, dict(d)
        frames = self.frames(s)
        n_w = len(self.models)
        gen = np.zeros((n_w, 2))
        f = np.zeros(self.n_dofs) if order >= 1 else None
        extra: list = [None] * n_w
        coupling, key, emits = [], [], []
        e_c = 0.0
        stream = order >= 2 and self._streams()
        for i, j, term in self.terms:
            out = term.evaluate(q[self.sl(i)], q[self.sl(j)], frames[i], frames[j], order, stream=stream)
            e_c += out["energy"]
            if order >= 1:
                f[self.sl(i)] += out["grad_slave"]
                f[self.sl(j)] += out["grad_master"]
                gen[i] += out["frame_slave"]
                gen[j] += out["frame_master"]
            if stream:
                rd, cd = out["coupling_index"]
                coupling.append((rd + self.offsets[i], cd + self.offsets[j], None))
                key.append(out["coupling_key"])
                emits.append((out["emit"], self.offsets[i], self.offsets[j]))
            elif order >= 2:
                for k, blk in ((i, out["element_blocks_slave"]), (j, out["element_blocks_master"])):
                    extra[k] = blk if extra[k] is None else extra[k] + blk
                rd, cd, V = out["coupling"]
                coupling.append((rd + self.offsets[i], cd + self.offsets[j], V))
                key.append(out["coupling_key"])
        E = e_c
        if stream:                  # the tangent's structure first, then every block straight into the CSR data
            index = [(m.edofs + o, m.edofs + o, None) for m, o in zip(self.models, self.offsets)]
            sink = self._assembler.stream(index, coupling, pattern_key=tuple(key))
            for k, model in enumerate(self.models):
                Ek, fk, _ = model.evaluate(q[self.sl(k)], order, shell=shell, sink=sink, offset=self.offsets[k])
                E += Ek
                f[self.sl(k)] += fk
            for emit, off_s, off_m in emits:
                emit(sink, off_s, off_m)
            return self._finish(s, q, E, f, sink.matrix(), e_c, gen, order, shell, details)
        blocks = []
        for k, model in enumerate(self.models):
            Ek, fk, Kk = model.evaluate(q[self.sl(k)], order, shell=shell, element_blocks=extra[k], blocks=True)
            E += Ek
            if order >= 1:
                f[self.sl(k)] += fk
            if order >= 2:
                blocks.append((model.edofs + self.offsets[k], model.edofs + self.offsets[k], Kk))
        K = None
        if order >= 2:
            # one matrix for all walls; its pattern changes only when other element pairs come into contact
            K = self._assembler.assemble(blocks, coupling, pattern_key=tuple(key))
        return self._finish(s, q, E, f, K, e_c, gen, order, shell, details)

    def _streams(self) -> bool:
        """Whether the tangent is streamed into its CSR data (sparse, compiled walls and contact terms)."""
        from . import compiled as cmp

        return (self.stream_tangent and not self._assembler.dense and self._assembler.scatter and cmp.enabled()
                and all(t.compiled is not False for _, _, t in self.terms)
                and all(m.compiled is not False for m in self.models))

    def _finish(self, s, q, E, f, K, e_c, gen, order, shell, details):
        d = {"interaction_energy": e_c, "frame_forces": gen}
        if order >= 1 and shell:
            self._last = (s, q.copy(), E, f.copy(), d)
        if details:
            return E, f, K, dict(d)
        return E, f, K


def breathing_start(system: WallSystem, s: float = 0.0, reduction: float = 1e-3, max_iter: int = 12) -> tuple:
    """A starting state for the relaxation: each wall displaced uniformly along its radius by the amount
    that makes the total energy stationary in that n_walls-dimensional subspace.

    One tangent evaluation gives the subspace Hessian ``V^T K V`` (V: one column per wall, 1 on its radial
    dofs, which satisfy every tie); then BFGS updates of it with an Armijo backtracking on the energy, order-1
    evaluations only, until the subspace gradient has dropped by ``reduction``. Returns (q, a record).
    The unrelaxed walls of a long finite tube carry the interlayer prestress of their chirality radii, which
    makes several modes of the tangent negative; from this state the full Newton starts near a stable minimum
    and needs no stabilizing shifts. Displacements [nm], energies [nN nm]."""
    import scipy.sparse as sp_

    n_w = len(system.models)
    rows, cols = [], []
    for k, m in enumerate(system.models):
        d = system.offsets[k] + m.space.dofs(np.arange(m.space.n_nodes), 1)
        rows.append(d)
        cols.append(np.full(len(d), k))
    V = sp_.csr_matrix((np.ones(sum(map(len, rows))), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(system.n_dofs, n_w))
    q = np.zeros(system.n_dofs)
    E, f, K = system.evaluate(q, s, 2)
    H = np.asarray((V.T @ (K @ V)).todense()) if sp_.issparse(K) else V.T @ (K @ V.toarray())
    H = 0.5 * (H + H.T)
    r = V.T @ f
    r0 = float(np.linalg.norm(r))
    delta = np.zeros(n_w)
    it = 0
    for it in range(1, max_iter + 1):
        if float(np.linalg.norm(r)) <= reduction * r0:
            it -= 1
            break
        lam = np.linalg.eigvalsh(H)
        Hs = H + max(0.0, 1e-8 * abs(lam).max() - lam.min()) * np.eye(n_w)   # a descent direction
        d = -np.linalg.solve(Hs, r)
        alpha = 1.0
        for _ in range(20):
            qt = q + V @ (alpha * d)
            try:
                Et, ft, _ = system.evaluate(qt, s, 1)
            except ValueError:            # a gap or projection out of range: shorter step
                alpha *= 0.5
                continue
            if Et <= E + 1e-4 * alpha * float(d @ r):
                break
            alpha *= 0.5
        else:
            break
        rt = V.T @ ft
        sk, yk = alpha * d, rt - r
        if float(sk @ yk) > 0:                                            # BFGS update of the subspace Hessian
            Hsk = H @ sk
            H = H - np.outer(Hsk, Hsk) / float(sk @ Hsk) + np.outer(yk, yk) / float(yk @ sk)
        q, E, r, delta = qt, Et, rt, delta + sk
    return q, {"radial_displacement_nm": delta, "iterations": it, "gradient_reduction": float(np.linalg.norm(r)) /
               max(r0, 1e-300)}


def pair_fields(system: WallSystem, q: np.ndarray, s: float, pair: int = 0) -> dict:
    """Contact fields of term ``pair`` on the quadrature grid of its integrated wall.

    ``pressure`` p = t_s . n_p and ``t1``, ``t2`` = t_s . a^_1, t_s . a^_2 [nN/nm^2] (the traction on
    the integrated wall in the orthonormal basis of the master at the projection, a^_1 along the
    axis, a^_2 = n_p x a^_1, as in Eq. ts) and ``g_n`` [nm], with the grid's ``theta1`` [nm] and
    ``theta2`` [rad] (reference coordinates of the integrated wall).
    """
    i, j, term = system.terms[pair]
    frames = system.frames(s)
    out = term.evaluate(q[system.sl(i)], q[system.sl(j)], frames[i], frames[j], order=1)
    sp_ = system.models[i].space
    ng = sp_.n_gauss
    ne1, ne2 = sp_.basis1.n_elements, sp_.basis2.n_elements
    n = out["normal"]
    a1 = out["tangent_1"]
    a1 = a1 / np.linalg.norm(a1, axis=-1, keepdims=True)
    a2 = np.cross(n, a1)
    t = out["slave_traction"]
    grid = lambda v: v.reshape(ne2, ne1, ng, ng).transpose(1, 2, 0, 3).reshape(ne1 * ng, ne2 * ng)  # noqa: E731
    pts = sp_.points.reshape(-1, 2)
    return {"theta1": grid(pts[:, 0])[:, 0], "theta2": grid(pts[:, 1])[0],
            "pressure": grid(np.einsum("mi,mi->m", t, n)), "t1": grid(np.einsum("mi,mi->m", t, a1)),
            "t2": grid(np.einsum("mi,mi->m", t, a2)), "g_n": grid(out["gap"][:, 0])}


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
    t_relax = time.perf_counter()
    relax = solve_path(system, [0.0], q0=q0, options=NewtonOptions(**{**opt.__dict__, "progress": False}))
    t_relax = time.perf_counter() - t_relax
    geo = system.geo
    attrs = {"scene": cfg.model_dump(mode="json"), "geometry": geo, "n_dofs": system.n_dofs,
             "n_walls": len(system.models), "integration": cfg.integration, "periodic": int(cfg.periodic),
             "mesh": cfg.mesh.model_dump(),
             "material": {"name": cfg.material, "set": cfg.material_parameters, **system.materials[0].model_dump()}}
    if not relax.converged:
        return xr.Dataset(attrs=archive.provenance(fidelity="fe-both", law=system.law, converged=0,
                                                   failure=_failure(relax.failure), **attrs))
    values = cfg.loading.path(geo["load_max"])
    t_path = time.perf_counter()
    res = solve_path(system, values, q0=relax.q, options=opt, s0=0.0)
    t_path = time.perf_counter() - t_path
    n_ok = len(res.states)
    coord = "u" if kind == "pullout" else "phi"
    main = "pullout_force" if kind == "pullout" else "twisting_moment"
    comp = 0 if kind == "pullout" else 1
    out, e_c, e_s, iters, rfin, t_asm, t_sol = ([] for _ in range(7))
    radius = np.full((max(n_ok, 1), len(system.models)), np.nan)
    fields = []
    hist = np.full((max(n_ok, 1), opt.max_iter + 1), np.nan)
    for k, (s, q, info) in enumerate(zip(res.loads, res.states, res.steps)):
        E, _, _, d = system.evaluate(q, s, 1, details=True)
        out.append(float(d["frame_forces"][0, comp]))
        e_c.append(d["interaction_energy"])
        e_s.append(E - d["interaction_energy"])
        iters.append(info.iterations)
        rfin.append(info.residuals[-1])
        t_asm.append(info.time_assembly)
        t_sol.append(info.time_solve)
        hist[k, :len(info.residuals)] = info.residuals
        for w, model in enumerate(system.models):
            x = model.positions(q[system.sl(w)])
            radius[k, w] = float(np.average(np.linalg.norm(x[:, 1:], axis=1), weights=model.w))
        if k in cfg.fields_at:
            fields.append((k, pair_fields(system, q, s)))
    ds = xr.Dataset(coords={coord: values[:n_ok], "iteration": np.arange(opt.max_iter + 1),
                            "wall": np.arange(len(system.models))})
    ds[main] = (coord, np.asarray(out))
    ds["interaction_energy"] = (coord, np.asarray(e_c))
    ds["strain_energy"] = (coord, np.asarray(e_s))
    ds["strain_energy"].attrs.update(units="nN nm", long_name="shell strain energy of all walls")
    ds["mean_radius"] = ((coord, "wall"), radius[:n_ok])
    ds["mean_radius"].attrs.update(units="nm", long_name="area-weighted mean radius of each wall")
    ds["wall"].attrs.update(units="1", long_name="wall index from the inside out")
    ds["wall_chirality"] = ("wall", [f"({n},{m})" for n, m in cfg.walls])
    ds["wall_chirality"].attrs.update(units="1", long_name="chirality (n, m) of each wall")
    ds["newton_iterations"] = (coord, np.asarray(iters, int))
    ds["newton_iterations"].attrs.update(units="1", long_name="Newton iterations of the (last sub-)step")
    ds["kept_tangent_corrections"] = (coord, np.asarray([st.reused for st in res.steps[:n_ok]], int))
    ds["kept_tangent_corrections"].attrs.update(units="1", long_name="corrections of the step made with a tangent "
                                                "kept from an earlier state (0: fresh tangents only)")
    ds = add_solver_and_fields(ds, coord, rfin, hist[:n_ok], t_asm, t_sol, fields, values,
                               where=" on the integrated wall of pair 0")
    if fields:
        ds["theta1"].attrs.update(units="nm", long_name="axial reference coordinate (quadrature grid)")
        ds["theta2"].attrs.update(units="rad", long_name="polar reference angle about +e1 (quadrature grid)")
    ds = archive.annotate(ds)
    r_relaxed = radius[0] if n_ok else np.full(len(system.models), np.nan)
    ds.attrs.update(archive.provenance(
        fidelity="fe-both", law=system.law, converged=int(res.converged),
        failure=_failure(res.failure) if res.failure else "",
        relaxed_radii=[float(r) for r in r_relaxed],
        relaxation_iterations=relax.steps[0].iterations, relaxation_residuals=relax.steps[0].residuals,
        wall_time=time.perf_counter() - t0, wall_time_relax_s=t_relax, wall_time_path_s=t_path,
        evaluations=int(sum(st.evaluations for st in res.steps)), **attrs))
    return ds


def _failure(info) -> str:
    return json.dumps({"s": info.s, "message": info.message, "residuals": info.residuals,
                       "step_lengths": info.step_lengths})
