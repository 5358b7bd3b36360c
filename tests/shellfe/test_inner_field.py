"""Walls whose embedded points form a two-point basis with an inner field, and the walls' own quadratic energy
(shellfe.embedded.EmbeddedCloud's basis_signs, shellfe.embedded_walls.EmbeddedInteraction's wall_stiffness): the
kinematics, and the whole system's gradient and tangent against central differences."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.sparse as sps

import contactlaws
from shellfe.bspline import BSplineBasis1D
from shellfe.embedded import EmbeddedCloud, lennard_jones
from shellfe.geometry import Cylinder
from shellfe.materials import get_material
from shellfe.space import ShellSpace
from shellfe.walls import EmbeddedInteraction, WallsModel, WallSystem

LJ = lennard_jones(4.556e-4, 0.34, 1.02, 0.7344)
L = 2.4


def _points(rng, m):
    return np.stack([rng.uniform(-L / 2, L / 2, m), rng.uniform(0, 2 * math.pi, m)], 1)


def test_the_inner_field_moves_the_two_signs_apart():
    space = ShellSpace(BSplineBasis1D(3, 4, -L / 2, L / 2, "periodic"), BSplineBasis1D(3, 10, 0, 2 * math.pi, "periodic"),
                       Cylinder(0.7))
    rng = np.random.default_rng(1)
    t = _points(rng, 40)
    sign = np.where(np.arange(40) % 2 == 0, 1.0, -1.0)
    plain, two = EmbeddedCloud(space, t), EmbeddedCloud(space, t, basis_signs=sign)
    assert two.n_dofs == 2 * plain.n_dofs == 2 * space.n_dofs
    qu, qs = rng.standard_normal(space.n_dofs), rng.standard_normal(space.n_dofs)
    moved = two.positions(np.r_[qu, np.zeros_like(qs)], (0.0, 0.0))
    assert np.allclose(moved, plain.positions(qu, (0.0, 0.0)))              # the displacement field as before
    split = two.positions(np.r_[np.zeros_like(qu), qs], (0.0, 0.0)) - two.X
    field = (plain.B @ qs).reshape(-1, 3)
    assert np.allclose(split, sign[:, None] * field)                         # +-s at the two signs
    with pytest.raises(ValueError, match="basis_signs"):
        EmbeddedCloud(space, t, basis_signs=np.zeros(40))
    with pytest.raises(ValueError, match="basis_signs"):
        EmbeddedCloud(space, t, basis_signs=sign[:-1])


def _system(stiffness: bool):
    rng = np.random.default_rng(3)
    pts = [_points(rng, 120), _points(rng, 180)]
    signs = [np.where(np.arange(len(p)) % 2 == 0, 1.0, -1.0) for p in pts]
    mesh = SimpleNamespace(degree=3, n_axial=4, n_circ=10, same_element_size=False, n_gauss=4)
    n_wall = 2 * 3 * 4 * 10                                                 # shell and inner field, per wall
    blocks = None
    if stiffness:
        blocks = []
        for _ in pts:
            M = sps.random(n_wall, n_wall, density=0.02, random_state=rng)
            blocks.append(10.0 * (M + M.T) + sps.identity(n_wall))
    emb = EmbeddedInteraction(pts, LJ, L, basis_signs=signs, wall_stiffness=blocks)
    model = WallsModel(radii=[0.66, 1.0], lengths=[L, L], periodic=True, mesh=mesh,
                       materials=[get_material("graphene", "AIREBO")] * 2, law=contactlaws.get_law("mgs2024"),
                       master_surface=lambda *a: None, embedded=emb)
    return WallSystem(model), rng


@pytest.mark.parametrize("stiffness", [False, True])
def test_walls_with_an_inner_field_by_central_differences(stiffness):
    system, rng = _system(stiffness)
    n_shell = sum(m.space.n_dofs for m in system.models)
    assert system.n_dofs == 2 * n_shell                         # the inner fields follow the shells' dofs
    assert [len(d) for d in system.wall_dofs] == [2 * m.space.n_dofs for m in system.models]
    q = 2e-3 * rng.standard_normal(system.n_dofs)
    s = 0.03
    E, f, K = system.evaluate(q, s, 2)
    d = rng.standard_normal(system.n_dofs)
    h = 1e-6
    Ep, fp, _ = system.evaluate(q + h * d, s, 1)
    Em, fm, _ = system.evaluate(q - h * d, s, 1)
    assert (Ep - Em) / (2 * h) == pytest.approx(f @ d, rel=1e-6)
    Kd = K @ d
    assert np.linalg.norm((fp - fm) / (2 * h) - Kd) <= 1e-6 * np.linalg.norm(Kd)
    inner = np.zeros(system.n_dofs)
    inner[n_shell:] = d[n_shell:]
    assert np.linalg.norm(K @ inner) > 0                        # the inner field is coupled in


def test_a_stiffness_block_of_the_wrong_size_is_refused():
    with pytest.raises(ValueError, match="wall_stiffness"):
        EmbeddedInteraction([np.zeros((2, 2))] * 2, LJ, L, wall_stiffness=[None])
    system_args = _system(False)[0].spec
    bad = EmbeddedInteraction(system_args.embedded.points, LJ, L, basis_signs=system_args.embedded.basis_signs,
                              wall_stiffness=[sps.identity(5), None])
    import dataclasses

    with pytest.raises(ValueError, match="does not match"):
        WallSystem(dataclasses.replace(system_args, embedded=bad))
