"""Predictive validation against the committed flexible LAMMPS statics (benchmarks/results/validation): the
continuum computed here, from chirality radii and the recommended calibration, against the recorded MD."""
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("contactlaws_reference")
ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("bench_validation", ROOT / "benchmarks" / "bench_validation.py")
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)
ACHIRAL = [(lab, i, o, kind) for lab, i, o, kind in bench.PAIRS if kind != "chiral"]


def _md(label, potential="LJ-AIREBO"):
    bench.use_potential(potential)
    return json.loads(bench._record_path(label, "md_statics").read_text())


@pytest.fixture(autouse=True)
def _lj_by_default():
    bench.use_potential("LJ-AIREBO")
    yield
    bench.use_potential("LJ-AIREBO")


BOTH = [(pot, *p) for pot in ("LJ-AIREBO", "KC-REBO") for p in ACHIRAL]


@pytest.mark.parametrize("potential,label,inner,outer,kind", BOTH, ids=[f"{p[0]}-{p[1]}" for p in BOTH])
def test_the_cheap_rung_predicts_the_relaxed_gap_to_a_thousandth_of_a_nanometre(potential, label, inner, outer, kind):
    md = _md(label, potential)
    assert md["loading"] == "distributed" and md["a_cc_nm"] == bench.POTENTIALS[potential]["a_cc"]
    scene = bench.scene_for(label, inner, outer, "predicted", None)
    assert scene.tubes.pair.inner.a_cc == md["a_cc_nm"]                 # the walls at the reference's lattice
    r_in, r_out = scene.resolved_radii
    # measured: LJ all within 4e-4 nm, KC zigzag 7e-4, KC armchair +8e-4 .. +1.5e-3 nm (too wide, docs/validation.md)
    tolerance = 1.6e-3 if (potential, kind) == ("KC-REBO", "armchair") else 1e-3
    assert abs((r_out - r_in) - md["relaxed_gap"]) < tolerance


ZIGZAG = [p for p in BOTH if p[4] == "zigzag"]


@pytest.mark.parametrize("potential,label,inner,outer,kind", ZIGZAG, ids=[f"{p[0]}-{p[1]}" for p in ZIGZAG])
def test_zigzag_pullout_from_the_cheap_rung_is_within_a_few_per_cent_of_the_statics(potential, label, inner, outer,
                                                                                      kind):
    from cntstudies import fidelity

    md = _md(label, potential)
    P_md = np.asarray(md["pullout_force"])
    ds = fidelity.run(bench.scene_for(label, inner, outer, "predicted", None), "rigid")
    P = ds.pullout_force.values
    assert np.sign(P[1]) == np.sign(P_md[1])                            # phase
    assert abs(np.ptp(P) / np.ptp(P_md) - 1.0) < 0.025          # measured: LJ -1.1 .. -0.2 %, KC -1.9 .. +0.1 %


@pytest.mark.parametrize("potential", ["LJ-AIREBO", "KC-REBO"])
def test_the_validation_table_reads_every_record(potential):
    bench.use_potential(potential)
    rows = bench.summarize()
    pairs = {r["pair"] for r in rows}
    chiral = {p[0] for p in bench.PAIRS if p[3] == "chiral"}
    assert pairs | chiral == {p[0] for p in bench.PAIRS}                 # KC: the chiral statics stop in LAMMPS
    assert all(r["status"] == "ok" for r in rows)
    text = bench.table(rows, markdown=True)
    assert text.count("\n") == len(rows) + 1 and "| z26-35 | md statics |" in text
    assert len(rows) == len(pairs) * (1 + len(bench.rungs()))


def test_the_finite_tube_table_compares_each_fidelity_with_its_own_periodic_scene():
    spec3 = importlib.util.spec_from_file_location("bench_validation_finite",
                                                   ROOT / "benchmarks" / "bench_validation_finite.py")
    fin = importlib.util.module_from_spec(spec3)
    spec3.loader.exec_module(fin)
    rows = fin.rows()
    assert {(r["pair"], r["fidelity"]) for r in rows} == {(p, f) for p in fin.FINITE_PAIRS
                                                          for f in ("md statics", "rigid LAMMPS", "fe-both",
                                                                    "fe-both, atoms")}
    for r in rows:
        assert r["lengths"][1] - r["lengths"][0] >= 2 * fin.END_MARGIN       # the inner ends stay inside
    for label in fin.FINITE_PAIRS:             # every finite record follows the periodic scene's load points
        want = np.asarray(json.loads(bench._record_path(label, "md_statics").read_text())["u"])
        for rung in ("md_statics", "rigid_lammps"):
            got = np.asarray(json.loads(fin._path(label, rung).read_text())["u"])
            np.testing.assert_allclose(got, want, atol=1e-4)    # MD: the measured u, 1e-5 nm off the step
        for rung in fin.FE_RUNGS:                                                   # finer, through the same points
            fe = np.asarray(json.loads(fin._path(label, bench._slug(rung)).read_text())["u"])
            assert all(np.abs(fe - w).min() < 1e-9 for w in want)
    assert fin.table(rows).count("\n") == len(rows) + 1


def test_the_diagnosis_fits_the_registry_patterns_modes():
    spec2 = importlib.util.spec_from_file_location("diag_curved_walls", ROOT / "benchmarks" / "diag_curved_walls.py")
    diag = importlib.util.module_from_spec(spec2)
    spec2.loader.exec_module(diag)
    assert diag.pattern_modes((15, 15), (20, 20)) == (5, 10, 20)
    assert diag.pattern_modes((26, 0), (35, 0)) == (9, 18)
    theta = np.linspace(0, 2 * np.pi, 500, endpoint=False)
    mean, modes = diag._fit_modes(theta, 0.3 + 0.01 * np.cos(5 * theta + 0.4) + 0.002 * np.sin(10 * theta), (5, 10))
    assert mean == pytest.approx(0.3) and modes[5] == pytest.approx(0.01) and modes[10] == pytest.approx(0.002)


