"""Cylinder contact kinematics (Secs. 3.3-3.4) and the traction gradient (App. C) by finite differences."""
import math

import numpy as np
import pytest

import contactlaws as cl
from contactlaws.kinematics import RigidCylinder

LAW = cl.get_law("mgs2024", "LJ")
CURVED = cl.get_law("mgs2024", "KC", variants=("curvature",))


def _slave_points(Rs, n=24, seed=0, noise=0.01):
    rng = np.random.default_rng(seed)
    psi = rng.uniform(-math.pi, math.pi, n)
    z = rng.uniform(-5, 5, n)
    X = np.stack([z, Rs * np.cos(psi), Rs * np.sin(psi)], axis=-1)
    return X + rng.normal(scale=noise, size=X.shape), X


def _fd(master, law, x, X, h=1e-6, **fields):
    grad = np.zeros_like(x)
    jac = np.zeros(x.shape + (3,))
    for i in range(3):
        dx = np.zeros(3)
        dx[i] = h
        p, m = master.contact(law, x + dx, X, 1, **fields), master.contact(law, x - dx, X, 1, **fields)
        grad[..., i] = -(p.energy - m.energy) / (2 * h)
        jac[..., i] = (p.traction - m.traction) / (2 * h)
    return grad, jac


CASES = [("inside", 1.0013, 1.3479, (26, 0)), ("outside", 1.3479, 1.0013, (26, 0)),
         ("inside", 1.0269, 1.3691, (21, 9)), ("outside", 1.3691, 1.0269, (28, 12))]


@pytest.mark.parametrize("side, Rm, Rs, chir", CASES)
@pytest.mark.parametrize("law", [LAW, CURVED], ids=["flat", "curved"])
def test_traction_and_stiffness_are_energy_derivatives(side, Rm, Rs, chir, law):
    master = RigidCylinder(Rm, side, chirality=chir, reference_gap=abs(Rs - Rm)).moved(u=0.07, rotation=0.4)
    x, X = _slave_points(Rs)
    fields = master.slave_fields(X) if law.required_fields else {}
    cs = master.contact(law, x, X, 2, **fields)
    grad, jac = _fd(master, law, x, X, **fields)
    assert np.abs(cs.traction - grad).max() <= 1e-7 * np.abs(cs.traction).max()
    assert np.abs(cs.tangent - jac).max() <= 1e-7 * np.abs(cs.tangent).max()
    np.testing.assert_allclose(cs.tangent, cs.tangent.swapaxes(-1, -2), atol=1e-12 * np.abs(cs.tangent).max())


