"""Finite-difference and invariance checks of the KL kernel and the assembled model."""
import numpy as np
import pytest

from shellfe.assemble import ShellModel
from shellfe.bspline import BSplineBasis1D
from shellfe.geometry import Cylinder, Plane, Sphere
from shellfe.kernel import reference_measures, shell_energy
from shellfe.materials import IsotropicKL, get_material
from shellfe.materials import SheetMaterial as Graphene
from shellfe.space import ShellSpace

rng = np.random.default_rng(0)


def _random_Y(m):
    Y = rng.normal(size=(m, 18))
    Y[:, 3:6] += [1.0, 0, 0]
    Y[:, 6:9] += [0, 1.0, 0]
    return Y


def test_kernel_gradient_and_hessian_fd():
    m = 5
    Yr = _random_Y(m)
    Aref, Ginv, Bref = reference_measures(Yr)
    Cm, Cb = Graphene(lam=48.27, mu=131.42, c_b=0.354, nu_b=0.2).voigt(Ginv)
    Y = Yr + 0.2 * rng.normal(size=Yr.shape)
    W, G, D = shell_energy(Y, Aref, Bref, Cm, Cb)
    h = 1e-6
    Gfd = np.zeros_like(G)
    Dfd = np.zeros_like(D)
    for i in range(18):
        dY = np.zeros(18)
        dY[i] = h
        Wp, Gp, _ = shell_energy(Y + dY, Aref, Bref, Cm, Cb)
        Wm, Gm, _ = shell_energy(Y - dY, Aref, Bref, Cm, Cb)
        Gfd[:, i] = (Wp - Wm) / (2 * h)
        Dfd[:, :, i] = (Gp - Gm) / (2 * h)
    assert np.abs(Gfd - G).max() <= 1e-6 * np.abs(G).max()
    assert np.abs(Dfd - D).max() <= 1e-6 * np.abs(D).max()
    assert np.allclose(D, D.transpose(0, 2, 1))


def _model(surface, kinds=("open", "open"), p=(2, 2), ne=(3, 4), box=((0, 1), (0, 1)), mat=None):
    b1 = BSplineBasis1D(p[0], ne[0], *box[0], kinds[0])
    b2 = BSplineBasis1D(p[1], ne[1], *box[1], kinds[1])
    return ShellModel(ShellSpace(b1, b2, surface), mat or get_material("graphene", "REBO+LJ"))


@pytest.mark.parametrize("case", ["plane", "cyl-periodic-p3", "cyl-cart", "sphere"])
def test_assembled_residual_and_tangent_fd(case):
    if case == "plane":
        mdl = _model(Plane())
    elif case == "cyl-periodic-p3":
        mdl = _model(Cylinder(1.0), ("open", "periodic"), (3, 3), (2, 5), ((0, 2), (0, 2 * np.pi)))
    elif case == "cyl-cart":
        mdl = _model(Cylinder(1.3, frame="cartesian"), ("open", "periodic"), (2, 3), (3, 6), ((0, 2), (0, 2 * np.pi)))
    else:
        mdl = _model(Sphere(2.0), ("open", "periodic"), (3, 2), (2, 5), ((0.4, 1.5), (0, 2 * np.pi)))
    q = 0.05 * rng.normal(size=mdl.n_dofs)
    E, f, K = mdl.evaluate(q)
    d = rng.normal(size=mdl.n_dofs)
    h = 1e-6
    Ep, fp, _ = mdl.evaluate(q + h * d, order=1)
    Em, fm, _ = mdl.evaluate(q - h * d, order=1)
    assert abs((Ep - Em) / (2 * h) - f @ d) <= 1e-6 * abs(f @ d)
    Kd = K @ d
    assert np.abs((fp - fm) / (2 * h) - Kd).max() <= 1e-6 * np.abs(Kd).max()
    assert abs(K - K.T).max() <= 1e-10 * abs(K).max()


