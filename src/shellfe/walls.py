"""Coaxial walls, every one deformable, interacting through a contact law (the engine of ``fe-both``).

Each wall is its own :class:`~shellfe.assemble.ShellModel` on its reference cylinder; neighbouring walls
interact through :class:`~shellfe.wallcontact.WallPairContact`, so no wall is rigid. Which wall of a pair is
integrated is a choice of quadrature, not of physics: ``integration = "inner"``, ``"outer"`` or ``"both"``
(the symmetric two-half-pass form: each wall is the slave of the other with weight 1/2, within one solve).

The input is explicit (:class:`WallsModel`): radii and lengths [nm], the mesh, one material object per wall,
a law object, and a factory of the master-surface kinematics of each pair (e.g.
:class:`contactlaws.kinematics.RigidCylinder` with the master's lattice). Scene descriptions with
chiralities, parameter-set names and the paper's defaults live above the engine
(:class:`cntstudies.walls.WallsConfig`, which builds a :class:`WallsModel`).

Loading moves wall 0 (the innermost) rigidly by ``u`` [nm] (pull-out) or ``phi`` [rad] (twisting) relative to
all other walls; the rigid motion is applied to the wall's frame, so the elastic displacement of every wall
has its mean axial component and the sum of its circumferential components tied to zero (in pull-out with
``relative_rotation = "free"`` each wall's frame but the outermost's turns as well, until the interaction's
moment on it vanishes: :mod:`shellfe.free_rotation`), and the joint
lateral translation (and, for finite walls, tilt) is tied on end rings of the outermost wall. The frame
forces are the analytic derivatives of the interaction energy with respect to the frame motion.
``periodic`` walls are a cell with periodic B-splines along the axis (no ends, fixed length). Finite walls
need every integrated wall to project inside its partner (a longer partner).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sps

from .assemble import ShellModel
from .assembly import BlockAssembler
from .bspline import BSplineBasis1D
from .constraints import Constraints
from .embedded import EmbeddedCloud, EmbeddedPairTerm
from .embedded_normals import NormalPairTerm
from .embedded_walls import EmbeddedInteraction, scatter_blocks
from .geometry import Cylinder
from .space import ShellSpace
from .wallcontact import WallPairContact


@dataclass(frozen=True)
class WallsModel:
    """Explicit description of coaxial walls for :class:`WallSystem`.

    ``radii``, ``lengths`` [nm] from the inside out; ``mesh`` any object with ``degree``, ``n_axial``,
    ``n_circ`` (of wall 0), ``same_element_size`` (scale ``n_circ`` with the radius) and ``n_gauss``;
    ``materials`` one :class:`~shellfe.materials.ShellMaterial` per wall; ``law`` a contact law object;
    ``master_surface(j, side, reference_gap)`` the kinematics of wall ``j`` as the master of a pair
    (``side`` "outside" when the integrated wall lies inside it, else "inside"; ``reference_gap`` [nm]);
    ``loading`` "pullout" or "twist"; ``relative_rotation`` (pull-out) "held": each wall's net rotation about the
    axis held at zero, or "free": each wall's but the outermost's (the joint rotation has no energy) turned by
    its frame until the interaction's moment on it vanishes (:func:`shellfe.free_rotation.solve_free_rotation`;
    statics that prescribe only the walls' axial separation);
    ``registry_offsets`` the rigid axial offset of each wall's frame [nm];
    ``embedded`` (:class:`EmbeddedInteraction`): neighbouring walls interact through pair sums between points
    embedded in them instead of the law (``law`` then only names the scene's law in the provenance)."""

    radii: Sequence[float]
    lengths: Sequence[float]
    periodic: bool
    mesh: Any
    materials: Sequence[Any]
    law: Any
    master_surface: Callable[[int, str, float], Any]
    integration: Literal["inner", "outer", "both"] = "inner"
    loading: Literal["pullout", "twist"] = "pullout"
    registry_offsets: Sequence[float] | None = None
    embedded: "EmbeddedInteraction | None" = None
    relative_rotation: Literal["held", "free"] = "held"

    def __post_init__(self) -> None:
        n = len(self.radii)
        if n < 2 or len(self.lengths) != n or len(self.materials) != n:
            raise ValueError(f"WallsModel needs at least two walls with one length and one material each (radii "
                             f"{len(self.radii)}, lengths {len(self.lengths)}, materials {len(self.materials)})")
        if any(b <= a for a, b in zip(self.radii, self.radii[1:])) or min(self.radii) <= 0:
            raise ValueError(f"radii must be positive and grow from the inside out (got {list(self.radii)} nm)")
        if min(self.lengths) <= 0:
            raise ValueError(f"lengths must be positive (got {list(self.lengths)} nm)")
        if self.integration not in ("inner", "outer", "both"):
            raise ValueError(f"integration must be 'inner', 'outer' or 'both' (got {self.integration!r})")
        if self.loading not in ("pullout", "twist"):
            raise ValueError(f"loading must be 'pullout' or 'twist' (got {self.loading!r})")
        if self.relative_rotation not in ("held", "free"):
            raise ValueError(f"relative_rotation must be 'held' or 'free' (got {self.relative_rotation!r})")
        if self.relative_rotation == "free" and self.loading != "pullout":
            raise ValueError("relative_rotation = 'free' is for pull-out: twisting prescribes the walls' relative "
                             "rotation")
        if self.registry_offsets is not None and len(self.registry_offsets) != n:
            raise ValueError(f"registry_offsets needs one offset per wall ({n}), got {len(self.registry_offsets)}")
        if self.embedded is not None and len(self.embedded.points) != n:
            raise ValueError(f"embedded.points needs one point set per wall ({n}), got {len(self.embedded.points)}")


def _space(spec, R: float, L: float, n_axial: int, n_circ: int) -> ShellSpace:
    """A wall's space of ``n_axial`` x ``n_circ`` elements on its cylinder of radius ``R`` and length ``L`` [nm]
    (the spec's degree, quadrature and periodicity)."""
    m = spec.mesh
    kind = "periodic" if spec.periodic else "open"
    return ShellSpace(BSplineBasis1D(m.degree, n_axial, -L / 2, L / 2, kind),
                      BSplineBasis1D(m.degree, n_circ, 0.0, 2 * np.pi, "periodic"), Cylinder(R), n_gauss=m.n_gauss)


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

    def __init__(self, spec: "WallsModel | Any") -> None:
        """``spec``: a :class:`WallsModel`, or a scene description with an ``engine_model()`` method that
        builds one (e.g. :class:`cntstudies.walls.WallsConfig`, kept as ``self.cfg``)."""
        self.cfg = None
        if not isinstance(spec, WallsModel):
            self.cfg = spec
            spec = spec.engine_model()
        self.spec = spec
        m = spec.mesh
        self.models: list[ShellModel] = []
        self.offsets = [0]
        self.materials = list(spec.materials)
        for k, (R, L) in enumerate(zip(spec.radii, spec.lengths)):
            nc = math.ceil(m.n_circ * R / spec.radii[0] - 1e-9) if m.same_element_size else m.n_circ
            space = _space(spec, R, L, m.n_axial, nc)
            self.models.append(ShellModel(space, self.materials[k]))
            self.offsets.append(self.offsets[-1] + space.n_dofs)
        self.n_dofs = self.offsets[-1]
        #: each wall's frame rotation about the axis [rad] on top of the load (pull-out with the rotation free)
        self.frame_rotations = np.zeros(len(self.models))
        #: each wall's dofs in the system: its shell's, then its inner field's (embedded points with basis signs)
        self.wall_dofs = [np.arange(self.offsets[k], self.offsets[k + 1]) for k in range(len(self.models))]
        self.law = spec.law
        R = list(spec.radii)
        self.terms: list[tuple[int, int, WallPairContact]] = []
        #: the embedded pair terms (wall i, wall j, term) when ``spec.embedded`` is given (then no law terms)
        self.embedded: list[tuple[int, int, EmbeddedPairTerm | NormalPairTerm]] = []
        emb = spec.embedded
        self._wall_quadratic = None
        self.inner_spaces = [None] * len(self.models)
        if emb is not None:
            signs = emb.basis_signs or [None] * len(self.models)
            #: the inner fields' spaces (None: the walls' own)
            self.inner_spaces = [None if emb.inner_mesh is None or sg is None else
                                 _space(spec, R, L, *emb.inner_mesh)
                                 for R, L, sg in zip(spec.radii, spec.lengths, signs)]
            clouds = [EmbeddedCloud(mm.space, t, basis_signs=sg, inner_space=isp)
                      for mm, t, sg, isp in zip(self.models, emb.points, signs, self.inner_spaces)]
            for k, c in enumerate(clouds):
                extra = c.n_dofs - self.models[k].space.n_dofs
                self.wall_dofs[k] = np.r_[self.wall_dofs[k], self.n_dofs + np.arange(extra)]
                self.n_dofs += extra
            if emb.wall_stiffness is not None:
                self._wall_quadratic = scatter_blocks(emb.wall_stiffness, self.wall_dofs, self.n_dofs)
            for k in range(len(clouds) - 1):
                if emb.potential is not None:
                    self.embedded.append((k, k + 1, EmbeddedPairTerm(clouds[k], clouds[k + 1], emb.potential,
                                                                     emb.period)))
                if emb.normal_potential is not None:
                    self.embedded.append((k, k + 1, NormalPairTerm(clouds[k], clouds[k + 1], emb.neighbours[k],
                                                                   emb.neighbours[k + 1], emb.normal_potential,
                                                                   emb.period)))
        for k in range(len(R) - 1 if emb is None else 0):
            G = R[k + 1] - R[k]
            halves = {"inner": [(k, k + 1, 1.0)], "outer": [(k + 1, k, 1.0)],
                      "both": [(k, k + 1, 0.5), (k + 1, k, 0.5)]}[spec.integration]
            for i, j, w in halves:
                master = spec.master_surface(j, "outside" if j > i else "inside", G)
                self.terms.append((i, j, WallPairContact(self.models[i], self.models[j], self.law, master,
                                                         weight=w)))
        self._constraints = self._build_constraints()
        self._assembler = BlockAssembler(self.n_dofs)
        #: stream the sparse tangent's blocks into its CSR data (memory: the matrix, not every block);
        #: False assembles all blocks at once (the reference path, same matrix)
        self.stream_tangent = True
        self._element_index = None
        self.scale = 1.0

    @property
    def geo(self) -> dict:
        """The walls' geometry: ``radii`` and ``lengths`` [nm] (plus the scene's resolved entries when built from
        a scene description)."""
        base = self.cfg.resolved() if self.cfg is not None and hasattr(self.cfg, "resolved") else {}
        return {**base, "radii": [float(r) for r in self.spec.radii], "lengths": [float(x) for x in self.spec.lengths]}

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
            ends = [0] if self.spec.periodic else [0, n1 - 1]
            rings = [sp_.node_index(i, np.arange(n2)) for i in ends]
            held = np.concatenate(rings)
            order = np.concatenate([held, np.setdiff1d(nodes, held)])
            dofs = base + np.concatenate([sp_.dofs(order, 1), sp_.dofs(order, 2)])
            rows = [np.concatenate([np.zeros(n), np.ones(n)])]                  # no net rotation
            if k == last:       # joint lateral translation (one ring) and, for finite tubes, tilt (both ends)
                th = sp_.basis2.greville()[np.arange(n2)]
                for r, _ in enumerate(rings[:1] if self.spec.periodic else rings):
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

    def turn(self, rotations) -> None:
        """Set the walls' frame rotations about the axis [rad] (on top of the load); forgets the last evaluation."""
        rotations = np.asarray(rotations, float)
        if rotations.shape != (len(self.models),) or not np.all(np.isfinite(rotations)):
            raise ValueError(f"rotations needs one finite angle [rad] per wall ({len(self.models)}), got {rotations}")
        if not np.array_equal(rotations, self.frame_rotations):     # the last evaluation stays valid otherwise
            self.frame_rotations = rotations.copy()
            self._last = None

    def frames(self, s: float) -> list[tuple[float, float]]:
        off = self.spec.registry_offsets or (0.0,) * len(self.models)
        f = [(float(o), float(a)) for o, a in zip(off, self.frame_rotations)]
        f[0] = (f[0][0] + s, f[0][1]) if self.spec.loading == "pullout" else (f[0][0], f[0][1] + s)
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
        pair_K: list = []
        for i, j, term in self.embedded:
            di, dj = self.wall_dofs[i], self.wall_dofs[j]
            out = term.evaluate(q[di], q[dj], frames[i], frames[j], order)
            e_c += out["energy"]
            if order >= 1:
                f[di] += out["grad_a"]
                f[dj] += out["grad_b"]
                gen[i] += out["frame_a"]
                gen[j] += out["frame_b"]
            if order >= 2:
                idx = np.r_[di, dj]
                T = out["tangent"].tocoo()
                pair_K.append(sps.csr_matrix((T.data, (idx[T.row], idx[T.col])), shape=(self.n_dofs, self.n_dofs)))
        E = e_c
        if self._wall_quadratic is not None:          # the walls' own quadratic energy (wall_stiffness)
            Aq = self._wall_quadratic @ q
            E += 0.5 * float(q @ Aq)
            if order >= 1:
                f += Aq
            if order >= 2:
                pair_K.append(self._wall_quadratic)
        if stream:                  # the tangent's structure first, then every block straight into the CSR data
            if self._element_index is None:      # the walls' own element dofs in the system: fixed per mesh
                self._element_index = [(m.edofs + o, m.edofs + o, None) for m, o in zip(self.models, self.offsets)]
            sink = self._assembler.stream(self._element_index, coupling, pattern_key=tuple(key))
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
            for Kp in pair_K:
                K = (K + Kp).tocsr() if sps.issparse(K) else K + Kp.toarray()
        return self._finish(s, q, E, f, K, e_c, gen, order, shell, details)

    def _streams(self) -> bool:
        """Whether the tangent is streamed into its CSR data (sparse, compiled walls and contact terms)."""
        from . import compiled as cmp

        return (self.stream_tangent and not self._assembler.dense and self._assembler.scatter and cmp.enabled()
                and not self.embedded and all(t.compiled is not False for _, _, t in self.terms)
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
    axis, a^_2 = n_p x a^_1, as in Eq. (e:ts)) and ``g_n`` [nm], with the grid's ``theta1`` [nm] and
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


def __getattr__(name: str):
    """The scene description moved to :mod:`cntstudies.walls` (old path kept for one release, with a warning)."""
    from contactlaws import _moved

    return _moved.moved_name(__name__, name)
