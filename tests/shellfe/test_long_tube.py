"""Long tubes: the unstable relaxed state and the stabilized Newton solver.

The 80 nm Case 1 tube held at its central ring failed to converge: at u = 0 the interlayer
energy is at a maximum along the axial sliding direction (P = -P_1 sin(4 pi u / l_a)), whose
negative sliding stiffness k = 4 pi P_1 / (l_a L) ~ 6.1 nN/nm^2 beats the axial stiffness of
the tube halves beyond L_c = pi sqrt(EA / k) ~ 56 nm: the reduced tangent is indefinite, the
Newton direction climbs the energy and the line search fails. A Frenkel-Kontorova chain held
at its centre has the same failure mode.
"""
import numpy as np
import pytest
import scipy.sparse as sp

from shellfe.constraints import Constraints
from cntstudies.shell_scene import SceneConfig, run_scene
from shellfe.linalg import _solve_inertia
from shellfe.solve import NewtonOptions, solve_path


class Chain:
    """Frenkel-Kontorova chain held at its centre: springs k, substrate V0 cos(2 pi (u - s) / a)
    (a maximum at u = s, like the tube at u = 0), load s = substrate displacement."""

    def __init__(self, n: int, k: float = 1.0, V0: float = 2.5e-4, a: float = 1.0) -> None:
        self.n_dofs, self.V0, self.w = n, V0, 2 * np.pi / a
        c = Constraints(n).fix([n // 2])
        P, g = c.build()
        self._c = (P, g, c.free())
        D = sp.eye(n - 1, n, 1) - sp.eye(n - 1, n)
        self.L = (k * D.T @ D).tocsr()

    def constraints(self, s):
        return self._c

    def evaluate(self, q, s, order):
        ph = self.w * (q - s)
        E = 0.5 * q @ (self.L @ q) + self.V0 * np.cos(ph).sum()
        R = self.L @ q - self.V0 * self.w * np.sin(ph) if order >= 1 else None
        K = (self.L - sp.diags(self.V0 * self.w ** 2 * np.cos(ph))).tocsr() if order >= 2 else None
        return E, R, K


def test_inertia_counts_negative_eigenvalues():
    n = 60
    A = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tocsc()
    lam = 2 - 2 * np.cos(np.arange(1, n + 1) * np.pi / (n + 1))
    for sigma in (0.0, 0.05, 1.3, 3.0):
        b = np.linspace(1, 2, n)
        x, n_neg = _solve_inertia(A - sigma * sp.eye(n), b)
        assert np.allclose((A - sigma * sp.eye(n)) @ x, b)
        if sigma < 2:
            assert n_neg == int((lam < sigma).sum())
        else:        # strongly indefinite: diagonal pivoting may be inaccurate, then unknown
            assert n_neg in (-1, int((lam < sigma).sum()))


def test_short_chain_unchanged_by_stabilization():
    """Stable problems: no shift, the same iterates (quadratic convergence kept)."""
    a = solve_path(Chain(11), [0.02, 0.1], options=NewtonOptions(stabilize=False))
    b = solve_path(Chain(11), [0.02, 0.1], options=NewtonOptions(stabilize=True))
    assert a.converged and b.converged
    assert [s.residuals for s in a.steps] == [s.residuals for s in b.steps]
    assert all(s.shifts == [] and s.negative_pivots == 0 for s in b.steps)


def test_long_chain_plain_newton_fails_stabilized_descends_to_stable_state():
    loads = [0.02, 0.04, 0.1]
    plain = solve_path(Chain(101), loads, options=NewtonOptions(stabilize=False, max_cuts=3))
    assert not plain.converged and "line search failed" in plain.failure.message
    assert plain.failure.negative_pivots > 0                  # the cause: an indefinite tangent
    res = solve_path(Chain(101), loads, options=NewtonOptions(stabilize=True, max_cuts=3))
    assert res.converged and len(res.states) == 3
    assert res.steps[0].shifts and res.steps[0].factorizations > res.steps[0].iterations
    assert all(s.negative_pivots == 0 for s in res.steps)    # stable end states
    assert not res.steps[-1].shifts                           # Newton again once stable
    ch = Chain(101)
    E, R, _ = ch.evaluate(res.q, 0.1, 1)
    P, g, free = ch.constraints(0.1)
    assert np.linalg.norm(R[free]) < 1e-8
    assert E < ch.evaluate(np.zeros(101), 0.1, 0)[0]          # below the unstable straight chain


def _long_tube(stabilize: bool, steps: int, **newton) -> SceneConfig:
    # 80.47 nm (8 x the paper length), coarse: quadratic, 41 x 32 elements (4128 dofs)
    return SceneConfig(length=80.4672, mesh=dict(degree=2, n_axial=41, n_circ=32),
                       loading=dict(n_steps=steps, max=0.4191 * steps / 24),
                       newton=dict(stabilize=stabilize, **newton), progress=False)


@pytest.mark.slow
def test_long_tube_relaxed_state_is_unstable_for_plain_newton():
    ds = run_scene(_long_tube(False, 1, max_cuts=0))
    assert ds.attrs["relaxation_negative_pivots"] > 0          # relaxed at the energy maximum (a saddle)
    assert ds.attrs["converged"] == 0 and "line search failed" in ds.attrs["failure"]


@pytest.mark.slow
def test_long_tube_converges_to_stable_states():
    ds = run_scene(_long_tube(True, 2))
    assert ds.attrs["converged"] == 1
    assert ds.attrs["relaxation_negative_pivots"] == 0
    P = ds["pullout_force"].values
    assert np.all(np.isfinite(P)) and len(P) == 3
    assert np.all(ds["negative_pivots"].values[1:] == 0)
    assert np.allclose(P, ds["pullout_force_reaction"].values, atol=1e-6 * max(1.0, abs(P).max()))
    assert P[1] < 0 and P[2] < P[1]
