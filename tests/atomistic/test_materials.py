"""Shell constants measured with LAMMPS (cntatomistic.materials); skipped without the [md] extra."""
import json
from pathlib import Path

import numpy as np
import pytest

from cntatomistic import adapter

OK, WHY = adapter.lammps_available()
pytestmark = [pytest.mark.lammps, pytest.mark.skipif(not OK, reason=f"LAMMPS extra missing: {WHY}")]
COMMITTED = (Path(__file__).resolve().parents[2] / "plugins" / "reference" / "src" / "contactlaws_reference" / "data"
             / "shell_constants.json")


def test_the_membrane_constants_are_those_committed_and_do_not_depend_on_the_strain_step():
    from cntatomistic.materials import membrane_constants

    committed = json.loads(COMMITTED.read_text())["airebo"]["values"]
    m = membrane_constants("airebo")
    assert m["lam"] == pytest.approx(committed["lam"], abs=1e-3) and m["mu"] == pytest.approx(committed["mu"], abs=1e-3)
    half = membrane_constants("airebo", strain=0.001)                 # quadratic: the step does not matter
    assert half["C11"] == pytest.approx(m["C11"], rel=0.02) and half["C12"] == pytest.approx(m["C12"], rel=0.05)
    assert m["rms"] < 1e-4 and abs(m["prestress"]) < 0.5                  # AIREBO's bond is the built 0.1397 nm


def test_rebo_graphene_has_its_known_poisson_ratio_and_bending_stiffness():
    from cntatomistic.materials import shell_constants

    c = shell_constants("rebo", tubes=((10, 0), (14, 0), (20, 0), (8, 8), (12, 12)))
    assert 0.38 < c.nu < 0.45                                             # REBO: 0.40-0.43 in the literature
    assert c.c_b == pytest.approx(0.225, abs=0.015)                      # 1.4 eV (Lu, Arroyo & Huang 2009)
    R = np.array([t["radius"] for t in c.tubes])
    w = np.array([t["strain_energy_per_area"] for t in c.tubes])
    assert np.all(np.diff(w[np.argsort(R)]) < 0)                          # flatter tubes store less


def test_rigid_tubes_take_the_whole_system_airebo():
    from cntatomistic.tubes import rigid_tube_scan

    ds = rigid_tube_scan(inner=(10, 0), outer=(19, 0), cells=2, potential="LJ-AIREBO", steps=[0.0, 0.05, 0.1])
    P = ds.pullout_force.values
    assert abs(P[0]) < 1e-6 and P[1] < 0 < -P[1] and ds["cells"].values.tolist() == [2, 2]
    assert "total potential energy" in ds["interaction_energy"].attrs["long_name"]     # not the interlayer part
    with pytest.raises(ValueError, match="intralayer"):
        from cntatomistic.materials import membrane_constants

        membrane_constants("tersoff")


def test_rebos_own_bond_is_the_lattice_of_the_kc_calibration():
    """A flat REBO sheet has its energy minimum at 0.14203 nm (AIREBO's at 0.1397 nm): the KC reference builds its
    walls there, and the committed REBO constants, measured about that lattice, carry no prestress."""
    from contactlaws_reference.calibrate import BOND_LENGTH
    from cntatomistic.adapter import shipped_potentials_dir
    from cntatomistic.materials import _sheet, membrane_constants
    from cntatomistic.runner import LammpsSession

    a = np.linspace(0.1410, 0.1430, 5)
    e = []
    for x in a:
        s = _sheet(4, 7, x)
        with LammpsSession(s, lambda d: ["pair_style rebo", f"pair_coeff * * {shipped_potentials_dir()}/CH.rebo C"]) as S:
            e.append(S.evaluate() / s.n_atoms)
    c = np.polyfit(a, e, 2)
    assert -c[1] / (2 * c[0]) == pytest.approx(BOND_LENGTH["rebo"], abs=2e-5)
    committed = json.loads(COMMITTED.read_text())["rebo"]
    assert committed["a_cc_nm"] == BOND_LENGTH["rebo"]
    m = membrane_constants("rebo", a_cc=BOND_LENGTH["rebo"])
    assert m["lam"] == pytest.approx(committed["values"]["lam"], abs=1e-3) and abs(m["prestress"]) < 0.05
