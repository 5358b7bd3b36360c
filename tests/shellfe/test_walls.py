"""Both walls deformable (fidelity fe-both): exact gradients, rigid limits, balance, clear errors."""
from __future__ import annotations

import numpy as np

from contactlaws import archive
import pytest

import contactlaws
from contactlaws.kinematics import RigidCylinder
from contactlaws.nanotube import PAPER_CASES
from contactlaws.rigid import RigidTubes
from cntstudies.walls import WallsConfig, common_axial_period, run_walls
from shellfe.walls import WallSystem
from shellfe.wallcontact import ProjectionError

COARSE = {"n_axial": 4, "n_circ": 24}
NOMINAL = {"lam": 48.27, "mu": 131.42, "c_b": 0.354}     # REBO+LJ of Table coil_param


def _state(system: WallSystem, amplitude: float, seed: int = 0) -> np.ndarray:
    return amplitude * np.random.default_rng(seed).standard_normal(system.n_dofs)


@pytest.fixture(scope="module")
def case1_both():
    return WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh=COARSE, integration="both"))


def test_residual_is_the_exact_energy_gradient(case1_both):
    system = case1_both
    q = _state(system, 2e-3)
    rng = np.random.default_rng(1)
    E, f, _ = system.evaluate(q, 0.07, 1)
    for _ in range(3):
        v = rng.standard_normal(system.n_dofs)
        h = 1e-6
        fd = (system.evaluate(q + h * v, 0.07, 0)[0] - system.evaluate(q - h * v, 0.07, 0)[0]) / (2 * h)
        assert f @ v == pytest.approx(fd, rel=1e-6)


def test_pullout_force_and_moment_are_energy_derivatives(case1_both):
    system = case1_both
    q = _state(system, 1e-3, seed=2)
    _, _, _, d = system.evaluate(q, 0.05, 1, details=True)
    h = 1e-6
    dE = (system.evaluate(q, 0.05 + h, 0)[0] - system.evaluate(q, 0.05 - h, 0)[0]) / (2 * h)
    assert d["frame_forces"][0, 0] == pytest.approx(dE, rel=1e-6)
    assert d["frame_forces"][1, 0] == pytest.approx(-d["frame_forces"][0, 0], rel=1e-12)   # action = reaction
    twist = WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh=COARSE, integration="inner",
                                   loading={"kind": "twist"}))
    q = _state(twist, 1e-2, seed=3)
    _, _, _, d = twist.evaluate(q, 0.01, 1, details=True)
    h = 1e-5                                   # central differences: error ~h^2 (3e-8 here, 3e-6 at h = 1e-4)
    dE = (twist.evaluate(q, 0.01 + h, 0)[0] - twist.evaluate(q, 0.01 - h, 0)[0]) / (2 * h)
    assert abs(d["frame_forces"][0, 1]) > 1e-3
    assert d["frame_forces"][0, 1] == pytest.approx(dE, rel=1e-6)


def test_contact_gradient_balances_a_joint_translation(case1_both):
    """Moving both walls together does not change the interaction: slave and master forces cancel."""
    system = case1_both
    q = _state(system, 2e-3, seed=4)
    _, f, _ = system.evaluate(q, 0.03, 1, shell=False)
    axial = np.concatenate([system.offsets[k] + system.models[k].space.dofs(np.arange(m.space.n_nodes), 0)
                            for k, m in enumerate(system.models)])
    per_wall = [f[system.offsets[k] + m.space.dofs(np.arange(m.space.n_nodes), 0)].sum()
                for k, m in enumerate(system.models)]
    assert abs(f[axial].sum()) < 1e-10 * max(abs(per_wall[0]), 1e-3)
    assert abs(per_wall[0]) > 1e-3                                         # a real force is being balanced


