"""Pair sums between points embedded in shell walls (shellfe.embedded): the pair potential's derivatives, the
term's gradient, tangent and frame forces against central differences, and the periodic minimum image."""
import math

import numpy as np
import pytest

from shellfe.bspline import BSplineBasis1D
from shellfe.embedded import EmbeddedCloud, EmbeddedPairTerm, PairPotential, lennard_jones
from shellfe.geometry import Cylinder
from shellfe.space import ShellSpace

EPS, SIGMA = 4.556e-4, 0.34            # nN nm, nm (AIREBO's carbon LJ)
LJ = lennard_jones(EPS, SIGMA, 3 * SIGMA, 2.16 * SIGMA)


def _wall(R, L, n_axial=4, n_circ=10):
    b1 = BSplineBasis1D(3, n_axial, -L / 2, L / 2, "periodic")
    b2 = BSplineBasis1D(3, n_circ, 0.0, 2 * math.pi, "periodic")
    return ShellSpace(b1, b2, Cylinder(R))


def _cloud(space, L, m, rng):
    t = np.stack([rng.uniform(-L / 2, L / 2, m), rng.uniform(0, 2 * math.pi, m)], 1)
    return EmbeddedCloud(space, t)


def _pair(period=True, seed=0):
    rng = np.random.default_rng(seed)
    L = 2.4
    a, b = _wall(0.6, L), _wall(0.94, L)
    term = EmbeddedPairTerm(_cloud(a, L, 150, rng), _cloud(b, L, 230, rng), LJ, L if period else None)
    return term, a.n_dofs, b.n_dofs, rng


def test_switched_lj_derivatives_and_switch():
    r = np.linspace(0.3, 1.1, 801)
    e, de, d2e = LJ.function(r)
    h = 1e-6
    ep, dep, _ = LJ.function(r + h)
    em, dem, _ = LJ.function(r - h)
    inside = (np.abs(r - 2.16 * SIGMA) > 2 * h) & (np.abs(r - 3 * SIGMA) > 2 * h)
    assert np.allclose(((ep - em) / (2 * h))[inside], de[inside], rtol=1e-6, atol=1e-9)
    assert np.allclose(((dep - dem) / (2 * h))[inside], d2e[inside], rtol=1e-5, atol=1e-8)
    plain = lennard_jones(EPS, SIGMA, 3 * SIGMA)
    below = r < 2.16 * SIGMA
    assert np.allclose(e[below], plain.function(r[below])[0])         # the switch leaves LJ alone below r_on
    assert np.allclose(e[r >= 3 * SIGMA], 0.0) and np.allclose(de[r >= 3 * SIGMA], 0.0)   # and ends smoothly
    at = LJ.function(np.array([3 * SIGMA - 1e-9]))
    assert abs(at[0][0]) < 1e-12 and abs(at[1][0]) < 1e-9