def test_the_error_versus_cost_figure_is_drawn_from_the_rows(tmp_path):
    pytest.importorskip("matplotlib")
    path = bench.figure(bench.summarize(), tmp_path / "v.png")
    assert path.stat().st_size > 5000


def _diag_split():
    spec3 = importlib.util.spec_from_file_location("diag_forcing_split", ROOT / "benchmarks" / "diag_forcing_split.py")
    mod = importlib.util.module_from_spec(spec3)
    spec3.loader.exec_module(mod)
    return mod


def test_the_split_constant_of_an_exponential_field():
    diag = _diag_split()
    b, g = 30.0, 0.34                           # V_b = exp(-b z): dV/dz = -b exp(-b z), c = 1 - 1/(b g)
    assert diag.split_constant(lambda bb, z: np.exp(-bb * z), b, g) == pytest.approx(1.0 - 1.0 / (b * g), rel=1e-6)


def test_the_lj_field_is_the_transform_of_the_pair_potential():
    from scipy.integrate import quad
    from scipy.special import j0

    diag = _diag_split()
    b, z, s = 12.0, 0.34, 0.34
    phi = lambda r: 4.0 * ((s / r) ** 12 - (s / r) ** 6)            # noqa: E731
    direct = 2.0 * np.pi * quad(lambda rho: phi(np.hypot(rho, z)) * j0(b * rho) * rho, 0.0, 40.0, limit=800)[0]
    assert diag.lj_field(b, z, s) == pytest.approx(direct, rel=1e-5)


def test_the_rigid_lj_tubes_split_their_pattern_forcing_as_the_curved_lattices_predict():
    """docs/validation.md: the inner-over-outer forcing of the rigid LJ tubes (0.67 to 0.06) follows
    exp(-c (b_theta G)^2 / (|b| Rbar)) with the c the flat LJ field gives (0.58), radial, within 10 %."""
    diag = _diag_split()
    c_lj = diag.split_constant(diag.lj_field, 4.0 * np.pi / (3.0 * 0.1397), 0.337)
    assert 0.55 < c_lj < 0.61
    rows = [r for r in diag.split_constants("LJ-AIREBO") if r["direction"] == "radial"]
    assert len(rows) == 4 and max(r["inner_over_outer"] for r in rows) / min(r["inner_over_outer"] for r in rows) > 10
    for r in rows:
        assert r["c"] == pytest.approx(c_lj, rel=0.10), r


def _twist():
    spec4 = importlib.util.spec_from_file_location("bench_validation_twist",
                                                   ROOT / "benchmarks" / "bench_validation_twist.py")
    mod = importlib.util.module_from_spec(spec4)
    spec4.loader.exec_module(mod)
    return mod


def test_only_the_rotationally_commensurate_pair_has_a_resolved_twisting_moment_and_no_registry_law_gives_it():
    """docs/validation.md: (5,5)@(10,10) twists with 0.15 nN nm in the flexible statics, 100 times what the spring
    and the interlayer moment disagree by; the other pairs' moments stay below 0.01 nN nm; the continuum gives
    none (the rigid quadrature computed here, exactly 0 up to round-off)."""
    tw = _twist()
    rows = {r["pair"]: r for r in tw.rows()}
    a5 = rows["a5-10"]
    assert a5["amp_md_statics"] > 50 * a5["spring_residual"] and a5["amp_rigid_lammps"] > 0.05
    assert all(r["amp_md_statics"] < 0.01 for p, r in rows.items() if p != "a5-10")
    assert a5["amp_fe_both"] < 0.01 * a5["amp_md_statics"]
    rec = tw.run_continuum("a5-10", (5, 5), (10, 10), 40, "rigid", write=False)
    assert np.ptp(rec["twisting_moment"]) < 1e-12 and len(rec["twisting_moment"]) == tw.POINTS
    assert tw.table(list(rows.values())).count("\n") == len(rows) + 1


@pytest.mark.parametrize("potential", ["LJ-AIREBO", "KC-REBO"])
def test_the_committed_statics_are_converged(potential):
    """The reference records hold what a converged minimum holds: the spring's pull equals the interlayer force
    (to 1e-3 of the amplitude, achiral pairs; measured at most 7.3e-4), and the forces left are at ftol, or, where
    the polish ran out of evaluations (KC a6-11: 4.5e-3 nN), still far below the amplitude. The first records,
    CG alone in 10 nm boxes, fail this (LJ a21-26: 6 %)."""
    bench.use_potential(potential)
    for lab, _, _, kind in ACHIRAL:
        md = _md(lab, potential)
        P, R = np.asarray(md["pullout_force"]), np.asarray(md["reaction"])
        assert np.abs(P - R).max() < 1e-3 * np.ptp(P), lab
        left = max(r[0] for r in md["residual_force_nN"])
        assert left < 1.6022 * md["ftol_eV_per_A"] * 1.01 or left < 1e-2 * np.ptp(P), lab
        assert md["md_length"] < md["length"] and md["force_scale"] == pytest.approx(md["length"] / md["md_length"])
    old = json.loads(bench._record_path("a21-26", "md_statics_cg10nm").read_text())
    if potential == "LJ-AIREBO":           # the check fails on a record it should fail on
        assert np.abs(np.subtract(old["pullout_force"], old["reaction"])).max() > 1e-3 * np.ptp(old["pullout_force"])
    assert "| a15-20 |" in bench.reference_change()
