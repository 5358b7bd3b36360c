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


def _md(label):
    return json.loads((bench.RESULTS / f"{label}--md_statics.json").read_text())


@pytest.mark.parametrize("label,inner,outer,kind", ACHIRAL, ids=[p[0] for p in ACHIRAL])
def test_the_cheap_rung_predicts_the_relaxed_gap_to_a_thousandth_of_a_nanometre(label, inner, outer, kind):
    md = _md(label)
    scene = bench.scene_for(label, inner, outer, "predicted", None)
    r_in, r_out = scene.resolved_radii
    assert abs((r_out - r_in) - md["relaxed_gap"]) < 1e-3                # measured: all within 4e-4 nm


@pytest.mark.parametrize("label,inner,outer,kind", [p for p in ACHIRAL if p[3] == "zigzag"],
                         ids=[p[0] for p in ACHIRAL if p[3] == "zigzag"])
def test_zigzag_pullout_from_the_cheap_rung_is_within_a_few_per_cent_of_the_statics(label, inner, outer, kind):
    from cntstudies import fidelity

    md = _md(label)
    P_md = np.asarray(md["pullout_force"])
    ds = fidelity.run(bench.scene_for(label, inner, outer, "predicted", None), "rigid")
    P = ds.pullout_force.values
    assert np.sign(P[1]) == np.sign(P_md[1])                            # phase
    assert abs(np.ptp(P) / np.ptp(P_md) - 1.0) < 0.02                   # measured: +0.8 .. +1.5 %


def test_the_validation_table_reads_every_record():
    rows = bench.summarize()
    pairs = {r["pair"] for r in rows}
    assert pairs == {p[0] for p in bench.PAIRS}
    assert all(r["status"] == "ok" for r in rows)
    text = bench.table(rows, markdown=True)
    assert text.count("\n") == len(rows) + 1 and "| z26-35 | md statics |" in text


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
