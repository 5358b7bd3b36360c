"""The speed paths agree with the reference implementations (issue 10): compiled kernels, the cached
assembly pattern, the dense tangent, the predictor, the solver's evaluation economy and the auto mesh."""
from __future__ import annotations

import json

import numpy as np

from contactlaws import archive
import pytest
import scipy.sparse as sp

from shellfe import compiled
from shellfe.assembly import BlockAssembler
from cntstudies.shell_scene import LoadingConfig
from shellfe.linalg import _solve_inertia
from shellfe.solve import NewtonOptions, _extrapolate, solve_path
from cntstudies.walls import WallsConfig
from shellfe.walls import WallSystem


@pytest.mark.skipif(not compiled.enabled(), reason="numba not installed")
@pytest.mark.parametrize("tangent", ["full", "gauss-newton"])
def test_compiled_contact_hessian_equals_the_numpy_reference(tangent):
    system = WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh={"degree": 2, "n_axial": 4, "n_circ": 8},
                                    integration="both"))
    q = 1e-2 * np.random.default_rng(3).standard_normal(system.n_dofs)
    for _, _, t in system.terms:
        t.tangent, t.compiled, t.chunk_points = tangent, False, 37     # the NumPy reference in chunks of 2 elements
    K0 = system.evaluate(q, 0.05, 2)[2]
    for _, _, t in system.terms:
        t.compiled, t.chunk_points = True, 4096
    K1 = system.evaluate(q, 0.05, 2)[2]
    assert np.abs(K1 - K0).max() <= 1e-12 * np.abs(K0).max()


def _blocks(rng, n, nb, d):
    rows = rng.integers(0, n, size=(nb, d))
    cols = rng.integers(0, n, size=(nb, d))
    return rows, cols, rng.standard_normal((nb, d, d))


def test_dense_and_sparse_assembly_equal_the_coo_sum_and_reuse_the_pattern():
    rng = np.random.default_rng(0)
    n = 40
    blocks = [_blocks(rng, n, 7, 5)]
    mirrored = [_blocks(rng, n, 4, 5)]

    def coo(bl, mir):
        r, c, v = [], [], []
        for rr, cc, vv in list(bl) + list(mir) + [(cc, rr, vv.transpose(0, 2, 1)) for rr, cc, vv in mir]:
            r.append(np.broadcast_to(rr[:, :, None], vv.shape).ravel())
            c.append(np.broadcast_to(cc[:, None, :], vv.shape).ravel())
            v.append(vv.ravel())
        return sp.coo_matrix((np.concatenate(v), (np.concatenate(r), np.concatenate(c))), shape=(n, n)).toarray()

    ref = coo(blocks, mirrored)
    dense, sparse = BlockAssembler(n, dense_limit=n), BlockAssembler(n, dense_limit=0)
    assert dense.dense and not sparse.dense
    Kd = dense.assemble(blocks, mirrored, pattern_key="a")
    Ks = sparse.assemble(blocks, mirrored, pattern_key="a")
    assert isinstance(Kd, np.ndarray) and sp.issparse(Ks)
    assert np.abs(Kd - ref).max() < 1e-13 and np.abs(Ks.toarray() - ref).max() < 1e-13
    # same pattern, new values: reused; new pattern: rebuilt
    b2 = [(blocks[0][0], blocks[0][1], 2 * blocks[0][2])]
    m2 = [(mirrored[0][0], mirrored[0][1], 3 * mirrored[0][2])]
    assert np.abs(sparse.assemble(b2, m2, pattern_key="a").toarray() - coo(b2, m2)).max() < 1e-13
    assert sparse.pattern_builds == 1
    b3 = [_blocks(rng, n, 6, 5)]
    assert np.abs(sparse.assemble(b3, (), pattern_key="b").toarray() - coo(b3, ())).max() < 1e-13
    assert sparse.pattern_builds == 2


def test_dense_inertia_counts_negative_eigenvalues():
    rng = np.random.default_rng(1)
    Q, _ = np.linalg.qr(rng.standard_normal((30, 30)))
    lam = np.concatenate([-np.arange(1, 4), np.arange(1, 28)]).astype(float)
    A = Q @ np.diag(lam) @ Q.T
    A = 0.5 * (A + A.T)
    b = rng.standard_normal(30)
    x, n_neg = _solve_inertia(A, b)
    assert n_neg == 3 and np.allclose(A @ x, b, atol=1e-10)
    x, n_neg = _solve_inertia(A + 5 * np.eye(30), b)
    assert n_neg == 0 and np.allclose((A + 5 * np.eye(30)) @ x, b, atol=1e-10)
    xs, n_s = _solve_inertia(sp.csc_matrix(A), b)           # the sparse LDL^T counts the same
    assert n_s in (3, -1) and np.allclose(xs, np.linalg.solve(A, b))


