"""fe-both contact at generic deformed states: exact derivatives and action = reaction (issue 15).

Every check compares two independently computed quantities (an analytic derivative against a central
difference of the quantity it differentiates, or a frame derivative against the same rigid motion
expressed in the dofs), at random states far from axisymmetry, for every ``integration`` choice and
both load kinds. Tolerances are those of central differences with h = 1e-6 in double precision
(truncation ~h^2, round-off ~1e-16/h), not bands fitted to the output.
"""
from __future__ import annotations

import numpy as np
import pytest

from cntstudies.walls import WallsConfig
from shellfe.walls import WallSystem

MESH = {"n_axial": 4, "n_circ": 16}


def _generic_state(system: WallSystem, seed: int) -> np.ndarray:
    """Random displacement of every wall: radial 5e-3 nm, axial and circumferential 2e-2 nm (frame comps)."""
    rng = np.random.default_rng(seed)
    q = rng.standard_normal(system.n_dofs).reshape(-1, 3)
    q *= np.array([2e-2, 5e-3, 2e-2])
    return q.ravel()


def _rotation_mode(model, q_wall: np.ndarray) -> np.ndarray:
    """Dof direction of an infinitesimal rigid rotation about +e1 of a *deformed* cylindrical wall.

    With x = X(theta) + T(theta) U, Rot(d) x(theta) = X(theta1, theta2 + d) + T(theta1, theta2 + d) U; in the
    frame at theta this is U + d (0, -U_c, R + U_r) to first order, a nodewise linear map, so exact in the
    B-spline space."""
    R = model.space.surface.radius
    U = q_wall.reshape(-1, 3)
    v = np.zeros_like(U)
    v[:, 1] = -U[:, 2]
    v[:, 2] = R + U[:, 1]
    return v.ravel()


def _axial_mode(model) -> np.ndarray:
    v = np.zeros((model.space.n_nodes, 3))
    v[:, 0] = 1.0
    return v.ravel()


@pytest.fixture(scope="module", params=[("inner", "pullout"), ("outer", "pullout"), ("both", "pullout"),
                                        ("inner", "twist"), ("outer", "twist"), ("both", "twist")],
                ids=lambda p: f"{p[0]}-{p[1]}")
def system(request):
    integration, kind = request.param
    return WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh=MESH, integration=integration,
                                  loading={"kind": kind}))


def test_residual_is_the_energy_gradient_at_a_generic_state(system):
    q = _generic_state(system, 11)
    s = 0.07 if system.cfg.loading.kind == "pullout" else 0.03
    _, f, _ = system.evaluate(q, s, 1)
    rng = np.random.default_rng(12)
    h = 1e-6
    for _ in range(2):
        v = rng.standard_normal(system.n_dofs)
        fd = (system.evaluate(q + h * v, s, 0)[0] - system.evaluate(q - h * v, s, 0)[0]) / (2 * h)
        assert f @ v == pytest.approx(fd, rel=1e-7)


def test_tangent_is_the_residual_gradient_at_a_generic_state(system):
    """Contact and shell together; ~1e-9 is what central differences of the residual reach here."""
    q = _generic_state(system, 13)
    s = 0.05 if system.cfg.loading.kind == "pullout" else 0.02
    _, _, K = system.evaluate(q, s, 2)
    assert abs(K - K.T).max() <= 1e-12 * abs(K).max()
    rng = np.random.default_rng(14)
    h = 1e-6
    for _ in range(2):
        v = rng.standard_normal(system.n_dofs)
        kd = (system.evaluate(q + h * v, s, 1)[1] - system.evaluate(q - h * v, s, 1)[1]) / (2 * h)
        assert np.linalg.norm(K @ v - kd) <= 1e-7 * np.linalg.norm(kd)
    # the contact part alone, which is what the speed work rewrites
    _, _, Kc = system.evaluate(q, s, 2, shell=False)
    v = rng.standard_normal(system.n_dofs)
    kd = (system.evaluate(q + h * v, s, 1, shell=False)[1] - system.evaluate(q - h * v, s, 1, shell=False)[1]) / (2 * h)
    assert np.linalg.norm(Kc @ v - kd) <= 1e-7 * np.linalg.norm(kd)