@pytest.mark.parametrize("frames", [((0.0, 0.0), (0.0, 0.0)), ((0.07, 0.3), (-0.02, -0.1))])
def test_gradient_tangent_and_frame_forces_by_central_differences(frames):
    term, na, nb, rng = _pair()
    qa, qb = 5e-3 * rng.standard_normal(na), 5e-3 * rng.standard_normal(nb)
    out = term.evaluate(qa, qb, *frames, order=2)
    assert out["n_pairs"] > 1000
    da, db = rng.standard_normal(na), rng.standard_normal(nb)
    h = 1e-6
    energy = lambda sa, sb, fa=frames[0], fb=frames[1]: term.evaluate(qa + sa * da, qb + sb * db, fa, fb, 0)["energy"]  # noqa: E731
    slope = (energy(h, h) - energy(-h, -h)) / (2 * h)
    assert slope == pytest.approx(out["grad_a"] @ da + out["grad_b"] @ db, rel=1e-6)
    plus = term.evaluate(qa + h * da, qb + h * db, *frames, order=1)
    minus = term.evaluate(qa - h * da, qb - h * db, *frames, order=1)
    fd = np.r_[plus["grad_a"] - minus["grad_a"], plus["grad_b"] - minus["grad_b"]] / (2 * h)
    Kd = out["tangent"] @ np.r_[da, db]
    assert np.linalg.norm(fd - Kd) <= 1e-6 * np.linalg.norm(Kd)
    assert abs(out["tangent"] - out["tangent"].T).max() <= 1e-12 * abs(out["tangent"]).max()
    (ua, aa), (ub, ab) = frames
    for k, (fa_p, fb_p) in enumerate((((ua + h, aa), (ub, ab)), ((ua, aa + h), (ub, ab)))):
        fa_m, fb_m = ((ua - h, aa), (ub, ab)) if k == 0 else ((ua, aa - h), (ub, ab))
        dE = (energy(0, 0, fa_p, fb_p) - energy(0, 0, fa_m, fb_m)) / (2 * h)
        assert dE == pytest.approx(out["frame_a"][k], rel=1e-6, abs=1e-10)
    assert out["frame_a"][0] == pytest.approx(-out["frame_b"][0], abs=1e-12)      # only the relative motion counts
    assert out["frame_a"][1] == pytest.approx(-out["frame_b"][1], abs=1e-12)


def test_periodic_minimum_image_equals_the_sum_over_images():
    term, na, nb, rng = _pair()
    qa, qb = 5e-3 * rng.standard_normal(na), 5e-3 * rng.standard_normal(nb)
    periodic = term.evaluate(qa, qb, (0.03, 0.0), (0.0, 0.0), 0)["energy"]
    L = term.period
    xa = term.a.positions(qa, (0.03, 0.0))
    xb = term.b.positions(qb, (0.0, 0.0))
    e = 0.0
    for image in (-1, 0, 1):
        d = xb[None, :, :] + np.array([image * L, 0, 0]) - xa[:, None, :]
        r = np.linalg.norm(d, axis=-1)
        e += LJ.function(r[r < LJ.cutoff])[0].sum()
    assert periodic == pytest.approx(e, rel=1e-12)


def test_bad_input_is_refused():
    space = _wall(0.6, 2.4)
    with pytest.raises(ValueError, match="cutoff"):
        PairPotential(lambda r: (r, r, r), 0.0)
    with pytest.raises(ValueError, match="switch_on"):
        lennard_jones(EPS, SIGMA, 1.0, 1.2)
    with pytest.raises(ValueError, match="epsilon and sigma"):
        lennard_jones(-1.0, SIGMA, 1.0)
    with pytest.raises(ValueError, match="shape"):
        EmbeddedCloud(space, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="weights"):
        EmbeddedCloud(space, np.zeros((3, 2)), weights=np.ones(2))
    c = EmbeddedCloud(space, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="period"):
        EmbeddedPairTerm(c, c, LJ, period=1.5)


def _normal_potential():
    from shellfe.embedded_normals import NormalPairPotential

    lam, dl = 8.0, 0.25

    def phi(r, pa, pb):
        G = np.exp(-lam * (r - 0.34))
        ta, tb = (r * r - pa * pa) / dl ** 2, (r * r - pb * pb) / dl ** 2
        fa, fb = np.exp(-ta) * (1 + ta), np.exp(-tb) * (1 + tb)
        fa1, fb1 = -np.exp(-ta) * ta, -np.exp(-tb) * tb                  # d f / d t
        fa2, fb2 = np.exp(-ta) * (ta - 1), np.exp(-tb) * (tb - 1)
        tr, k = 2 * r / dl ** 2, 2 / dl ** 2
        sa, sb = -2 * pa / dl ** 2, -2 * pb / dl ** 2
        e = G * (0.3 + fa + fb)
        d = np.stack([G * (-lam * (0.3 + fa + fb) + (fa1 + fb1) * tr), G * fa1 * sa, G * fb1 * sb], -1)
        H = np.zeros((len(r), 3, 3))
        H[:, 0, 0] = G * (lam ** 2 * (0.3 + fa + fb) - 2 * lam * (fa1 + fb1) * tr + (fa2 + fb2) * tr ** 2
                          + (fa1 + fb1) * k)
        H[:, 0, 1] = H[:, 1, 0] = G * (-lam * fa1 * sa + fa2 * tr * sa)
        H[:, 0, 2] = H[:, 2, 0] = G * (-lam * fb1 * sb + fb2 * tr * sb)
        H[:, 1, 1] = G * (fa2 * sa ** 2 - fa1 * k)
        H[:, 2, 2] = G * (fb2 * sb ** 2 - fb1 * k)
        return e, d, H

    return NormalPairPotential(phi, 0.6)