def test_predictor_is_exact_on_a_quadratic_path():
    a, b, c = (np.array([1.0, -2.0]), np.array([0.5, 3.0]), np.array([-1.0, 0.25]))
    q = lambda s: a + b * s + c * s * s          # noqa: E731
    loads = [0.0, 0.1, 0.25]
    guess = _extrapolate(loads, [q(s) for s in loads], 0.4, q(0.25))
    assert np.allclose(guess, q(0.4), atol=1e-14)
    assert np.allclose(_extrapolate(loads[:2], [q(s) for s in loads[:2]], 0.2, q(0.1)),
                       q(0.1) + (q(0.1) - q(0.0)), atol=1e-14)                     # linear with two states
    last = q(0.0)
    assert _extrapolate([0.0], [last], 0.1, last) is last                            # one state: no predictor


def _case1_coarse():
    system = WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh={"degree": 2, "n_axial": 4, "n_circ": 8}))
    system.scale = float(np.linalg.norm(system.evaluate(np.zeros(system.n_dofs), 0.0, 1, shell=False)[1]))
    return system


def test_a_load_step_costs_at_most_two_iterations_and_three_evaluations():
    """Tight tolerance (rtol 1e-8): after one probe step the kept tangent is switched off (it would need more
    than two corrections), and every later step is two fresh-tangent iterations and three evaluations."""
    system = _case1_coarse()
    opt = NewtonOptions()
    q0 = solve_path(system, [0.0], options=opt).q
    res = solve_path(system, 0.4191 * np.arange(1, 13) / 12, q0=q0, options=opt)
    assert res.converged
    assert res.steps[1].reused == 1 and res.steps[1].evaluations <= 5             # the one probe
    assert all(st.reused == 0 for st in res.steps[2:])
    assert max(st.iterations for st in res.steps[2:]) <= 2
    assert max(st.evaluations for st in res.steps[2:]) <= 3          # from the third step: predictor + economy


def test_kept_tangent_solves_load_steps_with_residual_evaluations_only():
    """At the fidelity layer's tolerance (rtol 5e-5) every step after the first is solved with the tangent
    kept from the first: no factorization, at most three (residual) evaluations, and the same states as
    fresh tangents to within the tolerance."""
    system = _case1_coarse()
    loads = 0.4191 * np.arange(1, 13) / 12
    runs = {}
    for reuse in (False, True):
        opt = NewtonOptions(rtol=5e-5, reuse_tangent=reuse)
        q0 = solve_path(system, [0.0], options=opt).q
        runs[reuse] = solve_path(system, loads, q0=q0, options=opt)
        assert runs[reuse].converged
    kept = runs[True]
    assert all(st.factorizations == 0 and st.reused >= 1 and st.evaluations <= 3 and st.tangent_evaluations == 0
               for st in kept.steps[1:])
    assert all(st.reused == 0 and st.tangent_evaluations >= 1 for st in runs[False].steps)
    # the same equilibria: generalized frame forces agree to a small multiple of the convergence tolerance
    for s, qa, qb in zip(loads, runs[False].states, kept.states):
        fa = system.evaluate(qa, s, 1, details=True)[3]["frame_forces"]
        fb = system.evaluate(qb, s, 1, details=True)[3]["frame_forces"]
        assert np.abs(fa - fb).max() <= 20 * 5e-5 * system.scale
    P, g, free = system.constraints(loads[-1])
    r = (P.T @ system.evaluate(kept.states[-1], loads[-1], 1)[1])
    assert np.linalg.norm(r) <= 5e-5 * system.scale


def test_a_stale_kept_tangent_is_replaced_and_an_unstable_one_never_used():
    """A tangent that contracts the residual by less than reuse_contraction is replaced by a fresh one at the
    current state; a kept tangent with negative pivots is never used (the stabilized Newton needs the inertia
    of the state it is at)."""
    from shellfe.solve import KeptTangent, newton_step

    system = _case1_coarse()
    opt = NewtonOptions(rtol=5e-5)
    q0 = solve_path(system, [0.0], options=opt).q
    P, g, free = system.constraints(0.0)
    K = system.evaluate(q0, 0.0, 2)[2]
    kept = KeptTangent()
    kept.keep(P, K=3.0 * (K.toarray() if sp.issparse(K) else K))           # three times too stiff: rho = 2/3
    q, info = newton_step(system, q0, 0.2, opt, kept=kept)
    assert info.converged and info.reused == 1 and info.factorizations >= 1
    assert (kept.K is not None or kept.Kr is not None) and kept.rho is None     # replaced by a fresh tangent
    assert kept.stale == 1 and kept.skip == 1                  # and the next step takes a fresh one (backoff)
    _, info_next = newton_step(system, q, 0.25, opt, kept=kept)
    assert info_next.converged and info_next.reused == 0 and kept.skip == 0
    kept = KeptTangent()
    Kd = K.toarray() if sp.issparse(K) else np.array(K)
    kept.keep(P, K=Kd - 2.0 * np.abs(Kd).max() * np.eye(Kd.shape[0]))       # indefinite
    q2, info2 = newton_step(system, q0, 0.2, opt, kept=kept)
    assert info2.converged and info2.reused == 0 and info2.negative_pivots == 0
    assert np.abs(q2 - q).max() <= 1e-3 * np.abs(q).max()
    with pytest.raises(ValueError, match="reuse_contraction"):
        NewtonOptions(reuse_contraction=1.5)