def test_contact_tangent_is_the_hessian_of_the_contact_energy():
    """Exact up to the master's third derivatives (~1e-5); Gauss-Newton (law tangent only) is off by ~1e-2."""
    from shellfe.solve import NewtonOptions, solve_path

    system = WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh=COARSE, integration="inner"))
    q = solve_path(system, [0.0, 0.05], options=NewtonOptions(progress=False)).q     # an equilibrium state
    rng = np.random.default_rng(6)
    h = 1e-6
    errors = {}
    for mode in ("full", "gauss-newton"):
        for _, _, term in system.terms:
            term.tangent = mode
        _, _, K = system.evaluate(q, 0.05, 2, shell=False)
        assert abs(K - K.T).max() <= 1e-12 * abs(K).max()
        v = rng.standard_normal(system.n_dofs)
        kd = (system.evaluate(q + h * v, 0.05, 1, shell=False)[1]
              - system.evaluate(q - h * v, 0.05, 1, shell=False)[1]) / (2 * h)
        errors[mode] = np.linalg.norm(K @ v - kd) / np.linalg.norm(kd)
    assert errors["full"] < 1e-4
    assert errors["gauss-newton"] > 30 * errors["full"]
    for _, _, term in system.terms:                      # chunked assembly (bounded memory) is the same matrix
        term.tangent = "full"
    K1 = system.evaluate(q, 0.05, 2, shell=False)[2]
    for _, _, term in system.terms:
        term.chunk_points = 37
    K2 = system.evaluate(q, 0.05, 2, shell=False)[2]
    assert abs(K1 - K2).max() <= 1e-12 * abs(K1).max()


def test_newton_converges_quadratically_on_the_path():
    cfg = WallsConfig(walls=((26, 0), (35, 0)), mesh=COARSE, integration="inner", loading={"max": 0.1, "n_steps": 2})
    ds = run_walls(cfg)
    assert ds.attrs["converged"] == 1
    assert ds.newton_iterations.values[1:].max() <= 3
    h = ds.residual_history.values[1]
    h = h[np.isfinite(h)]
    assert h[2] < 1e-3 * h[1]            # quadratic here; the Gauss-Newton tangent contracts by only ~1e-2


def test_undeformed_master_gives_the_rigid_cylinder_kinematics():
    """With the master wall at rest, the projection and gaps are those of RigidCylinder (any slave state)."""
    for integration, side in (("inner", "outside"), ("outer", "inside")):
        system = WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh=COARSE, integration=integration))
        i, j, term = system.terms[0]
        qs = _state(system, 5e-3, seed=7)[system.sl(i)]
        qm = np.zeros(system.models[j].n_dofs)
        out = term.evaluate(qs, qm, (0.11, 0.02), (0.0, 0.0), order=0)
        R = system.geo["radii"][j]
        tube = PAPER_CASES[1].outer if j == 1 else PAPER_CASES[1].inner
        cyl = RigidCylinder(radius=R, side=side, chirality=(tube.n, tube.m), reference_gap=system.geo["gaps"][0])
        x = system.models[i].positions(qs)
        c, s = np.cos(0.02), np.sin(0.02)
        x = x @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]]).T + np.array([0.11, 0, 0])
        X = system.models[i].Yref[:, :3]
        ref = cyl.project(x, X)
        # the rigid description measures the slave's motion against its own reference: add the frame motion
        assert np.allclose(out["gap"][:, 0], ref["gap"][:, 0], atol=1e-12)
        assert np.allclose(out["gap"][:, 1:], ref["gap"][:, 1:], atol=1e-10)


