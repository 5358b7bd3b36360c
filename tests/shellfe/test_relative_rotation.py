"""Pull-out with the walls free to turn (shellfe.walls.WallsModel's relative_rotation, shellfe.free_rotation): the
turns as dofs, their gradient (the moments) and tangent, and the solved path."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

import contactlaws
from shellfe.embedded import lennard_jones
from shellfe.free_rotation import FreeRotation
from shellfe.materials import get_material
from shellfe.solve import NewtonOptions, solve_path
from shellfe.walls import EmbeddedInteraction, WallsModel, WallSystem

L = 2.4
LJ = lennard_jones(4.556e-4, 0.34, 1.02, 0.7344)


def _lattice(n, m_rows, shift=0.0):
    """A rolled triangular lattice of ``n`` points around and ``m_rows`` along, turned by ``shift`` [rad] (the two
    walls' registry then changes with their turn, and no mirror symmetry keeps its moment at zero)."""
    th, x = np.meshgrid(2 * np.pi * np.arange(n) / n + shift, L * np.arange(m_rows) / m_rows)
    th = th + np.pi / n * (np.arange(m_rows) % 2)[:, None]
    return np.stack([x.ravel() - L / 2, th.ravel() % (2 * np.pi)], 1)


def _model(**kw):
    mesh = SimpleNamespace(degree=3, n_axial=4, n_circ=10, same_element_size=False, n_gauss=4)
    emb = EmbeddedInteraction([_lattice(15, 10), _lattice(20, 10, shift=0.05)], LJ, L)
    return WallsModel(radii=[0.66, 1.0], lengths=[L] * 2, periodic=True, mesh=mesh,
                      materials=[get_material("graphene", "AIREBO")] * 2, law=contactlaws.get_law("mgs2024"),
                      master_surface=lambda *a: None, embedded=emb, **kw)


def _free():
    system = WallSystem(_model(relative_rotation="free"))
    system.scale = 1.0
    return FreeRotation(system)


def test_the_turns_are_dofs_with_the_moments_as_their_gradient():
    problem = _free()
    n = problem.system.n_dofs
    assert problem.n_dofs == n + 1                              # the inner wall's turn; the outer one is the gauge
    P, g, free = problem.constraints(0.0)
    assert P.shape[0] == n + 1 and free[-1] == n and P[n, P.shape[1] - 1] == 1.0
    rng = np.random.default_rng(4)
    q = np.r_[1e-3 * rng.standard_normal(n), 0.013]
    s = 0.05
    E, grad, K = problem.evaluate(q, s, 2)
    for d in (np.r_[np.zeros(n), 1.0], np.r_[rng.standard_normal(n), 0.3]):
        h = 1e-6
        Ep, gp, _ = problem.evaluate(q + h * d, s, 1)
        Em, gm, _ = problem.evaluate(q - h * d, s, 1)
        assert (Ep - Em) / (2 * h) == pytest.approx(grad @ d, rel=1e-6, abs=1e-12)     # the moment is dE/dturn
        assert np.allclose(K @ d, (gp - gm) / (2 * h), rtol=1e-3, atol=1e-3 * np.abs(K @ d).max())
    assert grad[-1] != 0.0                                       # the registry turns the walls


def test_a_free_path_leaves_no_moment_and_no_more_energy_than_a_held_one():
    loads = [0.0, 0.03, 0.06]
    opt = NewtonOptions(rtol=1e-9)
    held = WallSystem(_model())
    held.scale = 1.0
    ref = solve_path(held, loads, options=opt)
    problem = _free()
    res = solve_path(problem, loads, q0=np.zeros(problem.n_dofs), options=opt)
    assert res.converged and ref.converged
    for s, q, q_held in zip(loads, res.states, ref.states):
        E, grad, _ = problem.evaluate(q, s, 1)
        assert abs(grad[-1]) < 1e-7                               # the inner wall's moment vanishes
        assert E <= held.evaluate(q_held, s, 0)[0] + 1e-12        # turning can only lower the energy
    turns = [problem.split(q)[1][0] for q in res.states]
    assert max(abs(t) for t in turns) > 1e-4                      # and it did turn
    moment = held.evaluate(ref.states[1], loads[1], 1, details=True)[3]["frame_forces"][0, 1]
    assert abs(moment) > 1e3 * 1e-7                               # where the held walls feel a moment


def test_a_free_rotation_is_refused_where_it_means_nothing():
    with pytest.raises(ValueError, match="twisting prescribes"):
        _model(relative_rotation="free", loading="twist")
    with pytest.raises(ValueError, match="'held' or 'free'"):
        _model(relative_rotation="loose")
    with pytest.raises(ValueError, match="one finite angle"):
        WallSystem(_model()).turn([0.0, math.nan])


def test_a_full_border_column_is_eliminated_by_its_schur_complement():
    """shellfe.linalg._factor_bordered: a sparse symmetric indefinite matrix with two full border columns (as the
    free turns add) is solved exactly and its negative eigenvalues counted, as a dense factorization does."""
    import scipy.sparse as sps

    from shellfe.linalg import _factor_bordered

    rng = np.random.default_rng(7)
    n = 300
    S = sps.random(n, n, density=0.01, random_state=rng)
    S = S + S.T + sps.diags(np.r_[-np.ones(3), np.ones(n - 3)] * 8.0)               # three negative modes
    C = rng.standard_normal((n, 2))
    A = sps.bmat([[S, C], [C.T, np.diag([-1.0, 50.0])]], format="csc")
    solve, n_neg = _factor_bordered(A)
    b = rng.standard_normal(n + 2)
    Ad = A.toarray()
    assert np.allclose(Ad @ solve(b), b, atol=1e-8 * np.abs(b).max())
    assert n_neg == int((np.linalg.eigvalsh(Ad) < 0).sum())
    B = rng.standard_normal((n + 2, 3))
    assert np.allclose(Ad @ solve(B), B, atol=1e-8 * np.abs(B).max())                # several right-hand sides