def test_bases_and_decomposition():
    master = RigidCylinder(1.0, "inside", chirality=(21, 9), reference_gap=0.34)
    x, X = _slave_points(1.34, noise=0.0)
    cs = master.contact(LAW, x, X, 1)
    basis = np.stack([cs.a1, cs.a2, cs.normal], axis=-2)
    np.testing.assert_allclose(basis @ basis.swapaxes(-1, -2), np.broadcast_to(np.eye(3), basis.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(basis), 1.0)   # right-handed (Fig. f:cyl)
    np.testing.assert_allclose(cs.gap[..., 0], 0.34, atol=1e-12)
    # t_s = p n + t^gamma a_gamma (Eq. ts)
    recon = cs.pressure[..., None] * cs.normal + cs.t_cov[..., :1] * cs.a1 + cs.t_cov[..., 1:] * cs.a2
    np.testing.assert_allclose(recon, cs.traction)
    # at the reference state the tangential gap is only the interference term (Eq. g2)
    np.testing.assert_allclose(cs.g_cov[..., 0], 0.0, atol=1e-14)
    np.testing.assert_allclose(cs.g_cov[..., 1], -0.34 * cs.xibar0, atol=1e-14)


def test_master_motion_equals_opposite_slave_motion():
    master = RigidCylinder(1.3479, "outside", chirality=(35, 0), reference_gap=0.3466)
    x, X = _slave_points(1.0013, noise=0.0)
    u, a = 0.031, 0.2
    moved = master.moved(u=u, rotation=a)
    c, s = math.cos(-a), math.sin(-a)
    rot = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    x_slave = X @ rot.T - np.array([u, 0, 0])
    np.testing.assert_allclose(moved.project(X, X)["gap"], master.project(x_slave, X)["gap"], atol=1e-12)


def _printed_appendix_c(master, law, x, X):
    """dt_s/dx_s exactly as printed in App. C (Eqs. dtsdxs, Cnn): C_nn, C_na = C_an, C_aa + p M."""
    k = master.project(x, X)
    ev = law.evaluate(k["gap"], 2)
    n, a1, a2, r = k["normal"], k["a1"], k["a2"], k["r"]
    Q = master.Q
    c22 = master.radius / r
    Qc = np.broadcast_to(Q, r.shape + (2, 2)).copy()
    Qc[..., :, 1] *= c22[..., None]
    K = ev.tangent
    a = np.stack([a1, a2], axis=-2)
    Cnn = K[..., 0, 0]
    Cna = np.einsum("...g,...ga->...a", K[..., 0, 1:], Qc)
    Caa = np.einsum("...ga,...gd,...db->...ab", Qc, K[..., 1:, 1:], Qc)
    Caa[..., 1, 1] += ev.traction[..., 0] * master.sign / r
    out = Cnn[..., None, None] * n[..., :, None] * n[..., None, :]
    out += np.einsum("...a,...i,...aj->...ij", Cna, n, a) + np.einsum("...a,...ai,...j->...ij", Cna, a, n)
    out += np.einsum("...ab,...ai,...bj->...ij", Caa, a, a)
    return out, n, a2


def test_printed_appendix_c_misses_the_t2_terms():
    """Our gradient matches finite differences; the printed one is off in the n-a2 coupling."""
    master = RigidCylinder(1.0013, "inside", chirality=(26, 0), reference_gap=0.3466).moved(u=0.05, rotation=0.01)
    x, X = _slave_points(1.3479, noise=0.002)
    _, jac = _fd(master, LAW, x, X)
    printed, n, a2 = _printed_appendix_c(master, LAW, x, X)
    ours = master.contact(LAW, x, X, 2).tangent
    ref = np.einsum("...i,...ij,...j->...", n, jac, a2)
    scale = np.abs(ref).max()
    err_ours = np.abs(np.einsum("...i,...ij,...j->...", n, ours, a2) - ref).max() / scale
    err_printed = np.abs(np.einsum("...i,...ij,...j->...", n, printed, a2) - ref).max() / scale
    assert err_ours < 1e-6
    assert err_printed > 1e-3


def _rigid_energy_density(pair_radii, slave, theta_outer_master, u, phi, psi):
    """Psi_c R_s at physical angles psi (outer-fixed frame) for rigid tubes."""
    R_in, R_out = pair_radii
    G = R_out - R_in
    if slave == "outer":
        master = RigidCylinder(R_in, "inside", chirality=(21, 9), reference_gap=G).moved(u=u, rotation=phi)
        Rs, ang = R_out, psi
    else:
        master = RigidCylinder(R_out, "outside", chiral_angle=theta_outer_master, reference_gap=G)
        master = master.moved(u=-u, rotation=-phi)
        Rs, ang = R_in, psi - phi      # the same physical point, in the frame of the inner tube
    X = np.stack([np.zeros_like(ang), Rs * np.cos(ang), Rs * np.sin(ang)], axis=-1)
    cs = master.contact(CURVED, X, X, 0, **master.slave_fields(X))
    return cs.energy * Rs


def test_inner_and_outer_slave_model_the_same_chiral_pair():
    """Pointwise equality of Psi_c dA between both descriptions (Sec. 3.2); with the
    same theta in Q for both (the literal Eq. gcc) they model mirror images."""
    from contactlaws.nanotube import PAPER_CASES

    pair = PAPER_CASES[3]
    radii = (pair.inner.radius, pair.outer.radius)
    theta = pair.outer.chiral_angle
    psi = np.linspace(-3.0, 3.0, 301)
    for u, phi in [(0.11, 0.0), (0.37, 0.05)]:
        e_out = _rigid_energy_density(radii, "outer", theta, u, phi, psi)
        e_in = _rigid_energy_density(radii, "inner", theta, u, phi, psi)
        np.testing.assert_allclose(e_in, e_out, rtol=1e-9)
        # the mirror image: an outer master whose lattice is not mirrored when seen from inside
        e_mirror = _rigid_energy_density(radii, "inner", -theta, u, phi, psi)
        assert np.abs(e_mirror - e_out).max() > 1e-3 * np.abs(e_out - e_out.mean()).max()


@pytest.mark.parametrize("kwargs, match", [
    (dict(radius=-1.0, side="inside", chirality=(5, 0)), "radius"),
    (dict(radius=1.0, side="left", chirality=(5, 0)), "side"),
    (dict(radius=1.0, side="inside"), "chirality"),
    (dict(radius=1.0, side="inside", chirality=(5, 0), chiral_angle=0.1), "either"),
    (dict(radius=1.0, side="inside", chirality=(5, 0), axis=(0, 0, 0)), "axis"),
])
def test_bad_master(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RigidCylinder(**kwargs)


def test_point_on_axis_is_an_error():
    m = RigidCylinder(1.0, "inside", chirality=(5, 0))
    with pytest.raises(ValueError, match="axis"):
        m.project(np.array([[1.0, 0, 0]]), np.array([[1.0, 0, 0]]))


def test_the_contact_tangent_has_one_name():
    """``ContactState.tangent`` (dt_s/dx_s) as the law's ``tangent`` (dt/dg); the old ``stiffness`` warns."""
    import warnings

    master = RigidCylinder(radius=1.4, side="outside", chirality=(35, 0), reference_gap=0.35)
    X = np.array([[0.1, 1.05, 0.0]])
    cs = master.contact(cl.get_law("mgs2024", "LJ"), X, X, 2)
    assert cs.tangent.shape == (1, 3, 3)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        assert cs.stiffness is cs.tangent
    assert any(issubclass(x.category, DeprecationWarning) for x in w)
