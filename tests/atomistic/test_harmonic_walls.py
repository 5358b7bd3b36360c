"""The harmonic-lattice-walls diagnosis (benchmarks/diag_harmonic_walls.py), which locates the atoms rung's
armchair residual in the walls' lattice response: its smallest pair against the committed statics."""
import importlib.util
from pathlib import Path

import pytest

from cntatomistic import adapter

OK, WHY = adapter.lammps_available()
pytestmark = [pytest.mark.lammps, pytest.mark.skipif(not OK, reason=f"LAMMPS extra missing: {WHY}")]
BENCH = Path(__file__).resolve().parents[2] / "benchmarks"


def test_harmonic_lattice_walls_reproduce_the_armchair_statics():
    """a6-11, LJ inside AIREBO (about 25 s): each wall its own relaxed lattice with its Hessian, every atom free,
    the engine's LJ pair sums between them. Measured: -1.0 % in amplitude and the gap to 1e-6 nm, where the atoms
    rung's Kirchhoff-Love walls give +11.9 %."""
    import sys

    sys.path.insert(0, str(BENCH))
    spec = importlib.util.spec_from_file_location("diag_harmonic_walls", BENCH / "diag_harmonic_walls.py")
    diag = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(diag)
    diag.bench.use_potential("LJ-AIREBO")
    rec = diag.run("a6-11")
    assert all(p["residual"] < 1e-5 for p in rec["points"])       # Newton converged [nN] (per-atom forces ~3e-2)
    assert abs(rec["amplitude"] / rec["statics_amplitude"] - 1) < 0.03
    assert rec["gap_last"] == pytest.approx(rec["statics_gap"], abs=1e-4)
    P = [p["P"] for p in rec["points"]]
    assert abs(P[0]) < 1e-6 * rec["amplitude"] and P[1] < 0 < P[3]                  # odd, phase of the statics
