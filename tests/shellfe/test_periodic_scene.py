"""Periodic cell of the rigid-master scene: an infinitely long tube (coarse meshes, few steps)."""
import numpy as np
import pytest
from pydantic import ValidationError

from contactlaws.nanotube import PAPER_CASES
from cntstudies.shell_scene import MeshConfig, SceneConfig, run_scene

PER = PAPER_CASES[1].axial_period          # (26,0)@(35,0): l_a = 3 a_cc = 0.4191 nm
COARSE = dict(degree=2, n_axial=4, n_circ=32)   # n_axial + degree even: allowed for a periodic cell only


def _cell(periods: int = 5, n_axial: int = 4, **kw) -> SceneConfig:
    mesh = {**COARSE, "n_axial": n_axial}
    return SceneConfig(periodic=True, length=periods * PER, mesh=mesh, progress=False, **kw)


def test_periodic_config_validation():
    assert PER == pytest.approx(3 * 0.1397)
    cfg = SceneConfig(periodic=True, mesh=COARSE)
    geo = cfg.resolved()
    assert geo["periodic"] and geo["cell_periods"] == 5             # smallest multiple >= 2 nm
    assert geo["length"] == pytest.approx(5 * PER) and geo["length"] >= 2.0
    assert SceneConfig(periodic=True, length=2 * PER, mesh=COARSE).resolved()["length"] == pytest.approx(2 * PER)
    with pytest.raises(ValidationError, match="length = 1.*whole number of the pair's common axial period"):
        SceneConfig(periodic=True, length=1.0, mesh=COARSE)
    with pytest.raises(ValidationError, match="length"):
        SceneConfig(periodic=True, length=2.5 * PER, mesh=COARSE)
    with pytest.raises(ValidationError, match="n_axial > mesh.degree"):
        SceneConfig(periodic=True, mesh=dict(degree=3, n_axial=3, n_circ=32))
    # the centre-row rule stays for finite tubes
    with pytest.raises(ValidationError, match="n_axial"):
        SceneConfig(mesh=COARSE)
    with pytest.raises(ValidationError, match="n_axial"):
        MeshConfig(**COARSE)
    assert SceneConfig(mesh=dict(COARSE, n_axial=5)).resolved()["periodic"] is False


def test_periodic_pullout_period_reaction_and_attributes():
    """Force periodic with l_a/2, P = -P_1 sin(4 pi u / l_a) sign, tie reaction = master force, no NaN."""
    ds = run_scene(_cell(loading=dict(n_steps=8)))
    assert ds.attrs["converged"] == 1
    P = ds["pullout_force"].values
    assert np.all(np.isfinite(P)) and np.all(np.isfinite(ds["residual_history"].values[:, 0]))
    assert ds["u"].values[-1] == pytest.approx(PER)
    assert np.allclose(P[:5], P[4:], atol=1e-9 * abs(P).max())       # period l_a / 2
    assert abs(P[0]) < 1e-9 and P[1] < 0 and P[3] > 0
    assert abs(P[2]) < 1e-9 * abs(P).max()
    assert np.allclose(P, ds["pullout_force_reaction"].values, rtol=1e-9, atol=1e-12)
    per_nm = -P[1] / (5 * PER)                                       # finite 10 nm tube: 2.05 nN / 10.06 nm
    assert 0.15 < per_nm < 0.25
    assert ds.attrs["periodic"] == 1 and ds.attrs["cell_length"] == pytest.approx(5 * PER)
    assert ds.attrs["slave_axial_strain"] == 0.0
    assert "mean axial strain is 0" in ds.attrs["slave_axial_strain_note"]
    assert 1.0 < ds.attrs["slave_radius_relaxed"] < 1.01


def test_periodic_force_is_energy_derivative():
    """pullout_force = dPi/du along the equilibrium path: Richardson-extrapolated central differences."""
    h = PER / 128
    ds = run_scene(_cell(loading=dict(max=4 * h, n_steps=4)))
    assert ds.attrs["converged"] == 1
    Pi = ds["interaction_energy"].values + ds["strain_energy"].values
    P = ds["pullout_force"].values
    d1 = (Pi[3] - Pi[1]) / (2 * h)
    d2 = (Pi[4] - Pi[0]) / (4 * h)
    dPi = (4 * d1 - d2) / 3
    assert abs(P[2]) > 0.05
    assert dPi == pytest.approx(P[2], rel=1e-4)
    assert d1 != pytest.approx(-P[2], rel=0.5)                       # the sign is checked too


def test_doubling_the_cell_doubles_the_force():
    one = run_scene(_cell(5, 4, loading=dict(max=PER / 8, n_steps=1)))
    two = run_scene(_cell(10, 8, loading=dict(max=PER / 8, n_steps=1)))
    assert one.attrs["converged"] == 1 and two.attrs["converged"] == 1
    assert two.attrs["n_dofs"] == 2 * one.attrs["n_dofs"]
    p1, p2 = one["pullout_force"].values[-1], two["pullout_force"].values[-1]
    assert abs(p1) > 0.1
    assert p2 == pytest.approx(2 * p1, rel=1e-6)
    e1, e2 = one["interaction_energy"].values[-1], two["interaction_energy"].values[-1]
    assert e2 == pytest.approx(2 * e1, rel=1e-9)
    assert two.attrs["slave_radius_relaxed"] == pytest.approx(one.attrs["slave_radius_relaxed"], rel=1e-9)


def test_periodic_twist_converges_with_tie_reaction():
    ds = run_scene(_cell(loading=dict(kind="twist", n_steps=2)))
    assert ds.attrs["converged"] == 1
    M = ds["twisting_moment"].values
    assert np.all(np.isfinite(M))
    assert np.allclose(M, ds["twisting_moment_reaction"].values, atol=1e-6 * max(1.0, abs(M).max()))
    assert abs(M).max() < 1e-2                                       # zigzag pair: no torque to discretization
