"""Contact with a rigid cylinder: FD-verified force and stiffness, master forces, Newton rate."""
import numpy as np
import pytest

import contactlaws
from contactlaws.kinematics import RigidCylinder
from shellfe.assemble import ShellModel
from shellfe.bspline import BSplineBasis1D
from shellfe.constraints import Constraints
from shellfe.contact import CylinderContact
from shellfe.geometry import Cylinder
from shellfe.materials import get_material
from shellfe.problem import ShellProblem
from shellfe.solve import NewtonOptions, solve_path
from shellfe.space import ShellSpace

rng = np.random.default_rng(1)


def tube_model(slave="inner", ne=(4, 16), p=(3, 3), L=2.0, law_variants=("curvature",)):
    Ri, Ro = 1.0013, 1.3479
    Rs, Rm = (Ri, 1.3466) if slave == "inner" else (Ro, 1.0036)
    side = "outside" if slave == "inner" else "inside"
    b1 = BSplineBasis1D(p[0], ne[0], -L / 2, L / 2)
    b2 = BSplineBasis1D(p[1], ne[1], 0, 2 * np.pi, "periodic")
    space = ShellSpace(b1, b2, Cylinder(Rs))
    law = contactlaws.get_law("mgs2024", parameters="LJ", variants=law_variants)
    master = RigidCylinder(radius=Rm, side=side, chirality=(35, 0) if slave == "inner" else (26, 0),
                           reference_gap=Ro - Ri)
    model = ShellModel(space, get_material("graphene", "REBO+LJ"))
    term = CylinderContact(master, law, model.Yref[:, :3])
    model.terms.append(term)
    return model, term


@pytest.mark.parametrize("slave", ["inner", "outer"])
def test_contact_residual_and_tangent_fd(slave):
    model, term = tube_model(slave)
    term.master = term.master.moved(u=0.05, rotation=0.02)
    q = 0.004 * rng.normal(size=model.n_dofs)
    E, f, K = model.evaluate(q, shell=False)
    d = rng.normal(size=model.n_dofs)
    h = 1e-6
    Ep, fp, _ = model.evaluate(q + h * d, order=1, shell=False)
    Em, fm, _ = model.evaluate(q - h * d, order=1, shell=False)
    assert abs((Ep - Em) / (2 * h) - f @ d) <= 1e-6 * abs(f @ d)
    Kd = K @ d
    assert np.abs((fp - fm) / (2 * h) - Kd).max() <= 1e-5 * np.abs(Kd).max()
    assert abs(K - K.T).max() <= 1e-8 * abs(K).max()


def test_master_generalized_forces_fd():
    model, term = tube_model("inner")
    q = 0.003 * rng.normal(size=model.n_dofs)
    x = model.positions(q)
    m0 = term.master
    out = term.master_generalized_forces(x, model.w)
    h = 1e-6
    E = lambda m: float(model.w @ m.contact(term.law, x, term.X, order=0, **term.fields).energy)
    du = (E(m0.moved(u=h)) - E(m0.moved(u=-h))) / (2 * h)
    da = (E(m0.moved(rotation=h)) - E(m0.moved(rotation=-h))) / (2 * h)
    assert out["dPi_du_m"] == pytest.approx(du, rel=1e-6, abs=1e-9)
    assert out["dPi_dalpha"] == pytest.approx(da, rel=1e-6, abs=1e-9)


def test_relaxation_newton_quadratic():
    """Relax a short inner tube in a rigid outer master: Newton converges quadratically."""
    model, term = tube_model("inner", ne=(4, 24))
    sp_ = model.space
    c = Constraints(model.n_dofs)
    mid = sp_.node_index((sp_.basis1.n_functions - 1) // 2, np.arange(sp_.basis2.n_functions))
    c.fix(sp_.dofs(mid, 0))
    th = sp_.dofs(mid, 2)
    c.tie(int(th[0]), th[1:], -np.ones(th.size - 1))
    x0 = model.positions(np.zeros(model.n_dofs))
    F0 = np.linalg.norm(model.evaluate(np.zeros(model.n_dofs), order=1, shell=False)[1])
    prob = ShellProblem(model, c, force_scale=F0)
    res = solve_path(prob, [1.0], options=NewtonOptions(rtol=1e-10))
    assert res.converged, res.failure
    r = np.array(res.steps[0].residuals)
    assert r[-1] <= 1e-10 * max(r[0], F0)
    # last contractions quadratic: r_{k+1} / r_k^2 bounded while r_k decreases by orders of magnitude
    k = int(np.flatnonzero(r < 1e-2 * r[0])[0])
    assert r[k + 1] <= 10 * r[k] ** 2 / r[0] or r[k + 1] <= 1e-10 * max(r[0], F0)
    # the radius grows in attraction (Case 1: 1.0013 -> 1.0036 in the paper's relaxation)
    x = model.positions(res.q)
    rr = np.linalg.norm(x[:, 1:], axis=1)
    assert np.average(rr, weights=model.w) > 1.0013
    del x0
