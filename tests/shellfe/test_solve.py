"""Newton-Raphson: quadratic convergence, load stepping, step cutting, honest failure reports."""
import numpy as np
import pytest

from shellfe.assemble import ShellModel
from shellfe.bspline import BSplineBasis1D
from shellfe.constraints import Constraints
from shellfe.geometry import Plane
from shellfe.materials import IsotropicKL
from shellfe.problem import ShellProblem, point_load
from shellfe.solve import NewtonOptions, solve_path
from shellfe.space import ShellSpace


def cantilever(load=1.0, ne=(8, 2)):
    """Plate strip 10 x 1 clamped at X1 = 0 (two control-point rows), tip load in -e3."""
    b1, b2 = BSplineBasis1D(2, ne[0], 0, 10), BSplineBasis1D(2, ne[1], 0, 1)
    space = ShellSpace(b1, b2, Plane())
    model = ShellModel(space, IsotropicKL(E=1.2e6, nu=0.0, thickness=0.1))
    c = Constraints(space.n_dofs)
    nodes = space.node_index(np.array([0, 1])[:, None], np.arange(b2.n_functions)[None, :]).ravel()
    for k in range(3):
        c.fix(space.dofs(nodes, k))
    t = np.array([[10.0, 0.0], [10.0, 1.0]])
    f = point_load(model, t, np.array([[0, 0, -load / 2], [0, 0, -load / 2]]))
    return ShellProblem(model, c, f), space


def test_linear_limit_matches_beam_theory():
    prob, space = cantilever(1e-6)
    q = prob.linear_solution()
    w = -space.displacement_at(q, [[10.0, 0.5]])[0, 2]
    EI = 1.2e6 * 0.1 ** 3 / 12
    assert w == pytest.approx(1e-6 * 10 ** 3 / (3 * EI), rel=0.01)


def test_newton_quadratic_and_large_deflection():
    prob, space = cantilever(4.0, (16, 1))          # P L^2 / EI = 4: large rotation
    res = solve_path(prob, np.linspace(0.1, 1, 10))
    assert res.converged and len(res.states) == 10
    r = np.array(res.steps[-1].residuals)
    # quadratic convergence at the end of the last step: the observed order log(r3/r2) / log(r2/r1) of the
    # last three residuals is 2 (1 for a linearly converging iteration)
    assert len(r) >= 3
    order = np.log(r[-1] / r[-2]) / np.log(r[-2] / r[-3])
    assert order > 1.8
    assert all(st.reused == 0 for st in res.steps[-3:])    # a strongly nonlinear path: fresh tangents
    u = -space.displacement_at(res.q, [[10.0, 0.5]])[0]
    # elastica (Mattiasson 1981) for P L^2/EI = 4: tip deflection 0.66996 L, shortening 0.32894 L
    assert u[2] / 10.0 == pytest.approx(0.670, abs=0.01)
    assert u[0] / 10.0 == pytest.approx(0.329, abs=0.01)


class _Fragile:
    """Wraps a problem and raises (like a GapError) when a step is too large."""

    def __init__(self, prob, limit):
        self.p, self.limit, self.last = prob, limit, 0.0
        self.n_dofs = prob.n_dofs

    def constraints(self, s):
        return self.p.constraints(s)

    def evaluate(self, q, s, order):
        if np.abs(q).max() > self.limit:
            raise ValueError("gap out of range")
        return self.p.evaluate(q, s, order)


class _StiffeningSpring:
    """One dof, E = cosh(q) - 1 - s q [any units]: R = sinh(q) - s, exact solution q = asinh(s). Evaluation
    beyond |q| > 3.5 raises (like a GapError), so a large load increment fails and must be cut."""

    n_dofs = 1

    def constraints(self, s):
        import scipy.sparse as sp

        return sp.identity(1, format="csr"), np.zeros(1), np.arange(1)

    def evaluate(self, q, s, order):
        import scipy.sparse as sp

        if abs(q[0]) > 3.5:
            raise ValueError("gap out of range")
        E = float(np.cosh(q[0]) - 1 - s * q[0])
        R = np.array([np.sinh(q[0]) - s]) if order >= 1 else None
        K = sp.csr_matrix([[np.cosh(q[0])]]) if order >= 2 else None
        return E, R, K


def test_step_cutting_recovers_a_failing_increment_and_reaches_the_exact_state():
    opt = NewtonOptions(max_iter=4, predictor=False)
    res = solve_path(_StiffeningSpring(), [10.0], options=opt)
    assert res.converged
    assert "cut" in res.steps[-1].message                     # the full increment failed and was cut
    assert res.q[0] == pytest.approx(np.arcsinh(10.0), abs=1e-10)
    # without cuts the same increment fails, and nothing false is kept
    bad = solve_path(_StiffeningSpring(), [10.0], options=NewtonOptions(max_iter=4, predictor=False, max_cuts=0))
    assert not bad.converged and bad.failure is not None and len(bad.states) == 0 and bad.failure.message
    with pytest.raises(RuntimeError):
        bad.q


def test_failure_report_keeps_only_converged_steps():
    prob, space = cantilever(4.0)
    res2 = solve_path(_Fragile(prob, 1e-3), [0.5, 1.0], options=NewtonOptions(max_iter=5, max_cuts=3))
    assert not res2.converged and res2.failure is not None and len(res2.states) == 0
    assert res2.failure.message


def test_options_validation():
    with pytest.raises(ValueError, match="rtol"):
        NewtonOptions(rtol=-1)


def test_a_trial_state_off_the_master_wall_shortens_the_step_instead_of_stopping_the_run():
    """A line-search trial whose slave points leave the master (ProjectionError, raised by the pairing) is
    treated like a law's GapError: the step is shortened or the increment cut, and the path converges."""
    from shellfe.wallcontact import ProjectionError

    class _OffTheEnd(_StiffeningSpring):
        def evaluate(self, q, s, order):
            if abs(q[0]) > 2.5:
                raise ProjectionError("slave points project beyond the end of the master wall")
            return super().evaluate(q, s, order)

    res = solve_path(_OffTheEnd(), [4.0], options=NewtonOptions(max_iter=6, predictor=False))
    assert res.converged and res.q[0] == pytest.approx(np.arcsinh(4.0), rel=1e-10)


def test_a_solved_path_as_a_labeled_dataset():
    """PathResult.to_dataset: one entry per converged step along the load coordinate, the Newton diagnostics
    equal to the StepInfo records, residual histories padded with NaN along ``iteration``, units attached."""
    prob, _ = cantilever(2.0, (8, 1))
    loads = np.linspace(0.25, 1.0, 4)
    res = solve_path(prob, loads, options=NewtonOptions(max_iter=12))
    ds = res.to_dataset("s", loads, 12, force_units="N", coord_attrs={"units": "1"})
    assert ds.sizes == {"s": 4, "iteration": 13} and np.allclose(ds["s"], loads)
    assert ds.newton_iterations.values.tolist() == [st.iterations for st in res.steps]
    assert ds.final_residual.values.tolist() == [st.residuals[-1] for st in res.steps]
    first = res.steps[0].residuals
    assert np.allclose(ds.residual_history.values[0, :len(first)], first)
    assert np.isnan(ds.residual_history.values[0, len(first):]).all()
    assert ds.final_residual.attrs["units"] == "N" and ds.time_solve.attrs["units"] == "s"
    assert ds["s"].attrs["units"] == "1" and (ds.negative_pivots.values == 0).all()