def test_explicit_load_values():
    assert np.allclose(LoadingConfig(values=(0.0, 0.3, 0.1)).path(1.0), [0.0, 0.3, 0.1])
    assert np.allclose(LoadingConfig(max=0.4, n_steps=4).path(1.0), [0, 0.1, 0.2, 0.3, 0.4])
    with pytest.raises(ValueError, match="loading.values"):
        LoadingConfig(values=())
    with pytest.raises(ValueError, match="loading.values"):
        LoadingConfig(values=(0.0, float("nan")))


def test_auto_mesh_records_its_choice_and_an_explicit_mesh_is_honoured():
    from cntstudies import fidelity
    from cntstudies.scene import Scene

    aliased = Scene.paper_case(1).with_changes(fe={"periodic": True}, loading={"steps": 4})
    with pytest.warns(fidelity.FidelityWarning, match="alias the force period"):
        fidelity.run(aliased, "fe-both")                     # every sample on a zero of the force
    sc = Scene.paper_case(1).with_changes(fe={"periodic": True}, loading={"steps": 8})
    assert sc.fe.mesh == "auto"
    ds = fidelity.run(sc, "fe-both")
    sel = json.loads(ds.attrs["mesh_selection"])
    assert sel["met"] and sel["chosen"] == fidelity.auto_mesh_level(sc, "fe-both", sel["level"])
    probe = [lv for lv in sel["levels"] if lv["path"] == "probe"][-1]
    assert 2 * probe["difference"] == pytest.approx(sel["error_estimate"], rel=1e-12)
    assert sel["error_estimate"] <= sc.fe.tolerance * float(ds.pullout_force.max() - ds.pullout_force.min())
    assert int(ds.attrs["size"]) < probe["dofs"]
    assert "mesh chosen automatically" in " ".join(archive.list_of(ds, "simplifications"))
    fixed = sc.with_changes(fe={"n_axial": 5, "n_circ": 12})
    assert fixed.fe.mesh == "fixed" and fixed.fe.fixed_mesh() == {"degree": 3, "n_axial": 5, "n_circ": 12}
    dsf = fidelity.run(fixed, "fe-both")
    assert "mesh_selection" not in dsf.attrs and int(dsf.attrs["size"]) == 2 * 5 * 12 * 3


@pytest.mark.skipif(not compiled.enabled(), reason="numba not installed")
def test_compiled_shell_kernel_equals_the_numpy_reference():
    from shellfe.kernel import reference_measures, shell_energy
    from shellfe.materials import SheetMaterial as Graphene

    rng = np.random.default_rng(5)
    Y = rng.normal(size=(200, 18))
    Y[:, 3:6] += [1.0, 0, 0]
    Y[:, 6:9] += [0, 1.0, 0]
    Aref, Ginv, Bref = reference_measures(Y)
    Cm, Cb = Graphene(lam=48.27, mu=131.42, c_b=0.354, nu_b=0.2).voigt(Ginv)
    Yd = Y + 0.2 * rng.normal(size=Y.shape)
    for order in (0, 1, 2):
        ref = shell_energy(Yd, Aref, Bref, Cm, Cb, order, compiled=False)
        got = shell_energy(Yd, Aref, Bref, Cm, Cb, order, compiled=True)
        for a, b in zip(ref, got):
            if a is None:
                assert b is None
            else:
                assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()


@pytest.mark.skipif(not compiled.enabled(), reason="numba not installed")
def test_compiled_and_numpy_fe_both_paths_give_the_same_curve():
    cfg = WallsConfig(walls=((26, 0), (35, 0)), mesh={"degree": 2, "n_axial": 4, "n_circ": 8},
                      loading={"max": 0.4191 / 4, "n_steps": 2})
    from cntstudies.walls import run_walls

    fast = run_walls(cfg).pullout_force.values
    system = WallSystem(cfg)
    q = 1e-2 * np.random.default_rng(9).standard_normal(system.n_dofs)
    E1, f1, K1 = system.evaluate(q, 0.03, 2)
    for _, _, t in system.terms:
        t.compiled = False
    for m in system.models:
        m.compiled = False
    E0, f0, K0 = system.evaluate(q, 0.03, 2)
    assert E1 == pytest.approx(E0, rel=1e-13)
    assert np.abs(f1 - f0).max() <= 1e-12 * np.abs(f0).max()
    assert np.abs(K1 - K0).max() <= 1e-12 * np.abs(K0).max()
    assert np.all(np.isfinite(fast)) and abs(fast[1]) > 0.1