def test_rigid_translation_and_expansion_exact():
    mdl = _model(Cylinder(1.0), ("open", "periodic"), (2, 3), (3, 8), ((0, 3), (0, 2 * np.pi)))
    q = np.zeros(mdl.n_dofs)
    E0, f0, _ = mdl.evaluate(q, order=1)
    assert abs(E0) < 1e-14 and np.abs(f0).max() < 1e-12
    # rigid rotation about the axis by phi: constant frame components (R(cos phi - 1), R sin phi)
    phi = 0.7
    q[1::3] = np.cos(phi) - 1.0
    q[2::3] = np.sin(phi)
    q[0::3] = 0.3                       # plus an axial translation
    E, f, _ = mdl.evaluate(q, order=1)
    assert abs(E) < 1e-12 and np.abs(f).max() < 1e-10


def test_rigid_motion_plate_cartesian():
    mdl = _model(Plane(), p=(3, 2), ne=(3, 3))
    # nodes' Greville points reproduce linear fields exactly: rigid rotation of a plane
    b1, b2 = mdl.space.basis1, mdl.space.basis2
    g1, g2 = np.meshgrid(b1.greville(), b2.greville(), indexing="xy")
    X = np.stack([g1.ravel(), g2.ravel(), 0 * g1.ravel()], -1)
    a = np.array([0.3, -0.5, 0.8])
    th = 1.1
    k = a / np.linalg.norm(a)
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    Q = np.eye(3) + np.sin(th) * Kx + (1 - np.cos(th)) * Kx @ Kx
    u = X @ Q.T - X + [0.1, 0.2, 0.3]
    E, f, _ = mdl.evaluate(u.ravel(), order=1)
    assert abs(E) < 1e-12 and np.abs(f).max() < 1e-10


def test_uniform_stretch_energy_matches_svk():
    mat = Graphene(lam=48.27, mu=131.42, c_b=0.354)
    mdl = _model(Plane(), mat=mat, box=((0, 2), (0, 1)))
    s = 0.01                                      # u = s X1 (exact: linear)
    g1, g2 = np.meshgrid(mdl.space.basis1.greville(), mdl.space.basis2.greville(), indexing="xy")
    q = np.zeros((g1.size, 3))
    q[:, 0] = s * g1.ravel()
    E, _, _ = mdl.evaluate(q.ravel(), order=0)
    E11 = 0.5 * ((1 + s) ** 2 - 1)
    assert E == pytest.approx(2.0 * (0.5 * mat.lam * E11 ** 2 + mat.mu * E11 ** 2), rel=1e-12)


@pytest.mark.parametrize("R", [1.0, 1.7])          # R != 1: A_11 != A_22, so a swapped metric shows up
def test_cylinder_bending_energy_matches_cb(R):
    mat = get_material("graphene", "DFT")
    mdl = _model(Cylinder(R), ("open", "periodic"), (2, 2), (2, 6), ((0, 1), (0, 2 * np.pi)), mat)
    # flattening test: curvature change from the reference only; check energy of a uniform expansion
    dR = 0.01
    q = np.zeros((mdl.space.n_nodes, 3))
    q[:, 1] = dR
    E, _, _ = mdl.evaluate(q.ravel(), order=0)
    r = R + dR
    # exact: circumferential E22 = (r^2 - R^2)/2 (covariant), physical strain e = (r^2/R^2 - 1)/2
    e = 0.5 * (r ** 2 / R ** 2 - 1)
    Wm = 0.5 * (mat.lam + 2 * mat.mu) * e ** 2
    Kphys = (r - R) / R ** 2                      # K_22 = b_22 - B_22 = r - R, physical / R^2
    Wb = 0.5 * mat.c_b * Kphys ** 2
    assert E == pytest.approx((Wm + Wb) * 2 * np.pi * R * 1.0, rel=1e-10)