def test_stiff_walls_converge_to_rigid_tubes():
    """Scaling the wall stiffness by k, fe-both tends to the rigid quadrature like 1/k (Case 1, chirality radii)."""
    law = contactlaws.get_law("mgs2024", parameters="LJ", variants=("curvature",))
    errors = []
    for k in (100.0, 1000.0):
        cfg = WallsConfig(walls=((26, 0), (35, 0)), mesh=COARSE, integration="inner",
                          material_overrides={n: v * k for n, v in NOMINAL.items()},
                          loading={"max": 3 * 0.1397 / 8, "n_steps": 1})      # u = 0 and the peak
        ds = run_walls(cfg)
        assert ds.attrs["converged"] == 1
        L = cfg.resolved()["lengths"][0]
        rigid = RigidTubes(PAPER_CASES[1], law, length=L, slave="inner").evaluate(u=ds.u.values)["pullout_force"]
        errors.append(np.abs(ds.pullout_force.values - rigid).max() / np.abs(rigid).max())
    assert errors[1] < 1e-3
    assert 5.0 < errors[0] / errors[1] < 20.0


def test_configuration_errors_are_specific():
    with pytest.raises(ValueError, match="at least two"):
        WallsConfig(walls=((26, 0),))
    with pytest.raises(ValueError, match="inside out"):
        WallsConfig(walls=((35, 0), (26, 0)))
    with pytest.raises(ValueError, match="whole number of the common axial period"):
        WallsConfig(walls=((26, 0), (35, 0)), length=1.0)
    with pytest.raises(ValueError, match="different chiral angles"):      # refused as by every fidelity
        WallsConfig(walls=((10, 0), (10, 10)))
    assert common_axial_period(((26, 0), (35, 0))) == pytest.approx(3 * 0.1397, rel=1e-12)


def test_finite_walls_that_leave_their_partner_stop_with_a_reason():
    cfg = WallsConfig(walls=((26, 0), (35, 0)), periodic=False, lengths=(4.0, 4.0), mesh=COARSE,
                      integration="inner", loading={"n_steps": 2})
    system = WallSystem(cfg)
    with pytest.raises(ProjectionError, match="beyond the end"):
        system.evaluate(np.zeros(system.n_dofs), 0.2, 1)
    ok = WallSystem(cfg.model_copy(update={"lengths": (4.0, 5.0)}))
    E, f, _ = ok.evaluate(np.zeros(ok.n_dofs), 0.2, 1)
    assert np.isfinite(E) and np.all(np.isfinite(f))


def test_three_walls_relax_and_pull_out_the_core():
    """(9,0)@(18,0)@(27,0): high curvature, two contact pairs; the core's force has the pair period."""
    cfg = WallsConfig(walls=((9, 0), (18, 0), (27, 0)), mesh={"n_axial": 4, "n_circ": 16}, integration="inner",
                      loading={"max": 3 * 0.1397 / 4, "n_steps": 2})             # u = 0, l/8 (peak), l/4 (zero)
    ds = run_walls(cfg)
    assert ds.attrs["converged"] == 1 and ds.attrs["n_walls"] == 3
    P = ds.pullout_force.values
    assert np.all(np.isfinite(P))
    assert abs(P[1]) > 1e3 * max(abs(P[0]), abs(P[2]))                        # zeros at u = 0 and l/4
    r = ds.mean_radius.values[0]
    r0 = cfg.resolved()["radii"]
    assert np.all(np.abs(r - r0) < 0.01) and np.all(np.diff(r) > 0.3)         # relaxed, still ordered


def test_fe_both_fidelity_in_the_ladder():
    from cntstudies import fidelity
    from cntstudies.scene import Scene

    sc = Scene.paper_case(1).with_changes(fe={"periodic": True, "n_axial": 4, "n_circ": 24},
                                          loading={"stop": 3 * 0.1397 / 8, "steps": 1})
    ds = fidelity.run(sc, "fe-both")
    assert ds.attrs["fidelity"] == "fe-both" and ds.attrs["size_kind"] == "degrees of freedom"
    simp = " ".join(archive.list_of(ds, "simplifications"))
    assert "no rigid master" in simp and "scaled to the tube length" in simp
    # exact: the fidelity's force is the periodic cell's force times (tube length / cell length), with
    # the cell a whole number of periods (5 here) and the tube 24 periods (Table cnt_geo)
    cfg = fidelity.fe_both_config(sc)
    cell = run_walls(cfg)
    L_cell, L_tube = cfg.resolved()["lengths"][0], sc.tubes.resolved_length
    assert L_cell == pytest.approx(5 * 3 * 0.1397, rel=1e-12) and L_tube == pytest.approx(24 * 3 * 0.1397, rel=1e-12)
    assert np.allclose(ds.pullout_force.values, cell.pullout_force.values * L_tube / L_cell, rtol=1e-12, atol=0)
    assert abs(ds.pullout_force.values[-1]) > 1.0            # a real force, not zero against zero