@pytest.mark.skipif(not compiled.enabled(), reason="numba not installed")
@pytest.mark.parametrize("degree", [2, 3, 4])
def test_compiled_bspline_derivatives_equal_the_numpy_reference(degree):
    from shellfe.bspline import BSplineBasis1D, basis_derivatives

    for kind in ("open", "periodic"):
        b = BSplineBasis1D(degree, 7, -1.0, 2.5, kind)
        t = np.random.default_rng(degree).uniform(-1.0, 2.5, 300)
        span = b.element_of(t) + degree
        ref = basis_derivatives(b.knots, degree, span, t, 2, compiled=False)
        got = basis_derivatives(b.knots, degree, span, t, 2, compiled=True)
        assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()


@pytest.mark.parametrize("shift", [0.0, 0.3])
def test_split_reduced_tangent_solves_and_counts_like_the_dense_reduction(shift):
    """Mean ties make dense rows of P; the Woodbury split keeps the factorization sparse and gives the same
    solution and the same number of negative eigenvalues (Haynsworth) as the dense P^T K P."""
    from shellfe.assembly import BlockAssembler
    from shellfe.linalg import ReducedTangent, reduce_tangent

    system = WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh={"degree": 3, "n_axial": 5, "n_circ": 12}))
    system._assembler = BlockAssembler(system.n_dofs, dense_limit=0)
    q = 2e-3 * np.random.default_rng(4).standard_normal(system.n_dofs)
    K = system.evaluate(q, 0.05, 2)[2]
    assert sp.issparse(K)
    P, g, free = system.constraints(0.05)
    PT = P.T.tocsr()
    Kd = reduce_tangent(PT, K.toarray(), P)
    lam = np.linalg.eigvalsh(Kd)
    K = K - shift * lam.max() * sp.identity(K.shape[0], format="csr")      # indefinite for shift > 0
    Kd = reduce_tangent(PT, K.toarray(), P)
    red = ReducedTangent(PT, K, P)
    assert red.split
    b = np.random.default_rng(5).standard_normal(Kd.shape[0])
    x, n_neg = red.solve(b)
    assert np.linalg.norm(Kd @ x - b) <= 1e-8 * np.linalg.norm(b) * np.abs(Kd).max() / np.abs(np.diag(Kd)).min()
    expected = int((np.linalg.eigvalsh(Kd) < 0).sum())
    assert n_neg == expected                             # Haynsworth's count equals the dense eigenvalue count
    assert (expected == 0) if shift == 0.0 else (expected > 0)


def test_node_level_pattern_equals_the_generic_pattern():
    """Blocks in the shell's dof layout (node triples) take the node-level pattern: same matrix."""
    from shellfe.assembly import _node_major

    rng = np.random.default_rng(7)
    n_nodes, n = 30, 90

    def blocks(nb, nl):
        nodes = np.stack([rng.choice(n_nodes, nl, replace=False) for _ in range(nb)])
        d = (3 * nodes[:, :, None] + np.arange(3)).reshape(nb, -1)
        return d

    b = [(blocks(6, 4), blocks(6, 4), None)]
    b = [(r, c, rng.standard_normal((6, 12, 12))) for r, c, _ in b]
    m = [(blocks(5, 4), blocks(5, 3), None)]
    m = [(r, c, rng.standard_normal((5, 12, 9))) for r, c, _ in m]
    assert _node_major(b[0][0]) and not _node_major(np.array([[0, 1, 3]]))
    scatter = BlockAssembler(n, dense_limit=0)
    node = scatter.assemble(b, m, pattern_key=1)
    dense = BlockAssembler(n, dense_limit=n).assemble(b, m, pattern_key=1)
    assert np.abs(node.toarray() - dense).max() < 1e-13
    assert node.has_sorted_indices or np.all(np.diff(node.indices[node.indptr[0]:node.indptr[1]]) > 0)
    # the compiled scatter (no position per entry) and the cached positions give the same matrix, also on reuse
    cached = BlockAssembler(n, dense_limit=0)
    cached.scatter = False
    assert isinstance(scatter._cache[0], str) == compiled.enabled() and not isinstance(cached.assemble(b, m, 1), str)
    assert not isinstance(cached._cache[0], str)
    b2 = [(r, c, 2.5 * v) for r, c, v in b]
    for K1, K2 in ((scatter.assemble(b2, m, 1), cached.assemble(b2, m, 1)),):
        assert np.array_equal(K1.indptr, K2.indptr) and np.array_equal(K1.indices, K2.indices)
        assert np.abs(K1.toarray() - K2.toarray()).max() < 1e-13
    assert scatter.pattern_builds == 1


