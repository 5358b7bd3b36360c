"""Contact between two deformable coaxial shell walls through any registered law (both walls flexible).

The paper (Sec. 5) lets one tube be a rigid cylinder, which biases the result
by which tube is rigid ("rigid-master error", 18.42 % in Case 2). Here both
walls are :class:`~shellfe.assemble.ShellModel` s. One of them is integrated
(the *slave* of this term); each of its quadrature points ``x_s`` is paired
with the point of the *deformed* other wall (the *master*) on the same radial
line, i.e. with the same axial coordinate and polar angle, found by a
vectorized Newton iteration in the master's parameters ``xi = (xi^1 [nm],
xi^2 [rad])``:

    r(xi) = (e1 . (x_m(xi) - x_s), (e1 x x_s) . x_m(xi)) = 0.

The gap vector is then that of :class:`contactlaws.kinematics.RigidCylinder`
with the deformed master: ``g_n = s (|P x_s| - |P x_m|)`` (``P`` projects
normal to the axis), ``n_p = s e_rho`` (Eqs. (e:np), (e:gn)), ``g^1 = xi^1 - X_s^1`` and
``g^2 = -s R_m wrap(xi^2 - psi_s0) - s G_n xibar_0`` (Eqs. (e:xi1), (e:xi2), (e:g1), (e:g2), with
``xi`` the *reference* coordinates of the master's material point, so the
master lattice moves and stretches with its wall) and ``g_cc = Q g`` (Eq. (e:gcc)).
For a rigidly moved master this is exactly the rigid kinematics (tested).

Why radial and not closest-point: the closest point on a wavy master shifts by
``g_n`` times the master's slope, which moves the registry at first order in
the deformation, while a wavy slave does not; the two walls would not be
equivalent (a 2x spread between integrating the inner or the outer wall in
Case 2, where the force comes from deformation alone). Along the radial line
both walls see the same pairs of points, so radial deformation gives the
same result whichever wall is integrated (tested). What remains is the law's
own choice of measuring the circumferential registry in the master's arc
length (a factor ``R_in/R_out`` between the two choices for tangential
deformation); ``integration = "both"`` in :mod:`shellfe.walls` averages it.

Energy ``Pi_c = sum_qp w Psi(g)`` [nN nm] (per reference slave area, as in
:mod:`shellfe.contact`). Gradient and tangent are exact: :class:`shellfe.radial._RadialKinematics`
gives ``dg/dz`` and ``d2g/dz2`` in ``z = (x_s, x_m, a_1, a_2, a_11, a_12, a_22)``
by implicit differentiation of ``r`` on the master's second-order Taylor
surface at the pairing; ``r`` involves ``x_m`` itself (not its tangents), so its
second derivatives need only ``a_ab`` and the Hessian is exact (the tests check it against central
differences of the residual to 1e-7 at generic deformed states, for every integration choice),
mapped to the dofs with the kinematic operators of both walls and assembled
as element blocks of each wall plus slave-master coupling blocks, in chunks of
slave elements (bounded memory). ``tangent="gauss-newton"`` keeps only the law
tangent ``J^T Psi_gg J`` (off by 2-3 %, linear Newton convergence).

Each wall may be moved rigidly by an axial translation ``u`` [nm] and a
rotation ``alpha`` [rad] about ``+e1`` applied on top of its elastic
displacement (``x = Rot(alpha) (X + T N q) + u e1``); only the relative motion
enters. The frame forces ``dPi_c/du`` and ``dPi_c/dalpha`` of both walls are
the pull-out force and the twisting moment.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .assemble import ShellModel
from .radial import _RadialKinematics

_E1 = np.array([1.0, 0.0, 0.0])


class ProjectionError(ValueError, RuntimeError):
    """The radial projection onto the master wall failed (no convergence, off its end, far side): the state
    is outside where the pair can be evaluated. A ValueError like a law's GapError, so that the Newton solver
    halves a trial step or cuts the increment that produced it instead of stopping the run."""


def _rot(alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _jet_operator(N: np.ndarray, T: np.ndarray, dT: np.ndarray) -> np.ndarray:
    """Rows of ``(x, a_1, a_2)`` of the kinematic operator: N (m,6,nloc), T (m,3,3), dT (m,2,3,3) -> (m,9,nloc*3)."""
    m, _, nloc = N.shape
    N0, N1, N2 = (N[:, i, :, None, None] for i in range(3))
    t = T[:, None]
    B = np.empty((m, 3, nloc, 3, 3))
    B[:, 0] = N0 * t
    B[:, 1] = N0 * dT[:, 0, None] + N1 * t
    B[:, 2] = N0 * dT[:, 1, None] + N2 * t
    return B.transpose(0, 1, 3, 2, 4).reshape(m, 9, nloc * 3)


def _surface_jet(model: ShellModel, q: np.ndarray, xi: np.ndarray):
    """Current x, a_a (m,3) and a_ab (m,3,3 as 11,12,22) of a wall at parameters ``xi`` (own frame): the NumPy
    reference of the pairing (any reference surface; cylinders take the compiled one-pass projection)."""
    sp_ = model.space
    nodes, N = sp_.basis_at(xi)
    geo = sp_.surface.evaluate(xi)
    U = np.asarray(q).reshape(-1, 3)[nodes]                     # (m, nloc, 3) frame components
    J = np.einsum("mdi,mik->mdk", N, U)                         # U, U_1, U_2, U_11, U_12, U_22
    T, dT, ddT = geo.T, geo.dT, geo.ddT
    Tv = lambda M, v: np.einsum("mxk,mk->mx", M, v)             # noqa: E731
    x = geo.X + Tv(T, J[:, 0])
    a1 = geo.dX[:, 0] + Tv(dT[:, 0], J[:, 0]) + Tv(T, J[:, 1])
    a2 = geo.dX[:, 1] + Tv(dT[:, 1], J[:, 0]) + Tv(T, J[:, 2])
    a11 = geo.ddX[:, 0] + Tv(ddT[:, 0], J[:, 0]) + 2 * Tv(dT[:, 0], J[:, 1]) + Tv(T, J[:, 3])
    a12 = geo.ddX[:, 1] + Tv(ddT[:, 1], J[:, 0]) + Tv(dT[:, 0], J[:, 2]) + Tv(dT[:, 1], J[:, 1]) + Tv(T, J[:, 4])
    a22 = geo.ddX[:, 2] + Tv(ddT[:, 2], J[:, 0]) + 2 * Tv(dT[:, 1], J[:, 2]) + Tv(T, J[:, 5])
    return x, a1, a2, np.stack([a11, a12, a22], 1), nodes, N, geo


@dataclass
class WallPairContact:
    """Interaction of ``slave`` (integrated) with the deformable ``master`` wall.

    ``master_cylinder`` is a :class:`contactlaws.kinematics.RigidCylinder`
    describing the master's *reference* surface (radius [nm], side, lattice,
    ``reference_gap`` G_n [nm]); it supplies ``Q``, the sign ``s`` and the
    slave fields of the curvature variant. ``weight`` scales the term (1/2 in
    the symmetric two-half-pass form). ``tol`` [nm] ends the projection.
    """

    slave: ShellModel
    master: ShellModel
    law: Any
    master_cylinder: Any
    weight: float = 1.0
    tol: float = 1e-12
    max_projection_iter: int = 12
    tangent: str = "full"
    chunk_points: int = 4096
    fields: dict = field(default_factory=dict)
    compiled: bool | None = None        #: compiled point kernels (None: when numba is installed)
    keep_last: bool = False             #: keep the last tangent's kinematics (profiling; memory of every point)

    def __post_init__(self) -> None:
        if self.tangent not in ("full", "gauss-newton"):
            raise ValueError(f"tangent must be 'full' or 'gauss-newton', got {self.tangent!r}")
        Xs = self.slave.Yref[:, :3]
        self.Xs = Xs
        self.w = self.slave.w * self.weight
        mc = self.master_cylinder
        self.s = mc.sign
        self.Rm = float(mc.radius)
        self.Q = mc.Q
        axial0, _, _, psi0 = mc._polar(Xs)
        self.axial0, self.psi0 = axial0, psi0
        self.xibar0 = np.mod(-self.s * psi0, 2.0 * math.pi) - math.pi
        req = tuple(getattr(self.law, "required_fields", ()))
        if req and not self.fields:
            avail = mc.slave_fields(Xs)
            missing = [k for k in req if k not in avail]
            if missing:
                raise ValueError(f"law needs fields {missing} that the wall pair cannot provide")
            self.fields = {k: np.asarray(avail[k], float) for k in req}
        self._Bs = None
        self._xi = None
        mb = self.master.space.basis1
        self._master_open = mb.kind == "open"
        self._master_range = (mb.a, mb.b)

    @property
    def sdofs(self) -> np.ndarray:
        """Slave dofs of every quadrature point (m, nd); the NumPy path's scatter (the compiled one reads the
        element dofs)."""
        return np.repeat(self.slave.edofs, self.slave.nq, axis=0)

    @property
    def Bs(self) -> np.ndarray:
        """Slave operator ``x = X + T N q`` at its quadrature points (m, 3, nd); reference only, built on first
        use (the NumPy path; the compiled kernels work from the basis values and frames)."""
        if self._Bs is None:
            sp_ = self.slave.space
            ne, nq = sp_.weights.shape
            N0 = sp_.N[:, :, 0, :].reshape(ne * nq, -1)
            self._Bs = np.einsum("mI,mxk->mxIk", N0, sp_.geo.T).reshape(ne * nq, 3, -1)
        return self._Bs

    # -- projection ---------------------------------------------------------------------
    def _project(self, xl: np.ndarray, qm: np.ndarray) -> tuple:
        """Radial projection onto the master (own frame): the master point with the slave point's axial
        coordinate and polar angle, ``r = (e1.(x_m - x_l), (e1 x x_l).x_m) = 0``."""
        if self._xi is not None and self._xi.shape[0] == xl.shape[0]:
            # warm start: the last pairing moved with the slave points (their axial and polar change)
            xi = self._xi.copy()
            d_ang = np.arctan2(xl[:, 2], xl[:, 1]) - np.arctan2(self._xl[:, 2], self._xl[:, 1])
            xi[:, 0] += xl[:, 0] - self._xl[:, 0]
            xi[:, 1] += np.mod(d_ang + math.pi, 2.0 * math.pi) - math.pi
        else:
            xi = np.stack([xl[:, 0], np.arctan2(xl[:, 2], xl[:, 1])], -1)
        if self._compiled_projection():
            return self._project_compiled(xi, xl, qm)
        c = np.cross(_E1, xl)
        for it in range(self.max_projection_iter + 1):
            if self._master_open:
                a, b = self._master_range
                off = (xi[:, 0] < a) | (xi[:, 0] > b)
                if np.any(off):
                    raise ProjectionError(f"{int(off.sum())} slave points project beyond the end of the master wall "
                                          f"(axial range [{a:.4g}, {b:.4g}] nm): use a periodic cell or a longer "
                                          "master")
            x, a1, a2, aab, nodes, N, geo = _surface_jet(self.master, qm, xi)
            r = np.stack([x[:, 0] - xl[:, 0], np.einsum("mi,mi->m", c, x)], -1)
            A = np.empty((len(xi), 2, 2))
            A[:, 0, 0], A[:, 0, 1] = a1[:, 0], a2[:, 0]
            A[:, 1, 0], A[:, 1, 1] = np.einsum("mi,mi->m", c, a1), np.einsum("mi,mi->m", c, a2)
            step = -np.linalg.solve(A, r[..., None])[..., 0]
            size = np.abs(step[:, 0]) + self.Rm * np.abs(step[:, 1])
            if not np.all(np.isfinite(size)):
                raise ProjectionError("non-finite radial projection onto the master wall")
            if it > 0 and size.max() <= self.tol:
                break
            if it == self.max_projection_iter:
                raise ProjectionError(f"radial projection onto the master wall did not converge in "
                                      f"{self.max_projection_iter} iterations (max step {size.max():.3g} nm)")
            xi = xi + step
        if np.any(np.einsum("mi,mi->m", x[:, 1:], xl[:, 1:]) <= 0):
            raise ProjectionError("radial projection landed on the far side of the master wall")
        self._xi, self._xl = xi, xl.copy()
        return xi, x, a1, a2, aab, A, nodes, N, geo

    def _compiled_projection(self) -> bool:
        """Whether the one-pass compiled projection applies: numba on, and a cylindrical master surface."""
        from . import compiled as cmp
        from .geometry import Cylinder

        if not (cmp.enabled() if self.compiled is None else self.compiled):
            return False
        return isinstance(self.master.space.surface, Cylinder)

    def _project_compiled(self, xi0: np.ndarray, xl: np.ndarray, qm: np.ndarray) -> tuple:
        """:meth:`_project` in one compiled pass (:func:`shellfe.compiled.radial_projection`), same results."""
        from . import compiled as cmp
        from .geometry import SurfaceData

        sp_ = self.master.space
        surf = sp_.surface
        status, detail, xi, jet, N, nodes, geo, A = cmp.radial_projection(
            xi0, xl, np.asarray(qm).reshape(-1, 3), sp_.basis1, sp_.basis2, surf.radius, surf.frame == "cylindrical",
            self.tol, self.max_projection_iter)
        if status == cmp.PROJ_OFF_END:
            a, b = self._master_range
            raise ProjectionError(f"slave points project beyond the end of the master wall (axial range "
                                  f"[{a:.4g}, {b:.4g}] nm; first at slave point {detail}): use a periodic cell or a "
                                  "longer master")
        if status == cmp.PROJ_NONFINITE:
            raise ProjectionError("non-finite radial projection onto the master wall")
        if status == cmp.PROJ_NO_CONVERGENCE:
            raise ProjectionError(f"radial projection onto the master wall did not converge in "
                                  f"{self.max_projection_iter} iterations (max step {detail:.3g} nm)")
        if status == cmp.PROJ_FAR_SIDE:
            raise ProjectionError("radial projection landed on the far side of the master wall")
        self._xi, self._xl = xi, xl.copy()
        return (xi, jet[:, 0], jet[:, 1], jet[:, 2], jet[:, 3:], A, nodes, N, SurfaceData(*geo))

    # -- kinematics + law ---------------------------------------------------------------
    def evaluate(self, qs: np.ndarray, qm: np.ndarray, frame_s: tuple[float, float], frame_m: tuple[float, float],
                 order: int = 2, stream: bool = False) -> dict:
        """Energy [nN nm], gradients w.r.t. slave and master dofs [nN], frame forces [nN, nN nm] and
        (order 2) the contact tangent [nN/nm] as element blocks of each wall plus slave-master coupling blocks.

        ``stream=True`` (compiled kernels only) returns the tangent's index layout instead of its blocks:
        ``coupling_index`` (slave rows, master columns of every touching element pair), ``coupling_key`` and
        ``emit(sink, offset_slave, offset_master)``, which computes the blocks chunk by chunk of slave
        elements and hands each chunk to ``sink.add(rows, cols, V)`` / ``sink.add_mirrored(...)`` (see
        :meth:`shellfe.assembly.BlockAssembler.stream`): memory bounded by one chunk instead of every block."""
        us, als = frame_s
        um, alm = frame_m
        Rb = _rot(als - alm)
        x_own = self.slave.positions(qs)
        xl = x_own @ Rb.T + (us - um) * _E1                        # slave points in the master's frame
        xi, xm, a1, a2, aab, A, nodes, N, geo = self._project(xl, qm)
        s = self.s
        from . import compiled as cmp

        use_cmp = cmp.enabled() if self.compiled is None else self.compiled
        J6 = None
        if use_cmp and order < 2:                # gap and dg/d(x_l, x_m) in one compiled pass
            gap, nrm, J6 = cmp.radial_gap(xl, xm, xi, a1, a2, A, s, self.Rm, self.psi0, self.axial0,
                                          float(self.master_cylinder.reference_gap) * self.xibar0, self.Q)
        else:
            rho_s = np.linalg.norm(xl[:, 1:], axis=1)
            rho_m = np.linalg.norm(xm[:, 1:], axis=1)
            gn = s * (rho_s - rho_m)
            nrm = np.zeros_like(xl)
            nrm[:, 1:] = s * xl[:, 1:] / rho_s[:, None]                   # n_p = s e_rho (Eq. (e:np))
            dpsi = np.mod(xi[:, 1] - self.psi0 + math.pi, 2.0 * math.pi) - math.pi
            g1 = xi[:, 0] - self.axial0
            g2 = -s * self.Rm * dpsi - s * float(self.master_cylinder.reference_gap) * self.xibar0
            gcc = np.stack([g1, g2], -1) @ self.Q.T
            gap = np.concatenate([gn[:, None], gcc], -1)
        ev = self.law.evaluate(gap, order, **self.fields)
        out = {"energy": float(self.w @ ev.energy), "gap": gap, "xi": xi, "normal": nrm,
               "psi": ev.energy}
        if order == 0:
            return out
        mpt = len(xi)
        if J6 is not None:                      # dg/da_a vanish at first order: dPsi/dy = (dPsi/dx_l, dPsi/dx_m, 0, 0)
            kin = None
            dPsi_dy = np.zeros((mpt, 12))
            dPsi_dy[:, :6] = -np.einsum("mk,mky->my", ev.traction, J6)
        else:
            D = np.array([1.0, -s * self.Rm])
            QD = self.Q * D[None, :]                                    # dg_cc/dxi
            kin = _RadialKinematics(xl, xm, a1, a2, aab, A, s, QD)
            J = kin.J[:, :, :12]                                        # dg/dy, y = (x_l, x_m, a_1, a_2)
            dPsi_dy = -np.einsum("mk,mky->my", ev.traction, J)          # dPsi/dy (m,12)
        wd = self.w[:, None] * dPsi_dy
        gx = wd[:, 0:3]                                            # w dPsi/dx_l
        mdofs = (3 * nodes[:, :, None] + np.arange(3)).reshape(mpt, -1)
        fs = np.zeros(self.slave.n_dofs)
        fm = np.zeros(self.master.n_dofs)
        if use_cmp:
            cmp.contact_gradient(gx @ Rb, self._slave_N0(), self.slave.space.geo.T, self.slave.edofs, self.slave.nq,
                                 wd, N, geo.T, geo.dT,
                                 mdofs, fs, fm)
        else:
            Bm = _jet_operator(N, geo.T, geo.dT)                   # (m,9,nd_m) in the master's own frame
            gs = np.einsum("mx,mxd->md", gx @ Rb, self.Bs)          # x_l = Rb x_own + ...
            gm = np.einsum("my,myd->md", wd[:, 3:12], Bm)
            np.add.at(fs, self.sdofs.ravel(), gs.ravel())
            np.add.at(fm, mdofs.ravel(), gm.ravel())
        # frame forces: d x_l/du_s = e1 = -d x_l/du_m; d x_l/dalpha_s = e1 x (x_l - axial) = -d/dalpha_m
        Fu = float(gx[:, 0].sum())
        Fa = float(np.einsum("mi,mi->", gx, np.cross(_E1, xl)))
        out.update(grad_slave=fs, grad_master=fm, traction=ev.traction, tangent_1=np.broadcast_to(_E1, xl.shape),
                   slave_traction=-dPsi_dy[:, 0:3],        # t_s = -dPsi/dx_s [nN/nm^2] (master frame)
                   frame_slave=(Fu, Fa), frame_master=(-Fu, -Fa))
        if order < 2:
            return out
        nq = self.slave.nq
        ne_s = self.slave.space.n_elements
        b1, b2 = self.master.space.basis1, self.master.space.basis2
        ne_m = b1.n_elements * b2.n_elements
        e_m = b1.element_of(xi[:, 0]) + b1.n_elements * b2.element_of(xi[:, 1])
        nd = self.slave.edofs.shape[1]
        Kss = np.empty((ne_s, nd, nd))
        Kmm_el = np.zeros((self.master.space.n_elements, nd, nd))
        ksm, Ksm = [], []
        dPsi, d2Psi = -ev.traction, -ev.tangent
        if self.keep_last:                       # for profiling (benchmarks/bench_kernels.py)
            self._last_kin, self._last_dpsi, self._last_d2psi = kin, dPsi, d2Psi
        full = self.tangent == "full"
        per = max(1, self.chunk_points // nq)
        from . import compiled as cmp

        if stream and use_cmp:
            e_s = np.arange(mpt) // nq
            ksm = np.unique(e_s * ne_m + e_m)
            es_k, em_k = np.divmod(ksm, ne_m)
            out.update(coupling_index=(self.slave.edofs[es_k], self.master.edofs[em_k]), coupling_key=ksm.tobytes(),
                       emit=lambda sink, off_s=0, off_m=0: self._emit_blocks(sink, off_s, off_m, kin, dPsi, d2Psi, full,
                                                                             per, Rb, N, geo, e_m, ne_m))
            return out
        if use_cmp:
            e_s = np.arange(mpt) // nq
            ksm, pidx = np.unique(e_s * ne_m + e_m, return_inverse=True)
            Ksm = np.zeros((len(ksm), nd, self.master.edofs.shape[1]))
            Kss[:] = 0.0
            RT = np.einsum("xy,myk->mxk", Rb, self.slave.space.geo.T)
            for e0 in range(0, ne_s, per):                           # slave elements in chunks: bounded memory
                p = slice(e0 * nq, min(ne_s, e0 + per) * nq)
                Hz = kin.hessian(p, dPsi[p], d2Psi[p], full=full, weights=self.w[p], compiled=True)
                cmp.contact_blocks(Hz, self._slave_N0()[p], RT[p], e_s[p], N[p], geo.T[p], geo.dT[p], geo.ddT[p], e_m[p],
                                   pidx[p], Kss, Kmm_el, Ksm)
        else:
            Kss, Kmm_el, ksm, Ksm = self._blocks_numpy(kin, dPsi, d2Psi, full, per, Rb, N, geo, e_m, ne_m, Kss,
                                                       Kmm_el)
        es_k, em_k = np.divmod(ksm, ne_m)
        # slave-slave and master-master blocks live on the walls' own elements; slave-master is a coupling
        out.update(element_blocks_slave=Kss, element_blocks_master=Kmm_el,
                   coupling=(self.slave.edofs[es_k], self.master.edofs[em_k], Ksm), coupling_key=ksm.tobytes())
        return out

    def _emit_blocks(self, sink, off_s, off_m, kin, dPsi, d2Psi, full, per, Rb, N, geo, e_m, ne_m) -> None:
        """The compiled tangent blocks of :meth:`evaluate`, one chunk of slave elements at a time, into ``sink``
        (slave-slave and master-master blocks with ``add``, slave-master pairs with ``add_mirrored``)."""
        from . import compiled as cmp

        nq = self.slave.nq
        ne_s = self.slave.space.n_elements
        nd_s, nd_m = self.slave.edofs.shape[1], self.master.edofs.shape[1]
        RT = np.einsum("xy,myk->mxk", Rb, self.slave.space.geo.T)
        N0s = self._slave_N0()
        for e0 in range(0, ne_s, per):
            e1 = min(ne_s, e0 + per)
            p = slice(e0 * nq, e1 * nq)
            e_s = np.arange(p.start, p.stop) // nq
            um, m_loc = np.unique(e_m[p], return_inverse=True)              # master elements of this chunk
            ks, k_loc = np.unique(e_s * ne_m + e_m[p], return_inverse=True)  # its pairs (only in this chunk)
            Kss = np.zeros((e1 - e0, nd_s, nd_s))
            Kmm = np.zeros((len(um), nd_m, nd_m))
            Ksm = np.zeros((len(ks), nd_s, nd_m))
            Hz = kin.hessian(p, dPsi[p], d2Psi[p], full=full, weights=self.w[p], compiled=True)
            cmp.contact_blocks(Hz, N0s[p], RT[p], e_s - e0, N[p], geo.T[p], geo.dT[p], geo.ddT[p], m_loc, k_loc,
                               Kss, Kmm, Ksm)
            es_k, em_k = np.divmod(ks, ne_m)
            sink.add(self.slave.edofs[e0:e1] + off_s, self.slave.edofs[e0:e1] + off_s, Kss)
            sink.add(self.master.edofs[um] + off_m, self.master.edofs[um] + off_m, Kmm)
            sink.add_mirrored(self.slave.edofs[es_k] + off_s, self.master.edofs[em_k] + off_m, Ksm)

    def _slave_N0(self) -> np.ndarray:
        """Scalar basis values of the slave at its quadrature points (m, nloc), cached."""
        if getattr(self, "_N0s", None) is None:
            ne, nq = self.slave.space.weights.shape
            self._N0s = np.ascontiguousarray(self.slave.space.N[:, :, 0, :].reshape(ne * nq, -1))
        return self._N0s

    def _blocks_numpy(self, kin, dPsi, d2Psi, full, per, Rb, N, geo, e_m, ne_m, Kss, Kmm_el):
        """NumPy reference of the contact tangent blocks (Kss, Kmm, pair keys, Ksm)."""
        from .kernel import kinematic_operator

        nq = self.slave.nq
        ne_s = self.slave.space.n_elements
        nd = self.Bs.shape[2]
        ksm, Ksm = [], []
        for e0 in range(0, ne_s, per):                               # slave elements in chunks: bounded memory
            els = np.arange(e0, min(ne_s, e0 + per))
            p = slice(e0 * nq, els[-1] * nq + nq)
            Hz = kin.hessian(p, dPsi[p], d2Psi[p], full=full, weights=self.w[p], compiled=False)
            Ws = np.einsum("xy,myd->mxd", Rb, self.Bs[p])             # dx_l/dq_s (c,3,nd_s)
            Wm = kinematic_operator(N[p], geo.T[p], geo.dT[p], geo.ddT[p])    # d(x,a_a,a_ab)_m/dq_m (c,18,nd_m)
            HWs = np.matmul(Hz[:, 0:3, 0:3], Ws)
            # slave-slave: the points of a slave element are contiguous
            Kss[els] = np.matmul(np.ascontiguousarray(Ws.reshape(len(els), nq * 3, nd).transpose(0, 2, 1)),
                                 HWs.reshape(len(els), nq * 3, nd))
            km, Kmm = segment_sums(Wm, np.matmul(Hz[:, 3:, 3:], Wm), e_m[p])
            np.add.at(Kmm_el, km, Kmm)
            e_s = np.arange(p.start, p.stop) // nq
            k, K = segment_sums(Ws, np.matmul(Hz[:, 0:3, 3:], Wm), e_s * ne_m + e_m[p])
            ksm.append(k)
            Ksm.append(K)
        return Kss, Kmm_el, np.concatenate(ksm), np.concatenate(Ksm)


def segment_sums(A: np.ndarray, B: np.ndarray, keys: np.ndarray, chunk: int = 2048):
    """``sum_{j: keys_j = k} A_j^T B_j`` for A (m,r,da), B (m,r,db): (keys (nk,), blocks (nk,da,db)).

    Points are sorted by key and reduced in chunks (bounded memory, ``np.add.reduceat``); a key split
    across chunks appears twice, which the assembly sums.
    """
    order = np.argsort(keys, kind="stable")
    ks, out = [], []
    for c0 in range(0, len(order), chunk):
        idx = order[c0:c0 + chunk]
        k = keys[idx]
        P = np.matmul(np.ascontiguousarray(A[idx].transpose(0, 2, 1)), B[idx])
        starts = np.flatnonzero(np.concatenate([[True], np.diff(k) != 0]))
        out.append(np.add.reduceat(P, starts, axis=0))
        ks.append(k[starts])
    return np.concatenate(ks), np.concatenate(out)