def test_compressed_walls_warn_then_push_apart():
    """(10,0)@(17,0): 0.2696 nm initial gap, below the law's conservative limit 0.29 nm. The law warns,
    the walls relax apart to a gap above the limit, and nothing is NaN."""
    from contactlaws.interface import ConservativeRangeWarning

    cfg = WallsConfig(walls=((10, 0), (17, 0)), mesh={"n_axial": 4, "n_circ": 16}, integration="inner",
                      loading={"max": 3 * 0.1397 / 8, "n_steps": 1})
    with pytest.warns(ConservativeRangeWarning):
        ds = run_walls(cfg)
    assert ds.attrs["converged"] == 1
    r = ds.mean_radius.values
    assert np.all(np.isfinite(r)) and np.all(np.isfinite(ds.pullout_force.values))
    assert (r[0, 1] - r[0, 0]) > 0.29 > cfg.resolved()["gaps"][0]


def test_fields_on_the_integrated_wall_carry_the_pullout_force():
    """-int t1 dA over the integrated (inner) wall is the pull-out force (t1 along the master's axis)."""
    cfg = WallsConfig(walls=((26, 0), (35, 0)), mesh=COARSE, integration="inner",
                      loading={"max": 3 * 0.1397 / 8, "n_steps": 1}, fields_at=(1,))
    ds = run_walls(cfg)
    system = WallSystem(cfg)
    sp_ = system.models[0].space
    ng = sp_.n_gauss
    assert ds["t1"].sel(field_step=1).shape == (COARSE["n_axial"] * ng, COARSE["n_circ"] * ng)
    assert ds["t1"].sel(field_step=1).attrs["units"] == "nN/nm^2"
    w = system.models[0].w.reshape(sp_.basis2.n_elements, sp_.basis1.n_elements, ng, ng).transpose(1, 2, 0, 3)
    w = w.reshape(ds["t1"].sel(field_step=1).shape)
    P = float(ds.pullout_force.values[1])
    assert abs(P) > 0.1
    assert -float((w * ds["t1"].sel(field_step=1).values).sum()) == pytest.approx(P, rel=1e-4)
    assert np.all(ds["g_n"].sel(field_step=1).values > 0.3) and np.all(np.diff(ds["theta1"].values) > 0)


@pytest.mark.parametrize("stiff_wall", [0, 1])
def test_one_stiff_wall_reproduces_the_rigid_master_model(stiff_wall):
    """Case 2 (a force made by deformation alone): a x1000 stiff wall in fe-both gives the rigid-master shell
    FE with the other wall as slave (same periodic cell, mesh and radii) to the stiffness ratio."""
    from cntstudies.shell_scene import SceneConfig, run_scene

    pair = PAPER_CASES[2]
    per = pair.axial_period
    load = {"max": per / 8, "n_steps": 1}                                 # u = l/8: a force peak
    mesh = {"n_axial": 4, "n_circ": 24}
    slave = "outer" if stiff_wall == 0 else "inner"
    both = run_walls(WallsConfig(walls=((15, 15), (20, 20)), length=9 * per, mesh=mesh, integration=slave,
                                 wall_overrides={stiff_wall: {k: 1000 * v for k, v in NOMINAL.items()}},
                                 loading=load)).pullout_force.values[-1]
    master_radius = pair.inner.radius if stiff_wall == 0 else pair.outer.radius
    fe = run_scene(SceneConfig(inner=(15, 15), outer=(20, 20), slave=slave, periodic=True, length=9 * per,
                               master_radius=master_radius, mesh=mesh, loading={"kind": "pullout", **load},
                               progress=False)).pullout_force.values[-1]
    assert abs(fe) > 1e-3
    assert both == pytest.approx(fe, rel=1e-2)