@pytest.mark.skipif(not compiled.enabled(), reason="numba not installed")
def test_compiled_shell_model_equals_the_numpy_reference_on_a_general_frame():
    """Energy, residual, tangent and positions of the B-free compiled path against the cached-B NumPy path,
    on a surface whose frame varies along both directions (tests/shellfe/test_kernel_frames.py)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from test_kernel_frames import _model

    model, q = _model(3)
    model.compiled = True
    E1, f1, K1 = model.evaluate(q)
    x1 = model.positions(q)
    model.compiled = False
    E0, f0, K0 = model.evaluate(q)
    x0 = model.positions(q)
    assert E1 == pytest.approx(E0, rel=1e-13)
    assert np.abs(f1 - f0).max() <= 1e-12 * np.abs(f0).max()
    assert abs(K1 - K0).max() <= 1e-12 * abs(K0).max()
    assert np.abs(x1 - x0).max() <= 1e-14 * np.abs(x0).max()


def _pair_term(periodic: bool, frame: str = "cylindrical", lengths=None):
    """The inner-wall half of a Case 1 wall pair, its master's surface in the given displacement frame."""
    from shellfe.assemble import ShellModel
    from shellfe.geometry import Cylinder
    from shellfe.space import ShellSpace

    cfg = WallsConfig(walls=((26, 0), (35, 0)), periodic=periodic, lengths=lengths, integration="inner",
                      mesh={"degree": 3, "n_axial": 5, "n_circ": 8})
    system = WallSystem(cfg)
    term = system.terms[0][2]
    if frame != "cylindrical":
        sp0 = term.master.space
        space = ShellSpace(sp0.basis1, sp0.basis2, Cylinder(sp0.surface.radius, frame), n_gauss=cfg.mesh.n_gauss)
        term.master = ShellModel(space, system.materials[1])
    return system, term


@pytest.mark.skipif(not compiled.enabled(), reason="numba not installed")
@pytest.mark.parametrize("periodic,frame,only", [(True, "cylindrical", None), (False, "cylindrical", None),
                                                  (True, "cartesian", None), (True, "cylindrical", 2),
                                                  (True, "cylindrical", 0)])
def test_compiled_radial_projection_equals_the_numpy_reference(periodic, frame, only):
    """``only = 2`` (0): the master moves only circumferentially (axially), so every axial (angular) Newton
    step is exactly zero and the stopping test must not let the other one off (mutants measured the step
    as |d1| - R |d2| or as |d2| + R |d2|)."""
    system, term = _pair_term(periodic, frame, None if periodic else (8.0, 10.0))
    rng = np.random.default_rng(5)
    qs = 2e-2 * rng.standard_normal(term.slave.n_dofs)
    qm = 2e-2 * rng.standard_normal(term.master.n_dofs)
    if only is not None:
        qm = qm.reshape(-1, 3) * (np.arange(3) == only)
        qm, qs = qm.ravel(), np.zeros_like(qs)
    xl = term.slave.positions(qs)
    xl[:, 0] += 0.3                                        # a relative axial shift: pairings across elements
    results = {}
    for comp in (False, True):
        term.compiled, term._xi = comp, None
        cold = term._project(xl, qm)
        warm = term._project(xl @ _rot_x(0.01).T, qm)         # warm start from the last pairing, rotated points
        results[comp] = (cold, warm)
    assert term._compiled_projection()
    for ref, got in zip(results[False], results[True]):
        xi0, x0, a10, a20, aab0, A0, nodes0, N0, geo0 = ref
        xi1, x1, a11, a21, aab1, A1, nodes1, N1, geo1 = got
        assert np.abs(xi1 - xi0).max() <= 1e-11
        for u, v in ((x0, x1), (a10, a11), (a20, a21), (aab0, aab1), (A0, A1), (N0, N1),
                     (geo0.X, geo1.X), (geo0.dX, geo1.dX), (geo0.ddX, geo1.ddX), (geo0.T, geo1.T),
                     (geo0.dT, geo1.dT), (geo0.ddT, geo1.ddT)):
            assert np.abs(u - v).max() <= 1e-11 * max(1.0, np.abs(u).max())
        assert np.array_equal(nodes0, nodes1)
    # the projection solves r = (e1.(x_m - x_l), (e1 x x_l).x_m) = 0 for the rotated points
    x = results[True][1][1]
    xr = xl @ _rot_x(0.01).T
    assert np.abs(x[:, 0] - xr[:, 0]).max() < 1e-12
    assert np.abs((np.cross([1.0, 0, 0], xr)[:, 1:] * x[:, 1:]).sum(1)).max() < 1e-11


def _rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


