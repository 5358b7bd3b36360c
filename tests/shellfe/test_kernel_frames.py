"""Kernel kinematics on a surface whose displacement frame varies along both parametric directions.

The cylinder's frame varies with the polar angle only, so the product-rule terms of the kinematic
operator with ``T_,1`` are zero on every nanotube mesh. A linearly reparametrized (skewed) cylinder,
``(axial, angle) = M theta``, turns every term on; the checks compare the operator with central
differences of the analytic map ``x(theta) = X(theta) + T(theta) U(theta)`` and the assembled model
with differences of its own energy and residual (issue 15).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from shellfe.assemble import ShellModel
from shellfe.bspline import BSplineBasis1D
from shellfe.geometry import Cylinder, SurfaceData
from shellfe.materials import get_material
from shellfe.space import ShellSpace

M = np.array([[1.0, 0.3], [0.4, 1.0]])           # (axial [nm], angle [rad]) = M (theta1, theta2)


@dataclass(frozen=True)
class SkewedCylinder:
    """Cylinder of radius R in skewed parameters; cylindrical frame, so T depends on theta1 and theta2."""

    radius: float

    def evaluate(self, t: np.ndarray) -> SurfaceData:
        p = np.asarray(t, float) @ M.T
        c = Cylinder(self.radius).evaluate(p)
        pairs = ((0, 0), (0, 1), (1, 1))
        idx = {(0, 0): 0, (0, 1): 1, (1, 0): 1, (1, 1): 2}

        def d1(D):      # D (n,2,...) in p -> in t: d/dt_i = M[j, i] d/dp_j
            return np.einsum("ji,nj...->ni...", M, D)

        def d2(DD):     # DD (n,3,...) in p (11,12,22) -> in t
            out = []
            for i, k in pairs:
                out.append(sum(M[j, i] * M[l, k] * DD[:, idx[(j, l)]] for j in range(2) for l in range(2)))
            return np.stack(out, 1)

        return SurfaceData(c.X, d1(c.dX), d2(c.ddX), c.T, d1(c.dT), d2(c.ddT))


def _model(seed: int = 0):
    b1 = BSplineBasis1D(3, 3, 0.0, 2.0, "open")
    b2 = BSplineBasis1D(3, 4, 0.0, 1.5, "open")
    model = ShellModel(ShellSpace(b1, b2, SkewedCylinder(1.2)), get_material("graphene", "REBO+LJ"))
    q = 0.05 * np.random.default_rng(seed).standard_normal(model.n_dofs)
    return model, q


def test_the_frame_varies_along_both_directions():
    d = SkewedCylinder(1.2).evaluate(np.array([[0.3, 0.2]]))
    assert np.abs(d.dT[0, 0]).max() > 0.1 and np.abs(d.dT[0, 1]).max() > 0.1
    assert np.abs(d.ddT[0, 0]).max() > 0.01


def test_kinematic_operator_matches_differences_of_the_deformed_surface():
    model, q = _model()
    sp_ = model.space
    el = np.arange(sp_.n_elements)
    B, idx = model._B_compute(el)
    qe = np.repeat(q[model.edofs[el]], model.nq, axis=0)
    Y = model.Yref[idx] + np.matmul(B, qe[:, :, None])[:, :, 0]
    t = sp_.points.reshape(-1, 2)[idx]
    inside = np.all((t > 1e-3 + 1e-2) & (t < np.array([2.0, 1.5]) - 1e-2), axis=1)   # stay in the patch
    t, Y = t[inside], Y[inside]

    def x(tt):
        nodes, N = sp_.basis_at(tt)
        g = sp_.surface.evaluate(tt)
        U = np.einsum("mI,mIk->mk", N[:, 0], q.reshape(-1, 3)[nodes])
        return g.X + np.einsum("mxk,mk->mx", g.T, U)

    h = 1e-4
    e = np.eye(2) * h
    assert np.abs(Y[:, 0:3] - x(t)).max() < 1e-13
    for a in range(2):
        fd = (x(t + e[a]) - x(t - e[a])) / (2 * h)
        assert np.abs(Y[:, 3 + 3 * a:6 + 3 * a] - fd).max() < 1e-7
    for k, (a, b) in enumerate(((0, 0), (0, 1), (1, 1))):
        fd = (x(t + e[a] + e[b]) - x(t + e[a] - e[b]) - x(t - e[a] + e[b]) + x(t - e[a] - e[b])) / (4 * h * h)
        assert np.abs(Y[:, 9 + 3 * k:12 + 3 * k] - fd).max() < 1e-5


def test_assembled_residual_and_tangent_fd_with_a_frame_varying_in_both_directions():
    model, q = _model(1)
    E, f, K = model.evaluate(q)
    rng = np.random.default_rng(2)
    h = 1e-6
    for _ in range(2):
        d = rng.standard_normal(model.n_dofs)
        Ep, fp, _ = model.evaluate(q + h * d, order=1)
        Em, fm, _ = model.evaluate(q - h * d, order=1)
        assert (Ep - Em) / (2 * h) == pytest.approx(f @ d, rel=1e-7)
        assert np.linalg.norm((fp - fm) / (2 * h) - K @ d) <= 1e-7 * np.linalg.norm(K @ d)


def test_rigid_motion_of_a_skewed_cylinder_costs_nothing():
    """A rigid translation and a rigid rotation about the axis, written in the frame components at the
    control points, are exact in the space (partition of unity, rotation-covariant frame): zero energy."""
    model, _ = _model()
    n = model.space.n_nodes
    q = np.zeros((n, 3))
    q[:, 0] = 0.37                                    # axial translation
    assert abs(model.evaluate(q.ravel(), order=0)[0]) < 1e-20
    # finite rotation by a about the axis: U = (0, R (cos a - 1), R sin a) in (e1, e_r, e_theta)
    a = 0.3
    q[:, 1] = 1.2 * (np.cos(a) - 1)
    q[:, 2] = 1.2 * np.sin(a)
    assert abs(model.evaluate(q.ravel(), order=0)[0]) < 1e-20


def test_the_contact_surface_jet_equals_the_shell_kinematics_on_a_frame_varying_in_both_directions():
    """``wallcontact._surface_jet`` (the NumPy pairing's x, a_a, a_ab at arbitrary parameters) against the
    shell's own kinematic operator at its quadrature points, on the skewed cylinder (every frame term on)."""
    from shellfe.wallcontact import _surface_jet

    model, q = _model(3)
    el = np.arange(model.space.n_elements)
    B, idx = model._B_compute(el)
    U = np.repeat(q[model.edofs[el]], model.nq, axis=0)
    Y = model.Yref[idx] + np.matmul(B, U[:, :, None])[:, :, 0]
    pts = model.space.points.reshape(-1, 2)[idx]
    x, a1, a2, aab, *_ = _surface_jet(model, q, pts)
    got = np.concatenate([x, a1, a2, aab.reshape(len(x), 9)], 1)
    assert np.abs(got - Y).max() <= 1e-12 * np.abs(Y).max()