def test_stretched_and_expanded_cylinder_energy_is_exact():
    """Axial stretch s and radial expansion dR of a cylinder of radius R != 1 (A_11 = 1, A_22 = R^2), both
    exact in the space: the membrane couples both directions through lam, so a wrong metric inverse in
    either direction changes the energy (a mutant that swaps A_11 and A_22 survived the tests before)."""
    mat = get_material("graphene", "REBO+LJ")
    R, L, s, dR = 1.7, 1.3, 0.02, 0.015
    mdl = _model(Cylinder(R), ("open", "periodic"), (2, 3), (2, 7), ((0, L), (0, 2 * np.pi)), mat)
    q = np.zeros((mdl.space.n_nodes, 3))
    g1 = np.tile(mdl.space.basis1.greville(), mdl.space.basis2.n_functions)
    q[:, 0] = s * g1
    q[:, 1] = dR
    E, _, _ = mdl.evaluate(q.ravel(), order=0)
    r = R + dR
    e11 = 0.5 * ((1 + s) ** 2 - 1)                    # physical Green-Lagrange strains
    e22 = 0.5 * (r ** 2 / R ** 2 - 1)
    Wm = 0.5 * mat.lam * (e11 + e22) ** 2 + mat.mu * (e11 ** 2 + e22 ** 2)
    Wb = 0.5 * mat.c_b * ((r - R) / R ** 2) ** 2     # K_22 / A_22; K_11 = K_12 = 0
    assert E == pytest.approx((Wm + Wb) * 2 * np.pi * R * L, rel=1e-10)


def test_material_validation():
    with pytest.raises(Exception, match="lam"):
        Graphene(lam=-1, mu=1, c_b=1)
    with pytest.raises(KeyError, match="REBO"):
        get_material("graphene", "nope")
    m = get_material("graphene", "REBO+LJ")
    assert m.young_2d == pytest.approx(304.89, rel=5e-3) and m.poisson == pytest.approx(0.16, abs=0.005)
    d = get_material("graphene", "DFT")
    assert d.young_2d == pytest.approx(340.46, rel=5e-3) and d.poisson == pytest.approx(0.19, abs=0.005)
    iso = IsotropicKL(E=1.0, nu=0.3, thickness=0.1)
    lam, mu = iso.membrane_lame()
    assert lam + 2 * mu == pytest.approx(0.1 / (1 - 0.09))


def test_reference_radius_is_exact_and_expansion_stays_exact():
    """The gap-critical radius: exact at every quadrature point, also after a uniform expansion."""
    R = 1.0012684069755164
    mdl = _model(Cylinder(R), ("open", "periodic"), (3, 3), (3, 17), ((-2, 2), (0, 2 * np.pi)))
    x0 = mdl.positions(np.zeros(mdl.n_dofs))
    assert np.abs(np.linalg.norm(x0[:, 1:], axis=1) - R).max() < 1e-15
    q = np.zeros((mdl.space.n_nodes, 3))
    q[:, 1] = 0.0023
    x = mdl.positions(q.ravel())
    assert np.abs(np.linalg.norm(x[:, 1:], axis=1) - (R + 0.0023)).max() < 1e-14


def test_twisted_cylinder_energy_is_the_linear_torsion_energy():
    """Pure twist u = gamma theta1 R e_theta (exact in the cylindrical frame: linear in theta1, constant in
    theta2): physical shear strain gamma R / 2 and twist curvature gamma, so per reference area
    W = mu (gamma R)^2 / 2 + c_b (1 - nu_b) gamma^2 to O(gamma^4) (membrane mu E:E with E_12 = gamma R / 2,
    bending mu_b K:K with mu_b = c_b (1 - nu_b) / 2 and K_12 = gamma)."""
    mat = get_material("graphene", "REBO+LJ").model_copy(update={"nu_b": 0.3})
    R, L, gamma = 1.7, 1.3, 2e-5
    mdl = _model(Cylinder(R), ("open", "periodic"), (2, 3), (3, 6), ((-L / 2, L / 2), (0, 2 * np.pi)), mat)
    q = np.zeros((mdl.space.n_nodes, 3))
    q[:, 2] = gamma * R * np.tile(mdl.space.basis1.greville(), mdl.space.basis2.n_functions)
    E, _, _ = mdl.evaluate(q.ravel(), order=0)
    W = 0.5 * mat.mu * (gamma * R) ** 2 + mat.c_b * (1 - mat.nu_b) * gamma ** 2
    assert E == pytest.approx(W * 2 * np.pi * R * L, rel=1e-6)
    # the bending part is resolved: without it the energy would be 0.3 % lower
    assert abs(E / (0.5 * mat.mu * (gamma * R) ** 2 * 2 * np.pi * R * L) - 1) > 1e-3