@pytest.mark.skipif(not compiled.enabled(), reason="numba not installed")
def test_compiled_radial_projection_reports_what_the_numpy_reference_reports():
    from shellfe.wallcontact import ProjectionError

    system, term = _pair_term(False, lengths=(10.0, 8.0))          # the master is shorter than the slave
    xl = term.slave.positions(np.zeros(term.slave.n_dofs))
    for comp in (False, True):
        for shift in (0.0, -1.5, 1.5):                             # off both ends, off the left, off the right
            term.compiled, term._xi = comp, None
            sel = xl[:, 0] < 0 if shift < 0 else (xl[:, 0] > 0 if shift > 0 else slice(None))
            with pytest.raises(ProjectionError, match="beyond the end of the master wall"):
                term._project(xl[sel] + [shift, 0.0, 0.0], np.zeros(term.master.n_dofs))
    # started on the far side, Newton converges to the far-side root of r = 0: refused by both paths;
    # thin tubes (transverse x_m . x_l < 1 nm^2) are not mistaken for it
    cfg = WallsConfig(walls=((9, 0), (18, 0)), integration="inner", mesh={"degree": 3, "n_axial": 4, "n_circ": 8})
    thin = WallSystem(cfg).terms[0][2]
    xl = thin.slave.positions(np.zeros(thin.slave.n_dofs))
    for comp in (False, True):
        thin.compiled, thin._xi = comp, None
        xi = thin._project(xl, np.zeros(thin.master.n_dofs))[0]
        assert np.allclose(np.cos(xi[:, 1]), xl[:, 1] / np.hypot(xl[:, 1], xl[:, 2]))
        thin._xi, thin._xl = xi + [0.0, np.pi], xl.copy()
        with pytest.raises(ProjectionError, match="far side of the master wall"):
            thin._project(xl, np.zeros(thin.master.n_dofs))
    system, term = _pair_term(True)
    xl = term.slave.positions(np.zeros(term.slave.n_dofs))
    qm = 5e-2 * np.random.default_rng(2).standard_normal(term.master.n_dofs)        # a wavy master
    for comp in (False, True):
        term.compiled, term._xi = comp, None
        term.max_projection_iter = 1                               # too few iterations from the cold start
        with pytest.raises(ProjectionError, match="did not converge in 1 iterations"):
            term._project(xl, qm)


@pytest.mark.skipif(not compiled.enabled(), reason="numba not installed")
@pytest.mark.parametrize("integration,twist", [("inner", 0.02), ("outer", 0.02), ("inner", 2.9)])
def test_compiled_residual_pass_equals_the_numpy_reference(integration, twist):
    """Order 1 (the residual of every kept-tangent correction): compiled gap and gap Jacobian against
    _RadialKinematics, and the whole contact term (energy, gradients, frame forces, tractions)."""
    from shellfe.wallcontact import _RadialKinematics

    system = WallSystem(WallsConfig(walls=((26, 0), (35, 0)), mesh={"degree": 3, "n_axial": 4, "n_circ": 8},
                                    integration=integration))
    q = 2e-2 * np.random.default_rng(11).standard_normal(system.n_dofs)
    i, j, term = system.terms[0]
    frames = [(0.13, twist), (0.0, -0.01)]                     # 2.9 rad: registry angles wrap around +-pi
    outs = {}
    for comp in (False, True):
        term.compiled, term._xi = comp, None
        outs[comp] = term.evaluate(q[system.sl(i)], q[system.sl(j)], frames[i], frames[j], 1)
    a, b = outs[False], outs[True]
    assert b["energy"] == pytest.approx(a["energy"], rel=1e-12)
    for key in ("gap", "normal", "grad_slave", "grad_master", "traction", "slave_traction"):
        assert np.abs(b[key] - a[key]).max() <= 1e-11 * max(1.0, np.abs(a[key]).max()), key
    assert np.allclose(b["frame_slave"], a["frame_slave"], rtol=1e-10, atol=1e-14)     # sums over 512 points
    # the Jacobian itself
    term.compiled, term._xi = True, None
    xl = term.slave.positions(q[system.sl(i)])
    xi, xm, a1, a2, aab, A, *_ = term._project(xl, q[system.sl(j)])
    D = np.array([1.0, -term.s * term.Rm])
    kin = _RadialKinematics(xl, xm, a1, a2, aab, A, term.s, term.Q * D[None, :])
    gap, nrm, J6 = compiled.radial_gap(xl, xm, xi, a1, a2, A, term.s, term.Rm, term.psi0, term.axial0,
                                       float(term.master_cylinder.reference_gap) * term.xibar0, term.Q)
    assert np.abs(J6 - kin.J[:, :, :6]).max() <= 1e-12 * np.abs(kin.J).max()
    assert np.abs(kin.J[:, :, 6:12]).max() == 0.0             # no first-order dependence on a_1, a_2