def test_frame_forces_are_load_derivatives(system):
    q = _generic_state(system, 15)
    kind = system.cfg.loading.kind
    comp = 0 if kind == "pullout" else 1
    s, h = (0.05, 1e-5) if kind == "pullout" else (0.02, 1e-5)
    _, _, _, d = system.evaluate(q, s, 1, details=True)
    Ep = system.evaluate(q, s + h, 0)[0]
    dE = (Ep - system.evaluate(q, s - h, 0)[0]) / (2 * h)
    assert abs(d["frame_forces"][0, comp]) > 1e-5            # a zigzag pair twists weakly, but not zero here
    assert d["frame_forces"][0, comp] == pytest.approx(dE, rel=1e-7, abs=100 * 2.2e-16 * abs(Ep) / h)


def test_action_equals_reaction_for_force_and_moment_on_every_wall(system):
    """Per pair: the frame force and moment of each wall equal its dof gradient contracted with the same
    rigid motion (translation along / rotation about the axis of the deformed wall), and the two walls'
    values cancel. This checks the master side independently of the slave side."""
    q = _generic_state(system, 16)
    s = 0.04 if system.cfg.loading.kind == "pullout" else 0.015
    frames = system.frames(s)
    for i, j, term in system.terms:
        qi, qj = q[system.sl(i)], q[system.sl(j)]
        out = term.evaluate(qi, qj, frames[i], frames[j], order=1)
        mi, mj = system.models[i], system.models[j]
        Fu_s, Fa_s = out["frame_slave"]
        Fu_m, Fa_m = out["frame_master"]
        assert abs(Fu_s) > 1e-4 and abs(Fa_s) > 1e-4
        # translation and rotation of the slave and of the master through their dofs
        assert out["grad_slave"] @ _axial_mode(mi) == pytest.approx(Fu_s, rel=1e-9)
        assert out["grad_master"] @ _axial_mode(mj) == pytest.approx(Fu_m, rel=1e-9)
        # rotation: the slave is rotated by its frame, so its mode is taken in the rotated dofs' frame
        assert out["grad_slave"] @ _rotation_mode(mi, qi) == pytest.approx(Fa_s, rel=1e-7)
        assert out["grad_master"] @ _rotation_mode(mj, qj) == pytest.approx(Fa_m, rel=1e-7)
        assert Fu_s + Fu_m == pytest.approx(0.0, abs=1e-12 * abs(Fu_s))
        assert Fa_s + Fa_m == pytest.approx(0.0, abs=1e-12 * abs(Fa_s))
        # and the master's frame derivative by finite differences of its own frame; the moment is small
        # against the energy, so round-off (eps |E| / h) sets the tolerance
        h = 1e-5
        Ep = term.evaluate(qi, qj, frames[i], (frames[j][0], frames[j][1] + h), order=0)["energy"]
        Em = term.evaluate(qi, qj, frames[i], (frames[j][0], frames[j][1] - h), order=0)["energy"]
        assert (Ep - Em) / (2 * h) == pytest.approx(Fa_m, rel=1e-7, abs=100 * 2.2e-16 * abs(Ep) / h)


def test_joint_rigid_rotation_of_all_walls_costs_nothing(system):
    """Shell and contact energy are invariant under a joint rotation of all walls (deformed state):
    the total residual is orthogonal to that mode."""
    q = _generic_state(system, 17)
    s = 0.03 if system.cfg.loading.kind == "pullout" else 0.01
    _, f, _ = system.evaluate(q, s, 1)
    v = np.concatenate([_rotation_mode(m, q[system.sl(k)]) for k, m in enumerate(system.models)])
    fwall = [f[system.sl(k)] @ v[system.sl(k)] for k in range(len(system.models))]
    assert max(abs(x) for x in fwall) > 1e-3                   # each wall alone feels a moment
    assert abs(f @ v) <= 1e-9 * max(abs(x) for x in fwall)


def test_required_fields_are_the_slave_fields_and_a_missing_one_is_refused():
    """The curvature variant's fields are the master cylinder's slave fields at the slave's reference points,
    for each half of the symmetric form; a law needing fields that a wall pair cannot give is refused."""
    from cntstudies.walls import WallsConfig
    from shellfe.walls import WallSystem

    system = WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh={"degree": 2, "n_axial": 4, "n_circ": 8}))
    for i, j, term in system.terms:
        want = term.master_cylinder.slave_fields(term.Xs)
        assert set(term.fields) == {"mean_curvature", "gaussian_curvature", "reference_gap"}
        for k, v in term.fields.items():
            assert np.array_equal(v, want[k])
        assert np.sign(term.fields["mean_curvature"]).tolist() == [term.s] * len(term.Xs)
    with pytest.raises(ValueError, match=r"law needs fields \['stretch_a', 'stretch_z'\]"):
        WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh={"degree": 2, "n_axial": 4, "n_circ": 8},
                               variants=("strain",)))
