"""The coloured sparse Hessian and its preconditioner (numpy only: a Morse pair field stands in for LAMMPS)."""
import numpy as np
import pytest
import scipy.sparse as sp

from cntatomistic.hessian import Preconditioner, coloured_hessian, colouring, rigid_modes

PERIOD = 8.0                                      # [A]


def _tube(n_ring=12, rings=8, radius=4.0):
    """A ring lattice of ``rings x n_ring`` atoms on a cylinder, periodic along x with PERIOD [A], jittered."""
    rng = np.random.default_rng(3)
    th = 2 * np.pi * np.arange(n_ring) / n_ring
    x = np.array([(PERIOD * k / rings, radius * np.cos(t), radius * np.sin(t)) for k in range(rings) for t in th])
    return x + 0.05 * rng.standard_normal(x.shape)


def _morse(x, reach=2.6, r0=1.8, a=1.5):
    """Forces [eV/A] and the exact Hessian [eV/A^2] of Morse pairs cut off at ``reach`` [A] (minimum image)."""
    n = len(x)
    d = x[:, None, :] - x[None, :, :]
    d[..., 0] -= PERIOD * np.round(d[..., 0] / PERIOD)
    r = np.linalg.norm(d, axis=-1) + np.eye(n)
    on = (r < reach) & ~np.eye(n, dtype=bool)
    e = np.exp(-a * (r - r0))
    dphi = 2 * a * e * (1 - e)                    # phi = (1 - e)^2
    ddphi = 2 * a * a * e * (2 * e - 1)
    u = d / r[..., None]
    f = -(np.where(on, dphi, 0.0)[..., None] * u).sum(axis=1)
    blocks = np.where(on, ddphi - dphi / r, 0.0)[..., None, None] * u[..., :, None] * u[..., None, :] \
        + np.where(on, dphi / r, 0.0)[..., None, None] * np.eye(3)
    H = -blocks.transpose(0, 2, 1, 3).reshape(3 * n, 3 * n)
    H[np.arange(3 * n), np.arange(3 * n)] = 0.0
    for i in range(n):
        H[3 * i:3 * i + 3, 3 * i:3 * i + 3] = -sum(H[3 * i:3 * i + 3, 3 * j:3 * j + 3] for j in range(n) if j != i)
    return f.ravel(), H


def test_a_colouring_keeps_each_colours_atoms_apart_across_the_period():
    x = _tube()
    c = colouring(x, 5.0, PERIOD)
    d = x[:, None, :] - x[None, :, :]
    d[..., 0] -= PERIOD * np.round(d[..., 0] / PERIOD)
    r = np.linalg.norm(d, axis=-1)
    same = (c[:, None] == c[None, :]) & ~np.eye(len(x), dtype=bool)
    assert r[same].min() >= 5.0
    assert c.max() + 1 < len(x) / 2                  # fewer evaluations than atoms
    with pytest.raises(ValueError, match="separation"):
        colouring(x, 0.0)


def test_the_coloured_hessian_is_the_exact_one_where_the_cutoff_spans_the_couplings():
    x = _tube()
    H_exact = _morse(x)[1]
    H, evaluations = coloured_hessian(x, lambda dd: _morse(x + dd.reshape(-1, 3))[0], cutoff=3.0, period=PERIOD,
                                      step=1e-6)
    assert evaluations < 3 * len(x)
    np.testing.assert_allclose(H.toarray(), H_exact, atol=2e-5 * np.abs(H_exact).max())
    short, _ = coloured_hessian(x, lambda dd: _morse(x + dd.reshape(-1, 3))[0], cutoff=1.5, period=PERIOD,
                                step=1e-6)        # couplings cut: no longer the Hessian
    assert np.abs(short.toarray() - H_exact).max() > 1e-2 * np.abs(H_exact).max()


def test_the_preconditioner_inverts_the_shifted_matrix_with_its_rank_one_terms_off_the_rigid_modes():
    rng = np.random.default_rng(0)
    x = _tube(n_ring=6, rings=4)
    n3 = 3 * len(x)
    H = _morse(x)[1]
    g1, g2 = rng.standard_normal(n3), rng.standard_normal(n3)
    modes = rigid_modes(x, rotation=True)
    P = Preconditioner(sp.csr_matrix(H), modes, shift=0.1).with_terms([(50.0, g1), (3.0, g2)])
    v = rng.standard_normal(n3)
    dense = np.linalg.solve(H + 0.1 * np.eye(n3) + 50.0 * np.outer(g1, g1) + 3.0 * np.outer(g2, g2), v)
    np.testing.assert_allclose(P(v), dense - modes @ (modes.T @ dense), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(modes.T @ modes, np.eye(4), atol=1e-12)
    bare = Preconditioner(sp.csr_matrix(H), modes, shift=0.1).with_terms([])
    assert np.abs(bare(v) - P(v)).max() > 1e-3 * np.abs(P(v)).max()