@pytest.mark.parametrize("use_compiled", [False, True] if compiled.enabled() else [False])
@pytest.mark.parametrize("cache_mb,chunk", [(1024.0, 5), (0.0, 5), (1024.0, 1)])
def test_a_shell_model_in_chunks_equals_one_chunk(use_compiled, cache_mb, chunk):
    """Elements in chunks of 5 or 1 (with and without the cached kinematic operators) give the energy, residual and
    tangent of one chunk to round-off: the chunking is a memory bound, never a result."""
    from shellfe.assemble import ShellModel

    system = _case1_coarse()
    base = system.models[0]
    q = 2e-2 * np.random.default_rng(4).standard_normal(base.n_dofs)
    ref = ShellModel(base.space, system.materials[0], compiled=use_compiled)
    chunked = ShellModel(base.space, system.materials[0], compiled=use_compiled, chunk=chunk, cache_limit_mb=cache_mb)
    assert base.space.n_elements > 2 * chunk
    E0, f0, K0 = ref.evaluate(q, 2)
    E1, f1, K1 = chunked.evaluate(q, 2)
    K0, K1 = (K.toarray() if sp.issparse(K) else K for K in (K0, K1))
    assert E1 == pytest.approx(E0, rel=1e-12)
    assert np.abs(f1 - f0).max() <= 1e-12 * np.abs(f0).max()
    assert np.abs(K1 - K0).max() <= 1e-12 * np.abs(K0).max()


@pytest.mark.skipif(not compiled.enabled(), reason="numba not installed")
@pytest.mark.parametrize("periodic", [False, True])
def test_streamed_tangent_equals_the_assembled_one(periodic):
    """The sparse tangent streamed chunk by chunk into its CSR data (shell and contact blocks, no block array
    held) is the matrix assembled from all blocks at once, with the same structure; also on pattern reuse."""
    cfg = WallsConfig(walls=((26, 0), (35, 0), (44, 0)), periodic=periodic,
                      lengths=None if periodic else (6.0, 8.0, 10.0),
                      mesh={"degree": 3, "n_axial": 8, "n_circ": 8, "same_element_size": True}, integration="inner")
    system = WallSystem(cfg)
    system._assembler = BlockAssembler(system.n_dofs, dense_limit=0)
    for t in system.terms:
        t[2].chunk_points = 200                          # several chunks of slave elements
    for m in system.models:
        m.chunk = 7
    rng = np.random.default_rng(11)
    for it in range(2):
        q = 2e-3 * rng.standard_normal(system.n_dofs)
        system.stream_tangent = True
        assert system._streams()
        E1, f1, K1 = system.evaluate(q, 0.07, 2)
        system.stream_tangent = False
        E0, f0, K0 = system.evaluate(q, 0.07, 2)
        assert abs(E1 - E0) <= 1e-12 * abs(E0) and np.abs(f1 - f0).max() <= 1e-12 * np.abs(f0).max()
        assert np.array_equal(K1.indptr, K0.indptr) and np.array_equal(K1.indices, K0.indices)
        assert np.abs((K1 - K0).data).max() <= 1e-12 * np.abs(K0.data).max()


def _chain_laplacian(n_rows: int, n_around: int) -> sp.csc_matrix:
    """SPD 5-point Laplacian (+ identity) on a cylinder grid: ``n_rows`` rings of ``n_around`` points."""
    import scipy.sparse as sps

    ring = sps.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n_around, n_around)).tolil()
    ring[0, -1] = ring[-1, 0] = -1
    axis = sps.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n_rows, n_rows))
    A = sps.kron(sps.identity(n_rows), ring) + sps.kron(axis, sps.identity(n_around)) + sps.identity(n_rows * n_around)
    rng = np.random.default_rng(3)
    p = rng.permutation(n_rows * n_around)                 # scrambled numbering: the ordering must find the band
    return sp.csc_matrix(A.tocsr()[p][:, p])


def _has_pardiso() -> bool:
    try:
        import pypardiso  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.parametrize("solver", ["superlu", pytest.param("pardiso", marks=pytest.mark.skipif(
    not _has_pardiso(), reason="pypardiso (extra [pardiso]) not installed"))])