def test_integration_side_does_not_matter_for_radial_deformation():
    """The radial projection pairs the same points whichever wall is integrated: with the outer wall deformed
    radially (Case 2, where the force comes from deformation alone) the pull-out force is the same."""
    per = PAPER_CASES[2].axial_period
    kw = dict(walls=((15, 15), (20, 20)), length=9 * per, mesh=COARSE)
    inner, outer = WallSystem(WallsConfig(integration="inner", **kw)), WallSystem(WallsConfig(integration="outer", **kw))
    q = np.zeros(inner.n_dofs)
    ring = inner.sl(1)
    w = q[ring].reshape(-1, 3)
    w[:, 1] = 2e-3 * np.random.default_rng(8).standard_normal(len(w))   # radial dofs of the outer wall only
    q[ring] = w.ravel()
    P = [S.evaluate(q, per / 8, 1, details=True)[3]["frame_forces"][0, 0] for S in (inner, outer)]
    assert abs(P[0]) > 1e-4
    assert P[0] == pytest.approx(P[1], rel=2e-3)


def test_shellfe_walls_command(tmp_path, capsys):
    from contactlaws import archive
    from cntstudies.shell_cli import main

    scene = tmp_path / "w.toml"
    scene.write_text('walls = [[26, 0], [35, 0]]\ncell_periods = 5\nintegration = "inner"\n'
                     '[mesh]\nn_axial = 4\nn_circ = 24\n[loading]\nmax = 0.0523875\nn_steps = 1\n')
    out = tmp_path / "w.nc"
    assert main(["walls", str(scene), "-o", str(out)]) == 0
    ds = archive.read(out)
    assert ds.attrs["fidelity"] == "fe-both" and ds["pullout_force"].attrs["units"] == "nN"
    assert "2 walls" in capsys.readouterr().out
    scene.write_text('walls = [[26, 0], [35, 0]]\ncell_periods = 5\nlength = 2.0\n')
    assert main(["walls", str(scene), "-o", str(out)]) == 2
    assert "cell_periods" in capsys.readouterr().err


def test_example_walls_scenes_load():
    from pathlib import Path

    from cntstudies.walls import load_walls

    files = sorted((Path(__file__).parents[2] / "examples" / "walls").glob("*.toml"))
    assert files
    for f in files:
        cfg = load_walls(f)
        assert cfg.periodic and cfg.resolved()["lengths"][0] > 2.0


L_A = 3 * 0.1397                        # zigzag axial period [nm]


def _finite_walls(n: int = 3, length: float = 6.0, **kw) -> WallSystem:
    walls = tuple((26 + 9 * k, 0) for k in range(n))
    return WallSystem(WallsConfig(walls=walls, periodic=False, lengths=tuple(length + 2.0 * k for k in range(n)),
                                  mesh={"degree": 2, "n_axial": 6, "n_circ": 8, "same_element_size": True},
                                  integration="inner", **kw))