def _three_nearest(cloud, L):
    from scipy.spatial import cKDTree

    y = cloud.X.copy()
    y[:, 0] = np.mod(y[:, 0], L)
    y[:, 1:] += 2.0
    return cKDTree(y, boxsize=[L, 8.0, 8.0]).query(y, k=4)[1][:, 1:]


@pytest.mark.parametrize("frames", [((0.0, 0.0), (0.0, 0.0)), ((0.05, 0.2), (-0.02, -0.1))])
def test_normal_dependent_pairs_by_central_differences(frames):
    """Normals from three neighbours: energy, gradient, tangent and frame forces of a potential of
    (r, n_a . d, n_b . d) against central differences."""
    from shellfe.embedded_normals import NormalPairTerm

    term0, na, nb, rng = _pair(seed=3)
    L = term0.period
    a, b = term0.a, term0.b
    term = NormalPairTerm(a, b, _three_nearest(a, L), _three_nearest(b, L), _normal_potential(), L)
    qa, qb = 3e-3 * rng.standard_normal(na), 3e-3 * rng.standard_normal(nb)
    out = term.evaluate(qa, qb, *frames, order=2)
    assert out["n_pairs"] > 200
    da, db = rng.standard_normal(na), rng.standard_normal(nb)
    h = 1e-6
    energy = lambda sa, sb, fa=frames[0], fb=frames[1]: term.evaluate(qa + sa * da, qb + sb * db, fa, fb, 0)["energy"]  # noqa: E731
    assert (energy(h, h) - energy(-h, -h)) / (2 * h) == pytest.approx(out["grad_a"] @ da + out["grad_b"] @ db, rel=1e-6)
    plus = term.evaluate(qa + h * da, qb + h * db, *frames, order=1)
    minus = term.evaluate(qa - h * da, qb - h * db, *frames, order=1)
    fd = np.r_[plus["grad_a"] - minus["grad_a"], plus["grad_b"] - minus["grad_b"]] / (2 * h)
    Kd = out["tangent"] @ np.r_[da, db]
    assert np.linalg.norm(fd - Kd) <= 1e-6 * np.linalg.norm(Kd)
    assert abs(out["tangent"] - out["tangent"].T).max() <= 1e-10 * abs(out["tangent"]).max()
    (ua, aa), (ub, ab) = frames
    for k in (0, 1):
        fp = (ua + h, aa) if k == 0 else (ua, aa + h)
        fm = (ua - h, aa) if k == 0 else (ua, aa - h)
        dE = (energy(0, 0, fp, frames[1]) - energy(0, 0, fm, frames[1])) / (2 * h)
        assert dE == pytest.approx(out["frame_a"][k], rel=1e-6, abs=1e-10)
        assert out["frame_a"][k] == pytest.approx(-out["frame_b"][k], rel=1e-9, abs=1e-12)


def test_normal_terms_refuse_bad_neighbours():
    from shellfe.embedded_normals import NormalPairPotential, NormalPairTerm

    term0, *_ = _pair()
    a, b = term0.a, term0.b
    with pytest.raises(ValueError, match="neighbours_a"):
        NormalPairTerm(a, b, np.zeros((len(a), 2), int), _three_nearest(b, term0.period), _normal_potential())
    with pytest.raises(ValueError, match="cutoff"):
        NormalPairPotential(lambda r, p, q: (r, r, r), -1.0)
