"""Shell obstacle course on the documented meshes (docs/shellfe.md), tolerances 1-2%."""
import pytest

from shellfe import obstacle as ob


def test_scordelis_lo_16():
    r = ob.scordelis_lo(16, 3)
    assert r.value == pytest.approx(0.3006, rel=0.01)


def test_pinched_cylinder_32x64():
    r = ob.pinched_cylinder(32, 64, 3)
    assert r.value == pytest.approx(1.8248e-5, rel=0.02)


def test_hemisphere_hole_16x64():
    r = ob.hemisphere(16, 64, 3)
    assert r.max_reaction < 1e-6            # symmetry constraints carry no load
    assert r.value == pytest.approx(0.0924, rel=0.02)


def test_coarse_meshes_are_worse():
    # convergence from below (membrane locking at coarse meshes) - the tests above can fail
    assert ob.pinched_cylinder(8, 16, 3).ratio < 0.5
    assert ob.hemisphere(4, 16, 3).ratio < 0.5


@pytest.mark.slow
def test_pinched_cylinder_fine():
    r = ob.pinched_cylinder(32, 128, 3)
    assert r.value == pytest.approx(1.8248e-5, rel=0.01)


def test_bad_input():
    with pytest.raises(ValueError, match="multiple of 4"):
        ob.hemisphere(4, 10)