def _rigid_motion(system: WallSystem, kind: str) -> np.ndarray:
    """Frame components (axial, radial, circumferential) of a joint rigid motion of all walls at their control
    points: a lateral translation along y or a (linearized) tilt about the y axis through the centre of the
    outermost wall's end ring (the tilt that a single held ring at that end leaves free)."""
    q = np.zeros(system.n_dofs)
    x0 = system.models[-1].space.basis1.a
    for k, m in enumerate(system.models):
        sp_ = m.space
        x = sp_.basis1.greville()[np.arange(sp_.n_nodes) % sp_.basis1.n_functions] - x0
        th = sp_.basis2.greville()[np.arange(sp_.n_nodes) // sp_.basis1.n_functions]
        R = m.space.surface.radius
        if kind == "translation":
            u = np.stack([0 * x, np.cos(th), -np.sin(th)], 1)             # e_y in (e_1, e_r, e_theta)
        else:                                                              # e_y x (x, R cos, R sin)
            u = np.stack([R * np.sin(th), -x * np.sin(th), -x * np.cos(th)], 1)
        q[system.offsets[k]:system.offsets[k + 1]] = u.ravel()
    return q


@pytest.mark.parametrize("kind", ["translation", "tilt"])
def test_finite_tubes_tie_their_joint_translation_and_tilt(kind):
    """Joint rigid lateral translation and tilt of all walls cost no energy; the ties of a finite tube remove
    both (q = P z + g cannot produce them), so the relaxation's tangent has no zero or negative mode from them."""
    system = _finite_walls()
    q = _rigid_motion(system, kind)
    E0 = system.evaluate(np.zeros(system.n_dofs), 0.0, 0)[0]
    E1 = system.evaluate(1e-4 * q, 0.0, 0)[0]
    assert abs(E1 - E0) <= 1e-6 * abs(E0)                                  # (nearly) free motion
    P, g, _ = system.constraints(0.0)
    z = np.linalg.lstsq(P.toarray(), q, rcond=None)[0]
    assert np.linalg.norm(P @ z - q) >= 0.05 * np.linalg.norm(q)          # not reachable through the ties


def test_registry_offsets_shift_the_walls_rigidly():
    """An axial offset of a wall's frame is the same as pulling it by that much; every zigzag pair's energy has
    period l_a/2 in it, with its maximum at the chirality registry and its minimum a quarter period away."""
    base = _finite_walls(2, length=8.0)
    shifted = _finite_walls(2, length=8.0, registry_offsets=(0.03, 0.0))
    q = np.zeros(base.n_dofs)
    assert abs(shifted.evaluate(q, 0.01, 0)[0] - base.evaluate(q, 0.04, 0)[0]) <= 1e-10
    E = [ _finite_walls(2, length=8.0, registry_offsets=(d, 0.0)).evaluate(q, 0.0, 0)[0]
         for d in (0.0, L_A / 4, L_A / 2)]
    assert E[1] < E[0] and abs(E[2] - E[0]) <= 1e-3 * abs(E[0] - E[1])
    with pytest.raises(ValueError, match="registry_offsets needs one finite offset"):
        _finite_walls(2, registry_offsets=(0.0,))


def test_breathing_start_relaxes_the_uniform_radial_modes():
    """The breathing start leaves the walls' radial subspace at a stationary point of the energy (its gradient
    reduced a thousandfold), lowers the energy, keeps the ties, and the full relaxation from it reaches the
    relaxation from the undeformed state."""
    from shellfe.solve import NewtonOptions, newton_step
    from shellfe.walls import breathing_start

    system = _finite_walls()
    system.scale = float(np.linalg.norm(system.evaluate(np.zeros(system.n_dofs), 0.0, 1, shell=False)[1]))
    q, rec = breathing_start(system)
    assert rec["gradient_reduction"] <= 1e-3 and rec["iterations"] >= 1
    E0 = system.evaluate(np.zeros(system.n_dofs), 0.0, 0)[0]
    assert system.evaluate(q, 0.0, 0)[0] < E0
    P, g, _ = system.constraints(0.0)
    z = np.linalg.lstsq(P.toarray(), q - g, rcond=None)[0]
    assert np.linalg.norm(P @ z + g - q) <= 1e-10
    d = rec["radial_displacement_nm"]
    assert d.shape == (3,) and d[-1] < 0 < d[0]                           # outer wall in, inner wall out
    qa, ia = newton_step(system, q, 0.0, NewtonOptions())
    qb, ib = newton_step(system, np.zeros(system.n_dofs), 0.0, NewtonOptions())
    assert ia.converged and ib.converged and np.abs(qa - qb).max() <= 1e-7