@pytest.mark.parametrize("shape, banded", [((400, 6), True), ((24, 24), False)])
def test_band_ordering_for_long_chains_and_minimum_degree_otherwise(shape, banded, solver, monkeypatch):
    """A long thin cylinder grid (a tube) gets the banded ordering, a square one minimum degree; either way the
    solve is exact and the inertia is that of the matrix (also when shifted to be indefinite). The same with
    PARDISO's symmetric indefinite factorization where it is installed."""
    from shellfe import linalg as solve_mod
    from shellfe.linalg import _band_ordering, _factor_sparse

    monkeypatch.setattr(solve_mod, "PARDISO_MIN_DOFS", 1 if solver == "pardiso" else 10 ** 12)
    monkeypatch.setattr(solve_mod, "PARDISO_ENVELOPE", 0.0)          # every band counts as wide here
    A = _chain_laplacian(*shape)
    assert (_band_ordering(A) is not None) == banded              # the original, imported before the patch
    b = np.cos(np.arange(A.shape[0]))
    for shift in (0.0, 2.5):
        M = sp.csc_matrix(A - shift * sp.identity(A.shape[0]))
        solve, n_neg = _factor_sparse(M)
        x = solve(b)
        assert isinstance(getattr(solve, "__self__", None), solve_mod._PardisoFactors) == (solver == "pardiso")
        assert np.linalg.norm(M @ x - b) <= 1e-10 * np.linalg.norm(b)
        X = solve(np.stack([b, 2 * b], 1))                 # several right-hand sides (the Woodbury split)
        assert np.allclose(X[:, 1], 2 * x)
        expected = int((np.linalg.eigvalsh(M.toarray()) < 0).sum())
        assert n_neg == expected and (expected > 0) == (shift > 0)


@pytest.mark.skipif(not _has_pardiso(), reason="pypardiso (extra [pardiso]) not installed")
def test_pardiso_factors_are_released_with_their_solve(monkeypatch):
    """PARDISO holds its factors outside Python's memory: they must go when the solve that uses them goes
    (a Newton run factorizes once per iteration; kept factors would add up to gigabytes on long tubes)."""
    import gc
    import weakref

    from shellfe import linalg

    monkeypatch.setattr(linalg, "PARDISO_MIN_DOFS", 1)
    monkeypatch.setattr(linalg, "PARDISO_ENVELOPE", 0.0)
    solve, n_neg = linalg._factor_sparse(_chain_laplacian(200, 6))
    factors = solve.__self__
    assert isinstance(factors, linalg._PardisoFactors) and n_neg == 0
    released = []
    original = factors.solver.free_memory
    factors.solver.free_memory = lambda everything=False: (released.append(everything), original(everything))
    ref = weakref.ref(factors)
    del solve, factors
    gc.collect()
    assert ref() is None and released == [True]



@pytest.mark.skipif(not _has_pardiso(), reason="pypardiso (extra [pardiso]) not installed")
def test_a_narrow_band_stays_with_superlu_and_a_wide_one_goes_to_pardiso(monkeypatch):
    """Where PARDISO is installed, a large tangent with a narrow banded envelope (a chain one cross-section wide,
    like two walls) is factorized by banded SuperLU and a wide one (a square grid, like five coupled walls at a
    micrometre) by PARDISO; both give the same solution."""
    from shellfe import linalg

    monkeypatch.setattr(linalg, "PARDISO_MIN_DOFS", 100)
    narrow, wide = _chain_laplacian(600, 4), _chain_laplacian(40, 40)
    s_narrow, _ = linalg._factor_sparse(narrow)
    s_wide, _ = linalg._factor_sparse(wide)
    assert not isinstance(getattr(s_narrow, "__self__", None), linalg._PardisoFactors)
    assert isinstance(getattr(s_wide, "__self__", None), linalg._PardisoFactors)
    for A, solve in ((narrow, s_narrow), (wide, s_wide)):
        b = np.sin(np.arange(A.shape[0]))
        assert np.linalg.norm(A @ solve(b) - b) <= 1e-10 * np.linalg.norm(b)


@pytest.mark.parametrize("split", [False, True])
def test_the_stabilizing_shift_is_estimated_from_the_kept_factorization(split, monkeypatch):
    """On a large indefinite tangent the shift comes from the pencil's eigenvalues nearest zero (ARPACK on the
    unshifted factorization): K_r + mu D is positive definite at the estimate and not at a fifth of it."""
    from shellfe import linalg
    from shellfe.linalg import ReducedTangent

    monkeypatch.setattr(linalg, "SHIFT_ESTIMATE_MIN_DOFS", 100)
    A = _chain_laplacian(60, 6)
    n = A.shape[0]
    K = sp.csr_matrix(A - 1.05 * sp.identity(n))          # a few negative eigenvalues near zero
    P = sp.identity(n, format="csr")
    if split:                                              # a dense tie row: the Woodbury path
        rows = [np.ones(n)]
        from shellfe.constraints import Constraints
        from shellfe.walls import _tie_rows

        c = Constraints(n)
        _tie_rows(c, np.array(rows), np.arange(n))
        P, g = c.build()
    PT = P.T.tocsr()
    red = ReducedTangent(PT, K, P)
    assert red.split == split
    _, n_neg = red.solve(np.ones(red.size))
    assert n_neg > 0
    mu = red.shift_estimate(n_neg)
    assert mu is not None and mu > 0
    assert red.solve(np.ones(red.size), mu)[1] == 0                # positive definite at the estimate
    assert red.solve(np.ones(red.size), mu / 5)[1] > 0             # and the estimate is not far above the need