def _fit(mdl, field):
    """Least-squares nodal values of a Cartesian displacement field u(theta) (n,3) at the quadrature points."""
    t = mdl.space.points.reshape(-1, 2)
    dofs, M = mdl.space.point_operator(t)
    A = np.zeros((3 * len(t), mdl.n_dofs))
    rows = np.repeat(np.arange(3 * len(t)).reshape(-1, 3, 1), dofs.shape[1], axis=2)
    np.add.at(A, (rows.ravel(), np.broadcast_to(dofs[:, None, :], M.shape).ravel()), M.ravel())
    return np.linalg.lstsq(A, field(t).ravel(), rcond=None)[0]


def test_ovalization_is_pure_bending_with_its_known_energy_in_both_frames():
    """Inextensional ovalization u_r = a cos 2 theta, u_theta = -(a/2) sin 2 theta (no membrane strain to first
    order) changes the curvature by 3 a cos 2 theta / R^2: per length ``9 pi c_b a^2 / (2 R^3)``. The same
    field fitted in the cylindrical and in the Cartesian displacement frame converges to that energy, so
    both frames' kinematics (the frame derivatives of the first, none in the second) agree."""
    mat = get_material("graphene", "REBO+LJ")
    R, L, a = 1.1, 0.8, 1e-4

    def field(t):
        th = t[:, 1]
        ur, ut = a * np.cos(2 * th), -0.5 * a * np.sin(2 * th)
        return np.stack([0 * th, ur * np.cos(th) - ut * np.sin(th), ur * np.sin(th) + ut * np.cos(th)], -1)

    exact = 4.5 * np.pi * mat.c_b * a ** 2 / R ** 3 * L
    errs = {}
    for frame in ("cylindrical", "cartesian"):
        errs[frame] = []
        for nc in (8, 16, 32):
            mdl = _model(Cylinder(R, frame), ("open", "periodic"), (2, 3), (1, nc), ((0, L), (0, 2 * np.pi)), mat)
            E, _, _ = mdl.evaluate(_fit(mdl, field), order=0)
            errs[frame].append(E / exact - 1)
    for frame, e in errs.items():
        assert abs(e[2]) < 2e-4, (frame, e)                    # the known energy, within the fit error
        assert abs(e[2]) < abs(e[1]) / 8 < abs(e[0]) / 64, (frame, e)     # converging (cubic: like h^4)


def test_a_dead_load_term_equals_the_consistent_nodal_load():
    """GravityLoad as an energy term psi = -b.(x - X): its residual is minus the consistent nodal load of
    problem.body_load, its energy -f.q (linear in q), its tangent zero."""
    from shellfe.assemble import GravityLoad
    from shellfe.problem import body_load

    b = np.array([0.3, -90.0, 2.0])
    mdl = _model(Cylinder(1.3), ("open", "periodic"), (2, 3), (3, 6), ((0, 2.0), (0, 2 * np.pi)))
    plain = _model(Cylinder(1.3), ("open", "periodic"), (2, 3), (3, 6), ((0, 2.0), (0, 2 * np.pi)))
    mdl.terms.append(GravityLoad(b))
    q = 1e-2 * np.random.default_rng(2).standard_normal(mdl.n_dofs)
    f_ext = body_load(plain, b)
    E1, g1, K1 = mdl.evaluate(q, 2)
    E0, g0, K0 = plain.evaluate(q, 2)
    assert E1 - E0 == pytest.approx(-f_ext @ q, rel=1e-10)
    assert np.abs((g1 - g0) + f_ext).max() <= 1e-10 * np.abs(f_ext).max()
    dK = (K1 - K0)
    dK = dK.toarray() if hasattr(dK, "toarray") else dK
    assert np.abs(dK).max() <= 1e-12 * np.abs(K0.toarray() if hasattr(K0, "toarray") else K0).max()
